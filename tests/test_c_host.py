"""Our FMUs in a C importer that does not link Python (tests/c_host/host.c, compiled here with gcc):
they load with dlopen, answer the FMI 3.0 Model Exchange calls as the standard says, agree with
FMPy in this Python process, survive two instances, Reset, free and re-instantiation, and the host
exits with an intact heap (glibc's MALLOC_CHECK_=3); a missing Python is an FMI error, not a crash."""

import ctypes
import os
import shutil
import subprocess
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from components.io.shipped import DATA_DIR

from .conftest import REPO, SCENARIOS

GCC = shutil.which("gcc") or shutil.which("cc")
pytestmark = pytest.mark.skipif(GCC is None, reason="no C compiler (gcc or cc) to build the C host")

#: input values given to each FMU (its inputs in model-description order): forces on a structure,
#: velocities and displacements into the contact, so every output and derivative is non-trivial
INPUTS = {"wheel": [120.0, -35.0, 900.0, 0.4], "rail": [-120.0, 35.0, -900.0, -0.4],
          "contact": [1e-3, -2e-3, 5e-4, 0.1, 2e-7, -1e-3, 1e-3, -4e-4, 0.05, -1e-7]}


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    from fmus.native_loader import fmi_headers

    out = tmp_path_factory.mktemp("c_host") / "host"
    subprocess.run([GCC, "-O1", "-Wall", "-Werror", f"-I{fmi_headers()}", str(REPO / "tests" / "c_host" / "host.c"),
                    "-o", str(out), "-ldl", "-lm"], check=True, capture_output=True)
    return out


@pytest.fixture(scope="module")
def fmus():
    """{role: (the .fmu, its unpacked folder)} from the build cache (fmus/builder.py). Each FMU is
    unpacked once, beside it in the cache, into a folder named by its content key: numba's cache of
    the kernels in its resources (keyed by their path and date) then serves the next runs too."""
    from fmus.builder import cached_fmu

    out = {}
    for role, d in (("wheel", "class158_wheel_right"), ("rail", "uic60_rail"), ("contact", None)):
        fmu = cached_fmu(role, DATA_DIR / f"{d}.yaml" if d else None)
        folder = fmu.with_name(f".{fmu.stem}.c_host")
        if not (folder / "modelDescription.xml").is_file():      # renamed into place whole: complete
            part = Path(tempfile.mkdtemp(prefix=folder.name, dir=fmu.parent))
            with zipfile.ZipFile(fmu) as z:
                z.extractall(part)
            shutil.rmtree(folder, ignore_errors=True)
            os.replace(part, folder)
        out[role] = (fmu, folder)
    return out


def description(folder: Path) -> dict:
    """What an importer reads from modelDescription.xml: identifier, token, the state count (the
    sizes of the ContinuousStateDerivative variables), event indicators, input and output vrs."""
    root = ET.parse(folder / "modelDescription.xml").getroot()
    variables = {v.get("valueReference"): v for v in root.find("ModelVariables")}
    structure = root.find("ModelStructure")
    nx = 0
    for d in structure.findall("ContinuousStateDerivative"):
        dims = [int(x.get("start")) for x in variables[d.get("valueReference")].findall("Dimension")]
        nx += int(np.prod(dims)) if dims else 1
    by_causality = {c: [int(vr) for vr, v in variables.items() if v.get("causality") == c] for c in ("input", "output")}
    return {"id": root.find("ModelExchange").get("modelIdentifier"), "token": root.get("instantiationToken"),
            "nx": nx, "nz": len(structure.findall("EventIndicator")), **by_causality}


def clean_env(**extra) -> dict:
    """An environment without Python: no virtual environment, no PYTHONPATH, no preloaded library."""
    env = {"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/tmp"), "MALLOC_CHECK_": "3",
           "MALLOC_PERTURB_": "165", "LANG": "C.UTF-8"}
    env.update(extra)
    return env


