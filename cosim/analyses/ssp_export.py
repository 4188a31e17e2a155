"""`cosim export SCENARIO --ssp FILE.ssp`: the scenario's coupled system as an SSP 1.0 archive.

The archive holds ``SystemStructure.ssd`` (a component per FMU: wheel, rail if any, contact; their connectors with
the FMUs' units; the connections of the loop, cosim/master/assembly.py's standard_connections, the sign flip of
the forces into the wheel as a linear transformation of factor -1; the units' definitions, so that a tool
converts between a third-party FMU's units and ours itself), the FMUs under ``resources/``, the FMUs'
parameter values as ``resources/parameters.ssv`` (bound to the system: names ``component.variable``), and the
scenario as ``resources/scenario.yaml`` with its wheel and rail definitions (for `cosim run FILE.ssp`: the
analysis settings; other tools ignore it). Only a one-patch loop of FMUs is exported (a second contact patch
needs native wheel and rail blocks).
"""

from __future__ import annotations

import datetime
import os
import tempfile
import zipfile
from pathlib import Path

import yaml

from components.io.errors import InputError
from cosim.analyses.time_domain import scenario_fmu_paths
from cosim.input.ssp import BASE_UNITS, NS, SCENARIO_RESOURCE, SSD, variable_unit
from cosim.master.assembly import (
    contact_fmu_parameters,
    has_rail_block,
    rail_fmu_parameters,
    standard_connections,
    wheel_fmu_parameters,
)
from cosim.version import __version__

PARAMETERS_RESOURCE = "resources/parameters.ssv"
#: FMI variable types -> SSP connector and parameter types
SSP_TYPES = {"Real": "Real", "Float64": "Real", "Float32": "Real", "Integer": "Integer", "Int32": "Integer",
             "Int64": "Integer", "Enumeration": "Integer", "Boolean": "Boolean"}


def _parameters(scenario, role: str) -> dict:
    body = getattr(scenario, role) if role in ("wheel", "rail") else None
    if body is not None and body.fmu is not None:          # a third-party FMU: its own parameters
        return dict(body.fmu_parameters)
    return {"wheel": wheel_fmu_parameters, "rail": rail_fmu_parameters,
            "contact": contact_fmu_parameters}[role](scenario)


def _names(scenario, role: str) -> dict:
    body = getattr(scenario, role) if role in ("wheel", "rail") else None
    return dict(body.fmu_variables) if body is not None and body.fmu is not None else {}


def _element(parent, tag: str, ns: str = "ssd", **attrs):
    from lxml import etree

    return etree.SubElement(parent, f"{{{NS[ns]}}}{tag}", {k: str(v) for k, v in attrs.items()})


def _value_text(t: str, value) -> str:
    if t == "Real":
        return repr(float(value))
    if t == "Boolean":
        return "true" if value else "false"
    return str(int(value))


