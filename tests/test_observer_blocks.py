"""The compiled RK4 hands each chunk's samples to the observers in blocks (cosim/master/integrators.py,
_Sink.samples) instead of one call per sample and observer: the blocks are cut where an observer may stop the
run, so a run fed in blocks must be the same run, sample for sample and bit for bit, stopping at the same sample
for the same reason, as one fed sample by sample."""

import numpy as np
import pytest

from cosim.analyses.time_domain import DIED_OUT, VEL, build_system, integrate
from cosim.input.scenario import Scenario
from cosim.master.manipulators import ForcePulse
from cosim.master.observers import LimitCycleDetector, Observer, Recorder, UntilLimitCycle

from .conftest import SCENARIOS


class OneByOne(Observer):
    """Says nothing of where it may stop: the sink then feeds every observer sample by sample."""


class CountingRecorder(Recorder):
    blocks = 0

    def on_block(self, t, y):
        self.blocks += 1
        return super().on_block(t, y)


def run(scenario, one_by_one: bool):
    system, _ = build_system(scenario, scenario.block_kinds("native"))
    td, lc = scenario.time_domain, scenario.time_domain.limit_cycle
    detectors = [LimitCycleDetector(f"wheel.{VEL[d]}", lc.window_s, lc.windows, lc.tolerance, min_rms=1e-7)
                 for d in ("lateral", "normal")]
    rec = CountingRecorder()
    until = UntilLimitCycle(detectors, td.spectrum.last_s, died_out=DIED_OUT, max_modulation=lc.max_modulation)
    observers = [rec, *detectors, until] + ([OneByOne()] if one_by_one else [])
    d = td.disturbance
    _, stats = integrate(system, scenario, system.initial_states(), td.max_duration_s, observers,
                         [ForcePulse(d.target, d.value, d.start_s, d.duration_s)])
    system.terminate()
    return rec.result(), stats, until, detectors, rec.blocks


@pytest.mark.parametrize("scenario, overrides", [
    ("single_mode_wheel_unstable.yaml", {"wheel.damping_factor": 11.4, "wheel.damping_applies_to": "all"}),
    ("single_mode_wheel_stable.yaml", {}),
])
def test_blocks_give_the_run_of_single_samples_bit_for_bit(scenario, overrides):
    """A run that grows to its limit cycle and one that dies out: each stops by UntilLimitCycle at a window's end,
    at the same sample either way."""
    sc = Scenario.load(SCENARIOS / scenario, overrides={"time_domain.max_duration_s": 3.0, **overrides})
    (t1, y1, _), s1, u1, d1, blocks = run(sc, one_by_one=False)
    (t2, y2, _), s2, u2, d2, none = run(sc, one_by_one=True)
    assert blocks > 10 and none == 0                                    # the two ways were taken
    assert s1.reason == s2.reason and s1.reason is not None            # stopped before the 3 s
    assert t1[-1] < 3.0 - 0.1
    assert np.array_equal(t1, t2) and np.array_equal(y1, y2)
    assert (u1.onset_s, u1.stopped, u1.modulation) == (u2.onset_s, u2.stopped, u2.modulation)
    for a, b in zip(d1, d2, strict=True):
        assert a.history == b.history and a.onset_s == b.onset_s
