"""Build the curve-squeal FMUs into ``fmus/build/`` (FMI 3.0 Model Exchange, pythonfmu3).

Each FMU carries in its resources: its script (copied under a module name unique to the FMU,
since two FMUs whose scripts share a module name clash in one process), ``squeal_fmu_common.py``,
a copy of the ``components`` package and, for a wheel or rail, the component definition as
``definition.yaml``. The model description is post-processed: pythonfmu3 writes no
``dependencies``, so without them a master would assume every output depends on every input; the
builder adds the true dependencies (structure outputs on the states only; contact outputs on the
inputs they use) and checks the result with FMPy's validation.

The FMU binary needs a Python host (it does not link libpython): run these FMUs under FMPy from a
Python that has numpy, scipy, numba and pyyaml (``pip install -e .``).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
BUILD_DIR = HERE / "build"


def build_dir() -> Path:
    """Where FMUs are built and cached: ``COSIM_FMU_BUILD_DIR`` when set (a Dask worker's own folder,
    cosim/studies/executor.py), else fmus/build of the package."""
    return Path(os.environ.get("COSIM_FMU_BUILD_DIR") or BUILD_DIR)
SCRIPTS = {"wheel": "wheel_fmu.py", "rail": "rail_fmu.py", "contact": "contact_fmu.py"}


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", name)


def _dependencies(kind: str, vr: dict) -> dict:
    """name -> list of names it depends on, for Outputs and ContinuousStateDerivatives (the block
    contract, components/interface.py)."""
    from components import interface

    if kind in ("wheel", "rail"):
        deps = {o: ["x"] for o in interface.names(interface.STRUCTURE_OUTPUTS)}
        deps["der(x)"] = ["x", *interface.names(interface.STRUCTURE_INPUTS)]
        return deps
    return {o: list(d) for o, d in interface.CONTACT_DEPENDENCIES.items()}


def add_dependencies(xml_text: bytes, kind: str) -> bytes:
    root = ET.fromstring(xml_text)
    vr = {}
    for v in root.find("ModelVariables"):
        vr[v.get("name")] = v.get("valueReference")
    by_vr = {v: k for k, v in vr.items()}
    deps = _dependencies(kind, vr)
    for el in root.find("ModelStructure"):
        name = by_vr.get(el.get("valueReference"))
        if name in deps:
            el.set("dependencies", " ".join(vr[d] for d in deps[name]))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def build_fmu(kind: str, definition: str | Path | None = None, out_dir: str | Path = BUILD_DIR,
              name: str | None = None) -> Path:
    """Build one FMU; returns its path. ``definition``: the component file of a wheel or rail."""
    from pythonfmu3 import FmuBuilder

    if kind not in SCRIPTS:
        raise ValueError(f"kind must be one of {sorted(SCRIPTS)}")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if kind in ("wheel", "rail"):
        if definition is None:
            raise ValueError(f"a {kind} FMU needs a component definition")
        definition = Path(definition)
        stem = name or f"{kind}_{definition.stem}"
    else:
        stem = name or "contact"
    stem = _safe(stem)
    with tempfile.TemporaryDirectory(prefix="squeal_fmu_") as td:
        td = Path(td)
        src = td / "src"
        src.mkdir()
        script = src / f"squeal_{stem}.py"            # a module name unique to this FMU
        shutil.copy2(HERE / SCRIPTS[kind], script)
        project = [HERE / "squeal_fmu_common.py", REPO / "components"]
        if definition is not None:
            shutil.copy2(definition, src / "definition.yaml")
            project.append(src / "definition.yaml")
        built = FmuBuilder.build_FMU(script, dest=td / "out", project_files=project)
        final = out_dir / f"{stem}.fmu"
        part = final.with_name(f"{final.name}.{os.getpid()}.tmp")   # parallel builders never share it
        with zipfile.ZipFile(built) as zin, zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as zout:
            for item in zin.infolist():
                data = zin.read(item.filename)
                if item.filename == "modelDescription.xml":
                    data = add_dependencies(data, kind)
                zout.writestr(item, data)
        part.replace(final)                             # atomic: readers see the old or the new FMU
    return final


def build_scenario_fmus(scenario, out_dir: str | Path | None = None, roles=("wheel", "rail", "contact")) -> dict:
    """The FMUs a scenario needs (wheel, rail if any, contact; or only ``roles``), built if missing
    or older than their sources into ``out_dir`` (default :func:`build_dir`). Returns {role: path}."""
    out_dir = build_dir() if out_dir is None else out_dir
    from components.definitions import resolve_definition_path

    out = {}
    sources = [HERE / f for f in (*SCRIPTS.values(), "squeal_fmu_common.py", "builder.py")]
    sources += list((REPO / "components").rglob("*.py"))
    newest = max(p.stat().st_mtime for p in sources)
    for role in roles:
        if role == "contact":
            d = None
        else:
            dname = getattr(scenario, role).definition
            if dname is None:
                continue
            d = resolve_definition_path(dname, scenario.base_dir)
        stem = _safe(f"{role}_{d.stem}" if d is not None else "contact")
        path = Path(out_dir) / f"{stem}.fmu"
        stale = not path.exists() or path.stat().st_mtime < newest or (d is not None and
                                                                      path.stat().st_mtime < d.stat().st_mtime)
        out[role] = build_fmu(role, d, out_dir) if stale else path
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="build the curve-squeal FMUs")
    ap.add_argument("--out", default=str(BUILD_DIR))
    ap.add_argument("--wheel", action="append", default=None, help="wheel definition(s) to build")
    ap.add_argument("--rail", action="append", default=None, help="rail definition(s) to build")
    args = ap.parse_args(argv)
    from components import DATA_DIR

    wheels = args.wheel or [DATA_DIR / "class158_wheel_right.yaml", DATA_DIR / "single_mode_wheel.yaml",
                            DATA_DIR / "twin_disc_wheel_adjusted.yaml"]
    rails = args.rail or [DATA_DIR / "uic60_rail.yaml", DATA_DIR / "twin_disc_rail_adjusted.yaml"]
    for w in wheels:
        print(build_fmu("wheel", w, args.out))
    for r in rails:
        print(build_fmu("rail", r, args.out))
    print(build_fmu("contact", None, args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
