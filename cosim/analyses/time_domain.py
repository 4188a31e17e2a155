"""`cosim run`: the self-excited loop in the time domain (thesis Sections 4.2, 5.4.1, 5.7.2.1).

Builds the standard loop (FMUs from the user's cache folder, fmus/builder.py, or native blocks),
starts it from the steady state with a short force pulse (or from given initial states),
integrates, and writes time histories,
spectra, plots and summary.json (dominant frequency, mode and direction, stability, limit-cycle
amplitude, RMS velocities). A run stopped by a divergence, an FMU error or Ctrl-C keeps what it
computed and says why (``complete: false``).

A run lasts ``time_domain.duration_s``, or with ``time_domain.until: limit_cycle`` goes on until its vibration
has saturated (UntilLimitCycle: the amplitude steady over the last ``spectrum.last_s``, the part the levels
are taken from) or died out, at most ``max_duration_s``. ``level_from`` in the summary says what the levels
are of: a limit cycle, or a vibration still growing, decaying, ... at the end of the run.
"""

from __future__ import annotations

import os
import time

import numpy as np

from components.interface import contact_block_name, patch_suffix
from components.io.errors import InputError
from cosim.analyses.acoustics import band_plot, loudest_stretch, sound_files, stretch_level_dba, wheel_sound
from cosim.analyses.response import DIED_OUT, classify_response
from cosim.analyses.run_start import start_state, still_linear
from cosim.analyses.spectra import SQUEAL_FROM_HZ, amplitude_spectrum
from cosim.analyses.stability import radiating_wheel
from cosim.analyses.verdict import DEFAULT_SQUEAL_THRESHOLD_DBA, run_verdict
from cosim.input.scenario import describe_blocks
from cosim.master.assembly import has_rail_block, loop_system
from cosim.master.compiled_rk4 import rk4_for
from cosim.master.fmu_block import FmuError
from cosim.master.fmu_modes import radiation_note
from cosim.master.integrators import ScipyIntegrator
from cosim.master.observers import (
    LIMIT_CYCLE_REACHED,
    VIBRATION_DIED_OUT,
    LimitCycleDetector,
    Observer,
    Progress,
    Recorder,
    UntilLimitCycle,
)
from cosim.output.plotting import figure
from cosim.output.results import TEST_SIGNAL_ENV, ResultsFolder, interrupt_reason, signal_point

DIRS = ("longitudinal", "lateral", "normal")
VEL = {"longitudinal": "velocity_longitudinal", "lateral": "velocity_lateral", "normal": "velocity_normal"}


class RunFailed(RuntimeError):
    """The run did not complete (the command exits with status 1); results were kept in ``folder``."""

    def __init__(self, reason: str, folder):
        super().__init__(f"{reason} (partial results in {folder})")
        self.reason, self.folder = reason, folder


def scenario_fmu_paths(scenario, kinds: dict) -> dict:
    """{role: FMU file} of the roles that ``kinds`` makes FMUs: the scenario's own (wheel.fmu, rail.fmu) or
    ours, built into the cache (fmus/builder.py)."""
    wanted = [r for r, k in kinds.items() if k == "fmu" and (r != "rail" or has_rail_block(scenario))]
    paths = {}
    if wanted:
        from fmus.builder import build_scenario_fmus

        own = {body: scenario.fmu_file(body) for body in ("wheel", "rail")
               if body in wanted and scenario.fmu_file(body) is not None}
        paths = build_scenario_fmus(scenario, roles=[r for r in wanted if r not in own])
        paths.update(own)
    return paths


def build_system(scenario, blocks=None):
    """The loop for ``blocks`` ("fmu", "native", a mapping per role, or None: the scenario's), and
    the FMU files it uses."""
    kinds = scenario.block_kinds(blocks)
    paths = scenario_fmu_paths(scenario, kinds)
    return loop_system(scenario, kinds, paths), list(paths.values())


