"""Where a time-domain run starts (``time_domain.start``): at the force pulse, or after its linear growth.

``pulse`` (the default, as the thesis' runs): the steady state, kicked by the short force pulse of
``time_domain.disturbance``. The self-excited vibration then grows from the pulse's tiny projection on the
unstable modes, e^(sigma t), over many e-foldings: a weakly unstable mode (sigma of 1-3 1/s) takes seconds of
simulated time to reach its limit cycle, a linear growth that the linearised loop predicts exactly.

``after_linear_growth`` (a network study's default, docs/network.md): the same pulse run, started at the time t*
where its linear growth has brought the first unstable mode to ``start_sliding_fraction`` of the steady sliding
speed |gamma0| V0 (Eq 5.37), with the state the linearised loop gives it there:

    x(T) = int_0^T e^(A s) ds b F          the state at the end T of the pulse (force F on input b)
    x(t*) = e^(A (t* - T)) x(T)            its free linear response (matrix exponentials, scipy expm)

A is the run's own loop linearised about its steady state by central differences through its blocks
(``InterconnectedSystem.linearize``, FMU or native), b the pulse's input column. t* comes from the modal
amplitudes of x(T): mode k (eigenvalue lambda_k, sigma_k = Re lambda_k > 0, eigenvector v_k, modal coordinate
c_k) has a sliding amplitude 2 |c_k| |S v_k| e^(sigma_k (t - T)) (|c_k| |S v_k| ... for a real one), S the map
from the states to the sliding velocities (rail minus wheel, longitudinal and lateral, every patch,
docs/conventions.md), and t* is the earliest time one of them reaches the target. The run therefore starts as the
pulse run would be at t*, with every mode (stable ones decayed, unstable ones grown) in the same proportions and
phases: the same mode competition as the pulse run, only without the seconds of linear growth. The start is
only as good as the linearisation up to that amplitude (a few percent of the steady sliding: inside the linear
range of the creep curve). Without an unstable mode, or when the pulse itself gives more than the target, the run
starts at the pulse, and says so. Only the modes of the squeal band count (from ``SQUEAL_FROM_HZ``, 20 Hz): a
rigid mode's slow drift (a real root of a few hundredths per second) would give no start, only seconds skipped.

Times in a summary's ``level_from`` are the pulse run's (the skipped time added); ``simulated_s`` is what the run
itself simulated.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm, solve

from components.interface import contact_block_name
from cosim.analyses.spectra import SQUEAL_FROM_HZ
from cosim.frequency.nyquist import unstable_mask
from cosim.master.manipulators import ForcePulse


def _sliding(system, scenario, x: np.ndarray) -> np.ndarray:
    """Sliding velocities (longitudinal, lateral of every patch, m/s) of the states ``x``, relative to the steady
    state: V0 (gamma_i - gamma_i0) from the contact blocks' creepage signals."""
    y = system.evaluate(0.0, x)
    v0 = scenario.contact.rolling_speed_m_s
    out = []
    for k in range(len(scenario.patches())):
        block = contact_block_name(k)
        g0 = scenario.steady_creepages(k)
        for i, d in enumerate(("longitudinal", "lateral")):
            out.append(v0 * (y[system.signal_index(f"{block}.creepage_{d}")] - g0[i]))
    return np.array(out)


