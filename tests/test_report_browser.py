"""The HTML report of the README's main job as a person sees it: rendered by a real headless
Chromium, every plot loaded, no failed request, no console error; a screenshot beside it.
(The bogie study's report is checked the same way in tests/test_bogie_squeal.py.)"""

import json
import subprocess
import sys

from .browser import assert_report_renders
from .conftest import REPO


def test_run_report_renders_in_a_browser(tmp_path):
    out = tmp_path / "case01"
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "run", "case01", "--native", "--duration", "0.3", "--out",
                        str(out), "--quiet"], cwd=REPO, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert {"spectra.png", "time_histories.png"} <= set(pngs)
    seen = assert_report_renders(out / "report.html", expect_images=len(pngs))
    assert len(seen.images) == len(pngs)                       # each plot of the folder, once
    assert s["title"] in seen.title
    assert f"{s['dominant_frequency_hz']:.6g}" in seen.text    # the answer is on the page, not only in JSON
    # re-rendering the report does not embed its own screenshot
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "report", str(out), "--quiet"], cwd=REPO,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "report.png" not in (out / "report.html").read_text()
    assert len(assert_report_renders(out / "report.html").images) == len(pngs)