def ssd_and_ssv(scenario, fmu_paths: dict) -> tuple[bytes, bytes]:
    """The SSD and the .ssv of the loop of FMUs ``fmu_paths`` {role: file}."""
    from fmpy import read_model_description
    from lxml import etree

    has_rail = has_rail_block(scenario)
    roles = [r for r in ("wheel", "rail", "contact") if r in fmu_paths]
    conns, _ = standard_connections(has_rail)
    used = {}                      # {role: {variable: (kind, type, unit)}}
    unit_defs = {}
    params = {}
    for role in roles:
        md = read_model_description(str(fmu_paths[role]), validate=False)
        variables = {v.name: v for v in md.modelVariables}
        for u in md.unitDefinitions or []:
            unit_defs.setdefault(u.name, u)
        used[role] = {}
        for v in md.modelVariables:
            if v.causality in ("input", "output"):
                used[role][v.name] = (v.causality, SSP_TYPES.get(v.type, "Real"), variable_unit(v))
        for name, value in _parameters(scenario, role).items():
            v = variables.get(name)
            if v is None:
                raise InputError(f"the FMU {fmu_paths[role]} has no parameter {name!r}", field=f"{role}.fmu_parameters")
            t = SSP_TYPES.get(v.type)
            if t is None:
                raise InputError(f"parameter {name!r} of type {v.type} cannot be written to an SSP",
                                 field=f"{role}.fmu_parameters")
            used[role][name] = ("parameter", t, variable_unit(v) if t == "Real" else None)
            params[f"{role}.{name}"] = (t, value, variable_unit(v) if t == "Real" else None)

    root = etree.Element(f"{{{NS['ssd']}}}SystemStructureDescription", nsmap={"ssd": NS["ssd"], "ssc": NS["ssc"]},
                         version="1.0", name=scenario.title or "cosim",
                         generationTool=f"curve-squeal cosim {__version__}",
                         generationDateAndTime=datetime.datetime.now(datetime.UTC).strftime(
                             "%Y-%m-%dT%H:%M:%SZ"))
    system = _element(root, "System", name="loop", description="wheel, rail and contact (Figure 5-5)")
    bindings = _element(system, "ParameterBindings")
    _element(bindings, "ParameterBinding", source=PARAMETERS_RESOURCE)
    elements = _element(system, "Elements")
    for role in roles:
        comp = _element(elements, "Component", name=role, source=f"resources/{role}.fmu",
                        type="application/x-fmu-sharedlibrary")
        cs = _element(comp, "Connectors")
        for name, (kind, t, unit) in used[role].items():
            c = _element(cs, "Connector", name=name, kind=kind)
            _element(c, t, "ssc", **({"unit": unit} if unit else {}))
    links = _element(system, "Connections")
    names = {r: _names(scenario, r) for r in roles}
    for c in conns:
        (sb, ss), (tb, ts) = c.source.split(".", 1), c.target.split(".", 1)
        link = _element(links, "Connection", startElement=sb, startConnector=names[sb].get(ss, ss),
                        endElement=tb, endConnector=names[tb].get(ts, ts))
        if c.gain != 1.0 or c.offset != 0.0:
            _element(link, "LinearTransformation", "ssc", factor=repr(float(c.gain)), offset=repr(float(c.offset)))
    units = _element(root, "Units")
    wanted = {u for r in roles for (_, _, u) in used[r].values() if u}
    for name in sorted(wanted):
        u = unit_defs.get(name)
        if u is None:
            raise InputError(f"the unit {name!r} of an FMU of the loop has no UnitDefinition: the SSP could not say "
                             "what it is", field="fmu")
        b = u.baseUnit
        attrs = {k: int(getattr(b, k) or 0) for k in BASE_UNITS if b is not None and int(getattr(b, k) or 0)}
        if b is not None and b.factor not in (None, 1.0):
            attrs["factor"] = repr(float(b.factor))
        if b is not None and b.offset not in (None, 0.0):
            attrs["offset"] = repr(float(b.offset))
        _element(_element(units, "Unit", "ssc", name=name), "BaseUnit", "ssc", **attrs)
    td = scenario.time_domain
    _element(root, "DefaultExperiment", startTime=0.0, stopTime=repr(float(td.duration_s)))

    ssv = etree.Element(f"{{{NS['ssv']}}}ParameterSet", nsmap={"ssv": NS["ssv"], "ssc": NS["ssc"]}, version="1.0",
                        name="scenario")
    ps = _element(ssv, "Parameters", "ssv")
    for name, (t, value, unit) in params.items():
        p = _element(ps, "Parameter", "ssv", name=name)
        _element(p, t, "ssv", value=_value_text(t, value), **({"unit": unit} if unit else {}))
    if wanted:
        su = _element(ssv, "Units", "ssv")
        for u in units:
            su.append(etree.fromstring(etree.tostring(u)))
    return (etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True),
            etree.tostring(ssv, xml_declaration=True, encoding="UTF-8", pretty_print=True))


def _scenario_resources(scenario, fmu_paths: dict) -> dict:
    """{archive name: bytes}: the scenario (its definitions and FMUs named as the archive has them) and its
    definitions."""
    from components.structures.definitions import resolve_definition_path

    doc = yaml.safe_load(yaml.safe_dump(scenario.document))
    out = {}
    for body in ("wheel", "rail"):
        section = doc.setdefault(body, {}) or {}
        name = getattr(scenario, body).definition
        if name is not None:
            p = resolve_definition_path(name, scenario.base_dir)
            section["definition"] = f"definitions/{p.name}"
            out[f"resources/definitions/{p.name}"] = p.read_bytes()
        if getattr(scenario, body).fmu is not None:
            section["fmu"] = f"{body}.fmu"
    doc.setdefault("time_domain", {})["blocks"] = "fmu"
    text = ("# The scenario of this SSP (`cosim export`): the settings `cosim run FILE.ssp` analyses its loop with;\n"
            "# the loop itself is SystemStructure.ssd's.\n" + yaml.safe_dump(doc, sort_keys=False))
    out[SCENARIO_RESOURCE] = text.encode()
    return out


def export_ssp(scenario, target: str | Path) -> dict:
    """Write the SSP of ``scenario`` to ``target`` (module docstring); returns {archive name: size}."""
    target = Path(target)
    if len(scenario.patches()) > 1:
        raise scenario.input_error(("contact", "second_patch"), "a second contact patch needs native wheel and rail "
                                   "blocks: only a loop of FMUs is exported as an SSP")
    paths = scenario_fmu_paths(scenario, dict.fromkeys(("wheel", "rail", "contact"), "fmu"))
    ssd, ssv = ssd_and_ssv(scenario, paths)
    entries = {SSD: ssd, PARAMETERS_RESOURCE: ssv, **_scenario_resources(scenario, paths)}
    files = {f"resources/{role}.fmu": Path(p) for role, p in paths.items()}
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".ssp-", dir=target.parent)
        os.close(fd)
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            for name, data in entries.items():
                z.writestr(name, data)
            for name, p in files.items():
                z.write(p, name)
        os.replace(tmp, target)
    except OSError as exc:
        raise InputError(f"cannot write the SSP ({exc.strerror or exc})", field="--ssp", file=str(target)) from None
    sizes = {k: len(v) for k, v in entries.items()}
    sizes.update({k: p.stat().st_size for k, p in files.items()})
    return sizes


__all__ = ["PARAMETERS_RESOURCE", "SSP_TYPES", "ssd_and_ssv", "export_ssp"]
