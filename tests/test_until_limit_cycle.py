"""Runs until the limit cycle (time_domain.until: limit_cycle, issue 26): the levels are those of the
saturated vibration however long it takes to grow, a run that does not saturate says so, and the
studies' switch puts it on their cases.

The prediction is Chapter 4's energy balance. The single-mode wheel is Eq 4.14 with the friction force of
Eq 4.15, m y'' + c1 y' + k y = f(y'). For a harmonic oscillation of velocity amplitude A at the natural
frequency, the friction puts in P_in(A) = <f(A sin wt) A sin wt> over a cycle (Eq 4.21, there for small A
through the equivalent damping c_e, here for the full non-linear force) and the structural damping takes
out c1 A^2 / 2 (Eq 4.22, 4.23); the limit cycle is the amplitude where the two balance (P = 0 in Eq 4.23,
the stability boundary Eq 4.24 turned into an amplitude: a describing function). Close to the stability
boundary of Eq 4.25 the cycle is nearly harmonic and this is accurate (to 1e-4 at the damping used here;
at the undamped wheel's ratio 0.01 it is 5 % low: the stronger cycle has harmonics).
"""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import brentq

from cosim.analyses import time_domain
from cosim.analyses.time_domain import run_time_domain, summary_text
from cosim.input.scenario import Scenario

from .conftest import REPO, SCENARIOS

#: the single-mode wheel's damping ratio x 11.4 (0.114): just unstable (Eq 4.25), so that it grows slowly,
#: at about 3 1/s; recorded every 0.2 ms (the 90 Hz cycle needs no more; a quarter of the samples to observe)
NEAR_BOUNDARY = {"wheel.damping_factor": 11.4, "wheel.damping_applies_to": "all", "time_domain.output_interval_s": 2e-4}


def wheel_and_friction(sc):
    """(m, c1, equivalent damping c_e of Eq 4.29, f(v): the dynamic friction force on the wheel, Eq 4.15)."""
    cm, w = sc.contact_model(), sc.wheel_structure()
    v0, g20 = sc.contact.rolling_speed_m_s, sc.steady_creepages()[1]
    m = float(w.modal_mass_kg[0])
    c1 = 2 * float(w.damping_ratio[0] * w.omega[0]) * m
    f0 = cm.forces(0.0, g20, 0.0)[1]

    def f(v):          # the force on the rail is F2; the wheel's sliding lowers the creepage (Eq 4.26)
        return -(cm.forces(0.0, g20 - v / v0, 0.0)[1] - f0)

    h = 1e-6 * v0
    c_e = -(f(h) - f(-h)) / (2 * h)                  # Eq 4.17: c_e = -df/dv at the equilibrium
    return m, c1, c_e, f


def energy_balance_amplitude(sc) -> float:
    """The velocity amplitude A at which P_in(A) = c1 A^2 / 2 (module docstring; Eqs 4.21-4.23)."""
    _, c1, _, f = wheel_and_friction(sc)
    theta = (np.arange(256) + 0.5) * 2 * np.pi / 256

    def surplus(a):
        v = a * np.sin(theta)
        return np.mean([f(x) * x for x in v]) - 0.5 * c1 * a * a

    return brentq(surplus, 1e-4, 0.2, xtol=1e-9)


def run(tmp_path, name, scenario="single_mode_wheel_unstable.yaml", **overrides):
    """(summary.json of a quick run with native blocks, the scenario): by default the wheel near its stability
    boundary."""
    base = NEAR_BOUNDARY if scenario == "single_mode_wheel_unstable.yaml" else {}
    sc = Scenario.load(SCENARIOS / scenario, overrides={"time_domain.blocks": "native", **base, **overrides})
    run_time_domain(sc, tmp_path / name, quiet=True, plots=False, outputs="compact", write_sound=False)
    return json.loads((tmp_path / name / "summary.json").read_text()), sc