def initial_states_for(system, scenario, lateral_displacement: float, lateral_creepage: float) -> np.ndarray:
    """States with the wheel at a lateral displacement and a total lateral creepage (rigid rail,
    min-norm modal states), for the phase-plane runs of Chapter 4."""
    wheel = scenario.wheel_structure()
    n = wheel.n_modes
    phi2 = wheel.contact_modeshape[1]
    v0 = scenario.contact.rolling_speed_m_s
    v = (scenario.steady_creepages()[1] - lateral_creepage) * v0     # gamma = gamma0 + (0 - v_w)/V0
    x0 = system.initial_states()
    sl = system.state_slices["wheel"]
    xw = np.zeros(2 * n)
    norm = float(phi2 @ phi2)
    xw[:n] = phi2 * v / norm
    xw[n:] = phi2 * lateral_displacement / norm
    x0[sl] = xw
    return x0


def integrate(system, scenario, x0, duration, observers, pulses):
    td = scenario.time_domain
    h, dt_out = td.time_step_s, td.output_interval_s
    bounds = {f"{b}.{VEL[d]}": td.max_velocity_m_s for b in ("wheel", "rail") if b in system.blocks for d in DIRS}
    solver = rk4_for(system, h) if td.integrator == "rk4" else ScipyIntegrator(td.integrator, td.rtol, td.atol)
    return solver.run(system, x0, 0.0, duration, dt_out, observers, pulses, bounds=bounds)


def _signal(names, y, ref):
    return y[:, names.index(ref)] if ref in names else np.zeros(len(y))


def diverged(reason: str | None) -> bool:
    """The run was stopped by a divergence (a non-finite signal or one beyond its bound)."""
    return reason is not None and reason.startswith("divergence")


def analyse_run(scenario, names, t, y, detectors, reason: str | None = None, saturated: bool | None = None) -> dict:
    """The summary of a run (``reason``: why it stopped early, None if it did not) and its spectra;
    ``saturated``: None for a run of a given duration (a limit cycle where a detector found one); True for a run
    until its limit cycle (UntilLimitCycle) that reached it, whose amplitude is that of the last window (not that
    at the detector's onset); False for one that did not: a detector's steady windows early in the run (a
    plateau of the response to the start) do not make it a limit cycle, its envelope classifies it."""
    td = scenario.time_domain
    v0 = scenario.contact.rolling_speed_m_s
    wheel = radiating_wheel(scenario)          # a third-party wheel FMU's own modes, labelled
    last = td.spectrum.last_s
    win = td.spectrum.window_s
    spectra = {}
    peaks = {}
    for body in ("wheel", "rail"):
        for d in DIRS:
            ref = f"{body}.{VEL[d]}"
            if ref not in names:
                continue
            f, a = amplitude_spectrum(t, _signal(names, y, ref), last, win)
            spectra[ref] = (f, a)
            if body == "wheel":
                band = f >= SQUEAL_FROM_HZ                  # the dominant line of the squeal band
                k = int(np.flatnonzero(band)[np.argmax(a[band])]) if band.any() else 0
                peaks[d] = (float(f[k]), float(a[k]))
    dom_dir = max(peaks, key=lambda d: peaks[d][1]) if peaks else None
    dom_f = peaks[dom_dir][0] if dom_dir else None
    i_mode = wheel.nearest_mode(dom_f) if dom_f is not None else None
    seg = t >= t[-1] - last if len(t) else slice(0)
    rms = {}
    for body in ("wheel", "rail"):
        for d in DIRS:
            ref = f"{body}.{VEL[d]}"
            if ref in names:
                v = _signal(names, y, ref)[seg]
                rms[f"{body}_{d}"] = float(np.sqrt(np.mean((v - v.mean()) ** 2))) if len(v) else None
    patches = range(len(scenario.patches()))
    for k in patches:
        block = contact_block_name(k)
        for d, i in (("longitudinal", 0), ("lateral", 1)):
            s = v0 * (_signal(names, y, f"{block}.creepage_{d}")[seg] - scenario.steady_creepages(k)[i])
            rms[f"sliding_{d}{patch_suffix(k)}"] = float(np.sqrt(np.mean(s ** 2))) if len(s) else None
    # friction power into the structures: f . v_s (forces on the rail, sliding rail - wheel), mean, per patch
    power = []
    for k in patches:
        block = contact_block_name(k)
        p = np.zeros(len(t))
        for i, (fsig, g) in enumerate((("force_longitudinal", "creepage_longitudinal"),
                                       ("force_lateral", "creepage_lateral"), ("moment_spin", "creepage_spin"))):
            vs = v0 * (_signal(names, y, f"{block}.{g}") - scenario.steady_creepages(k)[i])
            p += _signal(names, y, f"{block}.{fsig}") * vs
        power.append(float(np.mean(p[seg])) if len(p) else None)
    lc = {d.signal.split(".")[-1]: d.summary() for d in detectors}
    lat = next((d for d in detectors if d.signal == "wheel.velocity_lateral"), detectors[0])
    hist = np.array([h[1] for h in lat.history]) if lat.history else np.zeros(0)
    reached = bool(saturated) or (saturated is None and any(d.onset_s is not None for d in detectors))
    resp = classify_response(hist, lat.window, reached, diverged=diverged(reason))
    response, growth, stable = resp.kind, resp.growth_rate_per_s, resp.stable
    amp = None
    if dom_dir is not None:
        det = next((d for d in detectors if d.signal == f"wheel.{VEL[dom_dir]}"), None)
        if det is not None:
            amp = det.history[-1][2] if saturated is not None and det.history else det.summary()["amplitude"]
    return {"dominant_frequency_hz": dom_f, "dominant_direction": dom_dir,
            "dominant_mode": wheel.labels[i_mode] if i_mode is not None else None,
            "dominant_wheel_mode_id": wheel.mode_ids[i_mode] if i_mode is not None else None,
            "dominant_amplitude_m_s": peaks[dom_dir][1] if dom_dir else None,
            "stable": bool(stable), "response": response, "growth_rate_per_s": growth,
            "limit_cycle": {"reached": reached, "per_signal": lc}, "limit_cycle_amplitude": amp,
            "rms_velocity_m_s": rms,
            "friction_power_W": None if None in power else float(sum(power)),
            **({"friction_power_W_per_patch": power} if len(power) > 1 else {}),
            "spectral_peaks": {d: {"frequency_hz": peaks[d][0], "amplitude_m_s": peaks[d][1]} for d in peaks},
            **_fmu_mode_notes(wheel, i_mode)}, spectra


