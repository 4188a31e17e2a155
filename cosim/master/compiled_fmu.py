"""The compiled RK4 with a wheel FMU: a third-party (or our) Model-Exchange wheel FMU with the native rail
and contact blocks, integrated by RK4 in compiled code that calls the FMU's C functions directly.

The same calls, in the same order, as the generic master (:class:`cosim.master.system.InterconnectedSystem`
with :func:`cosim.master.integrators.run_rk4`) makes per right-hand side: the wheel's SetTime (when the time
changed), SetContinuousStates and its outputs (GetFloat64 / GetReal: the wheel has no direct feedthrough),
the rail's outputs, the contacts' outputs from their connected inputs, then the wheel's inputs (SetFloat64 /
SetReal) and its derivatives (GetContinuousStateDerivatives / GetDerivatives), the rail's derivatives. Every
connection keeps its gain and offset (the unit conversions of cosim.master.assembly.convert_units), so the
FMU gets and gives values in its own units. Each returned status is checked in the compiled loop: Discard,
Error or Fatal (or outputs or derivatives that are not finite) end the chunk with the call and the status,
and the run stops with the FmuError the generic path raises, after the samples computed so far went to the
observers (the partial results). The ctypes function objects are passed to numba as arguments (numba calls
them as external function pointers), so the compiled code is cached once for FMI 2.0 and once for FMI 3.0.
"""

from __future__ import annotations

import ctypes
import math

import numpy as np
from numba import njit
from numba.extending import overload

from components.contact.dynamics import contact_outputs_kernel
from cosim.master.blocks import ContactBlock, StructureBlock
from cosim.master.compiled_rk4 import (
    ChunkedRecording,
    CompiledRK4,
    _contact_names,
    _csr,
    _csr_matvec,
    _matrices,
    _matvec_add,
)
from cosim.master.fmu_block import STATUS, FmuBlock, FmuError
from cosim.master.integrators import interrupted

# the C prototypes: the instance pointer as a size_t (an address, passed in an integer register like a
# pointer), the arrays as void pointers
_SET_TIME = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_size_t, ctypes.c_double)
_STATES = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_size_t, ctypes.c_void_p, ctypes.c_size_t)
_VALUES2 = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_size_t, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p)
_VALUES3 = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_size_t, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p,
                            ctypes.c_size_t)
_NAMES = {True: ("fmi3SetTime", "fmi3SetContinuousStates", "fmi3SetFloat64", "fmi3GetFloat64",
                 "fmi3GetContinuousStateDerivatives"),
          False: ("fmi2SetTime", "fmi2SetContinuousStates", "fmi2SetReal", "fmi2GetReal", "fmi2GetDerivatives")}
# the failing call, as the chunk reports it
SET_TIME, SET_STATES, SET_INPUTS, GET_OUTPUTS, GET_DERIVATIVES, BAD_OUTPUTS, BAD_DERIVATIVES = range(1, 8)


def _values(fn, comp, vr, buf):
    """fmi2SetReal / fmi2GetReal (comp, vr, n, values) or fmi3SetFloat64 / fmi3GetFloat64 (..., values, n)."""
    raise NotImplementedError       # only compiled: see the overload


@overload(_values)  # noqa: V103 - numba calls it when it compiles _values
def _values_impl(fn, comp, vr, buf):
    if len(fn.sig.args) == 5:
        return lambda fn, comp, vr, buf: fn(comp, vr.ctypes, vr.size, buf.ctypes, buf.size)
    return lambda fn, comp, vr, buf: fn(comp, vr.ctypes, vr.size, buf.ctypes)


@njit(cache=True, error_model="numpy")
def _all_finite(a):
    for v in a:
        if not math.isfinite(v):
            return False
    return True


@njit(cache=True, error_model="numpy")
def _gather(y, idx, gain, off, lo, hi, pulses, block, t, u):
    """u = gain * y[idx] + off for the inputs lo..hi-1 of the flat tables, plus the active pulses on ``block``."""
    for k in range(lo, hi):
        u[k - lo] = y[idx[k]] * gain[k] + off[k]
    for k in range(pulses.shape[0]):
        if pulses[k, 0] == block and pulses[k, 3] <= t < pulses[k, 4]:
            u[int(pulses[k, 1])] += pulses[k, 2]