def test_the_single_mode_wheel_saturates_at_the_energy_balance_amplitude_however_long_it_grows(tmp_path):
    """Two pulses 100 times apart: the small one takes ln(100)/sigma longer to grow (sigma of Eq 4.19),
    and both end on the same limit cycle, whose amplitude the energy balance predicts."""
    big, sc = run(tmp_path, "big", **{"time_domain.until": "limit_cycle", "time_domain.disturbance.value": 100.0})
    small, _ = run(tmp_path, "small", **{"time_domain.until": "limit_cycle", "time_domain.disturbance.value": 1.0})
    m, c1, c_e, _ = wheel_and_friction(sc)
    sigma = -(c1 + c_e) / (2 * m)                    # the growth rate of Eq 4.19's envelope
    assert 1.0 < sigma < 10.0                        # just unstable: Eq 4.25 fails by a little
    predicted = energy_balance_amplitude(sc)
    onsets = []
    for s in (big, small):
        assert s["complete"] and s["until"] == "limit_cycle"
        assert s["response"] == "limit cycle" and s["level_from"].startswith("limit cycle (onset t = ")
        onset = s["limit_cycle"]["saturated_from_s"]
        assert s["level_from"] == f"limit cycle (onset t = {onset:.3g} s)"
        assert s["limit_cycle"]["saturated_signal"] == "wheel.velocity_lateral"
        onsets.append(onset)
        # the levels are of the saturated part: the run stops once it has held over the analysed last 0.5 s
        assert s["level_window_s"][0] >= onset - 1e-3 and s["simulated_s"] < s["max_duration_s"]
        assert s["limit_cycle_amplitude"] == pytest.approx(predicted, rel=0.01)
        # Section 4.3.3: close to the natural frequency (the spectra resolve 4 Hz)
        assert abs(s["dominant_frequency_hz"] - 90.2) < 4.0
    assert onsets[1] - onsets[0] == pytest.approx(math.log(100.0) / sigma, rel=0.15)
    assert "levels of the last 0.5 s: limit cycle (onset t = " in summary_text(small, tmp_path)
    # the same level: unweighted within 0.1 dB; A-weighted within 1 dB (the rectangular 0.5 s window of the
    # levels leaks this 90 Hz line into the higher, less attenuated bands by an amount that depends on where
    # the window cuts the cycle)
    assert small["spl_db"] == pytest.approx(big["spl_db"], abs=0.1)
    assert small["spl_dba"] == pytest.approx(big["spl_dba"], abs=1.0)


def test_a_run_that_has_not_saturated_by_its_maximum_says_it_is_still_growing(tmp_path):
    s, _ = run(tmp_path, "short", **{"time_domain.until": "limit_cycle", "time_domain.max_duration_s": 1.0})
    assert s["complete"] and s["simulated_s"] == pytest.approx(1.0, abs=1e-3)
    assert s["response"] == "growing"
    assert s["level_from"].startswith("still growing at t = 1 s (")
    assert s["level_from"].endswith("; no limit cycle within max_duration_s = 1 s")
    # the same run until: duration says the same of its level, without the maximum
    d, _ = run(tmp_path, "duration")
    assert d["until"] == "duration" and d["simulated_s"] == pytest.approx(1.0, abs=1e-3)
    assert d["level_from"].startswith("still growing at t = 1 s (") and "max_duration" not in d["level_from"]
    assert d["spl_dba"] == pytest.approx(s["spl_dba"], abs=1e-9)


def test_a_stable_wheel_stops_once_its_vibration_has_died_out(tmp_path):
    """Below the turning point (Section 4.3.2) the pulse dies away; the run stops when it has fallen to
    1e-3 of its largest window (cosim/analyses/response.py's DIED_OUT), not at the maximum."""
    s, _ = run(tmp_path, "stable", "single_mode_wheel_stable.yaml",
               **{"time_domain.until": "limit_cycle", "time_domain.max_duration_s": 5.0})
    assert s["complete"] and s["response"] == "decaying" and s["stable"] is True
    assert s["simulated_s"] < 2.0 and s["level_from"].startswith("decaying (died out at t = ")


