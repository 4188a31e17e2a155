"""`cosim fmus check FMU --role wheel|rail|contact`: does an FMU meet docs/fmu-interface.md?

Reports the FMI version and interface, then one problem per line: missing variables (after the
optional role -> name mapping), wrong causality or variability, units that are not convertible to
the role's SI unit, direct feedthrough where none is allowed, failure to instantiate, and a quick
dynamic check: the point mobilities from a short impulse response must be passive (Re Y >= 0). A
wheel's declared mode labels (cosim/master/fmu_modes.py) are read and reported.

The role -> name mapping comes from ``--map ROLE=NAME`` options and/or ``--map-file`` (:func:`read_map_file`):
a YAML mapping as a scenario's ``wheel.fmu_variables``, or a scenario file itself, whose ``wheel`` (or
``rail``) ``fmu_variables`` is taken.
"""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import numpy as np

from components.io.errors import InputError, short_repr
from components.io.yamlio import read_yaml
from cosim.master.blocks import (
    CONTACT_INPUTS,
    CONTACT_OUTPUTS,
    CONTACT_UNITS,
    STRUCTURE_INPUTS,
    STRUCTURE_OUTPUTS,
    STRUCTURE_UNITS,
)
from cosim.master.fmu_block import FmuBlock, FmuError, check_archive

SI_DIMS = {"N": {"kg": 1, "m": 1, "s": -2}, "N.m": {"kg": 1, "m": 2, "s": -2}, "m/s": {"m": 1, "s": -1},
           "rad/s": {"rad": 1, "s": -1}, "m": {"m": 1}, "1": {}, "1/m": {"m": -1}}


def _dims_of(block: FmuBlock, unit: str | None):
    if unit is None:
        return None
    dims = block.unit_dimensions(unit)
    return dims if dims is not None else SI_DIMS.get(unit)


def role_names(role: str) -> tuple:
    """The roles (variables of docs/fmu-interface.md) of an FMU of ``role``."""
    if role in ("wheel", "rail"):
        return (*STRUCTURE_INPUTS, *STRUCTURE_OUTPUTS)
    return (*CONTACT_INPUTS, *CONTACT_OUTPUTS)


def read_map_file(path, role: str) -> dict:
    """{role: FMU variable name} from a YAML file: either that mapping itself (as a scenario's
    ``wheel.fmu_variables``), or a scenario (a mapping with a ``wheel`` or ``rail`` section), whose
    ``<role>.fmu_variables`` is taken as written in that file. Errors name the file, line and field."""
    doc = read_yaml(path)
    data, where = doc.data, ()
    if not isinstance(data, dict):
        raise doc.error((), "a mapping of role: FMU variable name (or a scenario file) is expected")
    if "wheel" in data or "rail" in data:               # a scenario file
        if role == "contact":
            raise doc.error((), "a scenario names no contact FMU variables: give a mapping file for --role contact")
        section = data.get(role)
        if not isinstance(section, dict) or "fmu_variables" not in section:
            raise doc.error((role,), f"this scenario has no {role}.fmu_variables to check the FMU with")
        data, where = section["fmu_variables"], (role, "fmu_variables")
        if not isinstance(data, dict):
            raise doc.error(where, "a mapping of role: FMU variable name is expected")
    roles = role_names(role)
    out = {}
    for k, v in data.items():
        if k not in roles:
            raise doc.error(where + (k,), f"not a role of the {role} interface (docs/fmu-interface.md: "
                                          f"{', '.join(roles)})")
        if not isinstance(v, str) or not v.strip():
            raise doc.error(where + (k,), f"the FMU's variable name (text) is expected, got {short_repr(v)}")
        out[k] = v.strip()
    return out


