"""Reading an SSP archive (System Structure and Parameterization 1.0): the coupled system as `cosim run FILE.ssp`
runs it (cosim/analyses/ssp.py) and `cosim export SCENARIO --ssp FILE.ssp` writes it (cosim/analyses/ssp_export.py).

The archive is checked before anything is unpacked (at most SSP_MAX_ENTRIES entries, SSP_MAX_UNPACKED_BYTES in
all, no entry escaping its folder or compressed more than SSP_MAX_RATIO:1), unpacked into a private folder the
caller owns, and validated against the SSP schemas that FMPy ships (fmpy.ssp.ssd.read_ssd). Then its
``SystemStructure.ssd`` is read: the components (FMU files in the archive, their connectors), the connections
with their linear transformations, the units, and the parameter values of the ``.ssv`` files bound to the
system or to a component. A connection carries ``end = factor * convert(start) + offset``: the start value
converted to the end connector's unit first (the SSD's unit definitions, SSP 1.0 Section 5.3.4), then the
linear transformation. Every problem is an InputError naming the archive and the element (exit status 2).
"""

from __future__ import annotations

import stat
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

from components.io.archive import ESCAPES, OVERSIZE, RATIO, TOTAL, ArchiveRefused, check_entries, extract_entries
from components.io.errors import InputError, short_repr, short_text