def unstable_modes(a: np.ndarray, from_hz: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All eigenvalues and eigenvectors of ``a``, and the indices of the unstable ones (the frequency domain's
    criterion, cosim.frequency.nyquist.unstable_mask; one of each complex pair: Im >= 0) of at least ``from_hz``,
    fastest growing first."""
    lam, vec = np.linalg.eig(a)
    idx = np.flatnonzero(unstable_mask(lam) & (lam.imag >= 0) & (lam.imag >= 2 * np.pi * from_hz))
    return lam, vec, idx[np.argsort(-lam.real[idx])]


def _pulse_state(system, a: np.ndarray, x0: np.ndarray, dist) -> tuple[np.ndarray, float]:
    """The linear state at the end of the pulse (relative to ``x0``) and that time."""
    f0 = system.rhs(0.0, x0)
    system.set_extra_input(dist.target, dist.value)
    try:
        bf = system.rhs(0.0, x0) - f0                  # b F: the input enters linearly
    finally:
        system.set_extra_input(dist.target, 0.0)
    n = len(x0)
    m = np.zeros((n + 1, n + 1))
    m[:n, :n] = a
    m[:n, n] = bf
    return expm(m * dist.duration_s)[:n, n], dist.start_s + dist.duration_s


def start_state(system, scenario, duration: float) -> tuple[np.ndarray, list, dict]:
    """The initial states, the force pulses and the summary's ``start`` record of a run of ``duration`` s of
    pulse-run time (module doc). The start is at most ``duration`` less the spectrum's ``last_s``: a run whose
    linear growth takes longer than that starts there, for the last window the pulse run would have had (still
    growing, as that run would end); its ``skipped_s`` is the pulse-run time before the start, which the run does
    not simulate again (it lasts ``duration`` - ``skipped_s``)."""
    td = scenario.time_domain
    x0 = system.initial_states()
    dist = td.disturbance
    pulse = [ForcePulse(dist.target, dist.value, dist.start_s, dist.duration_s)]
    record = {"kind": "pulse", "force_N": dist.value, "duration_s": dist.duration_s, "target": dist.target}
    if td.start == "pulse":
        return x0, pulse, record
    a = system.linearize(x0)
    lam, vec, unstable = unstable_modes(a, SQUEAL_FROM_HZ)
    if len(unstable) == 0:
        return x0, pulse, {**record, "why": "time_domain.start is after_linear_growth, but the loop linearised "
                                             f"about its steady state has no unstable mode from {SQUEAL_FROM_HZ:g} "
                                             "Hz up (a slow drift of a rigid mode is no squeal): started at the "
                                             "pulse"}
    xp, t_pulse = _pulse_state(system, a, x0, dist)
    try:
        c = solve(vec, xp.astype(complex))              # modal coordinates of the state after the pulse
    except np.linalg.LinAlgError:
        c = np.full(len(lam), np.nan)
    if not np.all(np.isfinite(c[unstable])):            # a defective eigenbasis (e.g. a double rigid-body root)
        return x0, pulse, {**record, "why": "the linearised loop's modes are no basis of its states (a defective "
                                             "eigenvalue): started at the pulse"}
    v0 = scenario.contact.rolling_speed_m_s
    g1, g2, _ = scenario.steady_creepages(0)
    target = td.start_sliding_fraction * float(np.hypot(g1, g2)) * v0
    s0 = _sliding(system, scenario, x0)
    scale = 1e-6 / max(float(np.max(np.abs(vec))), 1e-300)
    modes, waits = [], []
    for k in unstable:
        v = vec[:, k]
        sv = ((_sliding(system, scenario, x0 + scale * v.real) - s0)
              + 1j * (_sliding(system, scenario, x0 + scale * v.imag) - s0)) / scale   # S is linear
        amp = (1.0 if lam[k].imag == 0 else 2.0) * abs(c[k]) * float(np.max(np.abs(sv)))
        wait = np.log(target / amp) / lam[k].real if amp > 0 else np.inf
        waits.append(wait)
        modes.append({"frequency_hz": float(lam[k].imag / (2 * np.pi)), "growth_rate_per_s": float(lam[k].real),
                      "sliding_amplitude_after_pulse_m_s": amp})
    wait = min(float(min(waits)), duration - td.spectrum.last_s - t_pulse)
    if not wait > 0.0:
        return x0, pulse, {**record, "why": "the pulse itself gives the first unstable mode more than "
                                            "start_sliding_fraction of the steady sliding, or the run is too short "
                                            "to skip its linear growth: started at the pulse"}
    x = x0 + np.real(expm(a * wait) @ xp)
    for m in modes:
        m["sliding_amplitude_at_start_m_s"] = m["sliding_amplitude_after_pulse_m_s"] * np.exp(m["growth_rate_per_s"]
                                                                                           * wait)
    return x, [], {**record, "kind": "after_linear_growth", "skipped_s": t_pulse + wait,
                   "sliding_fraction": td.start_sliding_fraction, "sliding_target_m_s": target,
                   "reached_target": bool(wait >= float(min(waits))), "modes": modes}


def still_linear(summary: dict) -> dict:
    """The response of a run whose start could not skip the whole linear growth (``reached_target`` false: its
    first unstable mode still below the target at the latest start, ``max_duration_s`` - ``last_s``), unless it
    decayed, diverged or saturated all the same: "growing" at the linearised loop's rate, which its last
    ``last_s`` are too short to measure (the pulse run, 10 s long, measures it). {} for every other run."""
    start = summary.get("start") or {}
    if start.get("reached_target") is not False or summary.get("response") in ("decaying", "diverged") or \
            (summary.get("limit_cycle") or {}).get("reached"):         # a limit cycle below the target: kept
        return {}
    return {"response": "growing", "stable": False,
            "growth_rate_per_s": max(m["growth_rate_per_s"] for m in start["modes"])}


__all__ = ["unstable_modes", "start_state", "still_linear"]
