"""Mode competition in the time domain (issue 26, docs/mode-competition.md).

Two paths to the growth rate of an unstable mode, independent of each other:

* the frequency domain: the real part of the mode's root of the full linearised loop (closed_loop.py);
* the time domain: the wheel's contact velocity of a run, band-filtered around the root's frequency
  (zero-phase Butterworth, +-``half_width_hz``), its envelope (Hilbert), and a least-squares line through
  the logarithm of the envelope over the linear growth phase. An exponentially growing oscillation
  e^(sigma t) sin(omega t) passes a linear filter with a constant gain, so the slope is sigma whatever the
  band, once the filter's transient is over: its poles must decay faster than the mode grows (2 pi
  half_width_hz well above sigma; 20 Hz measures Case 6's (0,c), 47 1/s, to 1 %, 10 Hz 30 % low).

The linear growth phase runs from ``start_s`` (the well-damped modes the pulse excites have died away)
to where the vibration as a whole first reaches ``saturation_fraction`` of its largest amplitude (from
there the friction's non-linearity bends the growth).

Which mode wins the competition is decided by the amplitude each starts from and its growth rate:
:func:`competition_run` starts a run from a force pulse at the contact in a chosen direction and, if
asked, a head start in chosen wheel modes (a modal velocity giving a contact velocity of so many m/s),
and reports the dominant mode as `cosim run` does (analyse_run). ``python -m cosim.analyses.mode_growth
case08`` prints the table of docs/mode-competition.md.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np
from scipy import signal

from cosim.analyses.stability import blocks_from_scenario
from cosim.analyses.time_domain import DIRS, VEL, analyse_run, build_system, integrate
from cosim.frequency.closed_loop import full_closed_loop, roots
from cosim.master.manipulators import ForcePulse
from cosim.master.observers import LimitCycleDetector, Recorder

#: the half-width of the band around a mode's frequency: narrower than the spacing of Case 8's unstable
#: modes, wide enough for the filter's transient (~1 / 20 Hz = 50 ms) to be short against the growth
HALF_WIDTH_HZ = 20.0
#: the linear growth phase starts after the pulse's well-damped modes have died away (Case 8: the slowest
#: decaying root near the (4,0) and (6,0) modes decays at 65 1/s, e^-3 in 50 ms)
START_S = 0.05
#: and ends where the whole vibration first reaches this fraction of its largest amplitude
SATURATION_FRACTION = 0.05
#: the contact force pulses of the competition, one per direction (the scenario's pulse is 100 N for 0.1 ms);
#: the spin moment of the same impulse over a lever of 10 mm, twice the contact's semi-axis
PULSES = {"longitudinal": ("wheel.force_longitudinal", 100.0), "lateral": ("wheel.force_lateral", 100.0),
          "vertical": ("wheel.force_normal", 100.0), "spin": ("wheel.moment_spin", 1.0)}


@dataclass(frozen=True)
class ModeRoot:
    """A wheel mode's root of the full linearised loop: growth rate (real part) and frequency."""

    mode: str
    growth_rate_per_s: float
    frequency_hz: float


def mode_root(scenario, mode: str) -> ModeRoot:
    """The least damped root of the full linearised loop whose nearest wheel mode is ``mode`` ("(4,0)")."""
    blocks = blocks_from_scenario(scenario)
    a, nw = full_closed_loop(blocks)
    lam = roots(a, nw).eigenvalues
    lam = lam[lam.imag > 0]
    wheel = scenario.wheel_structure()
    own = [z for z in lam if wheel.labels[wheel.nearest_mode(z.imag / (2 * np.pi))] == mode]
    if not own:
        raise ValueError(f"no closed-loop root near the wheel mode {mode}")
    z = max(own, key=lambda z: z.real)
    return ModeRoot(mode, float(z.real), float(z.imag / (2 * np.pi)))