SSD = "SystemStructure.ssd"
#: the scenario a run of the SSP takes its analysis settings from (time step, duration, disturbance, acoustics)
SCENARIO_RESOURCE = "resources/scenario.yaml"
NS = {"ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
SSP_MAX_ENTRIES = 1000
SSP_MAX_UNPACKED_BYTES = 2**31
SSP_MAX_RATIO = 200
SSP_RATIO_MIN_BYTES = 2**20
FMU_MAX_DESCRIPTION_BYTES = 2**28
#: the SSD's base-unit exponents (ssc:BaseUnit attributes)
BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


@dataclass
class SspConnector:
    name: str
    kind: str                  # input | output | parameter | ...
    type: str | None           # Real | Integer | Boolean | ... (None: not given)
    unit: str | None


@dataclass
class SspComponent:
    name: str
    fmu: Path                  # the unpacked FMU file
    source: str                # its path in the archive
    connectors: dict           # {name: SspConnector}
    parameters: dict = field(default_factory=dict)     # {variable: value}


@dataclass
class SspConnection:
    start: tuple               # (element, connector)
    end: tuple
    factor: float = 1.0        # end value = factor * start value + offset (unit conversion included)
    offset: float = 0.0


@dataclass
class SspSystem:
    name: str
    components: dict           # {name: SspComponent}
    connections: list          # [SspConnection]
    scenario: Path | None      # the unpacked resources/scenario.yaml, if the archive has one
    folder: Path


def _error(path, element: str, message: str) -> InputError:
    return InputError(message, file=str(path), field=element)


def check_ssp_archive(path: Path) -> list:
    """The entries of the SSP archive ``path``, checked (module docstring) before anything is unpacked."""
    try:
        st = path.stat()
    except OSError as exc:
        raise InputError(f"cannot read the SSP ({exc.strerror or exc})", file=str(path)) from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError("not a regular file", file=str(path))
    try:
        with zipfile.ZipFile(path) as z:
            infos = z.infolist()
    except (zipfile.BadZipFile, OSError, ValueError, EOFError):
        raise InputError("not an SSP archive (a zip file)", file=str(path)) from None
    if len(infos) > SSP_MAX_ENTRIES:
        raise InputError(f"{len(infos)} archive entries, more than {SSP_MAX_ENTRIES}; refused", file=str(path))
    try:
        check_entries(infos, max_ratio=SSP_MAX_RATIO, ratio_min_bytes=SSP_RATIO_MIN_BYTES,
                      max_bytes=SSP_MAX_UNPACKED_BYTES)
    except ArchiveRefused as exc:
        raise _error(path, short_repr(exc.info.filename), {
            ESCAPES: "archive entry escapes its folder; refused",
            RATIO: f"compressed more than {SSP_MAX_RATIO}:1; refused",
            TOTAL: f"the archive unpacks to more than {SSP_MAX_UNPACKED_BYTES} bytes; refused"}[exc.reason]) from None
    if SSD not in {i.filename for i in infos}:
        raise _error(path, SSD, "missing: an SSP has its system structure in SystemStructure.ssd")
    return infos


def _unpack(path: Path, infos: list, dest: Path) -> None:
    try:
        extract_entries(path, infos, dest, SSP_MAX_UNPACKED_BYTES)
    except ArchiveRefused as exc:
        raise _error(path, short_repr(exc.info.filename), {
            ESCAPES: "archive entry escapes its folder; refused",
            OVERSIZE: "unpacks to more than its header says; refused"}[exc.reason]) from None


def _validate(path: Path) -> None:
    """The SSD (and the .ssv files it binds) against the SSP 1.0 schemas FMPy ships."""
    from fmpy.ssp.ssd import read_ssd

    try:
        read_ssd(str(path), validate=True)
    except Exception as exc:  # noqa: BLE001 - lxml's syntax errors, FMPy's validation messages, missing files
        text = " ".join(str(exc).split())
        element = SSD
        if isinstance(exc, KeyError):
            element, text = "ParameterBinding", f"a bound file is not in the archive ({text})"
        elif "SystemStructureParameterValues" in text or ".ssv" in text:
            element = "ParameterValues (.ssv)"
        raise _error(path, element, f"not a valid SSP 1.0 document: {short_text(text, 400)}") from None


def _parse(path: Path, file: Path):
    from lxml import etree

    try:
        tree = etree.parse(str(file), etree.XMLParser(resolve_entities=False, no_network=True))
    except (etree.XMLSyntaxError, OSError) as exc:
        raise _error(path, file.name, f"malformed XML ({short_text(str(exc), 300)})") from None
    if tree.docinfo.doctype:
        raise _error(path, file.name, "a document type declaration (DOCTYPE) is refused")
    return tree.getroot()


def _check_fmu(path: Path, comp_name: str, source: str, fmu: Path) -> None:
    """The FMU is a zip archive whose model description is at most FMU_MAX_DESCRIPTION_BYTES, not compressed
    more than SSP_MAX_RATIO:1 (read before the FMU block's own checks, cosim/master/fmu_block.py)."""
    where = f"Component {comp_name!r}: source {short_repr(source)}"
    try:
        with zipfile.ZipFile(fmu) as z:
            info = z.getinfo("modelDescription.xml")
    except KeyError:
        raise _error(path, where, "not an FMU: it has no modelDescription.xml") from None
    except (zipfile.BadZipFile, OSError, ValueError, EOFError):
        raise _error(path, where, "not an FMU (a zip archive)") from None
    if info.file_size > FMU_MAX_DESCRIPTION_BYTES or (
            info.file_size > SSP_RATIO_MIN_BYTES and info.file_size > SSP_MAX_RATIO * max(info.compress_size, 1)):
        raise _error(path, where, f"its modelDescription.xml unpacks to {info.file_size} bytes; refused")


def _units(root) -> dict:
    """{unit name: (factor, offset, {base unit: exponent})} of the SSD's Units."""
    out = {}
    for u in root.findall("ssd:Units/ssc:Unit", NS):
        b = u.find("ssc:BaseUnit", NS)
        a = b.attrib if b is not None else {}
        dims = {k: int(a.get(k, 0)) for k in BASE_UNITS if int(a.get(k, 0))}
        out[u.get("name")] = (float(a.get("factor", 1.0)), float(a.get("offset", 0.0)), dims)
    return out


def _connectors(el) -> dict:
    out = {}
    for c in el.findall("ssd:Connectors/ssd:Connector", NS):
        kind = next((t for t in ("Real", "Integer", "Boolean", "String", "Enumeration", "Binary")
                     if c.find(f"ssc:{t}", NS) is not None), None)
        unit = c.find("ssc:Real", NS).get("unit") if kind == "Real" else None
        out[c.get("name")] = SspConnector(c.get("name"), c.get("kind"), kind, unit)
    return out


def _binding_values(path: Path, folder: Path, binding, owner: str) -> dict:
    """{parameter name: (value, unit or None)} of a ParameterBinding: its source .ssv or its inline values."""
    where = f"{owner}: ParameterBinding"
    if binding.get("prefix") or binding.find("ssd:ParameterMapping", NS) is not None:
        raise _error(path, where, "prefixes and parameter mappings are not supported: name the parameters "
                     "component.variable")
    source = binding.get("source")
    if source:
        file = (folder / source).resolve()
        if folder.resolve() not in file.parents or not file.is_file():
            raise _error(path, f"{where} source {short_repr(source)}", "not in the archive")
        root = _parse(path, file)
    else:
        source = where
        root = binding.find("ssd:ParameterValues/ssv:ParameterSet", NS)
        if root is None:
            return {}
    out = {}
    for p in root.findall("ssv:Parameters/ssv:Parameter", NS):
        for t in ("Real", "Integer", "Boolean"):
            v = p.find(f"ssv:{t}", NS)
            if v is not None:
                text = v.get("value")
                out[p.get("name")] = (float(text) if t == "Real" else int(text) if t == "Integer"
                                      else text.strip().lower() in ("true", "1"), v.get("unit"))
                break
        else:
            raise _error(path, f"{source}: Parameter {short_repr(p.get('name'))}", "only Real, Integer and Boolean "
                         "parameters are supported")
    return out


def _fmu_variables(path: Path, comp: SspComponent) -> dict:
    from fmpy import read_model_description

    try:
        md = read_model_description(str(comp.fmu), validate=False)
    except Exception as exc:  # noqa: BLE001 - any failure to read is the FMU's
        raise _error(path, f"Component {comp.name!r}: source {comp.source}",
                     f"not a readable FMU ({short_text(str(exc), 200)})") from None
    return {v.name: v for v in md.modelVariables}


def variable_unit(v) -> str | None:
    """The unit of an FMU variable (FMPy's model description): its own, or its declared type's."""
    return v.declaredType.unit if v.declaredType is not None and getattr(v.declaredType, "unit", None) else v.unit


def _check_connectors(path: Path, comp: SspComponent, parameter_units: dict) -> None:
    """Each connector is a variable of the component's FMU, of its causality and unit; so is each parameter
    value (of the FMU's unit, if the value gives one)."""
    variables = _fmu_variables(path, comp)
    for c in comp.connectors.values():
        v = variables.get(c.name)
        where = f"Component {comp.name!r}: Connector {c.name!r}"
        if v is None:
            raise _error(path, where, f"the FMU {comp.source} has no variable of this name")
        if c.kind in ("input", "output", "parameter") and v.causality != c.kind:
            raise _error(path, where, f"kind {c.kind}, but the FMU's variable is a {v.causality}")
        fmu_unit = variable_unit(v)
        if c.unit is not None and fmu_unit is not None and c.unit != fmu_unit:
            raise _error(path, where, f"unit {c.unit}, but the FMU's variable is in {fmu_unit}")
    for name in comp.parameters:
        where = f"ParameterValues: {comp.name}.{name}"
        if name not in variables:
            raise _error(path, where, f"the FMU {comp.source} has no variable of this name")
        unit, fmu_unit = parameter_units.get(name), variable_unit(variables[name])
        if unit is not None and fmu_unit is not None and unit != fmu_unit:
            raise _error(path, where, f"unit {unit}, but the FMU's variable is in {fmu_unit}")


def _conversion(path: Path, units: dict, where: str, a: str | None, b: str | None) -> tuple[float, float]:
    """(factor, offset) taking a value in unit ``a`` to unit ``b`` (SSP 1.0 unit conversion)."""
    if a == b or a is None or b is None:
        return 1.0, 0.0
    for u in (a, b):
        if u not in units:
            raise _error(path, where, f"unit {u!r} is not defined in the SSD's Units")
    fa, oa, da = units[a]
    fb, ob, db = units[b]
    if da != db:
        raise _error(path, where, f"unit mismatch: {a} and {b} are not of the same dimension")
    return fa / fb, (oa - ob) / fb          # SI = f x + o on both sides


def read_ssp(path: str | Path, folder: str | Path) -> SspSystem:
    """The system of the SSP archive ``path``, unpacked into the private folder ``folder`` (module docstring)."""
    path, folder = Path(path), Path(folder)
    infos = check_ssp_archive(path)
    _unpack(path, infos, folder)
    root = _parse(path, folder / SSD)
    for info in infos:                    # every XML document before FMPy's validation parses them
        if info.filename.lower().endswith((".ssv", ".ssm", ".ssb")):
            _parse(path, folder / info.filename)
    _validate(path)
    units = _units(root)
    system = root.find("ssd:System", NS)
    params = {}
    for b in system.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        params.update(_binding_values(path, folder, b, f"System {system.get('name')!r}"))
    components = {}
    for el in system.findall("ssd:Elements/*", NS):
        name = el.get("name")
        if el.tag != f"{{{NS['ssd']}}}Component":
            raise _error(path, f"Element {name!r}", "only components (FMUs) are supported, not nested systems")
        source = el.get("source") or ""
        fmu = (folder / source).resolve()
        if folder.resolve() not in fmu.parents or not fmu.is_file():
            raise _error(path, f"Component {name!r}: source {short_repr(source)}", "missing FMU: not in the archive")
        own = {k[len(name) + 1:]: v for k, v in params.items() if k.startswith(name + ".")}
        for b in el.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            own.update(_binding_values(path, folder, b, f"Component {name!r}"))
        _check_fmu(path, name, source, fmu)
        comp = SspComponent(name, fmu, source, _connectors(el), {k: v for k, (v, _) in own.items()})
        _check_connectors(path, comp, {k: u for k, (_, u) in own.items() if u})
        components[name] = comp
    connections = []
    for c in system.findall("ssd:Connections/ssd:Connection", NS):
        ends = [(c.get("startElement"), c.get("startConnector")), (c.get("endElement"), c.get("endConnector"))]
        where = f"Connection {ends[0][0]}.{ends[0][1]} -> {ends[1][0]}.{ends[1][1]}"
        found = []
        for (el, conn), kind in zip(ends, ("output", "input"), strict=True):
            if el is None:
                raise _error(path, where, "connections to the system's own connectors are not supported")
            if el not in components:
                raise _error(path, where, f"no component {el!r} (components: {', '.join(components)})")
            k = components[el].connectors.get(conn)
            if k is None:
                raise _error(path, where, f"component {el!r} has no connector {conn!r}")
            if k.kind != kind:
                raise _error(path, where, f"{el}.{conn} is an {k.kind}, not an {kind}")
            found.append(k)
        f, o = (1.0, 0.0) if c.get("suppressUnitConversion") == "true" else \
            _conversion(path, units, where, found[0].unit, found[1].unit)
        lt = c.find("ssc:LinearTransformation", NS)
        a, b = (float(lt.get("factor", 1.0)), float(lt.get("offset", 0.0))) if lt is not None else (1.0, 0.0)
        connections.append(SspConnection(tuple(ends[0]), tuple(ends[1]), a * f, a * o + b))
    scenario = folder / SCENARIO_RESOURCE
    return SspSystem(root.get("name") or system.get("name"), components, connections,
                     scenario if scenario.is_file() else None, folder)


__all__ = ["SSD", "SCENARIO_RESOURCE", "NS", "BASE_UNITS", "variable_unit", "SspConnector", "SspComponent",
           "SspConnection", "SspSystem", "check_ssp_archive", "read_ssp"]
