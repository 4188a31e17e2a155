"""Mode competition in Case 8 and the readings of Case 6's Nyquist assessment (issue 26 item 3,
docs/mode-competition.md).

Case 8: the growth rate of an unstable mode measured in the time domain (the band envelope of the wheel's
lateral contact velocity during the linear growth phase) agrees with the real part of the mode's root of
the full linearised loop, two independent paths (the non-linear co-simulation, an eigenproblem). The mode
that grows faster, (4,0), wins from the contact pulse; a head start in (6,0) lets it win instead, and its
limit cycle then holds the faster (4,0) down: two stable limit cycles, the initial condition decides.

Case 6: the every-eigenlocus reading, the encirclement count, the closed-loop roots and the time domain's
growth agree on an unstable (0,c); the thesis' reading (the largest-modulus eigenvalue only, Section 5.6.2)
finds none there, while it keeps every unstable flexible mode of Case 1.
"""

import numpy as np
import pytest

import cosim
from cosim.analyses.mode_growth import (
    PULSES,
    band_envelope,
    competition_run,
    mode_growth,
    mode_root,
)
from cosim.analyses.nyquist_readings import fine_reading
from cosim.analyses.stability import blocks_from_scenario

MODES = ("(4,0)", "(6,0)")
#: the measured growth rate within this fraction of the root's real part: the fit of a band envelope over
#: ~0.1 s of a run whose other unstable modes grow at similar rates (measured: within 1.5 %)
GROWTH_TOLERANCE = 0.05
#: a run long enough for the spectrum of the last 0.25 s (one window) to see the limit cycle that wins
DURATION_S = 0.6
SHORT_SPECTRUM = {"time_domain.spectrum.last_s": 0.25}


@pytest.fixture(scope="module")
def case08():
    return cosim.shipped("case08").with_overrides(SHORT_SPECTRUM)


@pytest.fixture(scope="module")
def roots08(case08):
    return {m: mode_root(case08, m) for m in MODES}


@pytest.fixture(scope="module")
def pulse_run(case08):
    return competition_run(case08, DURATION_S, pulse=PULSES["lateral"])


def test_case08_both_modes_are_unstable_roots_and_4_0_grows_faster(roots08):
    assert roots08["(4,0)"].growth_rate_per_s > roots08["(6,0)"].growth_rate_per_s > 0
    assert roots08["(4,0)"].frequency_hz == pytest.approx(1972, abs=10)
    assert roots08["(6,0)"].frequency_hz == pytest.approx(3983, abs=10)


def test_case08_early_growth_in_the_time_domain_is_the_real_part_of_the_closed_loop_root(pulse_run, roots08):
    fits = mode_growth(pulse_run, {m: r.frequency_hz for m, r in roots08.items()})
    for m in MODES:
        assert fits[m].window_s[1] - fits[m].window_s[0] > 0.05          # a linear phase long enough to fit
        assert fits[m].growth_rate_per_s == pytest.approx(roots08[m].growth_rate_per_s, rel=GROWTH_TOLERANCE)


def test_case08_the_pulse_lets_4_0_win_a_head_start_lets_6_0_win_and_hold_4_0_down(case08, pulse_run, roots08):
    assert pulse_run["summary"]["dominant_mode"] == "(4,0)"
    head = competition_run(case08, DURATION_S, pulse=PULSES["lateral"], head_start={"(6,0)": 0.01})
    assert head["summary"]["dominant_mode"] == "(6,0)"
    # the faster mode grew at first (the pulse seeded it), then decayed under the (6,0) limit cycle
    t = head["t"]
    v = head["y"][:, head["names"].index("wheel.velocity_lateral")]
    env = band_envelope(t, v, roots08["(4,0)"].frequency_hz)
    inner = (t > 0.05) & (t < t[-1] - 0.05)                          # away from the zero-phase filter's ends
    peak = int(np.argmax(np.where(inner, env, 0)))
    assert 0.05 < t[peak] < 0.3
    assert env[inner][-1] < 1e-2 * env[peak]


def test_case06_only_the_largest_modulus_reading_calls_it_stable():
    sc = cosim.shipped("case06")
    blocks = blocks_from_scenario(sc)
    r = fine_reading(blocks, sc.frequency.range_hz)
    wheel = blocks.wheel
    modes = [wheel.labels[wheel.nearest_mode(c["frequency_hz"])] for c in r["unstable"]]
    assert "(0,c)" in modes
    # the encirclements and the roots of the full linearised loop side with every-eigenlocus reading
    assert r["encirclements"] == r["unstable_roots"] == 2 * len(r["unstable"]) > 0
    assert r["max_modulus_unstable"] == []
    # and so does the time domain: (0,c) grows from the pulse at the rate of its root
    root = mode_root(sc, "(0,c)")
    assert root.growth_rate_per_s > 0
    run = competition_run(sc.with_overrides(SHORT_SPECTRUM), DURATION_S)
    assert run["summary"]["dominant_mode"] == "(0,c)"
    # with Table C-1's coefficients (as shipped) the 72 Hz (0,c) grows at about 62 1/s: from the default start
    # (0.05 s) it reaches 5 % of the largest amplitude within 33 ms, 2.4 of its periods, too few for the band
    # envelope (it read 54 1/s); from 0.03 s to 30 % the window spans about 6 periods, still in the linear phase
    fit = mode_growth(run, {"(0,c)": root.frequency_hz}, "wheel.velocity_longitudinal", start_s=0.03,
                      saturation_fraction=0.3)["(0,c)"]
    assert fit.window_s[1] - fit.window_s[0] > 5 / root.frequency_hz
    assert fit.growth_rate_per_s == pytest.approx(root.growth_rate_per_s, rel=GROWTH_TOLERANCE)


def test_case01_the_two_readings_agree_where_the_crossing_locus_is_the_largest():
    sc = cosim.shipped("case01")
    r = fine_reading(blocks_from_scenario(sc), sc.frequency.range_hz)
    assert len(r["unstable"]) == 7
    assert r["max_modulus_unstable"] == r["unstable"]