def band_envelope(t: np.ndarray, v: np.ndarray, frequency_hz: float, half_width_hz: float = HALF_WIDTH_HZ):
    """The envelope of ``v`` (sampled uniformly at ``t``) in the band ``frequency_hz`` +- ``half_width_hz``."""
    fs = 1.0 / float(t[1] - t[0])
    sos = signal.butter(4, [frequency_hz - half_width_hz, frequency_hz + half_width_hz], btype="band", fs=fs,
                        output="sos")
    return np.abs(signal.hilbert(signal.sosfiltfilt(sos, v)))


def linear_phase(t: np.ndarray, v: np.ndarray, start_s: float = START_S,
                 saturation_fraction: float = SATURATION_FRACTION) -> tuple[float, float]:
    """(start, end) of the linear growth phase of a run's signal ``v`` (module docstring); end <= start if the
    vibration is saturated by ``start_s`` already."""
    peak = np.maximum.accumulate(np.abs(v - v[0]))
    end = int(np.searchsorted(peak, saturation_fraction * peak[-1]))
    return float(start_s), float(t[min(end, len(t) - 1)])


@dataclass(frozen=True)
class GrowthFit:
    """The line through the log envelope: growth rate [1/s], amplitude at t = 0 [m/s] and the window [s]."""

    growth_rate_per_s: float
    initial_amplitude_m_s: float
    window_s: tuple[float, float]


def early_growth(t, v, frequency_hz: float, window: tuple[float, float],
                 half_width_hz: float = HALF_WIDTH_HZ) -> GrowthFit:
    """The growth of ``v``'s band around ``frequency_hz`` over ``window`` (least squares in log envelope)."""
    env = band_envelope(t, v, frequency_hz, half_width_hz)
    m = (t >= window[0]) & (t <= window[1]) & (env > 0)
    if m.sum() < 10:
        raise ValueError(f"the window {window} holds too few samples for a growth rate")
    slope, intercept = np.polyfit(t[m], np.log(env[m]), 1)
    return GrowthFit(float(slope), float(np.exp(intercept)), (float(window[0]), float(window[1])))


def competition_run(scenario, duration: float, *, pulse: tuple[str, float] | None = None,
                    head_start: dict | None = None) -> dict:
    """A native run of ``duration`` s from the steady state with a force pulse (``pulse`` (input, value), or the
    scenario's disturbance) and a head start: {mode: contact lateral velocity [m/s]} given to those wheel
    modes' modal velocities at t = 0. Returns the time histories (t, y, names) and analyse_run's summary."""
    sc = scenario.with_overrides({"time_domain.blocks": "native"})
    td = sc.time_domain
    target, value = pulse or (td.disturbance.target, td.disturbance.value)
    system, _ = build_system(sc)
    try:
        x0 = system.initial_states()
        wheel = sc.wheel_structure()
        lateral = wheel.contact_modeshape[1]
        sl = system.state_slices["wheel"]          # [modal velocities, modal displacements]
        for mode, velocity in (head_start or {}).items():
            i = wheel.labels.index(mode)
            if abs(lateral[i]) < 1e-9:
                raise ValueError(f"the wheel mode {mode} does not move the contact laterally: no head start in it")
            x0[sl.start + i] += velocity / lateral[i]
        lc = td.limit_cycle
        detectors = [LimitCycleDetector(f"wheel.{VEL[d]}", lc.window_s, lc.windows, lc.tolerance, min_rms=1e-7)
                     for d in DIRS]
        rec = Recorder()
        pulses = [ForcePulse(target, value, td.disturbance.start_s, td.disturbance.duration_s)]
        integrate(system, sc, x0, duration, [rec, *detectors], pulses)
        names = system.signal_names()
    finally:
        system.terminate()
    t, y, _ = rec.result()
    summary, _ = analyse_run(sc, names, t, y, detectors)
    return {"t": t, "y": y, "names": names, "summary": summary}


def mode_growth(run: dict, frequencies_hz: dict, signal_name: str = "wheel.velocity_lateral", **phase) -> dict:
    """{mode: GrowthFit} of a competition_run's ``signal_name`` for each {mode: frequency}, over its linear phase."""
    t, v = run["t"], run["y"][:, run["names"].index(signal_name)]
    window = linear_phase(t, v, **phase)
    return {mode: early_growth(t, v, f, window) for mode, f in frequencies_hz.items()}


