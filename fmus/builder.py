"""Build the curve-squeal FMUs (FMI 3.0 Model Exchange, pythonfmu3), into the user's cache folder.

Each FMU carries in its resources: its script (copied under a module name unique to the FMU,
since two FMUs whose scripts share a module name clash in one process), ``squeal_fmu_common.py``,
a copy of the ``components`` package and, for a wheel or rail, the component definition as
``definition.yaml``. The model description is post-processed: pythonfmu3 writes no
``dependencies``, so without them a master would assume every output depends on every input; the
builder adds the true dependencies (structure outputs on the states only; contact outputs on the
inputs they use) and checks the result with FMPy's validation.

The cache (:func:`cached_fmu`, :func:`build_scenario_fmus`) is the private folder ``fmus/`` of the
user's cache (components/io/cache.py; ``COSIM_FMU_BUILD_DIR`` overrides it, as a Dask worker does,
cosim/studies/executor.py). An FMU there is keyed by the content of everything that goes into it
(:func:`fmu_key`): its name is ``<role>_<definition stem>_<key>.fmu`` and a manifest beside it,
written after the FMU, holds the key and the FMU's SHA-256. Every reuse checks the FMU against its
manifest; an FMU without a valid manifest, or whose bytes differ, is never loaded: it is rebuilt
(with a warning). Builds are atomic (a temporary file renamed into place) and, where file locks
exist, one process at a time builds a key while the others wait and reuse it.

On Linux the FMU's binary is a small loader (fmus/native_loader.py, fmus/native/fmu_loader.c, compiled
here with the C compiler) beside pythonfmu3's binary: it starts the building interpreter (recorded in
``resources/python_runtime.txt``; ``SQUEAL_FMU_PYTHON`` and ``SQUEAL_FMU_LIBPYTHON`` override it) in a
host without Python, so any FMI 3.0 importer can load the FMU, and it works around pythonfmu3's
heap corruption at exit. The target machine needs that Python with numpy, scipy, numba and pyyaml
(``pip install -e .``; docs/fmu-interface.md). Without a compiler, Python headers or a shared
libpython the builder warns and ships pythonfmu3's binary alone: the FMU then loads in Python hosts
only (FMPy, our master).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import re
import shutil
import stat
import sys
import tempfile
import warnings
import zipfile
from contextlib import contextmanager
from functools import cache
from pathlib import Path
from xml.etree import ElementTree as ET

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
COMPONENTS = REPO / "components"
#: the folder of the built FMUs when set (a Dask worker's own private folder); else the user's cache
ENV = "COSIM_FMU_BUILD_DIR"
#: what `cosim fmus build` and `python -m fmus.builder` build by default (shipped definitions)
DEFAULT_WHEELS = ("class158_wheel_right", "single_mode_wheel", "twin_disc_wheel_adjusted", "twin_disc_wheel_original")
DEFAULT_RAILS = ("uic60_rail", "twin_disc_rail_adjusted", "twin_disc_rail_original")


class FmuCacheWarning(UserWarning):
    """A cached FMU did not match its manifest (or had none) and was rebuilt."""


class FmuLoaderWarning(UserWarning):
    """The loader could not be built here: the FMU loads in Python hosts only."""


def build_dir() -> Path:
    """The private folder of the built FMUs: ``COSIM_FMU_BUILD_DIR`` when set (a Dask worker's own
    folder, cosim/studies/executor.py), else ``fmus/`` of the user's cache folder; created 0700 and
    checked (components/io/cache.py: CacheFolderError if it is not private)."""
    from components.io.cache import cache_folder, private_folder

    env = os.environ.get(ENV)
    return private_folder(Path(env).expanduser()) if env else cache_folder("fmus")


SCRIPTS = {"wheel": "wheel_fmu.py", "rail": "rail_fmu.py", "contact": "contact_fmu.py"}


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", name)


def _dependencies(kind: str) -> dict:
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
    deps = _dependencies(kind)
    for el in root.find("ModelStructure"):
        name = by_vr.get(el.get("valueReference"))
        if name in deps:
            el.set("dependencies", " ".join(vr[d] for d in deps[name]))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _component_files() -> list[tuple[str, Path]]:
    """The files of the ``components`` package copied into every FMU: (path relative to it, file),
    sorted; no __pycache__ and no compiled files."""
    out = []
    for folder, dirs, names in os.walk(COMPONENTS):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for n in names:
            f = Path(folder) / n
            if not n.endswith((".pyc", ".pyo")) and f.is_file():
                out.append((f.relative_to(COMPONENTS).as_posix(), f))
    return sorted(out)


@cache
def _tool_key() -> str:
    """The part of every FMU's key that does not depend on its definition: the FMU scripts,
    squeal_fmu_common.py, this builder, every file of components/ copied into the FMU, the
    pythonfmu3 version (its binaries and Python files go into the FMU), the Python version and the
    platform, the loader's source and the runtime it records (fmus/native_loader.py). Read once per
    process."""
    from importlib.metadata import version

    from fmus.native_loader import loader_key

    h = hashlib.sha256()
    for rel, f in [(n, HERE / n) for n in (*sorted(SCRIPTS.values()), "squeal_fmu_common.py", "builder.py")] + \
            [(f"components/{r}", f) for r, f in _component_files()]:
        h.update(rel.encode() + b"\0" + hashlib.sha256(f.read_bytes()).digest())
    h.update(f"pythonfmu3 {version('pythonfmu3')}\0python {sys.implementation.cache_tag} {platform.python_version()}"
             f"\0{sys.platform} {platform.machine()}".encode())
    h.update(loader_key())
    return h.hexdigest()


def fmu_key(kind: str, definition: str | Path | None = None) -> str:
    """The content key of an FMU: its role, the bytes of its definition (not its name or date) and
    :func:`_tool_key`. Two definitions of one name in two folders have two keys; one changed byte
    changes the key."""
    if kind not in SCRIPTS:
        raise ValueError(f"kind must be one of {sorted(SCRIPTS)}")
    d = hashlib.sha256(Path(definition).read_bytes()).hexdigest() if definition is not None else "-"
    return hashlib.sha256(f"{kind}\0{d}\0{_tool_key()}".encode()).hexdigest()


def build_fmu(kind: str, definition: str | Path | None = None, out_dir: str | Path | None = None,
              name: str | None = None) -> Path:
    """Build one FMU into ``out_dir`` (default :func:`build_dir`), replacing a file of that name
    atomically; returns its path. ``definition``: the component file of a wheel or rail. No cache:
    :func:`cached_fmu` reuses a verified build."""
    from pythonfmu3 import FmuBuilder

    if kind not in SCRIPTS:
        raise ValueError(f"kind must be one of {sorted(SCRIPTS)}")
    out_dir = build_dir() if out_dir is None else Path(out_dir)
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
        components = td / "components"                # a clean copy: the files of the key, no caches
        for rel, f in _component_files():
            (components / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, components / rel)
        project = [HERE / "squeal_fmu_common.py", components]
        if definition is not None:
            shutil.copy2(definition, src / "definition.yaml")
            project.append(src / "definition.yaml")
        built = FmuBuilder.build_FMU(script, dest=td / "out", project_files=project)
        final = out_dir / f"{stem}.fmu"
        fd, part = tempfile.mkstemp(prefix=f".{final.name}.", suffix=".part", dir=out_dir)  # never shared
        try:
            with os.fdopen(fd, "wb") as fh, zipfile.ZipFile(built) as zin, \
                    zipfile.ZipFile(fh, "w", zipfile.ZIP_DEFLATED) as zout:
                loader = _loader_files(zin, td / "loader")
                for item in zin.infolist():
                    data = zin.read(item.filename)
                    if item.filename == "modelDescription.xml":
                        data = add_dependencies(data, kind)
                    if item.filename in loader:           # pythonfmu3's binary: renamed, the loader in its place
                        zout.writestr(_entry(loader[item.filename][0], item), data, zipfile.ZIP_DEFLATED)
                        data = loader[item.filename][1]
                    zout.writestr(item, data)
                if loader:
                    from fmus.native_loader import RUNTIME_FILE, runtime_record

                    zout.writestr(_entry(f"resources/{RUNTIME_FILE}", zin.getinfo("modelDescription.xml")),
                                  runtime_record(), zipfile.ZIP_DEFLATED)
            os.chmod(part, 0o644)
            os.replace(part, final)                    # atomic: readers see the old or the new FMU
        except BaseException:
            Path(part).unlink(missing_ok=True)
            raise
    return final


def _entry(name: str, like: zipfile.ZipInfo) -> zipfile.ZipInfo:
    """A zip entry ``name`` with the date and attributes of ``like`` (written deflated: the zip's default)."""
    info = zipfile.ZipInfo(name, like.date_time)
    info.external_attr = like.external_attr
    return info


def _loader_files(fmu: zipfile.ZipFile, work: Path) -> dict:
    """{pythonfmu3's Linux binary in ``fmu``: (its new name, the loader's bytes)}; empty, with a
    :class:`FmuLoaderWarning`, when the loader cannot be built here (fmus/native_loader.py)."""
    from fmus.native_loader import REAL_SUFFIX, build_loader, loader_problem

    ident = ET.fromstring(fmu.read("modelDescription.xml")).find("ModelExchange").get("modelIdentifier")
    binary = f"binaries/x86_64-linux/{ident}.so"
    if platform.machine() not in ("x86_64", "AMD64") or binary not in fmu.namelist():
        return {}
    problem = loader_problem()
    if problem:
        warnings.warn(f"{ident}: no loader in the FMU ({problem}): it loads in Python hosts only (FMPy, the "
                      "master), not in a C importer", FmuLoaderWarning, stacklevel=3)
        return {}
    out = build_loader(ident, work / f"{ident}.so", work)
    return {binary: (f"binaries/x86_64-linux/{ident}{REAL_SUFFIX}", out.read_bytes())}


def _sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _regular(path: Path) -> bool:
    try:
        return stat.S_ISREG(os.lstat(path).st_mode)
    except OSError:
        return False


def verify_cached(fmu: Path, key: str) -> str | None:
    """None if ``fmu`` is a regular file whose manifest (``<fmu>.json`` beside it) holds ``key`` and
    the FMU's SHA-256; else what is wrong."""
    manifest = fmu.with_name(fmu.name + ".json")
    if not _regular(fmu):
        return "no FMU" if not os.path.lexists(fmu) else "not a regular file"
    if not _regular(manifest):
        return "no manifest"
    try:
        m = json.loads(manifest.read_text())
    except (OSError, ValueError):
        return "an unreadable manifest"
    if not isinstance(m, dict) or m.get("key") != key:
        return "a manifest of another key"
    if m.get("sha256") != _sha256_file(fmu):
        return "content that differs from its manifest's SHA-256"
    return None


@contextmanager
def _locked(path: Path):
    """An exclusive lock on ``path`` (POSIX flock; none elsewhere: the atomic renames still hold)."""
    try:
        import fcntl
    except ImportError:
        yield
        return
    fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def cached_fmu(kind: str, definition: str | Path | None = None, cache_dir: str | Path | None = None) -> Path:
    """The FMU of ``kind`` for ``definition`` from the cache folder (default :func:`build_dir`; a
    given one is checked private too), built if missing; every reuse is verified against its manifest
    and an FMU that does not match is rebuilt, never loaded."""
    from components.io.cache import private_folder

    folder = build_dir() if cache_dir is None else private_folder(cache_dir)
    key = fmu_key(kind, definition)
    stem = _safe(f"{kind}_{Path(definition).stem}" if definition is not None else kind)[:60] + f"_{key[:16]}"
    fmu = folder / f"{stem}.fmu"
    with _locked(folder / f".{stem}.lock"):
        problem = verify_cached(fmu, key)
        if problem is None:
            return fmu
        if problem != "no FMU":
            warnings.warn(f"{fmu}: {problem}; not loaded, rebuilt", FmuCacheWarning, stacklevel=2)
            if not _regular(fmu) and os.path.lexists(fmu):
                if os.path.isdir(fmu) and not os.path.islink(fmu):
                    shutil.rmtree(fmu)
                else:
                    os.unlink(fmu)
        manifest = fmu.with_name(fmu.name + ".json")
        if os.path.lexists(manifest) and not _regular(manifest):
            os.unlink(manifest)
        build_fmu(kind, definition, folder, name=stem)
        record = {"key": key, "sha256": _sha256_file(fmu), "size": fmu.stat().st_size, "kind": kind,
                  "definition": None if definition is None else str(definition),
                  "definition_sha256": None if definition is None else hashlib.sha256(
                      Path(definition).read_bytes()).hexdigest()}
        fd, part = tempfile.mkstemp(prefix=f".{manifest.name}.", suffix=".part", dir=folder)
        with os.fdopen(fd, "w") as fh:
            json.dump(record, fh, indent=1)
        os.replace(part, manifest)                      # after the FMU: a manifest always names a complete one
    return fmu


def build_scenario_fmus(scenario, out_dir: str | Path | None = None, roles=("wheel", "rail", "contact")) -> dict:
    """The FMUs a scenario needs (wheel, rail if any, contact; or only ``roles``) from the cache
    folder ``out_dir`` (default :func:`build_dir`), built when no verified FMU of their content key
    is there (:func:`cached_fmu`). Returns {role: path}."""
    from components.structures.definitions import resolve_definition_path

    folder = build_dir() if out_dir is None else out_dir
    out = {}
    for role in roles:
        if role == "contact":
            d = None
        else:
            dname = getattr(scenario, role).definition
            if dname is None:
                continue
            d = resolve_definition_path(dname, scenario.base_dir)
        out[role] = cached_fmu(role, d, folder)
    return out


def build_default(wheels=None, rails=None, out_dir: str | Path | None = None) -> list[Path]:
    """The FMUs of ``wheels`` and ``rails`` (definition files; default: the shipped DEFAULT_WHEELS
    and DEFAULT_RAILS) and the contact FMU: into the cache (verified, built if missing), or with
    ``out_dir`` built anew into that folder. `cosim fmus build` and ``python -m fmus.builder``."""
    from components.io.shipped import DATA_DIR

    wheels = wheels or [DATA_DIR / f"{n}.yaml" for n in DEFAULT_WHEELS]
    rails = rails or [DATA_DIR / f"{n}.yaml" for n in DEFAULT_RAILS]
    todo = [("wheel", w) for w in wheels] + [("rail", r) for r in rails] + [("contact", None)]
    for kind, d in todo:
        if d is not None and not Path(d).is_file():
            from components.io.errors import InputError

            raise InputError("definition file not found", file=str(d), field=f"--{kind}")
    if out_dir is None:
        return [cached_fmu(kind, d) for kind, d in todo]
    return [build_fmu(kind, d, out_dir) for kind, d in todo]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="build the curve-squeal FMUs (default: into the user's cache folder)")
    ap.add_argument("--out", default=None, help="build into this folder instead of the cache")
    ap.add_argument("--wheel", action="append", default=None, help="wheel definition(s) to build")
    ap.add_argument("--rail", action="append", default=None, help="rail definition(s) to build")
    args = ap.parse_args(argv)
    for p in build_default(args.wheel, args.rail, args.out):
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
