"""A fast subset of the validation as co-simulation tests: time domain and frequency domain agree."""

import pytest

import cosim
from cosim.analyses.stability import blocks_from_scenario
from cosim.frequency.nyquist import analyse
from cosim.input.scenario import Scenario

from .conftest import SCENARIOS


def both(name, tmp_path, duration=0.6):
    sc = Scenario.load(SCENARIOS / name, overrides={"time_domain.blocks": "native"})
    r = analyse(blocks_from_scenario(sc), sc.frequency.range_hz)
    s = cosim.run(sc, tmp_path / name, duration=duration, quiet=True, plots=False)
    return r, s


@pytest.mark.parametrize("name", ["case01.yaml", "case09.yaml"])
def test_squealing_case_squeals_at_an_unstable_frequency(name, tmp_path):
    r, s = both(name, tmp_path)
    assert r.nyquist_unstable_count > 0 and s["response"] in ("limit cycle", "growing")
    # the time-domain dominant line lies at one of the frequency-domain unstable frequencies
    # (the 0.25 s windows resolve 4 Hz)
    assert min(abs(s["dominant_frequency_hz"] - u["frequency_hz"]) for u in r.unstable) < 6.0
    assert s["spl_dba"] > 80.0


@pytest.mark.parametrize("name", ["case11.yaml", "twin_disc_lubricated.yaml"])
def test_stable_case_decays_in_the_time_domain(name, tmp_path):
    r, s = both(name, tmp_path)
    assert r.nyquist_unstable_count == 0
    assert s["response"] == "decaying"


def test_case_2_squeals_only_with_the_kalker_coefficients_chapter_5_used(tmp_path):
    """Section 5.7.3.1: Case 2 (gamma20 = 0.005) is unstable, its largest loop gain at (2,0) and greater than
    Case 1's, "due to the higher slope of the friction curve close to the turning point". With Table C-1's
    coefficients (shipped) 0.005 lies past the turning point and it is so; with Kalker's table for the actual
    ellipse (a = b = 5 mm) the curve still rises there and Case 2 is stable. The section of docs/validation.md
    that sets the two readings side by side reads the same runs."""
    import json

    from cosim.studies import validation, validation_kalker
    from cosim.studies.executor import case_analysis, run_analyses

    steps = [case_analysis("stability"), case_analysis("run")]
    short = {"time_domain.blocks": "native", "time_domain.duration_s": 0.2}
    case = {"id": "case02", "base": str(SCENARIOS / "case02.yaml"), "set": short}
    runs = [(case["id"], case["set"])] + [(c["id"], c["set"]) for c in validation_kalker.kalker_cases([case], [])]
    for cid, overrides in runs:
        run_analyses(Scenario.load(case["base"], overrides=overrides), tmp_path / "cases" / cid, steps,
                     outputs="compact")

    def load(cid, analysis):
        p = tmp_path / "cases" / cid / analysis / "summary.json"
        return json.loads(p.read_text()) if p.exists() else None

    shipped, table = load("case02", "stability"), load("kalker_table_case02", "stability")
    assert not table["unstable"]
    top = max(shipped["unstable"], key=lambda u: u["loop_gain"])
    case1 = analyse(blocks_from_scenario(Scenario.load(SCENARIOS / "case01.yaml")), (0.0, 5000.0))
    assert top["mode"] == "(2,0)" and top["loop_gain"] > max(u["loop_gain"] for u in case1.unstable)
    section = validation_kalker.kalker_section(load, [case], [], validation.THESIS, tmp_path)
    row = next(ln for ln in section if ln.startswith("| case02 |"))
    assert "Case 2 with Table C-1's is a stick-slip" in section[-1]       # its stored spectra were read
    cells = [c.strip() for c in row.split("|")[1:-1]]
    assert cells[2].startswith("stable") and cells[3].startswith(f"{len(shipped['unstable'])} unstable")
