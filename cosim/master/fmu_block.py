"""FMU blocks: FMI 2.0 and 3.0 Model-Exchange FMUs through FMPy, with every status checked.

Each call's status is checked (after FMPy's discipline): Discard, Error and Fatal stop the run
with an :class:`FmuError` naming the block, the FMU file and the call; outputs or derivatives that
are not finite do the same. The hot calls (states, inputs, outputs, derivatives) go straight to
the FMU's C functions with preallocated buffers. An FMU is extracted into a temporary folder that
is removed on ``terminate`` or on any failure (archives whose paths escape their folder, with too many
entries, too large or too highly compressed entries are refused before anything is read: check_archive).
"""

from __future__ import annotations

import ctypes
import math
import os
import shutil
import stat
import tempfile
import zipfile
import zlib
from pathlib import Path

import numpy as np

from components.io.archive import ESCAPES, RATIO, ArchiveRefused, check_entries, extract_entries
from components.io.errors import short_repr, short_text
from cosim.master.blocks import Block

STATUS = {0: "OK", 1: "Warning", 2: "Discard", 3: "Error", 4: "Fatal", 5: "Pending"}

#: set once an FMU binary has been loaded in this process (see cosim.cli.main: pythonfmu3 FMUs can
#: crash the interpreter while it finalises, after all results are written)
LOADED = {"any": False}


class FmuError(RuntimeError):
    """An FMU call failed (exit status 1)."""


#: the most an FMU may unpack to, in bytes (its entries' sizes summed); the environment variable
#: COSIM_FMU_MAX_UNPACKED_BYTES overrides it (for FMUs with large resources)
FMU_MAX_UNPACKED_BYTES = 2**30
FMU_MAX_UNPACKED_ENV = "COSIM_FMU_MAX_UNPACKED_BYTES"
#: entries of an FMU archive (binaries, sources, resources: a generated FMU has tens)
FMU_MAX_ENTRIES = 10_000
#: the largest compression ratio of an entry that unpacks to more than FMU_RATIO_MIN_BYTES (zeros
#: compress about 1000:1 with deflate, binaries and tables 2-20:1)
FMU_MAX_RATIO = 200
FMU_RATIO_MIN_BYTES = 2**20


def fmu_unpack_limit() -> int:
    """FMU_MAX_UNPACKED_BYTES, or the value of $COSIM_FMU_MAX_UNPACKED_BYTES (a positive number of bytes)."""
    text = os.environ.get(FMU_MAX_UNPACKED_ENV, "").strip()
    if not text:
        return FMU_MAX_UNPACKED_BYTES
    try:
        value = int(float(text)) if len(text) <= 30 else -1
    except (ValueError, OverflowError):
        value = -1
    if value <= 0:
        raise FmuError(f"{FMU_MAX_UNPACKED_ENV} must be a positive number of bytes (got {short_repr(text)})")
    return value


def _mib(n: int) -> str:
    return f"{n / 2**20:.1f} MiB"