def mapping_from_options(role: str, map_file=None, maps=()) -> dict:
    """The role -> name mapping of `cosim fmus check`: ``--map-file``'s, then each ``--map ROLE=NAME``
    (which overrides the file's entry for that role)."""
    names = read_map_file(map_file, role) if map_file else {}
    for m in maps or ():
        if "=" not in m:
            raise InputError(f"--map needs ROLE=NAME (got {short_repr(m)})", field="--map")
        k, v = m.split("=", 1)
        names[k.strip()] = v.strip()
    return names


def check_fmu(path, role: str, names: dict | None = None, dynamic: bool = True) -> tuple[list[str], list[str]]:
    """Returns (information lines, problem lines)."""
    from fmpy import read_model_description

    info, problems = [], []
    p = Path(path)
    if p.exists() and not p.is_file():
        return info, [f"cannot read the model description: {p} is not a regular file"]
    if p.is_file() and zipfile.is_zipfile(p):
        try:
            check_archive(p)                # sizes, compression ratios, paths: before anything is read
        except FmuError as exc:
            return info, [str(exc)]
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:  # noqa: BLE001
        return info, [f"cannot read the model description: {exc}"]
    info.append(f"FMI {md.fmiVersion}; Model Exchange: {'yes' if md.modelExchange else 'no'}; "
                f"Co-Simulation: {'yes' if md.coSimulation else 'no'}; model {md.modelName}")
    if md.modelExchange is None:
        problems.append("no Model-Exchange interface: the master integrates FMUs itself")
        return info, problems
    names = dict(names or {})
    if role in ("wheel", "rail"):
        need_in, need_out, units = STRUCTURE_INPUTS, STRUCTURE_OUTPUTS, STRUCTURE_UNITS
    else:
        need_in, need_out, units = CONTACT_INPUTS, CONTACT_OUTPUTS, CONTACT_UNITS
    by_name = {v.name: v for v in md.modelVariables}
    roles_of = {}
    for r in (*need_in, *need_out):
        roles_of.setdefault(names.get(r, r), []).append(r)
    for fmu_name, roles in roles_of.items():
        if len(roles) > 1:
            problems.append(f"{fmu_name}: mapped to {len(roles)} roles ({', '.join(roles)}); each role needs its own "
                            "variable")
    for r in (*need_in, *need_out):
        fmu_name = names.get(r, r)
        v = by_name.get(fmu_name)
        want = "input" if r in need_in else "output"
        if v is None:
            problems.append(f"missing {want} {fmu_name}" + (f" (role {r})" if fmu_name != r else ""))
            continue
        if v.causality != want:
            problems.append(f"{fmu_name}: causality {v.causality}, expected {want}")
        if v.variability not in ("continuous", None):
            problems.append(f"{fmu_name}: variability {v.variability}, expected continuous")
        if v.type not in ("Real", "Float64"):
            problems.append(f"{fmu_name}: type {v.type}, expected Real/Float64")
        if getattr(v, "dimensions", None):
            problems.append(f"{fmu_name}: an array ({len(v.dimensions)} dimension(s)); each role is one scalar "
                            "variable")
    problems = list(dict.fromkeys(problems))        # a variable mapped to several roles: say each problem once
    mapped = {names.get(r, r) for r in (*need_in, *need_out)}
    extra = [v.name for v in md.modelVariables if v.causality in ("input", "output") and v.name not in mapped]
    if extra:
        info.append("extra inputs/outputs (ignored by the master; extra inputs are held at 0): " + ", ".join(extra))
    if problems:
        return info, problems
    try:
        b = FmuBlock(role, path, {}, names=names)
    except FmuError as exc:
        return info, [f"does not instantiate: {exc}"]
    try:
        for r in (*need_in, *need_out):
            u = b.units.get(r)
            want = units[r]
            dims = _dims_of(b, u)
            if u is None:
                info.append(f"{names.get(r, r)}: no unit declared, taken as {want}")
            elif dims is None:
                problems.append(f"{names.get(r, r)}: unit {u} is not defined (no UnitDefinitions entry)")
            elif dims != SI_DIMS[want]:
                problems.append(f"{names.get(r, r)}: unit {u} is not convertible to {want}")
            else:
                f, o = b.si_transform(r)
                if f != 1.0 or o != 0.0:
                    info.append(f"{names.get(r, r)}: {u} converted to {want} (x {f:g})")
        if role in ("wheel", "rail"):
            ft = b.feedthrough()
            for i, o in enumerate(b.output_names):
                if o in need_out and ft[i].any():
                    ins = [b.input_names[k] for k in np.flatnonzero(ft[i])]
                    problems.append(f"{names.get(o, o)}: direct feedthrough from {', '.join(ins)} "
                                    "(declare ModelStructure dependencies on the states only)")
            info.append(f"{b.n_states} continuous states")
            if role == "wheel":
                problems += _declared_modes(path, info)
            if dynamic and not problems:
                problems += _passivity(b)
    finally:
        b.terminate()
    return info, problems