@njit(cache=True, error_model="numpy")
def _rhs(t, x, fns, comp, vr_in, vr_out, buf, nr, ar, br, cr, p, idx, gain, off, pulses, dx, y, calls):
    """Derivatives into dx and the signals into y at (t, x); returns (failing call, FMI status), (0, 0) if none.

    fns: the FMU's (SetTime, SetContinuousStates, Set inputs, Get outputs, Get derivatives); buf: work arrays
    (wheel states, derivatives, inputs, outputs; rail inputs; contact inputs; the time last set, NaN if none);
    calls[0] counts the FMU calls. Inputs in the flat tables idx, gain, off: the wheel's, the rail's, then 10
    per contact."""
    set_time, set_states, set_inputs, get_outputs, get_derivatives = fns
    xw, dxw, uw, yw, ur, uc, last = buf
    nw, nuw, nyw, nur = xw.size, uw.size, yw.size, ur.size
    nyr = cr.shape[0]
    if last[0] != t:
        last[0] = t
        calls[0] += 1
        st = set_time(comp, t)
        if st > 1:
            return SET_TIME, st
    for i in range(nw):
        xw[i] = x[i]
    calls[0] += 1
    st = set_states(comp, xw.ctypes, nw)
    if st > 1:
        return SET_STATES, st
    calls[0] += 1
    st = _values(get_outputs, comp, vr_out, yw)
    if st > 1:
        return GET_OUTPUTS, st
    if not _all_finite(yw):
        return BAD_OUTPUTS, 0
    for k in range(nyw):
        y[k] = yw[k]
    if nr > 0:
        for k in range(nyr):
            y[nyw + k] = 0.0
        _matvec_add(cr, x[nw:nw + nr], y[nyw:nyw + nyr])
    for c in range(p.shape[0]):
        lo = nuw + nur + 10 * c
        _gather(y, idx, gain, off, lo, lo + 10, pulses, 2.0 + c, t, uc)
        contact_outputs_kernel(uc, p[c], y[nyw + nyr + 8 * c:nyw + nyr + 8 * c + 8])
    _gather(y, idx, gain, off, 0, nuw, pulses, 0.0, t, uw)
    calls[0] += 1
    st = _values(set_inputs, comp, vr_in, uw)
    if st > 1:
        return SET_INPUTS, st
    calls[0] += 1
    st = get_derivatives(comp, dxw.ctypes, nw)
    if st > 1:
        return GET_DERIVATIVES, st
    if not _all_finite(dxw):
        return BAD_DERIVATIVES, 0
    for i in range(nw):
        dx[i] = dxw[i]
    if nr > 0:
        _gather(y, idx, gain, off, nuw, nuw + nur, pulses, 1.0, t, ur)
        _csr_matvec(ar[0], ar[1], ar[2], x[nw:nw + nr], dx[nw:nw + nr])
        _matvec_add(br, ur, dx[nw:nw + nr])
    return 0, 0


