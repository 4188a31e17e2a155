"""A run started after its linear growth (time_domain.start: after_linear_growth, cosim/analyses/run_start.py).

The pulse run of a weakly unstable wheel spends seconds of simulated time in linear growth, which the
linearised loop predicts. Started where that growth has brought its first unstable mode to 5 % of the steady
sliding, the run must be the pulse run without those seconds: the same limit cycle (frequency, level), the same
verdict, and far less simulated time. The linearisation it starts from is the time-domain loop's own (central
differences through the blocks): its unstable roots must be the frequency domain's closed-loop roots, an
independent path (the analytic loop of cosim/frequency/closed_loop.py).
"""

import json

import numpy as np
import pytest

from cosim.analyses.run_start import unstable_modes
from cosim.analyses.stability import run_stability
from cosim.analyses.time_domain import build_system, run_time_domain
from cosim.input.scenario import Scenario

from .conftest import REPO

SLOW_CASE = REPO / "tests" / "data" / "scenarios" / "slow_growth_R150_two_point.yaml"
MULTI_MODE_CASE = REPO / "tests" / "data" / "scenarios" / "modulated_limit_cycle_R120.yaml"


@pytest.mark.parametrize("case", [MULTI_MODE_CASE, SLOW_CASE], ids=["R120 one patch", "R150 two patches"])
def test_the_time_domain_loop_linearised_has_the_frequency_domain_s_unstable_roots(tmp_path, case):
    sc = Scenario.load(case)
    system = build_system(sc, "native")[0]
    lam, _, unstable = unstable_modes(system.linearize(system.initial_states()))
    time_domain = sorted((lam[k].imag / (2 * np.pi), lam[k].real) for k in unstable)
    s = run_stability(sc, tmp_path / "stability", plots=False, outputs="summary")
    frequency_domain = sorted((r["frequency_hz"], r["real_per_s"]) for r in s["roots"]["full"])
    assert len(time_domain) == len(frequency_domain) >= 1
    for (f_t, s_t), (f_f, s_f) in zip(time_domain, frequency_domain, strict=True):
        assert f_t == pytest.approx(f_f, rel=1e-4)
        assert s_t == pytest.approx(s_f, rel=2e-3, abs=0.02)


def _run(tmp_path, name, outputs="summary", **settings):
    sc = Scenario.load(SLOW_CASE, overrides={f"time_domain.{k}": v for k, v in settings.items()})
    run_time_domain(sc, tmp_path / name, quiet=True, plots=False, outputs=outputs, write_sound=False,
                    until="limit_cycle", max_duration=4.0)
    return json.loads((tmp_path / name / "summary.json").read_text())


def _sliding_amplitude(folder, t_at: float, half_window_s: float = 0.005) -> float:
    """The largest sliding-velocity amplitude (half peak-to-peak, m/s) over the patches and directions 1, 2 of a
    recorded run about ``t_at``."""
    sc = Scenario.load(SLOW_CASE)
    d = np.load(folder / "time_histories.npz", allow_pickle=True)
    t, y, names = d["t"], d["y"], list(d["names"])
    near = np.abs(t - t_at) <= half_window_s
    amp = 0.0
    for k, block in enumerate(("contact", "contact_patch2")):
        for i, direction in enumerate(("longitudinal", "lateral")):
            v = sc.contact.rolling_speed_m_s * (y[near, names.index(f"{block}.creepage_{direction}")]
                                                - sc.steady_creepages(k)[i])
            amp = max(amp, 0.5 * float(np.ptp(v)))
    return amp


def test_a_run_after_its_linear_growth_is_the_pulse_run_without_it(tmp_path):
    pulse = _run(tmp_path, "pulse", outputs="compact")
    skipped = _run(tmp_path, "skipped", start="after_linear_growth")
    assert pulse["start"]["kind"] == "pulse" and pulse["limit_cycle"]["saturated_from_s"] > 1.5
    start = skipped["start"]
    assert start["kind"] == "after_linear_growth" and start["reached_target"]
    assert [round(m["frequency_hz"]) for m in start["modes"]] == [1972]
    # the linearised loop's prediction against the (non-linear) pulse run itself: at the skipped time its sliding
    # has grown to the target, 5 % of the steady sliding (8.5 mm/s; 8.4 mm/s recorded)
    assert start["skipped_s"] > 0.8
    assert _sliding_amplitude(tmp_path / "pulse", start["skipped_s"]) == pytest.approx(start["sliding_target_m_s"],
                                                                                        rel=0.1)
    # the same limit cycle, sooner
    for s in (pulse, skipped):
        assert s["complete"] and s["level_from"].startswith("limit cycle") and s["verdict"]["squeal"] is True
    assert skipped["dominant_frequency_hz"] == pytest.approx(pulse["dominant_frequency_hz"], abs=2.1)
    assert skipped["dominant_mode"] == pulse["dominant_mode"] == "(4,0)"
    assert skipped["spl_dba"] == pytest.approx(pulse["spl_dba"], abs=0.3)
    assert skipped["simulated_s"] < pulse["simulated_s"] - 0.8
    # the run and the skipped time make up no more than the pulse run's time
    assert skipped["simulated_s"] + start["skipped_s"] <= pulse["simulated_s"] + 0.2


def test_a_run_whose_start_could_not_skip_its_whole_linear_growth_is_still_growing():
    """A mode growing at 0.36 1/s from a pulse's 1.4e-5 m/s does not reach 5 % of the sliding within 10 s: the run
    starts at 9.5 s and its 0.5 s are too short to measure the growth (its envelope looks sustained). The
    linearised loop's rate says it is still growing: no verdict below the threshold, as the 10 s pulse run."""
    from cosim.analyses.run_start import still_linear
    from cosim.analyses.verdict import run_verdict

    start = {"kind": "after_linear_growth", "skipped_s": 9.5, "reached_target": False,
             "modes": [{"frequency_hz": 72.6, "growth_rate_per_s": 0.36}]}
    run = {"start": start, "response": "sustained", "stable": False, "growth_rate_per_s": -0.03, "spl_dba": 5.4,
           "limit_cycle": {"reached": False}}
    changed = {**run, **still_linear(run)}
    assert changed["response"] == "growing" and changed["growth_rate_per_s"] == 0.36
    # 5.4 dB(A) growing at 0.36 1/s: no squeal within another 10 s; at 72 dB(A), still open
    assert run_verdict({**changed, "max_duration_s": 10.0})["squeal"] is False
    assert run_verdict({**changed, "max_duration_s": 10.0, "spl_dba": 72.0})["squeal"] is None
    # a run that decayed, or saturated below the target all the same, keeps its own answer; so does a full start
    for other in ({"response": "decaying", "stable": True},
                  {"limit_cycle": {"reached": True}, "response": "limit cycle"},
                  {"start": {**start, "reached_target": True}}):
        assert still_linear({**run, **other}) == {}