def run_host(host, folder, role, **env):
    md = description(folder)
    vrs = lambda v: ",".join(map(str, v)) or "-"  # noqa: E731
    args = [str(host), str(folder), md["id"], md["token"], str(md["nx"]), str(md["nz"]), vrs(md["input"]),
            vrs(md["output"]), ",".join(repr(x) for x in INPUTS[role])]
    return subprocess.run(args, capture_output=True, text=True, env=clean_env(**env), timeout=120), md


def fmpy_values(fmu: Path, folder: Path, role: str) -> tuple[np.ndarray, np.ndarray]:
    """The host's sequence through FMPy in this (Python) process: the same numbers are expected."""
    from fmpy.fmi3 import FMU3Model

    md = description(folder)
    m = FMU3Model(guid=md["token"], unzipDirectory=str(folder), modelIdentifier=md["id"], instanceName="fmpy")
    m.instantiate()
    try:
        m.enterInitializationMode()
        m.exitInitializationMode()
        m.updateDiscreteStates()
        m.enterContinuousTimeMode()
        nx = md["nx"]
        x, der = (ctypes.c_double * nx)(), (ctypes.c_double * nx)()
        if nx:
            m.getContinuousStates(x, nx)
        m.setTime(1e-3)
        if nx:
            m.setContinuousStates(x, nx)
        m.setFloat64(md["input"], INPUTS[role])
        out = np.array(m.getFloat64(md["output"]))
        if nx:
            m.getContinuousStateDerivatives(der, nx)
        m.terminate()
    finally:
        m.freeInstance()
    return out, np.array(der[:])


def parse(stdout: str, key: str) -> np.ndarray:
    line = next(li for li in stdout.splitlines() if li.split()[0] == key)
    return np.array([float(v) for v in line.split()[1:]])


def test_the_host_links_no_python(host):
    readelf = shutil.which("readelf")
    if readelf is None:
        pytest.skip("no readelf to list the host's libraries")
    needed = subprocess.run([readelf, "-d", str(host)], capture_output=True, text=True, check=True).stdout
    assert "NEEDED" in needed and "python" not in needed.lower()


@pytest.mark.parametrize("role", ["wheel", "rail", "contact"])
def test_the_fmu_runs_in_a_c_host_without_python(host, fmus, role):
    fmu, folder = fmus[role]
    r, md = run_host(host, folder, role)
    assert r.returncode == 0, f"{role}: exit {r.returncode}\n{r.stdout[-2000:]}\n{r.stderr[-4000:]}"
    assert r.stdout.splitlines()[-1] == "done"
    out, der = parse(r.stdout, "outputs"), parse(r.stdout, "derivatives")
    assert out.shape == (len(md["output"]),) and der.shape == (md["nx"],)
    assert md["nx"] == {"wheel": 54, "contact": 0}.get(role, md["nx"]) and (role == "contact") == (md["nx"] == 0)
    assert np.any(out != 0) if role == "contact" else np.any(der != 0)   # the inputs reached the model
    ref_out, ref_der = fmpy_values(fmu, folder, role)
    np.testing.assert_allclose(out, ref_out, rtol=1e-12, atol=0)
    np.testing.assert_allclose(der, ref_der, rtol=1e-12, atol=0)


def test_a_missing_python_is_an_fmi_error_naming_it(host, fmus):
    """No libpython: instantiate logs through the FMI logger what is missing and returns NULL (the
    host reports it and exits 1: no signal, no abort)."""
    _, folder = fmus["rail"]
    r, _ = run_host(host, folder, "rail", SQUEAL_FMU_LIBPYTHON="/nonexistent/libpython3.so")
    assert r.returncode == 1, r.stderr
    assert "status 3 logStatusError" in r.stderr                        # fmi3Error through logMessage
    assert "/nonexistent/libpython3.so" in r.stderr and "SQUEAL_FMU_LIBPYTHON" in r.stderr
    assert "fmi3InstantiateModelExchange(a) returned NULL" in r.stderr


