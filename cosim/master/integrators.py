"""Integration of the global state vector (after libcosim's algorithms).

* ``rk4``: fixed-step classical Runge-Kutta, the reproducible default. Couplings are resolved in
  every stage (no hidden one-step delay). Output samples at multiples of the output interval
  (a multiple of the step) reuse the first-stage evaluation.
* ``RK45``, ``DOP853`` (adaptive explicit) and ``Radau``, ``BDF``, ``LSODA`` (stiff) through
  scipy's ``solve_ivp``; outputs are evaluated at the sample times afterwards.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

SCIPY_METHODS = ("RK45", "DOP853", "Radau", "BDF", "LSODA")


class Integrator:
    """The one solver interface: ``run(system, x0, t0, t_end, output_interval, observers,
    manipulators, bounds)`` -> (final state, RunStats). ``bounds`` {signal: largest |value|} stops a
    diverging run (a DivergenceGuard, or the compiled path's own check)."""

    name = ""

    def run(self, system, x0, t0: float, t_end: float, output_interval: float, observers=(), manipulators=(),
            bounds: dict | None = None):
        raise NotImplementedError

    @staticmethod
    def _guarded(observers, bounds):
        from cosim.master.observers import DivergenceGuard

        return [*observers, DivergenceGuard(bounds)] if bounds else list(observers)


@dataclass
class RK4(Integrator):
    """Fixed-step classical Runge-Kutta through the blocks (FMU or native)."""

    step: float
    name = "rk4"

    def run(self, system, x0, t0, t_end, output_interval, observers=(), manipulators=(), bounds=None):
        return run_rk4(system, x0, t0, t_end, self.step, output_interval, self._guarded(observers, bounds),
                       manipulators)


@dataclass
class ScipyIntegrator(Integrator):
    """One of scipy's solve_ivp methods (SCIPY_METHODS)."""

    method: str
    rtol: float = 1e-8
    atol: float = 1e-12
    max_step: float | None = None

    @property
    def name(self):
        return self.method

    def run(self, system, x0, t0, t_end, output_interval, observers=(), manipulators=(), bounds=None):
        return run_scipy(system, x0, t0, t_end, self.method, output_interval, self._guarded(observers, bounds),
                         manipulators, rtol=self.rtol, atol=self.atol, max_step=self.max_step)


@dataclass
class RunStats:
    method: str
    n_steps: int = 0
    n_rhs: int = 0
    complete: bool = True
    reason: str | None = None
    t_end_reached: float = 0.0
    extra: dict = field(default_factory=dict)


class _Sink:
    """Dispatches samples to observers; remembers why a run stopped."""

    def __init__(self, observers):
        self.observers = observers
        self.reason = None

    @classmethod
    def started(cls, observers, system, t0, t_end, n_samples) -> _Sink:
        """Start the observers (those that can, told how many samples to expect)."""
        for ob in observers:
            ob.on_start(system, t0, t_end, n_samples=n_samples)
        return cls(observers)

    def sample(self, t, x, y):
        for ob in self.observers:
            r = ob.on_sample(t, x, y)
            if r is not None and self.reason is None:
                self.reason = r
        return self.reason is None

    def samples(self, t, y) -> int:
        """The samples t[i], y[i] (no states) as sample() one by one would give them; how many the observers took
        (all, or up to and with the one at which the run stops). When every observer says where it may stop
        (Observer.stop_points), they take them in blocks cut at those points (the same values in the same order, a
        stop at the same sample); else one by one."""
        points = [ob.stop_points(t) for ob in self.observers]
        if any(p is None for p in points):
            for i in range(len(t)):
                if not self.sample(t[i], None, y[i]):
                    return i + 1
            return len(t)
        cuts = np.unique(np.concatenate([np.asarray(p, dtype=int) for p in points] + [[len(t) - 1]]))
        start = 0
        for end in cuts:
            if end < start:
                continue
            for ob in self.observers:
                r = ob.on_block(t[start:end + 1], y[start:end + 1])
                if r is not None and self.reason is None:
                    self.reason = r
            if self.reason is not None:
                return end + 1
            start = end + 1
        return len(t)

    def finish(self, stats: RunStats, t_end_reached: float) -> RunStats:
        """Close the run's statistics: how far it got, complete or why not."""
        stats.t_end_reached = t_end_reached
        stats.complete = self.reason is None
        stats.reason = self.reason
        return stats


def interrupted(exc: BaseException) -> str:
    """The reason of a run stopped by Ctrl-C, or by the SIGTERM the command line turns into
    KeyboardInterrupt("SIGTERM")."""
    what = exc.args[0] if exc.args and isinstance(exc.args[0], str) else "Ctrl-C"
    return f"interrupted ({what})"


def fixed_steps(t0: float, t_end: float, h: float, output_interval: float) -> tuple[int, int]:
    """(steps between samples, number of steps) of a fixed-step run."""
    return max(int(round(output_interval / h)), 1), int(math.ceil((t_end - t0) / h - 1e-9))


def _apply(manipulators, system, t):
    for m in manipulators:
        m.apply(system, t)


def run_rk4(system, x0, t0, t_end, h, output_interval, observers=(), manipulators=()):
    every, n_steps = fixed_steps(t0, t_end, h, output_interval)
    sink = _Sink.started(observers, system, t0, t_end, n_steps // every + 2)
    stats = RunStats("rk4")
    x = np.array(x0, dtype=float)
    t = t0
    try:
        for n in range(n_steps + 1):
            t = t0 + n * h
            _apply(manipulators, system, t)
            k1 = system.rhs(t, x)
            stats.n_rhs += 1
            if n % every == 0 and not sink.sample(t, x, system.last_outputs):
                break
            if n == n_steps:
                break
            _apply(manipulators, system, t + 0.5 * h)
            k2 = system.rhs(t + 0.5 * h, x + 0.5 * h * k1)
            k3 = system.rhs(t + 0.5 * h, x + 0.5 * h * k2)
            _apply(manipulators, system, t + h)
            k4 = system.rhs(t + h, x + h * k3)
            stats.n_rhs += 3
            x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            stats.n_steps += 1
    except KeyboardInterrupt as exc:
        sink.reason = interrupted(exc)
    finally:
        for ob in observers:
            ob.on_end()
    return x, sink.finish(stats, t)


def run_scipy(system, x0, t0, t_end, method, output_interval, observers=(), manipulators=(), rtol=1e-8,
              atol=1e-12, max_step=None):
    from scipy.integrate import solve_ivp

    if method not in SCIPY_METHODS:
        raise ValueError(f"integrator must be rk4 or one of {SCIPY_METHODS}")
    n = int(math.floor((t_end - t0) / output_interval + 1e-9))
    t_eval = t0 + output_interval * np.arange(n + 1)
    stats = RunStats(method)
    counter = {"n": 0}

    def f(t, x):
        _apply(manipulators, system, t)
        counter["n"] += 1
        return system.rhs(t, x)

    kw = {}
    pulses = [iv for iv in (m.active_interval() for m in manipulators) if iv is not None]
    if max_step is not None:
        kw["max_step"] = max_step
    elif pulses:
        kw["max_step"] = min((end - start) / 2 for start, end in pulses)       # do not step over a pulse
    sink = _Sink.started(observers, system, t0, t_end, n + 1)
    try:
        sol = solve_ivp(f, (t0, t_end), np.asarray(x0, float), method=method, t_eval=t_eval, rtol=rtol, atol=atol,
                        **kw)
        ok, msg = sol.success, sol.message
        ts, xs = sol.t, sol.y.T
    except KeyboardInterrupt as exc:
        ok, msg, ts, xs = False, interrupted(exc), np.zeros(0), np.zeros((0, system.n_states))
    x = np.asarray(x0, float)
    for tk, xk in zip(ts, xs, strict=True):
        _apply(manipulators, system, tk)
        y = system.evaluate(tk, xk)
        x = xk
        if not sink.sample(tk, xk, y):
            break
    for ob in observers:
        ob.on_end()
    stats.n_rhs = counter["n"]
    if not ok and sink.reason is None:
        sink.reason = f"integrator failed: {msg}"
    return x, sink.finish(stats, float(ts[-1]) if len(ts) else t0)


__all__ = ["interrupted", "SCIPY_METHODS", "Integrator", "RK4", "ScipyIntegrator", "RunStats", "fixed_steps",
           "run_rk4", "run_scipy"]
