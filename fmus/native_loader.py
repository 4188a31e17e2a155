"""The loader library that lets our FMUs load in a host without Python (fmus/native/fmu_loader.c).

pythonfmu3's Linux binary does not link libpython (PythonFMU issue #202): a C importer's dlopen fails
on ``_Py_NoneStruct``. The builder therefore ships, as ``binaries/<platform>/<id>.so``, a small C
library compiled here at build time, and pythonfmu3's binary beside it as ``<id>_pythonfmu3.so``.
On the first instantiation the loader starts the Python runtime recorded in
``resources/python_runtime.txt`` (the building interpreter's libpython and executable, so a virtual
environment's site-packages are found; ``SQUEAL_FMU_LIBPYTHON`` / ``SQUEAL_FMU_PYTHON`` override
them), unless the host already runs one, then forwards every FMI call to pythonfmu3's library.

Why a loader rather than adding libpython to pythonfmu3's binary as a NEEDED entry (patchelf):
with a NEEDED entry a missing Python makes dlopen fail with no FMI message, the interpreter would
start with pythonfmu3's program name ``./PythonFMU`` and so not find the virtual environment, and
pythonfmu3 would own and finalise the interpreter at unload, which is what crashes the host at exit
(``free(): corrupted unsorted chunks``, docs/fmu-interface.md). The loader logs through the FMI
logger, starts the interpreter for the recorded executable, and never finalises it.

Building it needs a C compiler (``cc``, or ``CC``), the Python headers of the building interpreter
and a shared libpython (CPython built with ``--enable-shared``, as python.org, pyenv with
PYTHON_CONFIGURE_OPTS and actions/setup-python are). Without them :func:`loader_problem` says what
is missing and the builder ships pythonfmu3's binary alone (the FMU then loads in Python hosts only).
Linux only: other platforms keep pythonfmu3's binaries.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import sysconfig
from functools import cache
from pathlib import Path

SOURCE = Path(__file__).resolve().parent / "native" / "fmu_loader.c"
#: pythonfmu3's library is shipped beside the loader under the model identifier plus this
REAL_SUFFIX = "_pythonfmu3.so"
#: the resource file the loader reads (key=value lines)
RUNTIME_FILE = "python_runtime.txt"
ENV_LIBPYTHON = "SQUEAL_FMU_LIBPYTHON"
ENV_PYTHON = "SQUEAL_FMU_PYTHON"
#: the instantiate functions and fmi3GetVersion are written by hand in fmu_loader.c
_HAND_WRITTEN = {"fmi3GetVersion", "fmi3InstantiateModelExchange", "fmi3InstantiateCoSimulation",
                 "fmi3InstantiateScheduledExecution"}


def fmi_headers() -> Path:
    """The FMI 3.0 headers pythonfmu3 ships with its C++ sources (BSD-2, Modelica Association)."""
    import pythonfmu3

    return Path(pythonfmu3.__file__).parent / "pythonfmu-export" / "src" / "fmi"


def libpython() -> Path | None:
    """The building interpreter's shared libpython, or None (a static build)."""
    if sys.platform != "linux" or not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        return None
    name = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY")
    for folder in (sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("LIBPL")):
        if folder and name and (Path(folder) / name).is_file():
            return Path(folder) / name
    return None


def compiler() -> str | None:
    """The C compiler: ``CC`` when set (and then only it), else ``cc`` or ``gcc`` on the PATH."""
    if os.environ.get("CC"):
        return shutil.which(os.environ["CC"])
    return shutil.which("cc") or shutil.which("gcc")


def loader_problem() -> str | None:
    """None when the loader can be built here; else what is missing."""
    if sys.platform != "linux":
        return f"the loader is built on Linux only (this is {sys.platform})"
    if compiler() is None:
        return f"no C compiler ({os.environ['CC']!r} from CC)" if os.environ.get("CC") else \
            "no C compiler (cc or gcc on the PATH, or set CC)"
    if libpython() is None:
        return f"the building Python ({sys.executable}) has no shared libpython (built without --enable-shared)"
    if not (Path(sysconfig.get_paths()["include"]) / "Python.h").is_file():
        return f"no Python.h in {sysconfig.get_paths()['include']} (install the Python development headers)"
    if not (fmi_headers() / "fmi3FunctionTypes.h").is_file():
        return f"pythonfmu3 does not ship the FMI 3.0 headers in {fmi_headers()}"
    return None


