"""A limit cycle whose amplitude wanders (time_domain.limit_cycle.max_modulation): a run until its limit cycle stops
once the vibration is steady on average, not only once it is steady window by window.

A stick-slip cycle beating with a second mode, or wandering slowly, never has 0.5 s of window peaks within 2 % of
each other: before this, such a run went on to its maximum (10 s) though its level had settled within 1 s. The
level it reports must be that of the settled vibration: the same as at the end of a longer run. Not every
unsteady run may stop: one still growing, or bursting on and off, must go on.
"""

import json
import types

import numpy as np
import pytest

from cosim.analyses.time_domain import run_time_domain
from cosim.input.scenario import Scenario
from cosim.master.observers import LIMIT_CYCLE_REACHED, LimitCycleDetector, UntilLimitCycle

from .conftest import REPO

MODULATED_CASE = REPO / "tests" / "data" / "scenarios" / "modulated_limit_cycle_R120.yaml"
DT = 5e-5                 # the default output interval
WINDOW, WINDOWS, TOL, HOLD = 0.02, 5, 0.02, 0.5          # the scenario defaults


def replay(envelope, duration=3.0, frequency_hz=416.0, max_modulation=0.25):
    """(stop time or None, the UntilLimitCycle) of a 416 Hz lateral line of amplitude ``envelope(t)``."""
    t = np.arange(0.0, duration, DT)
    names = ["wheel.velocity_lateral", "wheel.velocity_normal"]
    y = np.zeros((len(t), 2))
    y[:, 0] = envelope(t) * np.sin(2 * np.pi * frequency_hz * t)
    y[:, 1] = 0.05 * y[:, 0]
    system = types.SimpleNamespace(signal_index=names.index)
    detectors = [LimitCycleDetector(n, WINDOW, WINDOWS, TOL, min_rms=1e-7) for n in names]
    until = UntilLimitCycle(detectors, HOLD, max_modulation=max_modulation)
    for o in (*detectors, until):
        o.on_start(system, 0.0, duration)
    for ti, yi in zip(t, y, strict=True):
        for d in detectors:
            d.on_sample(ti, None, yi)
        if until.on_sample(ti, None, yi) is not None:
            return ti, until
    return None, until


def grown_then(modulation):
    """Growth at 20 1/s from 1e-4 m/s to 0.2 m/s (t = 0.38 s), then 0.2 m/s times ``modulation(t)``."""
    return lambda t: np.minimum(1e-4 * np.exp(20.0 * t), 0.2) * np.where(t > 0.38, modulation(t), 1.0)


def beat(t):
    """A wander of up to 5 %: two slow incommensurate beats."""
    return 1.0 + 0.03 * np.sin(2 * np.pi * 3.1 * t) + 0.02 * np.sin(2 * np.pi * 7.7 * t + 1.0)


def test_a_modulated_limit_cycle_stops_once_steady_on_average_and_a_steady_one_as_before():
    stop, until = replay(grown_then(beat))
    assert until.stopped == LIMIT_CYCLE_REACHED and stop < 1.6
    # the steady stretch (three blocks of half the hold) lies after the growth, and the wander is measured
    assert until.onset_s >= 0.38 - WINDOW and stop - until.onset_s >= 1.5 * HOLD - 2 * WINDOW
    assert 0.03 < until.modulation <= 0.06
    # the strict test alone never finds it steady: the window peaks differ by up to 10 %
    assert replay(grown_then(beat), max_modulation=None)[0] is None
    # a steady cycle still stops by the strict test (modulation None), after the hold alone
    stop, until = replay(grown_then(lambda t: np.ones_like(t)))
    assert until.modulation is None and stop < 0.38 + HOLD + 4 * WINDOW


@pytest.mark.parametrize("kind", ["still growing", "bursts"])
def test_a_vibration_still_growing_or_bursting_does_not_stop(kind):
    """Growing by 12 % a second (6 % between the outer blocks, beyond the 2 % tolerance though under the wander
    bound), or switching between 0.2 and 0.1 m/s every 0.1 s (steady on average, but intermittent: the windows
    are 33 % off their mean, beyond 25 %)."""
    if kind == "still growing":
        env = grown_then(lambda t: np.exp(0.12 * (t - 0.38)) * beat(t))
    else:
        env = grown_then(lambda t: np.where(np.floor(t / 0.1) % 2 == 0, 1.0, 0.5))
    assert replay(env)[0] is None


def test_the_example_line_s_modulated_case_stops_early_with_the_level_of_a_longer_run(tmp_path):
    """The leading inner wheel of the example line's 120 m curve (416 Hz, (2,0)): its window peaks wander by about
    6 % for ever (it ran to its 10 s maximum before). It now stops within 2 s, and its level, frequency and
    amplitude are those of the last 0.5 s of a 2.5 s run."""
    def run(name, **kw):
        sc = Scenario.load(MODULATED_CASE)
        run_time_domain(sc, tmp_path / name, quiet=True, plots=False, outputs="summary", write_sound=False, **kw)
        return json.loads((tmp_path / name / "summary.json").read_text())

    until = run("until", max_duration=2.5)
    longer = run("longer", duration=2.5)
    assert until["complete"] and until["simulated_s"] < 2.0
    mod = until["limit_cycle"]["modulation"]
    assert 0.02 < mod <= 0.25
    assert until["level_from"].startswith(f"limit cycle, modulated: peaks within {100 * mod:.0f} % of their mean")
    assert until["dominant_frequency_hz"] == pytest.approx(longer["dominant_frequency_hz"], abs=2.1)
    assert until["spl_dba"] == pytest.approx(longer["spl_dba"], abs=0.3)
    assert until["limit_cycle_amplitude"] == pytest.approx(longer["limit_cycle_amplitude"], rel=2 * mod)
    assert until["verdict"]["squeal"] is True and longer["verdict"]["squeal"] is True