def test_a_python_without_the_package_is_an_fmi_error_naming_the_module(host, fmus, tmp_path):
    """A Python that starts but lacks this package's environment (an empty virtual environment of the
    same base Python): the import error reaches the host's logger and instantiate returns NULL."""
    import sys

    _, folder = fmus["rail"]
    empty = tmp_path / "empty_venv"
    (empty / "bin").mkdir(parents=True)
    (empty / "pyvenv.cfg").write_text(f"home = {Path(sys._base_executable).parent}\n"
                                      "include-system-site-packages = false\n")
    (empty / "bin" / "python").symlink_to(sys._base_executable)
    r, _ = run_host(host, folder, "rail", SQUEAL_FMU_PYTHON=str(empty / "bin" / "python"), PYTHONNOUSERSITE="1")
    assert r.returncode == 1, r.stderr
    assert "No module named" in r.stderr and "fmi3InstantiateModelExchange(a) returned NULL" in r.stderr


def variables(folder: Path) -> dict:
    """name -> (value reference, type tag) from the model description."""
    root = ET.parse(folder / "modelDescription.xml").getroot()
    return {v.get("name"): (int(v.get("valueReference")), v.tag) for v in root.find("ModelVariables")}


def connections(table: str) -> list:
    """(source, target, gain) from the master's connection table (connections.txt of a run)."""
    out = []
    rows = table.splitlines()
    for row in rows[rows.index(next(r for r in rows if r.startswith("-----"))) + 1:]:
        source, rest = (x.strip() for x in row.split("  ->  "))
        target, _, transform = rest.partition(" ")
        transform = transform.strip()
        assert transform == "=" or transform.startswith("x "), f"a transformation the C host lacks: {row}"
        out.append((source, target, 1.0 if transform == "=" else float(transform[2:])))
    return out


def test_the_c_host_couples_case01_as_the_native_run(host, fmus, tmp_path):
    """Case 1 for 20 ms in C (RK4 through the three FMUs, the master's connections with their sign
    flips, the scenario's disturbance pulse) gives the contact-point velocities of the compiled
    native run (cosim run case01 --native) to 1e-9 of each signal's peak."""
    from cosim.input.scenario import Scenario
    from cosim.master.assembly import contact_fmu_parameters, native_system, rail_fmu_parameters, wheel_fmu_parameters
    from cosim.master.compiled_rk4 import rk4_for
    from cosim.master.manipulators import ForcePulse
    from cosim.master.observers import Recorder

    sc = Scenario.load(SCENARIOS / "case01.yaml")
    td, duration = sc.time_domain, 0.02
    dist = td.disturbance
    native = native_system(sc)
    rec = Recorder()
    rk4_for(native, td.time_step_s).run(native, native.initial_states(), 0.0, duration, td.output_interval_s, [rec],
                                         [ForcePulse(dist.target, dist.value, dist.start_s, dist.duration_s)])
    native.terminate()
    t_ref, y_ref, _ = rec.result()

    params = {"wheel": wheel_fmu_parameters(sc), "rail": rail_fmu_parameters(sc), "contact": contact_fmu_parameters(sc)}
    var = {role: variables(fmus[role][1]) for role in params}
    kind = {"Float64": "f", "Boolean": "b", "Int32": "i"}
    lines = []
    for role in params:
        md = description(fmus[role][1])
        lines.append(f"fmu {role} {fmus[role][1]} {md['id']} {md['token']} {md['nx']}")
        for name, value in params[role].items():
            vr, tag = var[role][name]
            lines.append(f"param {role} {kind[tag]} {vr} {float(value)!r}")

    def ref(signal):
        role, name = signal.split(".")
        return f"{role} {var[role][name][0]}"

    for source, target, gain in connections(native.connection_table()):
        lines.append(f"link {ref(source)} {ref(target)} {gain!r}")
    lines.append(f"pulse {ref(dist.target)} {dist.value!r} {dist.start_s!r} {dist.start_s + dist.duration_s!r}")
    recorded = [f"{b}.{v}" for b in ("wheel", "rail") for v in ("velocity_longitudinal", "velocity_lateral",
                                                                   "velocity_normal", "angular_velocity_spin")]
    lines += [f"record {ref(r)}" for r in recorded]
    every = round(td.output_interval_s / td.time_step_s)
    lines.append(f"run {td.time_step_s!r} {round(duration / td.time_step_s)} {every}")
    spec = tmp_path / "case01.spec"
    spec.write_text("\n".join(lines) + "\n")

    r = subprocess.run([str(host), "couple", str(spec)], capture_output=True, text=True, env=clean_env(), timeout=300)
    assert r.returncode == 0, f"exit {r.returncode}\n{r.stderr[-4000:]}"
    assert r.stdout.splitlines()[-1] == "done"
    c = np.array([[float(v) for v in li.split()] for li in r.stdout.splitlines()[:-1]])
    np.testing.assert_array_equal(c[:, 0], t_ref)
    names = native.signal_names()
    expected = np.column_stack([y_ref[:, names.index(s)] for s in recorded])
    scale = np.max(np.abs(expected), axis=0)
    assert np.all(scale > 0)                                           # every velocity moved
    deviation = np.max(np.abs(c[:, 1:] - expected) / scale)
    print(f"C host vs native run, Case 1, 20 ms: largest deviation {deviation:.2e} of the signal's peak")
    assert deviation < 1e-9