def runtime_record() -> str:
    """The text of resources/python_runtime.txt: the runtime the loader starts in a host without Python."""
    return (f"libpython={libpython()}\nexecutable={sys.executable}\nprefix={sys.prefix}\n"
            f"site_packages={sysconfig.get_paths()['purelib']}\n"
            f"version={sys.version_info.major}.{sys.version_info.minor}\n")


def _split_params(text: str) -> list[str]:
    return [p.strip() for p in text.split(",") if p.strip()]


def _param_name(param: str) -> str:
    return re.findall(r"[A-Za-z_]\w*", param.replace("[]", ""))[-1]


def forwarders(headers: Path | None = None) -> str:
    """C text of forwarders.h: for every function the FMI 3.0 header exports (but the hand-written
    ones) a pointer into pythonfmu3's library and a forwarder; a forwarder whose target is not
    loaded returns fmi3Error (FreeInstance does nothing). ``resolve_real(lib)`` fills the pointers."""
    headers = headers or fmi_headers()
    names = re.findall(r"^FMI3_Export\s+(\w+)TYPE\s+(\w+);", (headers / "fmi3Functions.h").read_text(), re.M)
    types = (headers / "fmi3FunctionTypes.h").read_text()
    decl, body, resolve = [], [], []
    for typ, name in names:
        assert typ == name, (typ, name)
        decl.append(f"static {name}TYPE *real_{name};")
        resolve.append(f'    real_{name} = ({name}TYPE *)dlsym(lib, "{name}");')
        if name in _HAND_WRITTEN:
            continue
        m = re.search(rf"typedef\s+([\w\s\*]+?)\s*{name}TYPE\s*\(([^;]*)\)\s*;", types)
        if m is None:
            raise RuntimeError(f"{name}: no typedef in {headers / 'fmi3FunctionTypes.h'}")
        ret, params = m.group(1).strip(), " ".join(m.group(2).split())
        args = [] if params in ("", "void") else [_param_name(p) for p in _split_params(params)]
        call = f"real_{name}({', '.join(args)})"
        if ret == "void":
            stmt = f"if (real_{name}) {call};"
        elif ret == "fmi3Status":
            stmt = f"return real_{name} ? {call} : fmi3Error;"
        else:
            stmt = f"return real_{name} ? {call} : ({ret})0;"
        body.append(f"FMI3_Export {ret} {name}({params or 'void'})\n{{\n    {stmt}\n}}\n")
    return ("/* generated by fmus/native_loader.py from the FMI 3.0 headers: do not edit */\n"
            + "\n".join(decl) + "\n\nstatic int resolve_real(void *lib)\n{\n" + "\n".join(resolve)
            + "\n    return real_fmi3InstantiateModelExchange && real_fmi3FreeInstance ? 0 : -1;\n}\n\n"
            + "\n".join(body))


@cache
def _python_flags() -> tuple[str, ...]:
    return (f"-I{sysconfig.get_paths()['include']}", f"-I{sysconfig.get_paths()['platinclude']}")


def build_loader(model_identifier: str, out: Path, work: Path) -> Path:
    """Compile the loader for ``model_identifier`` into ``out`` (``work``: a scratch folder)."""
    problem = loader_problem()
    if problem:
        raise RuntimeError(f"cannot build the FMU loader: {problem}")
    if not re.fullmatch(r"[A-Za-z_]\w*", model_identifier):
        raise ValueError(f"model identifier {model_identifier!r} is not a C identifier")
    work.mkdir(parents=True, exist_ok=True)
    (work / "forwarders.h").write_text(forwarders())
    cmd = [compiler(), "-shared", "-fPIC", "-O2", "-Wall", "-fvisibility=hidden", "-std=gnu11",
           f'-DMODEL_IDENTIFIER="{model_identifier}"', f'-DREAL_LIBRARY_SUFFIX="{REAL_SUFFIX}"',
           f'-DENV_LIBPYTHON="{ENV_LIBPYTHON}"', f'-DENV_PYTHON="{ENV_PYTHON}"', f'-DRUNTIME_FILE="{RUNTIME_FILE}"',
           f"-I{work}", f"-I{fmi_headers()}", *_python_flags(), str(SOURCE), "-o", str(out), "-ldl", "-lpthread",
           "-Wl,-z,defs"]                     # no undefined symbol: nothing of Python is linked
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"compiling the FMU loader failed ({' '.join(cmd)}):\n{r.stderr}")
    return out


def loader_key() -> bytes:
    """What the loader of an FMU depends on, for the builder's content key."""
    return (SOURCE.read_bytes() + Path(__file__).read_bytes()
            + runtime_record().encode() + str(loader_problem()).encode())