def test_the_command_line_runs_until_the_limit_cycle_and_refuses_a_duration_with_it(tmp_path):
    out = tmp_path / "cli"
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "run", str(SCENARIOS / "single_mode_wheel_stable.yaml"),
                        "--native", "--max-duration", "3", "--no-plots", "--out", str(out)], cwd=REPO,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["until"] == "limit_cycle" and s["max_duration_s"] == 3.0 and s["simulated_s"] < 3.0
    assert "levels of the last 0.5 s: decaying (died out at t = " in r.stdout
    assert r.stdout.splitlines()[-1] == "no squeal: the vibration decays (stable)"      # the run's verdict, last
    r = subprocess.run([sys.executable, "-m", "cosim.cli", "run", "single_mode_wheel_stable", "--native",
                        "--until", "limit_cycle", "--duration", "2", "--out", str(tmp_path / "bad")], cwd=REPO,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 2 and "--max-duration" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("on", [False, True])
def test_the_studies_switch_puts_until_limit_cycle_on_their_case_runs(monkeypatch, tmp_path, on):
    """One switch (time_domain.STUDIES_RUN_UNTIL_LIMIT_CYCLE) for the validation cases and the bogie squeal
    cases; a sensitivity line of a given duration stays a run of that duration."""
    from cosim.input.bogie import load_bogie_squeal
    from cosim.studies import validation
    from cosim.studies.bogie_squeal import plan, tabulated_curving
    from scenarios import SCENARIO_DIR

    monkeypatch.setattr(time_domain, "STUDIES_RUN_UNTIL_LIMIT_CYCLE", on)
    want = "limit_cycle" if on else None
    for c in validation.validation_cases():
        assert c["set"].get("time_domain.until") == want, c["id"]
    for c in validation.sensitivity_cases(("case03",)):
        assert c["set"].get("time_domain.until") == (None if "time_domain.duration_s" in c["set"] else want)
    study = load_bogie_squeal(SCENARIO_DIR / "bogie_squeal_class158.yaml", contacts_from="table")
    curvings = {(str(p), mu): tabulated_curving(study, str(p), mu) for p in study.curve_paths[:1]
                for mu in study.frictions[:1]}
    cases, _ = plan(study, curvings, tmp_path / "bogie")
    assert cases and all(c["set"].get("time_domain.until") == want for c in cases)
    sc = Scenario.load(cases[0]["base"], overrides=cases[0]["set"])
    assert sc.time_domain.until == (want or "duration")


def test_the_loudest_stretch_is_the_one_the_vibration_grew_to_not_the_ring_of_the_pulse():
    """A 90 Hz line that grows to 0.1 m/s by t = 1 s, holds it to 1.5 s and then holds 0.01 m/s (a mode quenched
    by another's limit cycle) was 20 dB louder at its peak (level ~ amplitude squared); a ring-down from the start
    grew to nothing."""
    from cosim.analyses.acoustics import loudest_stretch

    sc = Scenario.load(SCENARIOS / "single_mode_wheel_unstable.yaml")
    t = np.arange(0.0, 3.0, 5e-5)
    line = np.sin(2 * np.pi * 90.0 * t)
    amp = np.where(t < 1.0, 1e-4 * 1000.0 ** t, np.where(t < 1.5, 0.1, 0.01))
    zero = np.zeros_like(t)
    loud = loudest_stretch(sc, t, amp * line, zero, 0.25, 3.0)
    assert loud["from_s"] in (pytest.approx(1.0), pytest.approx(1.25))
    late = t >= 2.0
    steady = loudest_stretch(sc, t[late], 0.01 * line[late], zero[late], 0.25, -1.0)   # any stretch counts
    assert loud["spl_dba"] - steady["spl_dba"] == pytest.approx(20.0, abs=0.1)
    assert loudest_stretch(sc, t, np.exp(-3.0 * t) * line, zero, 0.25, 3.0) is None
