"""Frequency grids that resolve lightly damped resonances.

The wheel's flexible modes have damping ratios down to 1e-4: a half-power bandwidth of
2 zeta f = 0.08 Hz at 400 Hz, so a uniform 1 Hz grid misses their peaks. The grid is the union of
a uniform base grid and, around every resonance f_r with bandwidth B_r, points f_r + u B_r/2 with
u = sinh-spaced in [-200, 200] (0.075 half-bandwidths apart at the peak). ``refine_where`` then
bisects every interval in which a quantity (the characteristic function, the eigenloci) turns by
more than a set angle, so that phases unwrap and crossings are found.
"""

from __future__ import annotations

import numpy as np


def resonance_grid(f_min: float, f_max: float, resonances_hz, bandwidths_hz, base_step_hz: float = 1.0,
                   points_per_resonance: int = 161, span_half_bandwidths: float = 200.0,
                   density: float = 1.0) -> np.ndarray:
    """Base grid plus clusters around each resonance; ``density`` multiplies every point count."""
    n_base = max(int(np.ceil((f_max - f_min) / base_step_hz * density)) + 1, 2)
    parts = [np.linspace(f_min, f_max, n_base)]
    n = max(int(points_per_resonance * density) | 1, 3)
    u = np.sinh(np.linspace(-np.arcsinh(span_half_bandwidths), np.arcsinh(span_half_bandwidths), n))
    for fr, bw in zip(np.atleast_1d(resonances_hz), np.atleast_1d(bandwidths_hz), strict=True):
        if not (np.isfinite(fr) and fr > 0):
            continue
        half = max(0.5 * bw, 1e-6 * fr)
        parts.append(fr + u * half)
    f = np.concatenate(parts)
    f = f[(f >= f_min) & (f <= f_max)]
    return np.unique(f)


def refine_where(f: np.ndarray, values_fn, angle_tol: float = np.pi / 8, max_rounds: int = 12,
                 max_points: int = 200000, floor_fraction: float = 1e-6):
    """Bisect intervals where ``values_fn(f)`` (complex, shape (len(f), k)) turns too fast.

    An interval is split when any column changes its argument by more than ``angle_tol`` or its
    value by more than half its modulus, ignoring values below ``floor_fraction`` of the column's
    largest modulus (their phase is noise). Returns (f, values).
    """
    f = np.asarray(f, dtype=float)
    v = values_fn(f)
    floor = floor_fraction * np.abs(v.reshape(len(f), -1)).max(axis=0)
    for _ in range(max_rounds):
        v2 = v.reshape(len(f), -1)
        a, b = v2[:-1], v2[1:]
        big = np.maximum(np.abs(a), np.abs(b)) > floor[None, :]
        dang = np.abs(np.angle(b / np.where(a == 0, 1e-300, a)))
        drel = np.abs(b - a) / np.maximum(np.maximum(np.abs(a), np.abs(b)), 1e-300)
        bad = np.any(big & ((dang > angle_tol) | (drel > 0.5)), axis=1)
        if not bad.any() or len(f) + bad.sum() > max_points:
            break
        mid = 0.5 * (f[:-1][bad] + f[1:][bad])
        vm = values_fn(mid)
        f_new = np.concatenate([f, mid])
        order = np.argsort(f_new, kind="stable")
        f = f_new[order]
        v = np.concatenate([v, vm])[order]
    return f, v


__all__ = ["resonance_grid", "refine_where"]
