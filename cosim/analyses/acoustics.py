"""Wheel sound from the time-domain contact velocities (thesis Appendix G, Sections 5.7.2.3, 6.4.3).

The lateral and vertical wheel velocities at the contact (turned back from the contact frame to the
wheelset frame by the contact angle: axial = lateral, radial = vertical) are analysed over the
last part of the run in one-third-octave bands (Eqs G.10-G.14); each band's mean-square velocity
is given to the wheel mode of the right kind in or nearest to the band (axial modes for the axial
velocity, radial for the radial), whose radiation ratio and directivity give the band's sound power
and pressure (components/radiation.py).
"""

from __future__ import annotations

import math

import numpy as np

from components.radiation import (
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


def band_mean_squares(t, v, last_s: float, x_bands) -> np.ndarray:
    """Mean-square velocity of ``v`` in each band over the last ``last_s`` seconds (Parseval)."""
    t = np.asarray(t)
    dt = float(np.median(np.diff(t)))
    seg = np.asarray(v, dtype=float)[t >= t[-1] - last_s + 0.5 * dt]
    seg = seg - seg.mean()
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


def wheel_sound(scenario, t, wheel_lateral, wheel_vertical) -> dict:
    ac = scenario.acoustics
    wheel = scenario.wheel_structure()
    th = math.radians(scenario.contact.contact_angle_deg)
    axial = math.cos(th) * np.asarray(wheel_lateral) - math.sin(th) * np.asarray(wheel_vertical)
    radial = math.sin(th) * np.asarray(wheel_lateral) + math.cos(th) * np.asarray(wheel_vertical)
    rad = WheelRadiator(ac.wheel_radius_m, ac.hub_radius_m, ac.tyre_width_m,
                        ac.axial_mean_square_ratio, ac.radial_mean_square_ratio)
    dt = float(np.median(np.diff(t)))
    x = band_indices(20.0, min(20000.0, 0.5 / dt / 10 ** 0.05))
    fm = 1000.0 * 10 ** (x / 10)
    lo, hi = band_edges(x)
    last = scenario.time_domain.spectrum.last_s
    ms_a = band_mean_squares(t, axial, last, x)
    ms_r = band_mean_squares(t, radial, last, x)
    lp = np.empty(len(x))
    lw_total = []
    for k in range(len(x)):
        levels = []
        for ms, kind in ((ms_a[k], "axial"), (ms_r[k], "radial")):
            mt = _band_mode(wheel, kind, lo[k], hi[k], fm[k])
            w = float(sound_power(ms, fm[k], rad, mt, RADIATION_RATIOS[ac.radiation_ratio]))
            lw = float(power_level_db(w))
            lw_total.append(w)
            di = directivity_index_db(kind, ac.angle_deg, ac.directivity)
            levels.append(float(pressure_level_db(lw, ac.distance_m, di)))
        lp[k] = total_level_db(levels)
    lpa = lp + a_weighting_db(fm)
    return {"distance_m": ac.distance_m, "angle_deg": ac.angle_deg, "directivity": ac.directivity,
            "radiation_ratio": ac.radiation_ratio, "axial_mean_square_ratio": ac.axial_mean_square_ratio,
            "spl_db": total_level_db(lp), "spl_dba": total_level_db(lpa),
            "sound_power_level_db": float(power_level_db(sum(lw_total))),
            "bands": {"centre_hz": fm.tolist(), "spl_db": lp.tolist(), "spl_dba": lpa.tolist(),
                      "axial_mean_square_m2_s2": ms_a.tolist(), "radial_mean_square_m2_s2": ms_r.tolist()},
            "method": f"Appendix G, radiation ratios {ac.radiation_ratio} (components/radiation.py), "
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


__all__ = ["band_mean_squares", "wheel_sound", "band_plot"]
