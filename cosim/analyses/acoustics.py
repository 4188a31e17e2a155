"""Wheel sound from the time-domain contact velocities (thesis Appendix G, Sections 5.7.2.3, 6.4.3).

The lateral and vertical wheel velocities at the contact (turned back from the contact frame to the
wheelset frame by the contact angle: axial = lateral, radial = vertical) are analysed over the
last part of the run in one-third-octave bands (Eqs G.10-G.14); each band's mean-square velocity
is given to the wheel mode of the right kind in or nearest to the band (axial modes for the axial
velocity, radial for the radial), whose radiation ratio and directivity give the band's sound power
and pressure (components/acoustics/radiation.py).
"""

from __future__ import annotations

import math

import numpy as np

from components.acoustics.radiation import (
    RADIATION_RATIOS,
    ModeType,
    WheelRadiator,
    a_weighting_db,
    band_edges,
    band_indices,
    directivity_index_db,
    mode_type,
    nominal_band_centre,
    power_level_db,
    pressure_level_db,
    sound_power,
    total_level_db,
)
from components.acoustics.sound import P_REF, a_weighted, leq_db, pass_by, resample, wav_bytes


def band_mean_squares(t, v, last_s: float, x_bands, taper: bool = False) -> np.ndarray:
    """Mean-square velocity of ``v`` in each band over the last ``last_s`` seconds (Parseval); ``taper``: through
    a Hann window scaled to keep the mean square (little leakage from the ends of the stretch into other bands)."""
    t = np.asarray(t)
    dt = float(np.median(np.diff(t)))
    seg = np.asarray(v, dtype=float)[t >= t[-1] - last_s + 0.5 * dt]
    seg = seg - seg.mean()
    if taper:
        w = np.hanning(len(seg))
        seg = seg * w / np.sqrt(np.mean(w * w))
    n = len(seg)
    spec = np.fft.rfft(seg) / n
    p = 2 * np.abs(spec) ** 2
    p[0] /= 2
    if n % 2 == 0:
        p[-1] /= 2
    f = np.fft.rfftfreq(n, dt)
    lo, hi = band_edges(x_bands)
    return np.array([p[(f >= a) & (f < b)].sum() for a, b in zip(lo, hi, strict=True)])


def _band_mode(wheel, kind: str, f_lo: float, f_hi: float, fm: float) -> ModeType:
    types = [mode_type(lb) for lb in wheel.labels]
    cand = [i for i, ty in enumerate(types) if ty.kind == kind]
    if not cand:
        return ModeType(kind, 0)
    inside = [i for i in cand if f_lo <= wheel.frequency_hz[i] < f_hi]
    pool = inside or cand
    i = min(pool, key=lambda k: abs(math.log(wheel.frequency_hz[k] / fm)))
    return types[i]


def _axial_radial(scenario, wheel_lateral, wheel_vertical):
    th = math.radians(scenario.contact.contact_angle_deg)
    axial = math.cos(th) * np.asarray(wheel_lateral) - math.sin(th) * np.asarray(wheel_vertical)
    radial = math.sin(th) * np.asarray(wheel_lateral) + math.cos(th) * np.asarray(wheel_vertical)
    return axial, radial


def _bands(dt: float):
    x = band_indices(20.0, min(20000.0, 0.5 / dt / 10 ** 0.05))
    lo, hi = band_edges(x)
    return x, 1000.0 * 10 ** (x / 10), lo, hi


def band_pressure_gains(scenario, dt: float) -> dict:
    """Per band and kind the mean-square pressure at the receiver per unit mean-square contact velocity
    [Pa^2 s^2/m^2] (``axial``, ``radial``) and the sound power per unit mean-square contact velocity
    [W s^2/m^2] (``axial_power``, ``radial_power``): the band's mode (axial or radial), its radiation
    ratio, area, mean-square ratio, directivity and distance (Appendix G). wheel_sound and the sound
    signals use these same numbers."""
    from cosim.analyses.stability import radiating_wheel

    ac = scenario.acoustics
    wheel = radiating_wheel(scenario)          # a third-party wheel FMU's own modes
    rad = WheelRadiator(ac.wheel_radius_m, ac.hub_radius_m, ac.tyre_width_m,
                        ac.axial_mean_square_ratio, ac.radial_mean_square_ratio)
    x, fm, lo, hi = _bands(dt)
    out = {"centre_hz": fm, "low_hz": lo, "high_hz": hi}
    for kind in ("axial", "radial"):
        g, power = np.empty(len(x)), np.empty(len(x))
        di = directivity_index_db(kind, ac.angle_deg, ac.directivity)
        for k in range(len(x)):
            mt = _band_mode(wheel, kind, lo[k], hi[k], fm[k])
            power[k] = float(sound_power(1.0, fm[k], rad, mt, RADIATION_RATIOS[ac.radiation_ratio]))
            g[k] = P_REF ** 2 * 10 ** (float(pressure_level_db(float(power_level_db(power[k])), ac.distance_m, di))
                                       / 10)
        out[kind], out[f"{kind}_power"] = g, power
    return out


