"""Observers of a run (after libcosim): recorder, progress, limit-cycle detector, divergence guard, and the
stop of a run that goes on until its limit cycle.

Each observer sees every output sample ``(t, x, y)``; returning a text from ``on_sample`` stops the
run with that reason, keeping what was computed.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

#: why a run was stopped by UntilLimitCycle (neither is a failure) or by a detector with ``stop``
LIMIT_CYCLE_REACHED = "limit cycle reached"
VIBRATION_DIED_OUT = "the vibration died out"


class Observer:
    def on_start(self, system, t0: float, t_end: float, n_samples: int | None = None) -> None:
        """The run starts; ``n_samples``: how many samples to expect (None: unknown)."""

    def on_sample(self, t: float, x: np.ndarray, y: np.ndarray) -> str | None:
        return None

    def stop_points(self, t: np.ndarray) -> np.ndarray | None:
        """The indices of the samples at times ``t`` (the next ones) at which this observer may stop the run, for
        a run fed in blocks (_Sink.samples); None: at any sample, so it takes the samples one by one."""
        return None

    def on_block(self, t: np.ndarray, y: np.ndarray) -> str | None:
        """Samples t[i], y[i] in order, as on_sample one by one would take them (no states); the block ends at
        the latest at this observer's next stop point, so it can only stop the run at the block's last sample."""
        for ti, yi in zip(t, y, strict=True):
            r = self.on_sample(ti, None, yi)
            if r is not None:
                return r
        return None

    def on_end(self) -> None:
        pass


class Recorder(Observer):
    """Keeps every output sample of all signals (and optionally the states) in preallocated arrays."""

    def __init__(self, record_states: bool = False):
        self.record_states = record_states
        self.n = 0

    def on_start(self, system, t0, t_end, n_samples=None):
        self.names = system.signal_names()
        self.si_gain, self.si_offset = system.si_transforms()   # record in SI units
        self._convert = bool(np.any(self.si_gain != 1.0) or np.any(self.si_offset != 0.0))
        cap = n_samples or 1024
        self.t = np.empty(cap)
        self.y = np.empty((cap, system.n_signals))
        self.x = np.empty((cap, system.n_states)) if self.record_states else None
        self.n = 0

    def _grow(self):
        cap = 2 * len(self.t)
        self.t = np.resize(self.t, cap)
        self.y = np.resize(self.y, (cap, self.y.shape[1]))
        if self.x is not None:
            self.x = np.resize(self.x, (cap, self.x.shape[1]))

    def on_sample(self, t, x, y):
        if self.n >= len(self.t):
            self._grow()
        self.t[self.n] = t
        self.y[self.n] = y * self.si_gain + self.si_offset if self._convert else y
        if self.x is not None and x is not None:
            self.x[self.n] = x
        self.n += 1
        return None

    def stop_points(self, t):
        return np.zeros(0, dtype=int)

    def on_block(self, t, y):
        while self.n + len(t) > len(self.t):
            self._grow()
        self.t[self.n:self.n + len(t)] = t
        self.y[self.n:self.n + len(t)] = y * self.si_gain + self.si_offset if self._convert else y
        self.n += len(t)
        return None

    def result(self):
        return self.t[:self.n], self.y[:self.n], (self.x[:self.n] if self.x is not None else None)


class Progress(Observer):
    """Prints simulated time, elapsed and remaining wall time to stderr every few seconds."""

    def __init__(self, every_s: float = 2.0, stream=None, enabled: bool = True):
        self.every = every_s
        self.stream = stream or sys.stderr
        self.enabled = enabled

    def on_start(self, system, t0, t_end, n_samples=None):
        self.t0, self.t_end = t0, t_end
        self.w0 = self.last = time.perf_counter()
        self.printed = False

    def on_sample(self, t, x, y):
        if not self.enabled:
            return None
        now = time.perf_counter()
        if now - self.last >= self.every:
            self.last = now
            frac = (t - self.t0) / max(self.t_end - self.t0, 1e-300)
            el = now - self.w0
            # no estimate before 1 % is simulated: the start (compilation, FMU loading) would dominate it
            rem = f"{el * (1 - frac) / frac:6.1f} s remaining" if frac >= 0.01 else "estimating time left"
            self.stream.write(f"\r  simulated {t:.4f} s of {self.t_end:.4f} s ({100 * frac:4.1f} %), "
                              f"{el:6.1f} s elapsed, {rem} ")
            self.stream.flush()
            self.printed = True
        return None

    def stop_points(self, t):
        return np.zeros(0, dtype=int)

    def on_block(self, t, y):
        return self.on_sample(t[-1], None, y[-1]) if len(t) else None

    def on_end(self):
        if self.enabled and self.printed:
            self.stream.write("\n")


class DivergenceGuard(Observer):
    """Stops the run on NaN/inf, or when a signal exceeds its physical bound."""

    def __init__(self, bounds: dict | None = None):
        self.bounds = bounds or {}

    def on_start(self, system, t0, t_end, n_samples=None):
        self.idx = [(system.signal_index(k), v, k) for k, v in self.bounds.items()]
        self.si_gain, self.si_offset = system.si_transforms()        # bounds are in SI

    def on_sample(self, t, x, y):
        if not ((x is None or np.all(np.isfinite(x))) and np.all(np.isfinite(y))):
            return f"divergence: a state or output is not finite at t = {t:.6g} s"
        for i, bound, name in self.idx:
            if abs(y[i] * self.si_gain[i] + self.si_offset[i]) > bound:
                return f"divergence: |{name}| = {abs(y[i]):.3g} exceeds {bound:.3g} at t = {t:.6g} s"
        return None


class LimitCycleDetector(Observer):
    """Steady amplitude of a signal: the amplitude (half the peak-to-peak value) of consecutive
    windows changes by less than ``tolerance`` (unlike RMS values it does not depend on how many
    periods a window holds, as long as it holds one).

    ``onset_s`` is the start of the first of ``windows`` steady windows; ``amplitude`` the peak
    amplitude in the last window. RMS values below ``min_rms`` do not count (a decaying or not yet
    grown response).
    """

    def __init__(self, signal: str, window_s: float = 0.02, windows: int = 5, tolerance: float = 0.02,
                 min_rms: float = 1e-6, stop: bool = False):
        self.signal = signal
        self.window = window_s
        self.windows = windows
        self.tolerance = tolerance
        self.min_rms = min_rms
        self.stop = stop
        self.onset_s = None
        self.amplitude = None
        self.rms = None

    def on_start(self, system, t0, t_end, n_samples=None):
        self.i = system.signal_index(self.signal)
        self.win_start = t0
        self.acc = []
        self.history = []          # (start time, rms, peak)
        self.onset_s = None

    def on_sample(self, t, x, y):
        self.acc.append(y[self.i])
        if t - self.win_start >= self.window:
            return self._close(t, np.asarray(self.acc))
        return None

    def window_ends(self, t) -> np.ndarray:
        """The indices of the samples at times ``t`` (the next ones) that close a window (on_sample's test)."""
        ends, start, k = [], self.win_start, 0
        while k < len(t):
            j = int(np.argmax(t[k:] - start >= self.window))
            if not t[k + j] - start >= self.window:
                break
            ends.append(k + j)
            start, k = t[k + j], k + j + 1
        return np.array(ends, dtype=int)

    def stop_points(self, t):
        return self.window_ends(t)

    def on_block(self, t, y):
        """A block that closes at most one window, at its last sample (the sink cuts blocks at window_ends)."""
        if not len(t):
            return None
        self.acc.append(np.array(y[:, self.i]))
        if t[-1] - self.win_start >= self.window:
            return self._close(t[-1], np.concatenate([np.atleast_1d(v) for v in self.acc]))
        return None

    def _close(self, t, a):
        """Close the window at the sample ``t`` with its values ``a``."""
        a = a - a.mean()
        # amplitude = half the peak-to-peak value (independent of the window's mean, which
        # depends on how many periods of a non-symmetric stick-slip cycle the window holds)
        self.history.append((self.win_start, float(np.sqrt(np.mean(a * a))), 0.5 * float(np.ptp(a))))
        self.acc = []
        self.win_start = t
        if self.onset_s is None:
            start = self.steady_start(self.windows)
            if start is not None:
                self.onset_s = start
                self.amplitude = self.history[-1][2]
                self.rms = self.history[-1][1]
                if self.stop:
                    return LIMIT_CYCLE_REACHED
        return None

    def steady_start(self, n: int) -> float | None:
        """The start of the last ``n`` windows if the amplitude is steady over them (their peaks within
        the tolerance of their mean, every RMS above ``min_rms``), else None."""
        if len(self.history) < n:
            return None
        last = self.history[-n:]
        rms = np.array([h[1] for h in last])
        peak = np.array([h[2] for h in last])
        if rms.min() > self.min_rms and (peak.max() - peak.min()) <= self.tolerance * peak.mean():
            return last[0][0]
        return None

    def stationary_start(self, n: int, blocks: int = 3, max_modulation: float = 0.25) -> tuple | None:
        """(start, modulation) of the last ``blocks`` blocks of ``n // 2`` windows if the amplitude is steady on
        average over them, though not window by window (a limit cycle modulated by a slow beat or a wander):
        the blocks' mean peaks within the tolerance of their mean (no trend, no slow growth beyond the
        tolerance per block), every window's peak within ``max_modulation`` of that mean (not an intermittent
        burst), every RMS above ``min_rms``; the modulation is the largest window's departure from the mean
        (relative). Else None."""
        size = max(n // 2, 1)
        if len(self.history) < blocks * size:
            return None
        last = self.history[-blocks * size:]
        rms = np.array([h[1] for h in last])
        peak = np.array([h[2] for h in last])
        mean = peak.mean()
        means = peak.reshape(blocks, size).mean(axis=1)
        modulation = float(np.abs(peak - mean).max() / mean) if mean > 0 else math.inf
        if rms.min() > self.min_rms and means.max() - means.min() <= self.tolerance * mean \
                and modulation <= max_modulation:
            return last[0][0], modulation
        return None

    def summary(self) -> dict:
        if self.history:
            last = self.history[-1]
        return {"signal": self.signal, "reached": self.onset_s is not None, "onset_s": self.onset_s,
                "amplitude": self.amplitude if self.onset_s is not None else (self.history[-1][2] if self.history
                                                                              else None),
                "rms": self.rms if self.onset_s is not None else (last[1] if self.history else None)}


class UntilLimitCycle(Observer):
    """Stops a run once its vibration has saturated, or died out (``time_domain.until: limit_cycle``).

    Saturated: the amplitude of the strongest of the ``detectors``' signals (the largest peak in the latest
    window) has been steady, by its detector's test, over the whole of the last ``hold_s`` (at least the
    detector's own ``windows``): stricter than the detector's onset, which a slow growth or decay of under
    ``tolerance`` per ``windows`` windows passes; and, with ``confirm``, ``confirm(start, end)`` is true of that
    stretch (the sound level steady too: a mode growing under a saturated stronger one changes the level more than
    the peak amplitude). ``onset_s`` is the start of that steady stretch.
    Saturated and modulated (only with ``max_modulation``): the amplitude is not steady window by window, but it
    is on average over three blocks of half ``hold_s`` each (LimitCycleDetector.stationary_start: no trend
    beyond the tolerance between blocks, no window further than ``max_modulation`` from the mean), confirmed
    as above over those blocks; ``modulation`` is then the largest window's departure from the mean (None for a
    steady one). A stick-slip cycle beating with a second mode or wandering slowly is such a vibration: its
    level is settled though its peaks are not.
    Died out (only with ``died_out``): the RMS of every signal (but those that stayed zero) has fallen to
    ``died_out`` of its largest window and is lower at the end of the last ``hold_s`` than at its start.
    The detectors must come before this observer (they close their windows on the same sample).
    """

    def __init__(self, detectors, hold_s: float, died_out: float | None = None, confirm=None,
                 max_modulation: float | None = None):
        self.detectors = list(detectors)
        self.hold_s = hold_s
        self.died_out = died_out
        self.confirm = confirm
        self.max_modulation = max_modulation
        self.onset_s = None
        self.signal = None
        self.stopped = None
        self.modulation = None

    def on_start(self, system, t0, t_end, n_samples=None):
        d = self.detectors[0]
        self.n_hold = max(d.windows, math.ceil(self.hold_s / d.window - 1e-9))
        self.seen = 0
        self.largest_rms = [0.0] * len(self.detectors)
        self.onset_s = self.signal = self.stopped = self.modulation = None

    def on_sample(self, t, x, y):
        n = len(self.detectors[0].history)
        if n == self.seen:
            return None
        self.seen = n
        self.largest_rms = [max(r, d.history[-1][1]) for r, d in zip(self.largest_rms, self.detectors, strict=True)]
        strongest = max(self.detectors, key=lambda d: d.history[-1][2])
        start = strongest.steady_start(self.n_hold)
        if start is not None and (self.confirm is None or self.confirm(start, t)):
            self.onset_s, self.signal, self.stopped = start, strongest.signal, LIMIT_CYCLE_REACHED
            return LIMIT_CYCLE_REACHED
        if self.max_modulation is not None:
            found = strongest.stationary_start(self.n_hold, max_modulation=self.max_modulation)
            if found is not None and (self.confirm is None or self.confirm(found[0], t)):
                self.onset_s, self.modulation = found
                self.signal, self.stopped = strongest.signal, LIMIT_CYCLE_REACHED
                return LIMIT_CYCLE_REACHED
        if self.died_out is not None and n > self.n_hold and all(
                r == 0.0 or (d.history[-1][1] <= self.died_out * r and d.history[-1][1] < d.history[-self.n_hold][1])
                for d, r in zip(self.detectors, self.largest_rms, strict=True)):
            self.stopped = VIBRATION_DIED_OUT
            return VIBRATION_DIED_OUT
        return None

    def stop_points(self, t):
        """Where its detectors close a window (it acts only then)."""
        return np.unique(np.concatenate([d.window_ends(t) for d in self.detectors]))

    def on_block(self, t, y):
        return self.on_sample(t[-1], None, y[-1]) if len(t) else None


__all__ = ["Observer", "Recorder", "Progress", "DivergenceGuard", "LimitCycleDetector", "UntilLimitCycle",
           "LIMIT_CYCLE_REACHED", "VIBRATION_DIED_OUT"]
