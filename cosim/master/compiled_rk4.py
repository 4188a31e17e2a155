"""The compiled RK4 (the native fast path): the standard wheel/rail/contact loop integrated by RK4 in
compiled code.

The same blocks as :func:`cosim.master.assembly.native_system` (the wheel's and the rail's state spaces
from ``components``, the contact's :func:`components.contact.dynamics.contact_dynamics_kernel`),
the same connections and the same RK4 stages and output samples as :func:`cosim.master.integrators.run_rk4`,
fused into one compiled loop. It runs in chunks so that observers (progress, limit cycle,
divergence) see every sample and Ctrl-C keeps what was computed. It is the reference the FMU
runs are compared with (tests/test_timedomain.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from components.contact.dynamics import contact_outputs_kernel
from components.interface import contact_block_name
from cosim.master.blocks import ContactBlock, StructureBlock
from cosim.master.integrators import RK4, Integrator, RunStats, _Sink, fixed_steps, interrupted


@njit(cache=True, error_model="numpy", fastmath=True)
def _matvec_add(a, x, out):
    n, m = a.shape
    for i in range(n):
        s = 0.0
        for j in range(m):
            s += a[i, j] * x[j]
        out[i] += s


@njit(cache=True, error_model="numpy", fastmath=True)
def _csr_matvec(indptr, indices, data, x, out):
    """out = A x for A in compressed-sparse-row form (the modal and block-diagonal state matrices)."""
    for i in range(len(indptr) - 1):
        s = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            s += data[k] * x[indices[k]]
        out[i] = s


@njit(cache=True, error_model="numpy")
def _rhs(t, x, nw, aw, bw, cw, nr, ar, br, cr, p, pulses, dx, y, w):
    """Derivatives into dx and the signal vector into y (wheel 5 per contact, [rail 5 per contact], each
    contact 8), for the ``p.shape[0]`` contacts of p (one parameter row each: two-point contact has two).

    aw, ar: (indptr, indices, data) of the state matrices; cw, cr: the outputs point by point (5 per
    contact); w: work array (6, max(10, 8 * contacts))."""
    nc = p.shape[0]
    yw = w[0, :5 * nc]
    yr = w[1, :5 * nc]
    u = w[2, :10]
    uw = w[3, :4 * nc]
    ur = w[4, :4 * nc]
    ycs = w[5, :8 * nc]
    yw[:] = 0.0
    yr[:] = 0.0
    _matvec_add(cw, x[:nw], yw)
    if nr > 0:
        _matvec_add(cr, x[nw:nw + nr], yr)
    for c in range(nc):
        for k in range(5):
            u[k] = yw[5 * c + k]
            u[5 + k] = yr[5 * c + k]
        yc = ycs[8 * c:8 * c + 8]
        contact_outputs_kernel(u, p[c], yc)
        for k in range(4):
            uw[4 * c + k] = -yc[k]
            ur[4 * c + k] = yc[k]
    for k in range(pulses.shape[0]):
        if pulses[k, 3] <= t < pulses[k, 4]:
            if pulses[k, 0] == 0.0:
                uw[int(pulses[k, 1])] += pulses[k, 2]
            else:
                ur[int(pulses[k, 1])] += pulses[k, 2]
    _csr_matvec(aw[0], aw[1], aw[2], x[:nw], dx[:nw])
    _matvec_add(bw, uw, dx[:nw])
    if nr > 0:
        _csr_matvec(ar[0], ar[1], ar[2], x[nw:nw + nr], dx[nw:nw + nr])
        _matvec_add(br, ur, dx[nw:nw + nr])
    # signals in the order of the interconnected system
    j = 0
    for k in range(5 * nc):
        y[j] = yw[k]
        j += 1
    if nr > 0:
        for k in range(5 * nc):
            y[j] = yr[k]
            j += 1
    for k in range(8 * nc):
        y[j + k] = ycs[k]


def _work(n_contacts: int) -> np.ndarray:
    return np.zeros((6, max(10, 8 * n_contacts)))


@njit(cache=True, error_model="numpy")
def _rk4_chunk(x, n0, n1, t0, h, every, nw, aw, bw, cw, nr, ar, br, cr, p, pulses, t_rec, y_rec, bounds):
    """Steps n0 .. n1-1 from x (in place); samples where n % every == 0. Returns (samples, status)."""
    n_sig = y_rec.shape[1]
    ns = nw + nr
    k1 = np.empty(ns)
    k2 = np.empty(ns)
    k3 = np.empty(ns)
    k4 = np.empty(ns)
    xt = np.empty(ns)
    y = np.empty(n_sig)
    yt = np.empty(n_sig)
    w = np.zeros((6, max(10, 8 * p.shape[0])))
    m = 0
    for n in range(n0, n1):
        t = t0 + n * h
        _rhs(t, x, nw, aw, bw, cw, nr, ar, br, cr, p, pulses, k1, y, w)
        if n % every == 0:
            t_rec[m] = t
            bad = False
            for i in range(n_sig):
                y_rec[m, i] = y[i]
                if not math.isfinite(y[i]) or abs(y[i]) > bounds[i]:
                    bad = True
            m += 1
            if bad:
                return m, 1
        for i in range(ns):
            xt[i] = x[i] + 0.5 * h * k1[i]
        _rhs(t + 0.5 * h, xt, nw, aw, bw, cw, nr, ar, br, cr, p, pulses, k2, yt, w)
        for i in range(ns):
            xt[i] = x[i] + 0.5 * h * k2[i]
        _rhs(t + 0.5 * h, xt, nw, aw, bw, cw, nr, ar, br, cr, p, pulses, k3, yt, w)
        for i in range(ns):
            xt[i] = x[i] + h * k3[i]
        _rhs(t + h, xt, nw, aw, bw, cw, nr, ar, br, cr, p, pulses, k4, yt, w)
        for i in range(ns):
            x[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return m, 0


def _csr(a):
    from scipy.sparse import csr_matrix

    m = csr_matrix(a)
    return (m.indptr.astype(np.int64), m.indices.astype(np.int64), m.data.astype(float))


def _matrices(block):
    return _csr(block.ss.a), np.ascontiguousarray(block.ss.b), np.ascontiguousarray(block.output_matrix)


class CompiledRK4(Integrator):
    """RK4 of the standard all-native loop in compiled code (run_fast_rk4): the same stages and
    samples as RK4, the fast path. A subclass names another compiled ``runner`` of that signature."""

    name = "rk4 (native, compiled)"

    def __init__(self, step: float, chunk_s: float = 0.02):
        self.step, self.chunk_s = step, chunk_s

    @staticmethod
    def runner(*args, **kwargs):
        return run_fast_rk4(*args, **kwargs)

    def run(self, system, x0, t0, t_end, output_interval, observers=(), manipulators=(), bounds=None):
        return self.runner(system, x0, t0, t_end, self.step, output_interval, observers, manipulators,
                           chunk_s=self.chunk_s, bounds=bounds)


class ChunkedRecording:
    """What a compiled RK4 run records into, in chunks that observers see sample by sample: the signals' bounds
    (``bounds`` {signal: largest |value|}), the steps and the output stride, the sink to the observers and the
    chunk's sample buffers."""

    def __init__(self, system, observers, t0, t_end, h, output_interval, chunk_s, bounds, solver: str):
        names = system.signal_names()
        self.bounds = np.full(len(names), np.inf)
        for k, v in (bounds or {}).items():
            self.bounds[system.signal_index(k)] = v
        self.every, self.n_steps = fixed_steps(t0, t_end, h, output_interval)
        self.sink = _Sink.started(observers, system, t0, t_end, self.n_steps // self.every + 2)
        self.stats = RunStats(solver)
        self.steps_per_chunk = max(self.every * max(int(round(chunk_s / (h * self.every))), 1), self.every)
        self.t_rec = np.empty(self.steps_per_chunk // self.every + 2)
        self.y_rec = np.empty((len(self.t_rec), len(names)))


def rk4_for(system, step: float) -> Integrator:
    """RK4 for ``system``: the compiled path when it can take it (the standard loop, all native, with one
    contact block per patch; or with a wheel FMU and the native rail and contact: cosim.master.compiled_fmu),
    else through the blocks."""
    from cosim.master.compiled_fmu import CompiledFmuRK4, can_run_fmu_fast

    if can_run_fast(system):
        return CompiledRK4(step)
    return CompiledFmuRK4(step) if can_run_fmu_fast(system) else RK4(step)


def _contact_names(system) -> list:
    """The loop's contact blocks, one per patch, in order."""
    wheel = system.blocks.get("wheel")
    n = getattr(wheel, "n_points", 1)
    return [contact_block_name(k) for k in range(n)]


def can_run_fast(system) -> bool:
    names = list(system.blocks)
    contacts = _contact_names(system)
    ok = names in (["wheel", *contacts], ["wheel", "rail", *contacts])
    return ok and all(isinstance(system.blocks[n], StructureBlock) for n in names if n not in contacts) and \
        all(isinstance(system.blocks[n], ContactBlock) for n in contacts) and not system.has_extra_inputs()


def run_fast_rk4(system, x0, t0, t_end, h, output_interval, observers=(), pulses=(), chunk_s: float = 0.02,
                 bounds: dict | None = None):
    """RK4 of the standard loop in compiled code; ``pulses`` are :class:`cosim.master.manipulators.ForcePulse`."""
    wheel = system.blocks["wheel"]
    aw, bw, cw = _matrices(wheel)
    if "rail" in system.blocks:
        ar, br, cr = _matrices(system.blocks["rail"])
    else:
        ar, br, cr = _csr(np.zeros((0, 0))), np.zeros((0, bw.shape[1])), np.zeros((cw.shape[0], 0))
    nw, nr = bw.shape[0], br.shape[0]
    p = np.ascontiguousarray(np.vstack([system.blocks[n].p for n in _contact_names(system)]))
    inputs = list(system.blocks["wheel"].input_names)
    pl = []
    for m in pulses:
        bname, sig = m.target.split(".", 1)
        pl.append([0.0 if bname == "wheel" else 1.0, inputs.index(sig), m.value, m.start, m.end])
    pulses_arr = np.array(pl, dtype=float).reshape(-1, 5)
    names = system.signal_names()
    rec = ChunkedRecording(system, observers, t0, t_end, h, output_interval, chunk_s, bounds, CompiledRK4.name)
    bvec, every, n_steps, sink, stats = rec.bounds, rec.every, rec.n_steps, rec.sink, rec.stats
    steps_per_chunk, t_rec, y_rec = rec.steps_per_chunk, rec.t_rec, rec.y_rec
    x = np.array(x0, dtype=float)
    n = 0
    try:
        while n <= n_steps:
            n1 = min(n + steps_per_chunk, n_steps + 1)
            last = n1 == n_steps + 1
            m, status = _rk4_chunk(x, n, n1 - 1 if last else n1, t0, h, every, nw, aw, bw, cw, nr, ar, br, cr, p,
                                   pulses_arr, t_rec, y_rec, bvec)
            stats.n_steps += (n1 - 1 if last else n1) - n
            if last and status == 0 and n_steps % every == 0:
                # the final sample at t_end (no step after it)
                y = np.empty(len(names))
                dx = np.empty(nw + nr)
                _rhs(t0 + n_steps * h, x, nw, aw, bw, cw, nr, ar, br, cr, p, pulses_arr, dx, y, _work(p.shape[0]))
                t_rec[m], y_rec[m] = t0 + n_steps * h, y
                m += 1
            sink.samples(t_rec[:m], y_rec[:m])
            if status == 1 and sink.reason is None:
                sink.reason = f"divergence: a signal is not finite or beyond its bound at t = {t_rec[m - 1]:.6g} s"
            if sink.reason is not None:
                break
            n = n1
    except KeyboardInterrupt as exc:
        sink.reason = interrupted(exc)
    finally:
        for ob in observers:
            ob.on_end()
    stats.n_rhs = 4 * stats.n_steps
    return x, sink.finish(stats, float(t_rec[max(m - 1, 0)]) if stats.n_steps else t0)


__all__ = ["CompiledRK4", "ChunkedRecording", "rk4_for", "can_run_fast", "run_fast_rk4"]