@njit(cache=True, error_model="numpy")
def _rk4_chunk(x, n0, n1, n_last, t0, h, every, fns, comp, vr_in, vr_out, buf, nr, ar, br, cr, p, idx, gain, off,
               pulses, si_gain, si_off, bounds, t_rec, y_rec, calls, fail):
    """Steps n0 .. n1-1 from x (in place), as run_rk4: samples where n % every == 0, none after step n_last.
    Returns (samples, status, steps): status 0 done, 1 divergence, 2 an FMU call failed (fail: the call, its
    status, the time)."""
    n_sig = y_rec.shape[1]
    ns = x.size
    k1 = np.empty(ns)
    k2 = np.empty(ns)
    k3 = np.empty(ns)
    k4 = np.empty(ns)
    xt = np.empty(ns)
    y = np.empty(n_sig)
    yt = np.empty(n_sig)
    m = 0
    for n in range(n0, n1):
        t = t0 + n * h
        call, st = _rhs(t, x, fns, comp, vr_in, vr_out, buf, nr, ar, br, cr, p, idx, gain, off, pulses, k1, y, calls)
        if call:
            fail[0], fail[1], fail[2] = call, st, t
            return m, 2, n - n0
        if n % every == 0:
            t_rec[m] = t
            bad = False
            for i in range(n_sig):
                y_rec[m, i] = y[i]
                if not math.isfinite(y[i]) or abs(y[i] * si_gain[i] + si_off[i]) > bounds[i]:
                    bad = True
            m += 1
            if bad:
                return m, 1, n - n0
        if n == n_last:
            return m, 0, n - n0
        for i in range(ns):
            xt[i] = x[i] + 0.5 * h * k1[i]
        call, st = _rhs(t + 0.5 * h, xt, fns, comp, vr_in, vr_out, buf, nr, ar, br, cr, p, idx, gain, off, pulses,
                        k2, yt, calls)
        if call == 0:
            for i in range(ns):
                xt[i] = x[i] + 0.5 * h * k2[i]
            call, st = _rhs(t + 0.5 * h, xt, fns, comp, vr_in, vr_out, buf, nr, ar, br, cr, p, idx, gain, off,
                            pulses, k3, yt, calls)
        if call == 0:
            for i in range(ns):
                xt[i] = x[i] + h * k3[i]
            call, st = _rhs(t + h, xt, fns, comp, vr_in, vr_out, buf, nr, ar, br, cr, p, idx, gain, off, pulses,
                            k4, yt, calls)
        if call:
            fail[0], fail[1], fail[2] = call, st, buf[6][0]
            return m, 2, n - n0
        for i in range(ns):
            x[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return m, 0, n1 - n0


def _supported_wheel(wheel) -> bool:
    """A wheel FMU the compiled path takes: FMI 2.0 or 3.0 Model Exchange (FmuBlock loads nothing else), with
    states, no event indicators and no direct feedthrough."""
    md = getattr(wheel, "md", None)
    return (isinstance(wheel, FmuBlock) and md is not None and wheel.n_states > 0
            and wheel.fmi_version.startswith(("2", "3")) and not md.numberOfEventIndicators
            and not getattr(md, "eventIndicators", None) and not wheel.feedthrough().any()
            and getattr(wheel, "fmu", None) is not None)


def can_run_fmu_fast(system) -> bool:
    """The standard loop with a wheel FMU the compiled path supports (_supported_wheel), the native rail (or a
    rigid one) and native contacts, nothing on top of the connections (set_extra_input)."""
    names = list(system.blocks)
    contacts = _contact_names(system)
    if names not in (["wheel", *contacts], ["wheel", "rail", *contacts]) or system.has_extra_inputs():
        return False
    if getattr(system, "has_loop", False) or not _supported_wheel(system.blocks["wheel"]):
        return False
    rail = system.blocks.get("rail")
    return (rail is None or isinstance(rail, StructureBlock)) and \
        all(isinstance(system.blocks[n], ContactBlock) and system.blocks[n].n_states == 0 for n in contacts)


class CompiledFmuRK4(CompiledRK4):
    """RK4 of the standard loop with a wheel FMU in compiled code (run_fmu_fast_rk4): the same stages, calls and
    samples as RK4 through the blocks."""

    name = "rk4 (wheel FMU, compiled)"

    @staticmethod
    def runner(*args, **kwargs):
        return run_fmu_fast_rk4(*args, **kwargs)


def _fmu_calls(wheel):
    """The wheel FMU's five hot C functions as ctypes objects numba calls, and its instance's address."""
    v3 = wheel.fmi_version.startswith("3")
    f = wheel.fmu._functions
    protos = (_SET_TIME, _STATES, _VALUES3 if v3 else _VALUES2, _VALUES3 if v3 else _VALUES2, _STATES)
    fns = tuple(proto(ctypes.cast(f[n], ctypes.c_void_p).value) for proto, n in zip(protos, _NAMES[v3], strict=True))
    c = wheel.fmu.component
    return fns, int(c.value if isinstance(c, ctypes.c_void_p) else c)


def _error(wheel, call: int, status: int, t: float, outputs: np.ndarray) -> FmuError:
    """The FmuError of cosim.master.fmu_block.FmuBlock for a failed call (the same words as the generic path)."""
    v3 = wheel.fmi_version.startswith("3")
    head = f"FMU {wheel.path.name} ({wheel.name}): "
    if call == BAD_OUTPUTS:
        bad = [wheel.output_names[i] for i in range(len(outputs)) if not math.isfinite(outputs[i])]
        return FmuError(f"{head}{'GetFloat64' if v3 else 'GetReal'} returned non-finite outputs {', '.join(bad)} "
                        f"at t = {t:.6g} s")
    what = {SET_TIME: "SetTime", SET_STATES: "SetContinuousStates",
            SET_INPUTS: "SetFloat64 (inputs)" if v3 else "SetReal (inputs)",
            GET_OUTPUTS: "GetFloat64 (outputs)" if v3 else "GetReal (outputs)",
            GET_DERIVATIVES: "GetContinuousStateDerivatives" if v3 else "GetDerivatives",
            BAD_DERIVATIVES: "GetContinuousStateDerivatives" if v3 else "GetDerivatives"}[call]
    if call == BAD_DERIVATIVES:
        return FmuError(f"{head}{what} returned non-finite derivatives at t = {t:.6g} s")
    return FmuError(f"{head}{what} returned {STATUS.get(status, status)} at t = {t:.6g} s")


def _input_tables(system, order):
    """Flat (signal index, gain, offset) of the inputs of the blocks ``order``, one after another (cf.
    InterconnectedSystem._gathered)."""
    idx, gain, off = [], [], []
    for name in order:
        for kind, i, g, o, _ in system.input_map[name]:
            idx.append(i if kind == "signal" else 0)
            gain.append(g if kind == "signal" else 0.0)
            off.append(o)
    return np.array(idx, dtype=np.int64), np.array(gain, dtype=float), np.array(off, dtype=float)


def _pulse_table(system, pulses, contacts) -> np.ndarray:
    """(block code, input index, value in the input's unit, start, end) per ForcePulse: wheel 0, rail 1,
    contact k 2 + k (the value in SI divided by the input's SI factor, as set_extra_input does)."""
    codes = {"wheel": 0.0, "rail": 1.0, **{n: 2.0 + k for k, n in enumerate(contacts)}}
    rows = []
    for m in pulses:
        bname, k = system.resolve(m.target, "input")
        b = system.blocks[bname]
        rows.append([codes[bname], k, m.value / b.si_transform(b.input_names[k])[0], m.start, m.end])
    return np.array(rows, dtype=float).reshape(-1, 5)


def run_fmu_fast_rk4(system, x0, t0, t_end, h, output_interval, observers=(), pulses=(), chunk_s: float = 0.02,
                     bounds: dict | None = None):
    """RK4 of the standard loop with a wheel FMU (can_run_fmu_fast) in compiled code; ``pulses`` are
    :class:`cosim.master.manipulators.ForcePulse`. An FMU call that fails raises the FmuError of the generic
    path after the samples so far went to the observers."""
    wheel = system.blocks["wheel"]
    contacts = _contact_names(system)
    fns, comp = _fmu_calls(wheel)
    nw, nuw, nyw = wheel.n_states, len(wheel.input_names), len(wheel.output_names)
    if "rail" in system.blocks:
        ar, br, cr = _matrices(system.blocks["rail"])
    else:
        ar, br, cr = _csr(np.zeros((0, 0))), np.zeros((0, 0)), np.zeros((0, 0))
    nr = br.shape[0]
    vr_in = np.array([v.valueReference for v in wheel.input_vars], dtype=np.uint32)
    vr_out = np.array([v.valueReference for v in wheel.output_vars], dtype=np.uint32)
    buf = (np.zeros(nw), np.zeros(nw), np.zeros(nuw), np.zeros(nyw), np.zeros(br.shape[1]), np.zeros(10),
           np.full(1, wheel._t if wheel.call_count else np.nan))     # SetTime when the time changes (FmuBlock)
    p = np.ascontiguousarray(np.vstack([system.blocks[n].p for n in contacts]))
    idx, gain, off = _input_tables(system, [n for n in system.blocks])
    pulses_arr = _pulse_table(system, pulses, contacts)
    si_gain, si_off = system.si_transforms()
    rec = ChunkedRecording(system, observers, t0, t_end, h, output_interval, chunk_s, bounds, CompiledFmuRK4.name)
    bvec, every, n_steps, sink, stats = rec.bounds, rec.every, rec.n_steps, rec.sink, rec.stats
    steps_per_chunk, t_rec, y_rec = rec.steps_per_chunk, rec.t_rec, rec.y_rec
    x = np.array(x0, dtype=float)
    calls = np.zeros(1, dtype=np.int64)
    fail = np.zeros(3)
    n, m, t_reached = 0, 0, t0
    try:
        while n <= n_steps:
            n1 = min(n + steps_per_chunk, n_steps + 1)
            calls0 = calls[0]
            m, status, done = _rk4_chunk(x, n, n1, n_steps, t0, h, every, fns, comp, vr_in, vr_out, buf, nr, ar, br,
                                         cr, p, idx, gain, off, pulses_arr, si_gain, si_off, bvec, t_rec, y_rec, calls,
                                         fail)
            wheel.call_count += int(calls[0] - calls0)
            stats.n_steps += done
            stats.n_rhs += 4 * done
            taken = sink.samples(t_rec[:m], y_rec[:m])
            if taken:
                t_reached = float(t_rec[taken - 1])
            if status == 2:
                raise _error(wheel, int(fail[0]), int(fail[1]), float(fail[2]), buf[3])
            if status == 1 and sink.reason is None:
                sink.reason = f"divergence: a signal is not finite or beyond its bound at t = {t_reached:.6g} s"
            if sink.reason is not None:
                break
            n = n1
        else:
            stats.n_rhs += 1                      # the last evaluation (the sample at t_end, no step after it)
            t_reached = t0 + n_steps * h
    except KeyboardInterrupt as exc:
        sink.reason = interrupted(exc)
    finally:
        wheel._t = float(buf[6][0])              # the block knows the FMU's time again
        for ob in observers:
            ob.on_end()
    return x, sink.finish(stats, t_reached)

__all__ = ["CompiledFmuRK4", "can_run_fmu_fast", "run_fmu_fast_rk4"]