def test_without_a_compiler_the_builder_warns_and_ships_pythonfmu3s_binary(tmp_path, monkeypatch):
    """No C compiler (CC names none): a warning says what is missing and that the FMU loads in Python
    hosts only; the FMU holds pythonfmu3's binary alone, and FMPy still runs it."""
    from fmus.builder import FmuLoaderWarning, build_fmu

    monkeypatch.setenv("CC", str(tmp_path / "no_such_cc"))
    with pytest.warns(FmuLoaderWarning, match="no C compiler.*Python hosts only"):
        fmu = build_fmu("contact", None, tmp_path)
    folder = tmp_path / "unpacked"
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        z.extractall(folder)
    assert "binaries/x86_64-linux/SquealContact.so" in names
    assert not [n for n in names if n.endswith("_pythonfmu3.so") or n.endswith("python_runtime.txt")]
    out, _ = fmpy_values(fmu, folder, "contact")
    assert np.all(np.isfinite(out)) and np.any(out != 0)


def test_two_wheel_fmus_in_one_c_process_do_not_interfere(host, fmus, tmp_path):
    """Two wheel FMUs of one model identifier (Class 158 and the single-mode wheel) in one C process,
    each kicked by a lateral pulse: the Class 158 wheel's response is the one it gives alone."""
    from fmus.builder import cached_fmu

    single = cached_fmu("wheel", DATA_DIR / "single_mode_wheel.yaml")
    folder = tmp_path / "single"
    with zipfile.ZipFile(single) as z:
        z.extractall(folder)

    def spec(wheels):
        lines = []
        for name, f in wheels:
            md, v = description(f), variables(f)
            lines += [f"fmu {name} {f} {md['id']} {md['token']} {md['nx']}",
                      f"pulse {name} {v['force_lateral'][0]} 100.0 0.0 1e-4",
                      f"record {name} {v['velocity_lateral'][0]}"]
        path = tmp_path / f"{len(wheels)}.spec"
        path.write_text("\n".join(lines + ["run 1e-5 300 10"]) + "\n")
        r = subprocess.run([str(host), "couple", str(path)], capture_output=True, text=True, env=clean_env(),
                           timeout=120)
        assert r.returncode == 0 and r.stdout.endswith("done\n"), r.stderr[-4000:]
        return np.array([[float(x) for x in li.split()] for li in r.stdout.splitlines()[:-1]])

    both = spec([("class158", fmus["wheel"][1]), ("single", folder)])
    alone = spec([("class158", fmus["wheel"][1])])
    np.testing.assert_array_equal(both[:, :2], alone)
    assert np.max(np.abs(both[:, 1])) > 0 and np.max(np.abs(both[:, 2])) > 0
    assert not np.allclose(both[:, 1], both[:, 2])                  # two different wheels answered