def _fmu_mode_notes(wheel, i_mode) -> dict:
    """A third-party wheel FMU's: how its mode labels were found (the dominant mode's too), and what that makes
    of the sound radiation."""
    note = getattr(wheel, "label_note", None)
    if not note:
        return {}
    found = getattr(wheel, "modes", None)
    how = found.found_by[i_mode] if found is not None and i_mode is not None else None
    return {"mode_labels": note, "dominant_mode_label_found_by": how, "radiating_modes": radiation_note(note)}


def _plots(res, scenario, names, t, y, spectra, summary):
    v0 = scenario.contact.rolling_speed_m_s
    fig, axs = figure(2, 2, figsize=(11, 6.5))
    detail = t >= t[-1] - 0.01
    for row, d in enumerate(("longitudinal", "lateral")):
        g0 = scenario.steady_creepages()[row]
        for col, m in enumerate((slice(None), detail)):
            ax = axs[row, col]
            ax.plot(t[m], _signal(names, y, f"wheel.{VEL[d]}")[m] / v0, lw=0.7, label="wheel v/V0")
            if f"rail.{VEL[d]}" in names:
                ax.plot(t[m], _signal(names, y, f"rail.{VEL[d]}")[m] / v0, lw=0.7, label="rail v/V0")
            ax.plot(t[m], _signal(names, y, f"contact.creepage_{d}")[m], lw=0.7, label="total creepage")
            ax.axhline(g0, color="grey", lw=0.5, ls="--")
            ax.set_title(f"{d}: {'whole run' if col == 0 else 'last 10 ms'}")
            ax.set_xlabel("time [s]")
            ax.legend(loc="best")
    fig.suptitle(f"{scenario.title}: time histories (velocities normalised by V0 = {v0:g} m/s)")
    fig.tight_layout()
    res.save_figure("time_histories.png", fig)
    fig, axs = figure(3, 1, figsize=(8, 8), sharex=True)
    for ax, d in zip(axs, DIRS, strict=True):
        top = 0.0
        for body in ("wheel", "rail"):
            ref = f"{body}.{VEL[d]}"
            if ref in spectra:
                f, a = spectra[ref]
                ax.semilogy(f, a + 1e-30, lw=0.7, label=body)
                top = max(top, float(a.max()))
        if top > 0:
            ax.set_ylim(top * 1e-6, top * 3)
        ax.set_ylabel(f"{d} velocity amplitude [m/s]")
        ax.legend(loc="best")
    if summary["dominant_frequency_hz"]:
        axs[0].set_title(f"{scenario.title}\nspectra of the last {scenario.time_domain.spectrum.last_s:g}"
                         f" s; dominant {summary['dominant_frequency_hz']:.1f} Hz ({summary['dominant_mode']}, "
                         f"{summary['dominant_direction']})")
    axs[-1].set_xlabel("frequency [Hz]")
    axs[-1].set_xlim(0, min(5000.0, 0.5 / max(float(np.median(np.diff(t))), 1e-9)))
    res.save_figure("spectra.png", fig)