def _band_levels(scenario, t, wheel_lateral, wheel_vertical, last_s: float, taper: bool = False):
    """(band centres, axial and radial band mean squares, band gains, band SPL [dB]) of the last ``last_s``."""
    axial, radial = _axial_radial(scenario, wheel_lateral, wheel_vertical)
    dt = float(np.median(np.diff(t)))
    x, fm, _, _ = _bands(dt)
    gains = band_pressure_gains(scenario, dt)
    ms_a = band_mean_squares(t, axial, last_s, x, taper)
    ms_r = band_mean_squares(t, radial, last_s, x, taper)
    p2 = gains["axial"] * ms_a + gains["radial"] * ms_r
    return fm, ms_a, ms_r, gains, 10 * np.log10(np.maximum(p2, 1e-300) / P_REF ** 2)


def stretch_level_dba(scenario, t, wheel_lateral, wheel_vertical) -> float:
    """The A-weighted level [dB(A)] of wheel_sound over the whole of a stretch of a run, tapered (Hann): for
    comparing stretches of one run, whose ends then matter little (cosim/analyses/time_domain.py)."""
    fm, *_, lp = _band_levels(scenario, t, wheel_lateral, wheel_vertical, float(t[-1] - t[0]) * 2, taper=True)
    return float(total_level_db(lp + a_weighting_db(fm)))


def loudest_stretch(scenario, t, wheel_lateral, wheel_vertical, stretch_s: float, rise_db: float) -> dict | None:
    """The loudest of the consecutive stretches of ``stretch_s`` of a run from its start (stretch_level_dba) that
    the vibration grew to: ``rise_db`` louder than a stretch before it, so not the ring-down of the starting
    pulse. {"spl_dba", "from_s", "to_s"}, or None. A vibration that grew and then saturated lower (a mode
    quenched by another's limit cycle) was louder before its limit cycle."""
    t = np.asarray(t)
    n = int((t[-1] - t[0]) / stretch_s + 1e-9) if len(t) > 1 else 0
    best, quietest = None, math.inf
    for k in range(n):
        a, b = np.searchsorted(t, [t[0] + k * stretch_s, t[0] + (k + 1) * stretch_s])
        if b - a < 8:
            continue
        level = stretch_level_dba(scenario, t[a:b], wheel_lateral[a:b], wheel_vertical[a:b])
        if level > quietest + rise_db and (best is None or level > best["spl_dba"]):
            best = {"spl_dba": level, "from_s": float(t[a]), "to_s": float(t[b - 1])}
        quietest = min(quietest, level)
    return best


def wheel_sound(scenario, t, wheel_lateral, wheel_vertical) -> dict:
    ac = scenario.acoustics
    fm, ms_a, ms_r, gains, lp = _band_levels(scenario, t, wheel_lateral, wheel_vertical,
                                             scenario.time_domain.spectrum.last_s)
    power = float(np.sum(gains["axial_power"] * ms_a + gains["radial_power"] * ms_r))     # W
    lpa = lp + a_weighting_db(fm)
    return {"distance_m": ac.distance_m, "angle_deg": ac.angle_deg, "directivity": ac.directivity,
            "radiation_ratio": ac.radiation_ratio, "axial_mean_square_ratio": ac.axial_mean_square_ratio,
            "spl_db": total_level_db(lp), "spl_dba": total_level_db(lpa),
            "sound_power_level_db": float(power_level_db(power)),
            "bands": {"centre_hz": fm.tolist(), "spl_db": lp.tolist(), "spl_dba": lpa.tolist(),
                      "axial_mean_square_m2_s2": ms_a.tolist(), "radial_mean_square_m2_s2": ms_r.tolist()},
            "method": f"Appendix G, radiation ratios {ac.radiation_ratio} (components/acoustics/radiation.py), "
                      + (f"dipole directivity of axial modes at {ac.angle_deg:g} deg from the axle"
                         if ac.directivity else "point source without directivity")}