def _declared_modes(path, info: list) -> list[str]:
    """The mode labels a wheel FMU declares (docs/fmu-interface.md, Mode labels): an info line, or the problem."""
    from cosim.master.fmu_modes import declared_modes

    try:
        modes, where = declared_modes(path)
    except InputError as exc:
        return [f"mode labels: {exc}"]
    if modes:
        info.append(f"mode labels: {len(modes)} declared in {where}")
    else:
        info.append("mode labels: none declared; they will be matched to wheel.definition by the modeshape at the "
                    "contact")
    return []


def _passivity(b: FmuBlock) -> list[str]:
    """Point mobilities from the response to a short force pulse in each direction must be passive.

    Lightly damped modes ring far longer than any affordable record, so the response is weighted by
    exp(-alpha t) (alpha = 8 / record length): its transform is Y(s) at s = alpha + j omega, and a
    passive (positive-real) mobility keeps Re Y >= 0 there."""
    import warnings

    from cosim.master.integrators import RK4
    from cosim.master.manipulators import ForcePulse
    from cosim.master.observers import Recorder
    from cosim.master.system import InterconnectedSystem

    out = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        system = InterconnectedSystem([b], [], name="check")
    h, tau, dur, f0 = 1e-5, 1e-4, 0.2, 1.0
    for r, vel in zip(STRUCTURE_INPUTS, STRUCTURE_OUTPUTS[:4], strict=True):
        rec = Recorder()
        RK4(h).run(system, b.initial_states(), 0.0, dur, h, [rec], [ForcePulse(f"{b.name}.{r}", f0, 0.0, tau)])
        system.set_extra_input(f"{b.name}.{r}", 0.0)
        t, y, _ = rec.result()
        v = y[:, system.signal_index(f"{b.name}.{vel}")]
        if not np.all(np.isfinite(v)):
            out.append(f"response to {r} is not finite")
            continue
        alpha = 8.0 / dur
        n = 1 << int(math.ceil(math.log2(len(v) * 4)))
        freq = np.fft.rfftfreq(n, h)
        vf = np.fft.rfft(v * np.exp(-alpha * t), n) * h
        s_ = alpha + 2j * np.pi * freq
        ff = f0 * (1 - np.exp(-s_ * tau)) / s_
        band = (freq > 5.0) & (freq < 5000.0)
        ymob = vf[band] / ff[band]
        scale = np.max(np.abs(ymob)) if len(ymob) else 0.0
        if scale == 0.0:
            continue
        worst = float(np.min(ymob.real) / scale)
        if worst < -0.05:
            k = int(np.argmin(ymob.real))
            out.append(f"point mobility {vel}/{r} is not passive: Re Y = {ymob[k].real:.3g} at "
                       f"{freq[band][k]:.0f} Hz ({-100 * worst:.0f} % of its peak)")
    return out


__all__ = ["SI_DIMS", "role_names", "read_map_file", "mapping_from_options", "check_fmu"]
