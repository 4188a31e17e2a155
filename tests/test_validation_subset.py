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
