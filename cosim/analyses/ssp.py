"""`cosim run FILE.ssp`: an SSP archive's coupled system through our master (cosim/input/ssp.py reads it).

The loop is built from the SSD, not from the scenario: a block per component (its FMU from the archive, its
parameters from the .ssv), a connection per SSD connection (unit conversion and linear transformation as the
connection's gain and offset), an input no connection drives held at its FMU start value. The scenario the
archive carries (resources/scenario.yaml, written by `cosim export`) gives the analysis its settings (time step,
duration, disturbance, limit cycle, acoustics) and the signal roles of a third-party FMU (``fmu_variables``):
the components must be named wheel, rail (if any) and contact, the roles of docs/fmu-interface.md.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from components.io.errors import InputError
from cosim.analyses.time_domain import run_time_domain
from cosim.input.scenario import Scenario
from cosim.input.ssp import SCENARIO_RESOURCE, SspSystem, read_ssp
from cosim.master.blocks import STRUCTURE_INPUTS, STRUCTURE_OUTPUTS
from cosim.master.system import Connection, InterconnectedSystem

ROLES = ("wheel", "rail", "contact")


def _role_names(scenario, component: str) -> dict:
    """{role signal: FMU variable} of a component: a third-party wheel's or rail's fmu_variables, else the FMU's."""
    body = getattr(scenario, component) if component in ("wheel", "rail") else None
    return dict(body.fmu_variables) if body is not None and body.fmu is not None else {}


def check_roles(ssp: SspSystem, path) -> None:
    """The components are named by their roles: wheel, rail (if any), contact."""
    for name in ssp.components:
        if name not in ROLES:
            raise InputError(f"a component of the loop is named {', '.join(ROLES)} (the roles of "
                             "docs/fmu-interface.md)", file=str(path), field=f"Component {name!r}")
    for name in ("wheel", "contact"):
        if name not in ssp.components:
            raise InputError(f"the loop has no component {name!r}", file=str(path), field="System")


def ssp_loop(ssp: SspSystem, scenario, path) -> tuple[InterconnectedSystem, list]:
    """The loop of the SSP's components and connections (module docstring), and its FMU files."""
    from cosim.master.fmu_block import FmuBlock

    check_roles(ssp, path)
    blocks, roles = [], {}
    try:
        for name, comp in ssp.components.items():
            names = _role_names(scenario, name)
            roles[name] = {v: k for k, v in names.items()}
            block = FmuBlock(name, comp.fmu, comp.parameters, names=names or None)
            blocks.append(block)
            missing = [r for r in (*STRUCTURE_INPUTS, *STRUCTURE_OUTPUTS) if name != "contact"
                       and r not in (*block.input_names, *block.output_names)]
            if missing:
                raise InputError(f"its FMU {comp.source} has no signal for the roles {', '.join(missing)} (a "
                                 f"third-party FMU's names map to the roles by the scenario's {name}.fmu_variables)",
                                 file=str(path), field=f"Component {name!r}")
        conns, driven = [], set()
        for c in ssp.connections:
            src = f"{c.start[0]}.{roles[c.start[0]].get(c.start[1], c.start[1])}"
            dst = f"{c.end[0]}.{roles[c.end[0]].get(c.end[1], c.end[1])}"
            conns.append(Connection(src, dst, c.factor, c.offset))
            driven.add(dst)
        fixed = {f"{b.name}.{n}": float(v.start) if v.start not in (None, "") else 0.0     # the FMU's start value
                 for b in blocks for n, v in zip(b.input_names, b.input_vars, strict=True)
                 if f"{b.name}.{n}" not in driven}
        system = InterconnectedSystem(blocks, conns, fixed, name=ssp.name or scenario.title)
    except BaseException:
        for b in blocks:
            b.terminate()
        raise
    return system, [c.fmu for c in ssp.components.values()]


def run_ssp(path: str | Path, out_dir, blocks: str | None = None, **options) -> dict:
    """`cosim run FILE.ssp` into ``out_dir`` (module docstring); ``options`` as run_time_domain's."""
    path = Path(path)
    if blocks == "native":
        raise InputError("an SSP runs its FMUs: --native does not apply", field="--native")
    folder = Path(tempfile.mkdtemp(prefix="cosim-ssp-"))
    try:
        ssp = read_ssp(path, folder)
        check_roles(ssp, path)
        if ssp.scenario is None:
            raise InputError(f"no {SCENARIO_RESOURCE}: `cosim run` takes the analysis settings from the scenario "
                             "the SSP carries (`cosim export SCENARIO --ssp FILE` writes it)", file=str(path),
                             field=SCENARIO_RESOURCE)
        scenario = Scenario.load(ssp.scenario)
        for body in ("wheel", "rail"):          # the scenario's own FMU is the SSD's (not a file outside the archive)
            own = scenario.fmu_file(body)
            comp = ssp.components.get(body)
            if own is not None and (comp is None or Path(own).resolve() != comp.fmu):
                raise InputError(f"names {getattr(scenario, body).fmu}, not the SSD's {body} component's FMU",
                                 file=str(path), field=f"{SCENARIO_RESOURCE}: {body}.fmu")

        def build(sc, _blocks):
            return ssp_loop(ssp, sc, path)

        return run_time_domain(scenario, out_dir, blocks="fmu", build=build, **options)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


__all__ = ["ROLES", "check_roles", "ssp_loop", "run_ssp"]
