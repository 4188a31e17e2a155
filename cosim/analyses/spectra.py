"""Spectra of time histories (Section 5.7.2.1: the last 0.5 s, rectangular windows of 0.25 s)."""

from __future__ import annotations

import numpy as np

#: the lowest frequency of a squeal line: below lie the rigid-body (suspension) modes, a drift of the wheelset
#: and the slow wander of an intermittent response, not squeal
SQUEAL_FROM_HZ = 20.0


def amplitude_spectrum(t: np.ndarray, v: np.ndarray, last_s: float = 0.5, window_s: float = 0.25):
    """Amplitude spectrum (peak amplitude per line) of the last ``last_s`` seconds of ``v``.

    The segment is cut into consecutive rectangular windows of ``window_s`` (resolution 1/window_s)
    whose power spectra are averaged; a pure tone of amplitude A on a line gives A. Returns (f, A).
    """
    t = np.asarray(t)
    v = np.asarray(v, dtype=float)
    if len(t) < 4:
        return np.zeros(1), np.zeros(1)
    dt = float(np.median(np.diff(t)))
    seg = v[t >= t[-1] - last_s + 0.5 * dt]
    n = max(int(round(window_s / dt)), 2)
    n_win = max(len(seg) // n, 1)
    n = min(n, len(seg))
    power = np.zeros(n // 2 + 1)
    for k in range(n_win):
        x = seg[k * n:(k + 1) * n]
        x = x - x.mean()
        spec = np.fft.rfft(x) / n
        power += np.abs(spec) ** 2
    amp = 2.0 * np.sqrt(power / n_win)
    amp[0] /= 2.0
    return np.fft.rfftfreq(n, dt), amp


__all__ = ["amplitude_spectrum"]
