"""The HTML report of the README's main job as a person sees it: rendered by a real headless
Chromium, every plot loaded, no failed request, no console error, no wider than a 1280 px window, its
verdict on the first screen; a screenshot beside it.
(The bogie study's report is checked the same way in tests/test_bogie_squeal.py.)"""

import json
import subprocess
import sys

from .browser import assert_report_renders
from .conftest import REPO


def test_run_report_renders_in_a_browser(tmp_path):
    out = tmp_path / "case01"
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "run", "case01", "--native", "--duration", "0.3", "--out",
                        str(out)], cwd=REPO, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    # the run ends with its verdict: Case 1 squeals (Section 5.7.2: the (3,0) mode at 1.1 kHz), at the
    # summary's dominant frequency and level
    verdict = r.stdout.splitlines()[-1]
    assert verdict.startswith(f"SQUEAL: {s['dominant_frequency_hz']:.0f} Hz, wheel mode {s['dominant_mode']}, ")
    assert f"{s['spl_dba']:.1f} dB(A) at 7.5 m (point source)" in verdict and s["spl_dba"] > 80.0
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert {"spectra.png", "time_histories.png"} <= set(pngs)
    seen = assert_report_renders(out / "report.html", expect_images=len(pngs))
    assert len(seen.images) == len(pngs)                       # each plot of the folder, once
    assert s["title"] in seen.title
    assert verdict in seen.text                                # the answer is on the page, first (the banner
    assert seen.verdict_bottom is not None                     # within the first screen: assert_report_renders)
    # re-rendering the report does not embed its own screenshot
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "report", str(out), "--quiet"], cwd=REPO,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "report.png" not in (out / "report.html").read_text()
    assert len(assert_report_renders(out / "report.html").images) == len(pngs)
