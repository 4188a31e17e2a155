"""Sweeps on a local 2-worker Dask cluster: a failing case is recorded, a re-run resumes."""

import json
import subprocess
import sys

from .conftest import REPO, SCENARIOS


def test_sweep_with_a_failing_case_and_resume(tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text((SCENARIOS / "single_mode_wheel_unstable.yaml").read_text())
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(f"""title: single-mode wheel, creepage x damping ratio
base: {base}
analyses: [stability]
grid:
  contact.creepages.lateral: [0.0015, 0.005]
  wheel.damping_factor: [1.0, 15.0]
set: {{wheel.damping_applies_to: all}}
cases:
  - {{name: broken, set: {{contact.friction.mu0: -1.0}}}}
""")
    out = tmp_path / "out"

    def run():
        return subprocess.run([sys.executable, "-m", "cosim.cli", "sweep", str(sweep), "--out", str(out),
                               "--workers", "2", "--quiet"], cwd=REPO, capture_output=True, text=True, timeout=600)

    r = run()
    assert r.returncode == 1                      # one case failed ...
    assert "broken" in r.stderr and "mu0" in r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["n_cases"] == 5 and s["n_complete"] == 4 and s["n_failed"] == 1   # ... and the sweep went on
    rows = {row.split(",")[0]: row for row in (out / "table.csv").read_text().splitlines()[1:]}
    assert len(rows) == 5
    # physics in the table: unstable only at the creepage beyond the turning point, and the
    # damping ratio of 0.15 (factor 15) stabilises it, as Chapter 4 says
    done = {p.parent.name: json.loads(p.read_text()) for p in (out / "cases").glob("*/done.json")}
    count = {k: v.get("stability.nyquist_unstable_count") for k, v in done.items()}
    assert count["002_lateral=0.005_damping_factor=1.0"] == 2
    assert count["003_lateral=0.005_damping_factor=15.0"] == 0
    assert count["000_lateral=0.0015_damping_factor=1.0"] == 0
    assert (out / "squeal_map.png").stat().st_size > 0 and (out / "table.html").exists()
    # the studies' one squeal criterion (cosim/studies/criteria.py): frequency domain only -> unstable poles
    head = (out / "table.csv").read_text().splitlines()[0].split(",")
    verdict = {k: v.split(",")[head.index("squeal")] for k, v in rows.items()}
    assert verdict["002_lateral=0.005_damping_factor=1.0"] == "True"
    assert verdict["003_lateral=0.005_damping_factor=15.0"] == "False"
    stamp = (out / "cases" / "002_lateral=0.005_damping_factor=1.0" / "done.json").stat().st_mtime_ns
    r2 = run()                                   # resume: the complete cases are skipped
    s2 = json.loads((out / "summary.json").read_text())
    assert s2["n_skipped"] == 4 and s2["n_failed"] == 1
    assert (out / "cases" / "002_lateral=0.005_damping_factor=1.0" / "done.json").stat().st_mtime_ns == stamp
    assert r2.returncode == 1
    # the resume key is the content: a comment changes nothing, a changed field makes the cases stale
    base.write_text(base.read_text() + "\n# edited\n")
    run()
    assert json.loads((out / "summary.json").read_text())["n_skipped"] == 4
    base.write_text(base.read_text().replace("saturation_coefficient: 0.005", "saturation_coefficient: 0.006"))
    run()
    s3 = json.loads((out / "summary.json").read_text())
    assert s3["n_skipped"] == 0 and s3["n_complete"] == 4


def test_a_grid_of_words_gives_a_map_with_categorical_axes(tmp_path):
    """`contact.friction.variant: [weighting, none]` in the grid: every case ran, then drawing the map
    crashed (the axis values were sorted as numbers). Words are ticks in the grid's order, numbers sorted;
    two stability cases on one worker, compact case folders (about 20 s)."""
    base = tmp_path / "base.yaml"
    base.write_text((SCENARIOS / "single_mode_wheel_unstable.yaml").read_text())
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(f"""title: variant x creepage
base: {base}
analyses: [stability]
case_outputs: compact
grid:
  contact.friction.variant: [weighting, none]
  contact.creepages.lateral: [0.005]
""")
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "sweep", str(sweep), "--out", str(out), "--workers", "1",
                        "--quiet"], cwd=REPO, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["n_complete"] == 2 and s["complete"]
    assert s["maps"]["x"] == "contact.friction.variant" and s["maps"]["y"] == "contact.creepages.lateral"
    assert s["maps"]["x_ticks"] == ["weighting", "none"] and s["maps"]["y_ticks"] == ["0.005"]
    assert (out / "squeal_map.png").stat().st_size > 0


def test_map_axes_of_any_values():
    """Numbers sorted; words, booleans, lists and mixtures in the order of first appearance (lists are
    not hashable: no set of them)."""
    from cosim.studies.sweep import axis_values

    assert axis_values([0.005, 0.0015, 0.005, 1]) == [0.0015, 0.005, 1]
    assert axis_values(["weighting", "none", "weighting"]) == ["weighting", "none"]
    assert axis_values([True, False, True]) == [True, False]
    assert axis_values([[0.005, 0.004], [0.006, 0.005], [0.005, 0.004]]) == [[0.005, 0.004], [0.006, 0.005]]
    assert axis_values([0.3, "none", None, 0.3]) == [0.3, "none", None]