def check_archive(path: str | Path) -> list:
    """The entries of an FMU archive, checked before anything is read or unpacked: a regular file, a
    zip archive, at most FMU_MAX_ENTRIES entries, none escaping its folder, none compressed more than
    FMU_MAX_RATIO:1 (beyond FMU_RATIO_MIN_BYTES), at most fmu_unpack_limit() bytes in all. Raises
    FmuError naming the FMU and the entry."""
    path = Path(path)
    try:
        st = path.stat()
    except OSError as exc:
        raise FmuError(f"FMU {path}: cannot read ({exc.strerror or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        raise FmuError(f"FMU {path}: not a regular file; refused")
    limit = fmu_unpack_limit()
    try:
        with zipfile.ZipFile(path) as z:
            infos = z.infolist()
    except (zipfile.BadZipFile, OSError, ValueError, EOFError):
        raise FmuError(f"FMU {path}: not a valid FMU archive") from None
    if len(infos) > FMU_MAX_ENTRIES:
        raise FmuError(f"FMU {path}: {len(infos)} archive entries, more than {FMU_MAX_ENTRIES}; refused")
    try:
        check_entries(infos, max_ratio=FMU_MAX_RATIO, ratio_min_bytes=FMU_RATIO_MIN_BYTES, max_bytes=limit)
    except ArchiveRefused as exc:
        info, name = exc.info, short_repr(exc.info.filename)
        if exc.reason == ESCAPES:
            raise FmuError(f"FMU {path}: archive entry {name} escapes its folder; refused") from None
        if exc.reason == RATIO:
            raise FmuError(f"FMU {path}: archive entry {name} unpacks to {_mib(info.file_size)} from "
                           f"{info.compress_size} bytes, compressed more than {FMU_MAX_RATIO}:1 (a zip bomb?); "
                           "refused") from None
        raise FmuError(f"FMU {path}: unpacks to more than {_mib(limit)} (at archive entry {name}); refused "
                       f"(${FMU_MAX_UNPACKED_ENV} raises the limit)") from None
    return infos


def safe_extract(path: Path, dest: Path) -> None:
    """Unpack a checked FMU (check_archive) into ``dest``, counting the bytes written: an entry that
    unpacks to more than its header says stops the extraction (the caller removes ``dest``)."""
    infos = check_archive(path)
    try:
        extract_entries(path, infos, dest, fmu_unpack_limit())
    except ArchiveRefused as exc:
        name = short_repr(exc.info.filename)
        if exc.reason == ESCAPES:
            raise FmuError(f"FMU {path}: archive entry {name} escapes its folder; refused") from None
        raise FmuError(f"FMU {path}: archive entry {name} unpacks to more than its header says or than the "
                       "limit; refused") from None
    except (zipfile.BadZipFile, EOFError, zlib.error, NotImplementedError, RuntimeError) as exc:
        raise FmuError(f"FMU {path}: not a valid FMU archive ({short_text(str(exc), 200)})") from None
    except OSError as exc:
        raise FmuError(f"FMU {path}: cannot unpack ({exc.strerror or exc})") from None


class FmuBlock(Block):
    kind = "fmu"

    def __init__(self, name: str, path: str | Path, parameters: dict | None = None, names: dict | None = None):
        """``names`` maps this block's signal names (the roles of docs/fmu-interface.md) to the FMU's
        variable names, for third-party FMUs; by default the names are the FMU's own."""
        from fmpy import read_model_description

        self.name = name
        self.path = Path(path)
        self._tmp = None
        check_archive(self.path)            # before its model description is read: sizes, ratios, paths
        try:
            self.md = read_model_description(str(self.path), validate=False)
        except Exception as exc:  # noqa: BLE001 - any failure to read is the FMU's
            raise FmuError(f"FMU {self.path}: cannot read its model description ({exc})") from None
        md = self.md
        self.fmi_version = md.fmiVersion
        if md.modelExchange is None:
            raise FmuError(f"FMU {self.path}: it has no Model-Exchange interface")
        names = dict(names or {})
        inv = {v: k for k, v in names.items()}
        self.vars = {v.name: v for v in md.modelVariables}
        ins = [v for v in md.modelVariables if v.causality == "input"]
        outs = [o.variable for o in md.outputs]
        self.input_vars, self.output_vars = ins, outs
        self.input_names = tuple(inv.get(v.name, v.name) for v in ins)
        self.output_names = tuple(inv.get(v.name, v.name) for v in outs)
        self.units = {inv.get(v.name, v.name): (v.declaredType.unit if v.declaredType is not None and
                                                getattr(v.declaredType, "unit", None) else v.unit)
                      for v in ins + outs}
        self._units_si = self._unit_table()
        self._n = self._count_states()
        self.state_names = tuple(f"x[{i}]" for i in range(self._n))
        self._ft = self._feedthrough()
        self._instantiate(parameters or {})

    # ---- model description ------------------------------------------------------------------
    def _unit_table(self) -> dict:
        """unit name -> (factor, offset, base dimensions) from the FMU's UnitDefinitions."""
        out = {}
        for u in getattr(self.md, "unitDefinitions", None) or []:
            b = u.baseUnit
            if b is None:
                out[u.name] = (1.0, 0.0, {})
                continue
            dims = {k: int(getattr(b, k) or 0) for k in ("kg", "m", "s", "A", "K", "mol", "cd", "rad")}
            out[u.name] = (float(b.factor if b.factor is not None else 1.0),
                           float(b.offset if b.offset is not None else 0.0), {k: v for k, v in dims.items() if v})
        return out

    def unit_dimensions(self, unit: str) -> dict | None:
        """SI base dimensions {base unit: exponent} of a unit the FMU's model description defines, or None."""
        return self._units_si[unit][2] if unit in self._units_si else None

    def si_transform(self, name: str) -> tuple[float, float]:
        """(factor, offset) with value_SI = factor * value_FMU + offset for a signal (1, 0 if unknown)."""
        u = self.units.get(name)
        if u is None or u not in self._units_si:
            return 1.0, 0.0
        f, o, _ = self._units_si[u]
        return f, o

    def _count_states(self) -> int:
        n = 0
        for d in self.md.derivatives:
            v = d.variable
            dims = getattr(v, "dimensions", None) or []
            size = 1
            for dim in dims:
                if dim.start is not None:
                    size *= int(dim.start)
                else:
                    size *= int(self.md.modelVariables[int(dim.valueReference)].start)
            n += size
        return n

    def _feedthrough(self) -> np.ndarray:
        ft = np.zeros((len(self.output_vars), len(self.input_vars)), dtype=bool)
        index = {v.valueReference: k for k, v in enumerate(self.input_vars)}
        for i, o in enumerate(self.md.outputs):
            if o.dependencies is None:           # not declared: every input
                ft[i, :] = True
            else:
                for d in o.dependencies:
                    if d.valueReference in index:
                        ft[i, index[d.valueReference]] = True
        return ft

    def feedthrough(self):
        return self._ft

    # ---- instantiation -----------------------------------------------------------------------
    def _instantiate(self, parameters: dict):
        from fmpy import fmi2, fmi3

        self._tmp = Path(tempfile.mkdtemp(prefix=f"cosim_{self.name}_"))
        try:
            safe_extract(self.path, self._tmp)
        except BaseException:                # any failure (a refusal, a full disk, Ctrl-C): no folder left
            self._cleanup()
            raise
        me = self.md.modelExchange
        kw = dict(guid=self.md.guid, unzipDirectory=str(self._tmp), modelIdentifier=me.modelIdentifier,
                  instanceName=self.name)
        try:
            if self.fmi_version.startswith("3"):
                self.fmu = fmi3.FMU3Model(**kw)
                self._v3 = True
            elif self.fmi_version.startswith("2"):
                self.fmu = fmi2.FMU2Model(**kw)
                self._v3 = False
            else:
                raise FmuError(f"FMU {self.path}: FMI {self.fmi_version} is not supported (2.0 or 3.0)")
        except FmuError:
            self._cleanup()
            raise
        except Exception as exc:  # noqa: BLE001
            self._cleanup()
            raise FmuError(f"FMU {self.path} ({self.name}): cannot load its binary ({exc})") from None
        self.call_count = 0
        LOADED["any"] = True
        try:
            self.fmu.instantiate()
        except Exception as exc:  # noqa: BLE001
            self._cleanup()
            raise FmuError(f"FMU {self.path} ({self.name}): instantiate failed ({exc})") from None
        self._wrap("set parameters", lambda: self._set_parameters(parameters))
        if self._v3:
            self._wrap("fmi3EnterInitializationMode", lambda: self.fmu.enterInitializationMode())
            self._wrap("fmi3ExitInitializationMode", lambda: self.fmu.exitInitializationMode())
            self._wrap("fmi3UpdateDiscreteStates", lambda: self.fmu.updateDiscreteStates())
            self._wrap("fmi3EnterContinuousTimeMode", lambda: self.fmu.enterContinuousTimeMode())
        else:
            self._wrap("fmi2SetupExperiment", lambda: self.fmu.setupExperiment(startTime=0.0))
            self._wrap("fmi2EnterInitializationMode", lambda: self.fmu.enterInitializationMode())
            self._wrap("fmi2ExitInitializationMode", lambda: self.fmu.exitInitializationMode())
            self._wrap("fmi2NewDiscreteStates", lambda: self.fmu.newDiscreteStates())
            self._wrap("fmi2EnterContinuousTimeMode", lambda: self.fmu.enterContinuousTimeMode())
        self._setup_fast_calls()

    def _wrap(self, call, fn):
        try:
            return fn()
        except FmuError:
            raise
        except Exception as exc:  # noqa: BLE001 - FMPy raises FMICallException and others
            self.terminate()
            raise FmuError(f"FMU {self.path} ({self.name}): {call} failed ({exc})") from None

    def _set_parameters(self, parameters):
        for name, value in parameters.items():
            v = self.vars.get(name)
            if v is None:
                import difflib

                close = difflib.get_close_matches(name, list(self.vars), n=3)
                raise FmuError(f"FMU {self.path} ({self.name}) has no variable {short_repr(name)}"
                               + (f"; close matches: {', '.join(close)}" if close else ""))
            vr = [v.valueReference]
            t = v.type
            if self._v3:
                if t == "Float64":
                    self.fmu.setFloat64(vr, [float(value)])
                elif t == "Boolean":
                    self.fmu.setBoolean(vr, [bool(value)])
                elif t in ("Int32", "Enumeration"):
                    self.fmu.setInt32(vr, [int(value)]) if t == "Int32" else self.fmu.setInt64(vr, [int(value)])
                else:
                    raise FmuError(f"FMU {self.path}: parameter {name} of type {t} is not supported")
            else:
                if t == "Real":
                    self.fmu.setReal(vr, [float(value)])
                elif t == "Boolean":
                    self.fmu.setBoolean(vr, [bool(value)])
                elif t in ("Integer", "Enumeration"):
                    self.fmu.setInteger(vr, [int(value)])
                else:
                    raise FmuError(f"FMU {self.path}: parameter {name} of type {t} is not supported")

    def _setup_fast_calls(self):
        f = self.fmu._functions
        c = self.fmu.component
        P = ctypes.POINTER
        self._c = c
        self._x = np.zeros(self._n)
        self._dx = np.zeros(self._n)
        self._u = np.zeros(len(self.input_vars))
        self._y = np.zeros(len(self.output_vars))
        self._xp = self._x.ctypes.data_as(P(ctypes.c_double))
        self._dxp = self._dx.ctypes.data_as(P(ctypes.c_double))
        self._up = self._u.ctypes.data_as(P(ctypes.c_double))
        self._yp = self._y.ctypes.data_as(P(ctypes.c_double))
        self._vr_in = (ctypes.c_uint32 * len(self.input_vars))(*[v.valueReference for v in self.input_vars])
        self._vr_out = (ctypes.c_uint32 * len(self.output_vars))(*[v.valueReference for v in self.output_vars])
        # the same C functions without ctypes argument conversion (argtypes): every argument is
        # passed as a prepared ctypes object, which saves about 0.8 us a call
        proto = ctypes.CFUNCTYPE(ctypes.c_int)

        def raw(name):
            return proto(ctypes.cast(f[name], ctypes.c_void_p).value)

        names = (("fmi3SetTime", "fmi3SetContinuousStates", "fmi3GetContinuousStateDerivatives", "fmi3SetFloat64",
                  "fmi3GetFloat64") if self._v3 else
                 ("fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetDerivatives", "fmi2SetReal", "fmi2GetReal"))
        set_time, set_x, get_dx, set_u, get_y = (raw(n) for n in names)
        comp = ctypes.c_void_p(c.value if isinstance(c, ctypes.c_void_p) else c)
        nx = ctypes.c_size_t(self._n)
        nu = ctypes.c_size_t(len(self.input_vars))
        ny = ctypes.c_size_t(len(self.output_vars))
        self._set_x, self._ax = set_x, (comp, self._xp, nx)
        self._get_dx, self._adx = get_dx, (comp, self._dxp, nx)
        self._set_u = set_u
        self._au = (comp, self._vr_in, nu, self._up, nu) if self._v3 else (comp, self._vr_in, nu, self._up)
        self._get_y = get_y
        self._ay = (comp, self._vr_out, ny, self._yp, ny) if self._v3 else (comp, self._vr_out, ny, self._yp)
        self._set_time, self._comp = set_time, comp
        self._t = 0.0
        # initial states from the FMU
        if self._n:
            x0 = (ctypes.c_double * self._n)()
            fn = f["fmi3GetContinuousStates"] if self._v3 else f["fmi2GetContinuousStates"]
            self.call_count += 1
            self._check(fn(c, x0, self._n), "GetContinuousStates")
            self._x0 = np.array(x0[:])
        else:
            self._x0 = np.zeros(0)

    def _check(self, status, call):
        if status > 1:
            raise FmuError(f"FMU {self.path.name} ({self.name}): {call} returned {STATUS.get(status, status)} "
                           f"at t = {self._t:.6g} s")

    # ---- Block interface -------------------------------------------------------------------------
    def initial_states(self):
        return self._x0.copy()

    def set_time(self, t):
        if t != self._t or self.call_count == 0:
            self._t = t
            st = self._set_time(self._comp, ctypes.c_double(t))
            self.call_count += 1
            if st > 1:
                self._check(st, "SetTime")

    def set_states(self, x):
        if self._n:
            self._x[:] = x
            st = self._set_x(*self._ax)
            self.call_count += 1
            if st > 1:
                self._check(st, "SetContinuousStates")

    def set_inputs(self, u):
        n = len(self._u)
        if n:
            self._u[:] = u
            st = self._set_u(*self._au)
            self.call_count += 1
            if st > 1:
                self._check(st, "SetFloat64 (inputs)" if self._v3 else "SetReal (inputs)")

    def outputs(self):
        """The output buffer (valid until the next call; the master copies it)."""
        n = len(self._y)
        st = self._get_y(*self._ay)
        self.call_count += 1
        if st > 1:
            self._check(st, "GetFloat64 (outputs)" if self._v3 else "GetReal (outputs)")
        if not math.isfinite(sum(self._y.tolist())):
            bad = [self.output_names[i] for i in range(n) if not math.isfinite(self._y[i])]
            raise FmuError(f"FMU {self.path.name} ({self.name}): {'GetFloat64' if self._v3 else 'GetReal'} "
                           f"returned non-finite outputs {', '.join(bad)} at t = {self._t:.6g} s")
        return self._y

    def derivatives(self):
        if not self._n:
            return self._dx
        st = self._get_dx(*self._adx)
        self.call_count += 1
        call = "GetContinuousStateDerivatives" if self._v3 else "GetDerivatives"
        if st > 1:
            self._check(st, call)
        if not math.isfinite(sum(self._dx.tolist())):
            raise FmuError(f"FMU {self.path.name} ({self.name}): {call} returned non-finite derivatives at "
                           f"t = {self._t:.6g} s")
        return self._dx

    def terminate(self):
        fmu = getattr(self, "fmu", None)
        if fmu is not None:
            try:
                fmu.terminate()
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass
            try:
                fmu.freeInstance()
            except Exception:  # noqa: BLE001
                pass
            self.fmu = None
        self._cleanup()

    def _cleanup(self):
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    def describe(self):
        return f"{self.name} (FMI {self.fmi_version} ME, {self.path.name})"


__all__ = ["STATUS", "LOADED", "FMU_MAX_UNPACKED_BYTES", "FMU_MAX_UNPACKED_ENV", "FMU_MAX_ENTRIES", "FMU_MAX_RATIO",
           "FMU_RATIO_MIN_BYTES", "FmuError", "fmu_unpack_limit", "check_archive", "safe_extract", "FmuBlock"]
