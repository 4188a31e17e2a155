"""The Python API (cosim/api.py, docs/python-api.md): the example script and notebook run and compare two wheels
with the physics one expects; a curve from keywords is the one the command line makes from its options; the
results are typed and still read as the summaries' mappings."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import pytest

import cosim
from components.io.errors import InputError
from cosim.api_results import BogieResult, WheelVerdict

from .conftest import REPO

EXAMPLES = REPO / "docs" / "examples"
#: the time-domain dominant line lies at an unstable frequency of the frequency domain within this [Hz]: the
#: 0.25 s spectrum windows resolve 4 Hz (as tests/test_validation_subset.py)
LINE_AT_UNSTABLE_HZ = 6.0
#: runs the code cells of a notebook in order in one namespace (what a kernel does, without one): the runner
#: of the example notebook, so that the tests need no Jupyter kernel
NOTEBOOK_RUNNER = """import json, sys
ns = {"__name__": "__main__"}
for i, cell in enumerate(json.load(open(sys.argv[1]))["cells"]):
    if cell["cell_type"] == "code":
        exec(compile("".join(cell["source"]), f"cell {i}", "exec"), ns)
"""


def _env():
    return {**os.environ, "PYTHONPATH": str(REPO), "MPLBACKEND": "Agg"}


def test_the_example_compares_the_class158_wheel_with_one_damped_ten_times(tmp_path):
    """docs/examples/compare_two_wheels.py as a user runs it: ten times the modal damping lowers the largest loop
    gain and leaves no mode unstable that the shipped wheel has stable; each run's dominant line is one of its own
    wheel's unstable frequencies (the time and the frequency domain agree); the spectrum is drawn."""
    r = subprocess.run([sys.executable, str(EXAMPLES / "compare_two_wheels.py"), "out"], cwd=tmp_path, env=_env(),
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    png = tmp_path / "out" / "spectrum.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    wheels = json.loads((tmp_path / "out" / "comparison.json").read_text())["wheels"]
    base, damped = wheels["Class 158"], wheels["damping x10"]
    assert damped["damping_factor"] == pytest.approx(10 * base["damping_factor"])
    assert damped["largest_loop_gain"] < base["largest_loop_gain"]
    assert len(damped["unstable_modes"]) < len(base["unstable_modes"])
    assert {m.split()[0] for m in damped["unstable_modes"]} <= {m.split()[0] for m in base["unstable_modes"]}
    for w in (base, damped):
        unstable_hz = [float(m.split()[1]) for m in w["unstable_modes"]]
        assert min(abs(w["dominant_frequency_hz"] - f) for f in unstable_hz) < LINE_AT_UNSTABLE_HZ
        # a growing run squeals above 80 dB(A); below it, it does not, or has no answer yet
        assert (w["squeals"] is True) == (w["spl_dba"] > 80.0)
        assert w["level_from"].startswith("still growing")   # 0.2 s: the run says its level is not saturated
        assert w["verdict"] in r.stdout


def test_the_example_notebook_runs_its_cells_in_order(tmp_path):
    """docs/examples/compare_two_wheels.ipynb, its code cells run in order (as a kernel would): the spectrum it
    saves and the two wheels' stability it prints, the damped wheel's largest loop gain the lower."""
    r = subprocess.run([sys.executable, "-c", NOTEBOOK_RUNNER, str(EXAMPLES / "compare_two_wheels.ipynb")],
                       cwd=tmp_path, env=_env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "results" / "compare_two_wheels_notebook" / "spectrum.png").stat().st_size > 10_000
    gains = {name: float(g) for name, g in re.findall(r"^(Class 158|damping x10) .* largest loop gain ([\d.e+]+)",
                                                      r.stdout, re.M)}
    assert set(gains) == {"Class 158", "damping x10"} and gains["damping x10"] < gains["Class 158"]
    assert r.stdout.splitlines()[0].startswith("SQUEAL: ")          # the run's verdict


def test_a_curve_from_keywords_is_the_curve_the_command_line_makes_from_its_options():
    """cosim.curve(radius=..., ...) and `cosim curving --radius ...` give the same curving scenario (one code path,
    cosim/input/curve_study.py), the defaults included."""
    from cosim.cli import build_parser
    from cosim.cli_curve import curve_fields
    from cosim.input.curving import curving_document

    args = build_parser().parse_args(["curving", "--radius", "300", "--speed", "12.5", "--cant-deg", "2",
                                      "--contact-model", "hertz"])
    from_options = curving_document(curve_fields(args, "curving"), cosim.api.CURVE_SOURCE)
    curve = cosim.curve(radius=300, speed=12.5, cant_deg=2, contact_model="hertz")
    assert dict(curve.document) == from_options
    assert curve.scenario().curve.radius_m == 300.0 and curve.scenario().contact.model == "hertz"


def test_a_curve_refuses_an_unknown_keyword_and_a_value_outside_its_domain():
    with pytest.raises(TypeError, match="radiu"):
        cosim.curve(radiu=150, speed=6)
    with pytest.raises(InputError) as exc:
        cosim.curve(radius=-150, speed=6)
    assert "radius_m" in str(exc.value)


def test_an_unknown_shipped_scenario_names_the_shipped_ones():
    with pytest.raises(InputError, match="case01"):
        cosim.shipped("case_that_is_not_shipped")


def test_the_bogie_result_reads_one_row_per_wheel_of_the_verdict_table(tmp_path):
    """The typed rows are the verdict table's columns: one curve (wheel first) and several (curve, mu0 first)."""
    from cosim.studies.bogie_verdict import bogie_verdict

    squealing = {"variant": "base", "contact": "leading_inner", "radius_m": 150.0, "speed_m_s": 6.0, "cant_deg": 0.0,
                 "friction": 0.3, "status": "complete", "run.spl_dba": 95.0, "run.stable": False,
                 "run.response": "limit cycle", "run.dominant_frequency_hz": 1975.0, "run.dominant_mode": "(4,0)",
                 "run.dominant_direction": "lateral"}
    quiet = {**squealing, "contact": "leading_outer", "run.spl_dba": 60.0, "run.stable": True,
             "run.response": "decaying"}
    for table, several in (([squealing, quiet], False), ([squealing, {**quiet, "friction": 0.2}], True)):
        summary = {"verdict": bogie_verdict(table, 80.0), "n_squeal": 1, "failed": []}
        b = BogieResult.of(summary, tmp_path)
        assert [w.wheel for w in b.wheels] == ["leading inner", "leading outer"]
        assert b.wheels[0] == WheelVerdict("leading inner", "yes", "1975 Hz", "(4,0)", "lateral", "95.0 dB(A)", "",
                                           *(("R 150 m, 6 m/s, cant 0 deg", "0.3") if several else ()))
        assert b.wheels[1].squeals == "no" and b.wheels[1].frequency == "-"
        assert b.verdict.squeals and b["n_squeal"] == b.n_squeal == 1


def test_every_function_of_the_api_has_an_example_in_its_page():
    """docs/python-api.md calls each function of cosim.__all__ in one of its code blocks."""
    code = "".join(re.findall(r"^```python\n(.*?)^```", (REPO / "docs" / "python-api.md").read_text(), re.M | re.S))
    functions = [n for n in cosim.__all__ if n not in ("Scenario", "__version__")]
    assert len(functions) == 8
    assert [n for n in functions if f"cosim.{n}(" not in code] == []


def test_the_damping_threshold_of_mitigate_divides_the_stable_wheels_from_the_unstable(tmp_path):
    """cosim.mitigate's linear-stability threshold of the damping lever on Case 1 against cosim.stability run on its
    own either side of it (2 % off: the bisection's tolerance is 0.2 %): stable above, unstable below."""
    case1 = cosim.shipped("case01")
    m = cosim.mitigate(case1, "damping", tmp_path / "mitigate", confirm=False)
    assert (m.lever, m.field, m.stable_side, m.current_stable) == ("damping", "wheel.damping_factor", "above", False)
    assert m["threshold"] == m.threshold and m.squeal_threshold is None         # no time domain asked for
    for factor, stable in ((1.02, True), (0.98, False)):
        sc = case1.with_overrides({"wheel.damping_factor": factor * m.threshold})
        assert cosim.stability(sc, tmp_path / f"at {factor}", plots=False).stable is stable


def test_the_bogie_study_through_the_api_gives_the_direct_run_of_its_contact(tmp_path):
    """cosim.bogie_squeal end to end on Dask (one wheel, the thesis' contacts of R 150 m, 6 m/s, mu0 0.3, 0.3 s of
    time domain) against cosim.run of the contact scenario the study wrote: two paths (the study's cases shipped to
    a worker as data; one run in this process), the same dominant line and level to round-off."""
    from scenarios import SCENARIO_DIR

    out = tmp_path / "bogie"
    short = {"time_domain.duration_s": 0.3}
    r = cosim.bogie_squeal(SCENARIO_DIR / "bogie_squeal_class158_hertz.yaml", out, contacts_from="table", workers=1,
                           overrides={"curves": ["curving_R150_V6.yaml"], "frictions": [0.3],
                                      "example": {"curve": "curving_R150_V6.yaml", "friction": 0.3},
                                      "contacts": ["leading_inner"], "squeal.set": short})
    assert isinstance(r, BogieResult) and not r.failed and [w.wheel for w in r.wheels] == ["leading inner"]
    scenario = next((out / "scenarios").glob("*leading_inner.yaml"))
    direct = cosim.run(cosim.Scenario.load(scenario, short), tmp_path / "direct", quiet=True, plots=False)
    wheel = r.wheels[0]
    assert wheel.frequency == f"{direct.dominant_frequency_hz:.0f} Hz"
    assert wheel.mode == direct.dominant_mode
    assert wheel.spl.startswith(f"{direct.spl_dba:.1f}")
    assert (wheel.squeals == "yes") == direct.verdict.squeals