def _phase_plane(res, scenario, blocks, quiet, build=build_system):
    """Chapter 4: runs from the given initial (displacement, creepage) pairs, plotted y vs gamma2."""
    td = scenario.time_domain
    ics = td.initial_conditions
    if not ics:
        return None
    fig, ax = figure()
    out = []
    for ic in ics:
        system, _ = build(scenario, blocks)
        try:
            x0 = initial_states_for(system, scenario, ic.lateral_displacement_m, ic.lateral_creepage)
            rec = Recorder()
            integrate(system, scenario, x0, min(td.duration_s, 0.5), [rec], [])
        finally:
            system.terminate()
        t, y, _ = rec.result()
        names = system.signal_names()
        v = _signal(names, y, "wheel.velocity_lateral")
        disp = ic.lateral_displacement_m + np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
        g = _signal(names, y, "contact.creepage_lateral")
        ax.plot(g, disp * 1e6, lw=0.7, label=f"y0 = {ic.lateral_displacement_m:g} m, gamma2 = "
                                            f"{ic.lateral_creepage:g}")
        out.append({"initial": ic, "final_displacement_amplitude_m": float(np.ptp(disp[len(disp) // 2:]) / 2)})
    ax.axvline(scenario.steady_creepages()[1], color="grey", lw=0.5, ls="--")
    ax.set_xlabel("total lateral creepage gamma2")
    ax.set_ylabel("dynamic lateral displacement y [um]")
    ax.set_title(f"{scenario.title}\nphase plane")
    ax.legend(loc="best")
    res.save_figure("phase_plane.png", fig)
    return out


class _SignalAtHalfTime(Observer):
    """Test-only (COSIM_TEST_SIGNAL_AT=integration:...): the signal half-way through the integration."""

    def on_start(self, system, t0, t_end, n_samples=None):
        self.half = 0.5 * (t0 + t_end)

    def on_sample(self, t, x, y):
        if t >= self.half:
            signal_point("integration")
        return None


def _level_steady(scenario, rec: Recorder, tolerance_db: float):
    """UntilLimitCycle's confirmation: the A-weighted levels of the two halves of a stretch of the record agree
    within ``tolerance_db`` (the limit cycle's amplitude tolerance as a level)."""
    def steady(t0: float, t1: float) -> bool:
        t, y, _ = rec.result()
        i0, i1, i2 = np.searchsorted(t, [t0, 0.5 * (t0 + t1), t1], side="right")
        lateral, vertical = (_signal(rec.names, y, f"wheel.{VEL[d]}") for d in ("lateral", "normal"))
        levels = [stretch_level_dba(scenario, t[a:b], lateral[a:b], vertical[a:b]) for a, b in ((i0, i1), (i1, i2))]
        return abs(levels[1] - levels[0]) <= tolerance_db

    return steady


def _failed_build(res, scenario, summary, exc):
    """A loop that could not be built (an FMU that does not load): the summary says so."""
    res.write_text("scenario.yaml", scenario.text)
    reason = f"FMU error: {exc}" if isinstance(exc, FmuError) else str(exc)
    res.write_summary({**summary, "simulated_s": 0.0}, complete=False, reason=reason)
    return reason


#: the loudest stretch of a run (summary "loudest") is one the vibration grew to by this much; `cosim run` tells of it
#: when it is this much above the level reported
LOUDER_BEFORE_DB = 3.0
#: the longest record a run may keep: about 30 signals of 8 bytes a sample, so 2e6 samples are ~0.5 GB in
#: memory and as much again in the CSV (Case 1's default second is 2e4 samples)
MAX_SAMPLES = 2_000_000
#: the most RK4 steps a run may take (1e5 for Case 1's second; 1e8 is ~15 min native, hours through FMUs)
MAX_STEPS = 100_000_000


def check_run_size(scenario, duration: float) -> None:
    """Refuse a run whose record or step count is beyond the bounds above (an InputError naming the field),
    before anything is built: each field is within its own range, but not every product of them is."""
    td = scenario.time_domain
    samples = duration / td.output_interval_s
    if samples > MAX_SAMPLES:
        raise InputError(f"{duration:g} s recorded every {td.output_interval_s:g} s is {samples:.3g} samples, more "
                         f"than {MAX_SAMPLES:.0e}: record less often or run shorter",
                         file=str(scenario.path) if scenario.path else None,
                         field="time_domain.output_interval_s")
    steps = duration / td.time_step_s
    if td.integrator == "rk4" and steps > MAX_STEPS:
        raise InputError(f"{duration:g} s at a step of {td.time_step_s:g} s is {steps:.3g} RK4 steps, more than "
                         f"{MAX_STEPS:.0e}: a longer step or a shorter run",
                         file=str(scenario.path) if scenario.path else None, field="time_domain.time_step_s")


def run_length(scenario, duration: float | None = None, until: str | None = None,
               max_duration: float | None = None) -> tuple[str, float]:
    """(until, end time) of a run: ``until`` "duration" (``duration`` or the scenario's duration_s) or
    "limit_cycle" (at most ``max_duration`` or the scenario's max_duration_s); ``until`` None: "duration" when a
    ``duration`` is given, "limit_cycle" when a ``max_duration`` is, else the scenario's ``time_domain.until``."""
    td = scenario.time_domain
    until = until or ("duration" if duration is not None else "limit_cycle" if max_duration is not None else td.until)
    if until not in ("duration", "limit_cycle"):
        raise ValueError(f"until must be duration or limit_cycle (got {until!r})")
    if (duration, max_duration)[until == "duration"] is not None:
        raise ValueError("a duration belongs to a run until: duration, a maximum duration to one until: limit_cycle")
    if until == "duration":
        return until, float(duration or td.duration_s)
    return until, float(max_duration or td.max_duration_s)


def level_source(summary: dict, detectors, until: UntilLimitCycle | None, last_s: float) -> str:
    """What the levels of a run (the spectra, RMS values and SPL of its last ``last_s``) are of: "limit cycle
    (onset t = ... s)", "still growing at t = ... s (... 1/s)", "decaying at t = ... s", ..."""
    skipped = (summary.get("start") or {}).get("skipped_s", 0.0)     # times in the pulse run's clock
    t1 = summary["simulated_s"] + skipped
    kind, growth = summary.get("response"), summary.get("growth_rate_per_s")
    if until is not None and until.stopped == LIMIT_CYCLE_REACHED:
        if until.modulation is not None:
            return (f"limit cycle, modulated: peaks within {100 * until.modulation:.0f} % of their mean, steady on "
                    f"average (onset t = {until.onset_s + skipped:.3g} s)")
        return f"limit cycle (onset t = {until.onset_s + skipped:.3g} s)"
    if until is not None and until.stopped == VIBRATION_DIED_OUT:
        return f"decaying (died out at t = {t1:.3g} s)"
    short = (f"; no limit cycle within max_duration_s = {summary['max_duration_s']:g} s"
             if until is not None and kind != "diverged" else "")
    if kind == "limit cycle":
        dom = summary.get("dominant_direction")
        onsets = [d.onset_s for d in detectors if d.onset_s is not None and (dom is None or d.signal.endswith(dom))]
        onset = min(onsets or [d.onset_s for d in detectors if d.onset_s is not None]) + skipped
        if onset > t1 - last_s + 1e-9:
            return (f"limit cycle from t = {onset:.3g} s, partly still growing: the levels are of the last "
                    f"{last_s:g} s, from t = {max(t1 - last_s, skipped):.3g} s")
        return f"limit cycle (onset t = {onset:.3g} s)"
    if kind == "growing":
        return f"still growing at t = {t1:.3g} s" + (f" ({growth:.3g} 1/s)" if growth is not None else "") + short
    if kind == "decaying":
        return f"decaying at t = {t1:.3g} s"
    if kind == "diverged":
        return f"diverged at t = {t1:.3g} s"
    return f"{kind}, not steady, at t = {t1:.3g} s{short}"


def run_time_domain(scenario, out_dir, *, duration: float | None = None, until: str | None = None,
                    max_duration: float | None = None, blocks: str | None = None, quiet: bool = False,
                    plots: bool = True, outputs: str = "full", write_sound: bool = True,
                    squeal_threshold_dba: float = DEFAULT_SQUEAL_THRESHOLD_DBA, build=build_system) -> dict:
    """A run (module docstring) into ``out_dir``: ``duration`` s, or ``until`` "limit_cycle" at most
    ``max_duration`` s (run_length); returns the summary, with its verdict (cosim/analyses/verdict.py, at
    ``squeal_threshold_dba``). ``build(scenario, blocks)`` gives the loop and its FMU files (default
    build_system; an SSP's: cosim/analyses/ssp.py)."""
    td = scenario.time_domain
    blocks = scenario.block_kinds(blocks)              # {role: "fmu" | "native"}
    for body in ("wheel", "rail"):
        if getattr(scenario, body).fmu is not None and blocks[body] == "native":
            raise InputError(f"the scenario's {body} is the FMU {body}.fmu: a native {body} block would integrate "
                             f"{body}.definition instead, another model (run it without --native, or set {body}.fmu: "
                             "null to run the definition)", field="blocks")
    label = describe_blocks(blocks)
    until, duration = run_length(scenario, duration, until, max_duration)
    check_run_size(scenario, duration)
    res = ResultsFolder(out_dir, outputs=outputs)      # nothing written before the loop is built (start-up)
    plots = plots and not res.compact
    summary = {"analysis": "run", "title": scenario.title, "blocks": label, "until": until,
               ("duration_s" if until == "duration" else "max_duration_s"): duration}
    if scenario.contact.second_patch is not None:
        summary["second_patch"] = ("simulated: both patches excite the wheel and the rail through their point and "
                                   "cross mobilities (contact blocks contact and contact_patch2)")
    w0 = time.perf_counter()
    signal_point("startup")
    try:
        system, fmu_files = build(scenario, blocks)
    except FmuError as exc:
        raise RunFailed(_failed_build(res, scenario, summary, exc), res.dir) from None
    except InputError as exc:
        _failed_build(res, scenario, summary, exc)
        raise
    res.write_text("scenario.yaml", scenario.text)
    reason = None
    try:
        res.write_text("connections.txt", system.connection_table() + "\n")
        system.resolve(td.disturbance.target, "input")
        lc = td.limit_cycle
        detectors = [LimitCycleDetector(f"wheel.{VEL[d]}", lc.window_s, lc.windows, lc.tolerance,
                                        min_rms=1e-7) for d in DIRS]
        rec = Recorder()
        observers = [rec, *detectors, Progress(enabled=not quiet)]
        stop = None
        if until == "limit_cycle":     # after the detectors: it reads the windows they have just closed
            stop = UntilLimitCycle(detectors, max(td.spectrum.last_s, lc.windows * lc.window_s), died_out=DIED_OUT,
                                   confirm=_level_steady(scenario, rec, 20 * np.log10(1 + lc.tolerance)),
                                   max_modulation=lc.max_modulation or None)
            observers.append(stop)
        if os.environ.get(TEST_SIGNAL_ENV, "").startswith("integration:"):
            observers.append(_SignalAtHalfTime())
        try:
            x0, pulses, summary["start"] = start_state(system, scenario, duration)
            _, stats = integrate(system, scenario, x0, duration - summary["start"].get("skipped_s", 0.0), observers,
                                 pulses)
            reason = stats.reason
            if stop is not None and reason == stop.stopped:     # saturated or died out: complete
                reason = None
        except FmuError as exc:
            stats, reason = None, f"FMU error: {exc}"
        calls = sum(getattr(b, "call_count", 0) for b in system.blocks.values())
    finally:
        system.terminate()
    t, y, _ = rec.result()
    names = system.signal_names()
    summary["simulated_s"] = float(t[-1]) if len(t) else 0.0
    if diverged(reason):       # a verdict even when too short to analyse: never "stable"
        summary.update({"stable": False, "response": "diverged", "growth_rate_per_s": None})

    def integration_record():
        wall = time.perf_counter() - w0
        return {"method": stats.method if stats else td.integrator, "time_step_s": td.time_step_s,
                "n_steps": stats.n_steps if stats else None, "n_rhs": stats.n_rhs if stats else None,
                "fmi_calls_per_rhs": (calls / stats.n_rhs if stats and stats.n_rhs and calls else None),
                "wall_s": wall, "realtime_factor": (float(t[-1]) / wall if len(t) else 0.0)}

    try:
        # after the integration a Ctrl-C (or SIGTERM) keeps the arrays and the summary computed so far
        res.write_npz("time_histories.npz", t=t, y=y, names=np.array(names))
        if len(t) > 8:
            s, spectra = analyse_run(scenario, names, t, y, detectors, reason,
                                     saturated=None if stop is None else stop.stopped == LIMIT_CYCLE_REACHED)
            summary.update(s)
            summary.update(still_linear(summary))
            if stop is not None:     # where the run until its limit cycle found it steady (None: it did not)
                summary["limit_cycle"].update({"saturated_from_s": stop.onset_s, "saturated_signal": stop.signal,
                                               "modulation": stop.modulation})
            summary["level_from"] = level_source(summary, detectors, stop, td.spectrum.last_s)
            summary["level_window_s"] = [max(float(t[-1]) - td.spectrum.last_s, float(t[0])), float(t[-1])]
        signal_point("postprocess")
        res.write_csv("time_histories.csv", ["t_s"] + names, np.column_stack([t, y]) if len(t) else
                      np.zeros((0, 1 + len(names))))
        res.write_mat("time_histories.mat", t=t, y=y, names=np.array(names, dtype=object))
        if len(t) > 8:
            fr = (spectra.get("wheel.velocity_lateral") or next(iter(spectra.values())))[0]
            res.write_csv("spectra.csv", ["frequency_hz"] + [k for k in spectra],
                          np.column_stack([fr] + [spectra[k][1] for k in spectra]))

            lateral, vertical = _signal(names, y, "wheel.velocity_lateral"), _signal(names, y, "wheel.velocity_normal")
            sound = wheel_sound(scenario, t, lateral, vertical)
            summary["spl_db"], summary["spl_dba"] = sound["spl_db"], sound["spl_dba"]
            summary["sound"] = sound
            summary["verdict"] = run_verdict(summary, squeal_threshold_dba)
            summary["loudest"] = loudest_stretch(scenario, t, lateral, vertical, td.spectrum.window_s, LOUDER_BEFORE_DB)
            if write_sound and reason is None:          # sound.wav (and sound_passby.wav), docs/sound.md
                summary["sound_wav"] = sound_files(scenario, t, lateral, vertical, res, scenario.acoustics.pass_by,
                                                   spectrogram=plots)
            if plots:
                _plots(res, scenario, names, t, y, spectra, summary)
                band_plot(res, scenario, sound)
        if plots and reason is None and td.initial_conditions:
            summary["phase_plane"] = _phase_plane(res, scenario, blocks, quiet, build)
        summary["integration"] = integration_record()
        res.write_summary(summary, complete=reason is None, reason=reason, fmu_files=fmu_files)
    except KeyboardInterrupt as exc:
        reason = (f"{reason}; then " if reason else "") + f"{interrupt_reason(exc)} after the integration, " \
            "while the results were written (the arrays and the summary computed so far are kept)"
        summary["integration"] = integration_record()
        res.write_summary(summary, complete=False, reason=reason, fmu_files=fmu_files)
    if reason is not None:
        raise RunFailed(reason, res.dir)
    return summary


def summary_text(summary: dict, out) -> str:
    """What `cosim run` prints for a summary of run_time_domain written to the folder ``out``."""
    s = summary
    lines = [s["title"]]
    if s.get("dominant_frequency_hz") is not None:
        lines.append(f"  dominant {s['dominant_frequency_hz']:.1f} Hz, mode {s['dominant_mode']}, "
                     f"{s['dominant_direction']}; limit cycle: {s['limit_cycle']['reached']}; stable: {s['stable']}")
    if s.get("level_from") is not None:
        spl = f"SPL {s['spl_dba']:.1f} dB(A), " if s.get("spl_dba") is not None else ""
        lines.append(f"  {spl}levels of the last {s['level_window_s'][1] - s['level_window_s'][0]:.3g} s: "
                     f"{s['level_from']}")
    loud = s.get("loudest")
    if loud and s.get("spl_dba") is not None and loud["spl_dba"] > s["spl_dba"] + LOUDER_BEFORE_DB:
        lines.append(f"  louder before: {loud['spl_dba']:.1f} dB(A) from t = {loud['from_s']:.3g} to "
                     f"{loud['to_s']:.3g} s")
    lines.append(f"  {s['simulated_s']:.3f} s simulated with {s['blocks']} blocks in "
                 f"{s['integration']['wall_s']:.1f} s")
    lines.append(f"  results: {out}")
    if s.get("verdict"):
        lines.append(s["verdict"]["text"])
    return "\n".join(lines)


#: the one switch of the studies' runs (issue 26): True, the case runs of the validation report and of the bogie squeal
#: study go on until their limit cycle (``time_domain.until: limit_cycle``, at most the scenario's max_duration_s), so
#: that their levels are those of the saturated vibration; False, they last their scenario's duration_s (1 s)
STUDIES_RUN_UNTIL_LIMIT_CYCLE = True


def study_run_settings(overrides: dict | None = None) -> dict:
    """A study case's time-domain overrides: ``overrides`` with ``time_domain.until: limit_cycle`` when the switch
    above is on, unless they set the run's length themselves (a ``time_domain.duration_s`` or ``until``: a run of a
    given duration stays one). Part of each case's key, so that flipping the switch runs the cases again."""
    overrides = dict(overrides or {})
    if STUDIES_RUN_UNTIL_LIMIT_CYCLE and not {"time_domain.duration_s", "time_domain.until"} & set(overrides):
        return {"time_domain.until": "limit_cycle", **overrides}
    return overrides


def study_run_text(overrides: dict | None = None) -> str:
    """What a study case's run lasts, in words, for ``overrides`` (its ``set``): "the time domain until its limit
    cycle (at most 10 s)" or "1 s of time domain"."""
    from cosim.input.scenario import CONTACT_SCHEMA

    s = study_run_settings(overrides)
    td = CONTACT_SCHEMA.fields["time_domain"].fields
    if s.get("time_domain.until", td["until"].default) == "limit_cycle":
        return f"the time domain until its limit cycle (at most " \
               f"{s.get('time_domain.max_duration_s', td['max_duration_s'].default):g} s)"
    return f"{s.get('time_domain.duration_s', td['duration_s'].default):g} s of time domain"


def run_case(scenario, out_dir, outputs: str, options: dict) -> dict:
    """The run of a study case (cosim/studies/executor.py), quiet; ``options``: ``sounds`` (write sound.wav),
    ``squeal_threshold_dBA`` (the study's, for the run's verdict)."""
    return run_time_domain(scenario, out_dir, quiet=True, outputs=outputs, write_sound=bool(options.get("sounds")),
                           squeal_threshold_dba=options.get("squeal_threshold_dBA", DEFAULT_SQUEAL_THRESHOLD_DBA))


def skip_reason(row: dict, options: dict) -> str | None:
    """Why a study case leaves its run out (cosim/studies/executor.py, CaseAnalysis.skip), or None: with the
    study's ``skip_when_stable`` (squeal.skip_stable_time_domain) where its stability, run before, finds no
    unstable closed-loop pole."""
    if options.get("skip_when_stable") and row.get("stability.nyquist_unstable_count") == 0:
        return "the frequency domain finds no unstable mode (stability.nyquist_unstable_count 0)"
    return None


def summary_row(summary: dict) -> dict:
    """A run's columns in a study table (the executor names them ``run.<column>``)."""
    return {"dominant_frequency_hz": summary.get("dominant_frequency_hz"),
            "dominant_mode": summary.get("dominant_mode"), "stable": summary.get("stable"),
            "dominant_direction": summary.get("dominant_direction"), "response": summary.get("response"),
            "limit_cycle": summary.get("limit_cycle", {}).get("reached"),
            "spl_dba": summary.get("spl_dba"), "undecided": (summary.get("verdict") or {}).get("undecided", False)}


__all__ = ["DIRS", "VEL", "MAX_SAMPLES", "MAX_STEPS", "RunFailed", "build_system", "scenario_fmu_paths",
           "check_run_size", "diverged",
           "initial_states_for", "integrate", "analyse_run", "level_source", "run_length", "run_time_domain",
           "STUDIES_RUN_UNTIL_LIMIT_CYCLE", "study_run_settings", "study_run_text", "run_case", "skip_reason",
           "summary_row",
           "summary_text"]