def compete(scenario, modes, duration: float, conditions: dict,
            signal_name: str = "wheel.velocity_lateral") -> list[dict]:
    """One row per initial condition {name: {"pulse": ..., "head_start": ...}}: the dominant mode and, for each of
    ``modes``, its frequency-domain growth rate, the one measured in ``signal_name`` and the amplitude it started
    from."""
    ref = {m: mode_root(scenario, m) for m in modes}
    rows = []
    for name, kwargs in conditions.items():
        run = competition_run(scenario, duration, **kwargs)
        s = run["summary"]
        try:
            fits = mode_growth(run, {m: r.frequency_hz for m, r in ref.items()}, signal_name)
        except ValueError:                          # saturated before the linear phase began (a head start)
            fits = {}
        rows.append({"condition": name, "dominant_mode": s["dominant_mode"],
                     "dominant_frequency_hz": s["dominant_frequency_hz"], "direction": s["dominant_direction"],
                     "response": s["response"], "modes": {m: {"root": ref[m], "fit": fits.get(m)} for m in modes}})
    return rows


def default_conditions(head_starts=()) -> dict:
    """A pulse at the contact in each direction, and the lateral pulse with each head start {mode: m/s}."""
    out = {f"{d} pulse": {"pulse": p} for d, p in PULSES.items()}
    for hs in head_starts:
        out["lateral pulse, head start " + ", ".join(f"{m} {v:g} m/s" for m, v in hs.items())] = {
            "pulse": PULSES["lateral"], "head_start": hs}
    return out


def table(rows: list[dict], modes) -> str:
    """The rows of :func:`compete` as a Markdown table."""
    head = ["initial condition", "dominant mode (Hz)"]
    for m in modes:
        head += [f"{m} measured growth [1/s]", f"{m} amplitude at t = 0 [m/s]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["condition"], f"{r['dominant_mode']} ({r['dominant_frequency_hz']:.0f})"]
        for m in modes:
            fit = r["modes"][m]["fit"]
            cells += [f"{fit.growth_rate_per_s:.1f}", f"{fit.initial_amplitude_m_s:.2g}"] if fit else ["-", "-"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _head_start(text: str) -> dict:
    mode, velocity = text.rsplit("=", 1)
    return {mode: float(velocity)}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(prog="python -m cosim.analyses.mode_growth", description=__doc__.split("\n")[0])
    p.add_argument("scenario", help="a scenario file or the name of a shipped one")
    p.add_argument("--modes", nargs="+", default=["(4,0)", "(6,0)"])
    p.add_argument("--duration", type=float, default=1.0)
    p.add_argument("--signal", default="wheel.velocity_lateral",
                   help="the signal the growth is measured in (the circumferential modes: wheel.velocity_longitudinal)")
    p.add_argument("--head-start", action="append", default=[], type=_head_start, metavar="MODE=M_S",
                   help="also a run from the lateral pulse with this mode's contact velocity at t = 0, e.g. (6,0)=0.01")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help="override a scenario field")
    a = p.parse_args(argv)
    from components.io.yamlio import read_yaml_value
    from cosim.input.scenario import Scenario
    from scenarios import shipped_scenario

    path = shipped_scenario(a.scenario) or a.scenario
    overrides = {k.strip(): read_yaml_value(v, k.strip()) for k, v in (s.split("=", 1) for s in a.set)}
    sc = Scenario.load(path, overrides)
    for m in a.modes:
        r = mode_root(sc, m)
        print(f"{m}: closed-loop root {r.growth_rate_per_s:.2f} 1/s at {r.frequency_hz:.1f} Hz")
    print(table(compete(sc, a.modes, a.duration, default_conditions(a.head_start), a.signal), a.modes))


if __name__ == "__main__":
    main()


__all__ = ["HALF_WIDTH_HZ", "START_S", "SATURATION_FRACTION", "PULSES", "ModeRoot", "mode_root", "band_envelope",
           "linear_phase", "GrowthFit", "early_growth", "competition_run", "mode_growth", "compete",
           "default_conditions", "table", "main"]