def band_plot(res, scenario, sound):
    from cosim.output.plotting import figure

    fm = np.array(sound["bands"]["centre_hz"])
    lp = np.array(sound["bands"]["spl_db"])
    lpa = np.array(sound["bands"]["spl_dba"])
    fig, ax = figure(figsize=(9, 4.5))
    pos = np.arange(len(fm))
    floor = np.nanmax(lpa[np.isfinite(lpa)]) - 80 if np.isfinite(lpa).any() else 0
    ax.bar(pos - 0.2, np.maximum(lp, floor) - floor, 0.4, bottom=floor, label="SPL [dB]")
    ax.bar(pos + 0.2, np.maximum(lpa, floor) - floor, 0.4, bottom=floor, label="A-weighted [dB(A)]")
    ax.set_xticks(pos)
    nominal = [nominal_band_centre(f) for f in fm]
    ax.set_xticklabels([f"{f:g}" if f < 1000 else f"{f / 1000:g}k" for f in nominal], rotation=90, fontsize=7)
    ax.set_xlabel("one-third-octave band centre frequency [Hz]")
    ax.set_ylabel(f"sound pressure level at {sound['distance_m']:g} m")
    ax.set_title(f"{scenario.title}\nwheel radiation: {sound['spl_db']:.1f} dB, {sound['spl_dba']:.1f} dB(A)")
    ax.legend(loc="best")
    res.save_figure("sound_bands.png", fig)


def pressure_signal(scenario, t, wheel_lateral, wheel_vertical) -> tuple[float, np.ndarray]:
    """(sample rate, sound pressure at the receiver [Pa]) over the whole run, the same model as wheel_sound:
    each band of the axial and the radial contact velocity (the bands of wheel_sound, cut sharply in the
    frequency domain) times its band's pressure gain (band_pressure_gains), the two parts combined by power
    at every frequency line, as the band SPL combines them (combine_by_power). Over the analysis window its
    mean square in each band is that of wheel_sound (Parseval), so the levels agree."""
    axial, radial = _axial_radial(scenario, wheel_lateral, wheel_vertical)
    t = np.asarray(t, dtype=float)
    dt = float(np.median(np.diff(t)))
    gains = band_pressure_gains(scenario, dt)
    n = len(t)
    f = np.fft.rfftfreq(n, dt)
    band = np.searchsorted(gains["high_hz"], f, side="right")          # the band of each frequency line
    inside = (band < len(gains["centre_hz"])) & (f >= gains["low_hz"][0])
    band = np.where(inside, band, 0)
    parts = [np.where(inside, np.sqrt(gains[kind][band]), 0.0) * np.fft.rfft(np.asarray(v, dtype=float) - np.mean(v))
             for kind, v in (("axial", axial), ("radial", radial))]
    return 1.0 / dt, np.fft.irfft(combine_by_power(*parts), n)


def combine_by_power(axial_spectrum: np.ndarray, radial_spectrum: np.ndarray) -> np.ndarray:
    """The pressure spectrum at the receiver from its axial and radial parts, line by line: the magnitude
    sqrt(|P_axial|^2 + |P_radial|^2), the phase of their coherent sum (of the larger part where that sum
    vanishes).

    Why by power: the axial part is radiated by the web's bending (a dipole along the axle, antisymmetric
    about the wheel plane), the radial part by the tyre's radial motion (symmetric about it). Their
    directivity patterns are orthogonal, so over the directions around the wheel their cross term
    integrates to zero and the sound powers add (Appendix G, Eq G.10-G.14: the band SPL is a power sum).
    The model gives each part's level at the receiver from its sound power and a directivity index, not
    its phase there, so the coherent sum of the two velocities has no physical meaning at 7.5 m; it can
    read up to 3 dB above the power sum or cancel far below it (docs/sound.md). The phase of the sum is kept
    only so that the signal's waveform follows the vibration's."""
    a = np.asarray(axial_spectrum, dtype=complex)
    r = np.asarray(radial_spectrum, dtype=complex)
    magnitude = np.sqrt(np.abs(a) ** 2 + np.abs(r) ** 2)
    coherent = a + r
    larger = np.where(np.abs(a) >= np.abs(r), a, r)
    phase_of = np.where(np.abs(coherent) > 1e-6 * magnitude, coherent, larger)
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = np.where(np.abs(phase_of) > 0, phase_of / np.abs(phase_of), 0.0)
    return magnitude * unit


def _loop(x: np.ndarray, fs: float, fade_s: float = 0.01) -> np.ndarray:
    """A stationary segment made seamless for repetition (its end faded into its start)."""
    m = min(int(fade_s * fs), len(x) // 4)
    if m < 2:
        return x
    w = np.linspace(0.0, 1.0, m)
    y = x[:-m].copy()
    y[:m] = x[:m] * w + x[-m:] * (1 - w)
    return y


def _file_signal(scenario, t, wheel_lateral, wheel_vertical) -> np.ndarray:
    """The pressure signal of sound.wav at 44.1 kHz [Pa] (pressure_signal, resampled)."""
    fs, p = pressure_signal(scenario, t, wheel_lateral, wheel_vertical)
    return resample(p, fs)


def file_level_dba(scenario, t, wheel_lateral, wheel_vertical) -> float:
    """The A-weighted Leq [dB(A)] that sound.wav has over the last time_domain.spectrum.last_s (IEC A-filter on
    the 44.1 kHz signal): what a sound level meter would read from the file, beside wheel_sound's spl_dba."""
    return _window_laeq(_file_signal(scenario, t, wheel_lateral, wheel_vertical), scenario.time_domain.spectrum.last_s)


def _window_laeq(p44: np.ndarray, last_s: float) -> float | None:
    """The A-weighted Leq [dB(A)] of the last ``last_s`` of a 44.1 kHz pressure signal (IEC A-filter over the
    whole signal, so the window starts with the filter settled); None for an empty window."""
    n = min(int(last_s * 44100), len(p44))
    return leq_db(a_weighted(p44, 44100)[-n:]) if n else None


def sound_files(scenario, t, wheel_lateral, wheel_vertical, res, pass_by_settings=None,
                spectrogram: bool = True) -> dict:
    """Write sound.wav (the pressure at the receiver over the run, 16-bit PCM at 44.1 kHz) and, when asked,
    sound_passby.wav (the limit cycle passing the receiver at the rolling speed); returns what the summary
    needs to play them at their true level and the A-weighted levels measured back from the signals.
    ``spectrogram``: also draw sound_spectrogram.png (not with --no-plots)."""
    p44 = _file_signal(scenario, t, wheel_lateral, wheel_vertical)
    data, full_scale = wav_bytes(p44)
    res.write_bytes("sound.wav", data)
    seg = p44[-int(scenario.time_domain.spectrum.last_s * 44100):]
    peak = float(np.max(np.abs(p44))) if p44.size else 0.0
    out = {"file": "sound.wav", "sample_rate_hz": 44100, "bits": 16, "duration_s": len(p44) / 44100,
           "full_scale_pa": full_scale,
           "scale": "a sample s is s / 32767 x full_scale_pa pascal at the receiver",
           "peak_pa": peak, "peak_level_db": 20 * math.log10(max(peak, 1e-12) / P_REF),
           "leq_dba_last_s": _window_laeq(p44, scenario.time_domain.spectrum.last_s),
           "leq_db_last_s": leq_db(seg) if len(seg) else None, "receiver_distance_m": scenario.acoustics.distance_m}
    if spectrogram:
        _spectrogram(res, scenario, p44)
    if pass_by_settings is not None and pass_by_settings.enabled and len(seg) > 100:
        v = scenario.contact.rolling_speed_m_s
        d = scenario.acoustics.distance_m
        tt, pp = pass_by(_loop(seg, 44100), 44100, v, d, d, pass_by_settings.duration_s)
        data, fsc = wav_bytes(pp)
        res.write_bytes("sound_passby.wav", data)
        pa = a_weighted(pp, 44100)
        from components.acoustics.sound import fast_level_db

        out["pass_by"] = {"file": "sound_passby.wav", "speed_m_s": v, "closest_distance_m": d,
                          "duration_s": pass_by_settings.duration_s, "full_scale_pa": fsc,
                          "laeq_db": leq_db(pa), "lafmax_db": float(np.max(fast_level_db(pa, 44100))),
                          "doppler_ratio": (343.0 + v) / (343.0 - v)}
    return out


def _spectrogram(res, scenario, p44) -> None:
    if res.compact or len(p44) < 2048:
        return
    from cosim.output.plotting import figure

    fig, ax = figure(figsize=(8, 3.6))
    pxx, _, _, im = ax.specgram(p44, NFFT=2048, Fs=44100, noverlap=1536, cmap="magma", scale="dB")
    top = 10 * math.log10(max(float(np.max(pxx)), 1e-30))
    im.set_clim(top - 80.0, top)                 # 80 dB below the loudest line (a decaying run is quiet)
    fig.colorbar(im, ax=ax, label="dB re 1 Pa^2/Hz")
    ax.set_ylim(0, 8000)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(f"{scenario.title}\nsound.wav: pressure at {scenario.acoustics.distance_m:g} m", fontsize=9)
    res.save_figure("sound_spectrogram.png", fig)


__all__ = ["band_mean_squares", "band_pressure_gains", "stretch_level_dba", "loudest_stretch", "wheel_sound",
           "band_plot", "pressure_signal", "combine_by_power", "file_level_dba", "sound_files"]
