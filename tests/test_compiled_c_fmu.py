"""The compiled path for a third-party wheel FMU (cosim/master/compiled_fmu.py): the C wheel FMU of
tests/fmu_sources/c_wheel (FMI 2.0 and 3.0, its own names, kN and mm/s) with the native rail and contact,
integrated in compiled code calling the FMU's C functions, against the generic master through the blocks."""

import sys

import numpy as np
import pytest
import yaml

from components.io.shipped import DATA_DIR
from cosim.input.scenario import Scenario
from cosim.master.assembly import loop_system
from cosim.master.compiled_fmu import CompiledFmuRK4
from cosim.master.compiled_rk4 import rk4_for
from cosim.master.fmu_block import FmuError
from cosim.master.integrators import RK4
from cosim.master.manipulators import ForcePulse
from cosim.master.observers import Recorder

from .conftest import REPO, SCENARIOS

sys.path.insert(0, str(REPO / "tests" / "fmu_sources" / "c_wheel"))
from build_c_wheel import build_c_wheel  # noqa: E402

MAP = {"force_longitudinal": "Fx", "force_lateral": "Fy", "force_normal": "Fz", "moment_spin": "Mz",
       "velocity_longitudinal": "vx", "velocity_lateral": "vy", "velocity_normal": "vz",
       "angular_velocity_spin": "wz", "displacement_normal": "uz"}
KINDS = {"wheel": "fmu", "rail": "native", "contact": "native"}


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("cfmu")
    d = DATA_DIR / "class158_wheel_right.yaml"
    return {2: build_c_wheel(d, out), 3: build_c_wheel(d, out, fmi_version=3)}


def scenario(tmp_path, fmu, params=None, rigid_rail: bool = False) -> Scenario:
    d = yaml.safe_load((SCENARIOS / "case01.yaml").read_text())
    d["wheel"]["definition"] = str(DATA_DIR / d["wheel"]["definition"])
    d["rail"]["definition"] = None if rigid_rail else str(DATA_DIR / d["rail"]["definition"])   # native
    d["wheel"].update({"fmu": str(fmu), "fmu_variables": MAP, "fmu_parameters": params or {}})
    d.setdefault("time_domain", {})["blocks"] = dict(KINDS)
    p = tmp_path / f"third_party_{fmu.stem}.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return Scenario.load(p)


def run(sc, fmu, solver, duration):
    """(t, y in SI, the FMU's call count, the error or None) of a run with a lateral force pulse on the wheel."""
    system = loop_system(sc, KINDS, {"wheel": fmu})
    rec = Recorder()
    err = None
    try:
        solver.run(system, system.initial_states(), 0.0, duration, sc.time_domain.output_interval_s, [rec],
                   [ForcePulse("wheel.force_lateral", 100.0, 0.0, 1e-4)])
    except FmuError as exc:
        err = str(exc)
    finally:
        calls = system.blocks["wheel"].call_count
        system.terminate()
    t, y, _ = rec.result()
    return t, y, calls, err


@pytest.mark.parametrize("version,rigid_rail", [(2, False), (3, False), (3, True)],
                         ids=["fmi2", "fmi3", "fmi3-rigid-rail"])
def test_compiled_path_equals_the_generic_path(fmus, tmp_path, version, rigid_rail):
    sc = scenario(tmp_path, fmus[version], rigid_rail=rigid_rail)
    h = sc.time_domain.time_step_s
    system = loop_system(sc, KINDS, {"wheel": fmus[version]})
    try:
        assert isinstance(rk4_for(system, h), CompiledFmuRK4)
    finally:
        system.terminate()
    ta, ya, calls_a, err_a = run(sc, fmus[version], CompiledFmuRK4(h), 0.02)
    tb, yb, calls_b, err_b = run(sc, fmus[version], RK4(h), 0.02)
    assert err_a is None and err_b is None
    assert np.array_equal(ta, tb) and ta[-1] == pytest.approx(0.02)
    assert calls_a == calls_b                       # the same FMI calls, in number
    scale = np.abs(yb).max(axis=0)
    assert np.all(scale > 0)                        # every signal moved (the pulse reached the rail and contact)
    if rigid_rail:                                  # the same arithmetic, operation by operation
        assert np.array_equal(ya, yb)
    else:       # but for the rail's matrix products' summation order: round-off, grown to ~1e-12 of a peak in 20 ms
        assert np.max(np.abs(ya - yb) / scale) < 1e-11


@pytest.mark.parametrize("version,fault", [(2, 1), (2, 2), (2, 3), (3, 1), (3, 2), (3, 3)])
def test_fmu_errors_stop_the_compiled_run_as_the_generic_one(fmus, tmp_path, version, fault):
    """fault 1: GetReal/GetFloat64 returns Error, 2: the derivatives Discard, 3: NaN outputs, after 5 ms."""
    sc = scenario(tmp_path, fmus[version], {"fault": fault, "fault_time": 0.005})
    h = sc.time_domain.time_step_s
    ta, ya, _, err_a = run(sc, fmus[version], CompiledFmuRK4(h), 0.02)
    tb, yb, _, err_b = run(sc, fmus[version], RK4(h), 0.02)
    words = {1: "(outputs) returned Error", 2: "returned Discard", 3: "returned non-finite outputs"}[fault]
    assert err_a == err_b and words in err_a and fmus[version].name in err_a
    assert np.array_equal(ta, tb) and 0.0049 < ta[-1] <= 0.0051          # the partial results, kept
    assert np.max(np.abs(ya - yb) / np.abs(yb).max(axis=0).clip(1e-300)) < 1e-11



def test_cosim_run_takes_the_compiled_path_and_keeps_partial_results_on_a_fault(fmus, tmp_path):
    """`cosim run` of a scenario with the C wheel FMU and native rail and contact: the compiled path, the
    same response as our native wheel (recorded in SI), and a fault stops it with the FMU's status and the
    samples so far."""
    import json
    import os
    import subprocess

    def cosim_run(sc, out):
        return subprocess.run([sys.executable, "-m", "cosim.cli", "run", str(sc.path), "--duration", "0.02", "--out",
                               str(out), "--quiet", "--no-plots"], cwd=REPO, capture_output=True, text=True,
                              timeout=600, env={**os.environ, "TMPDIR": str(tmp_path)})

    sc = scenario(tmp_path, fmus[3])
    r = cosim_run(sc, tmp_path / "c")
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert s["integration"]["method"] == CompiledFmuRK4.name
    _, yb, _, _ = run(sc, fmus[3], RK4(sc.time_domain.time_step_s), 0.02)       # through the blocks
    ya = np.load(tmp_path / "c" / "time_histories.npz")["y"]
    assert np.max(np.abs(ya - yb) / np.abs(yb).max(axis=0)) < 1e-11
    r = cosim_run(scenario(tmp_path, fmus[3], {"fault": 1, "fault_time": 0.005}), tmp_path / "f")
    assert r.returncode == 1 and "GetFloat64 (outputs) returned Error" in r.stderr and "Traceback" not in r.stderr
    s = json.loads((tmp_path / "f" / "summary.json").read_text())
    assert s["complete"] is False and "GetFloat64 (outputs) returned Error" in s["reason"]
    t = np.load(tmp_path / "f" / "time_histories.npz")["t"]
    assert 0.0049 < t[-1] <= 0.0051
    assert not list(tmp_path.glob("cosim_wheel_*"))      # the extracted FMU removed


def test_a_wheel_fmu_the_compiled_path_does_not_take_runs_through_the_blocks(fmus, tmp_path):
    """With event indicators (which no master here handles in compiled code) or a value on top of a
    connection, rk4_for falls back to RK4 through the blocks."""
    sc = scenario(tmp_path, fmus[3])
    h = sc.time_domain.time_step_s
    system = loop_system(sc, KINDS, {"wheel": fmus[3]})
    try:
        assert isinstance(rk4_for(system, h), CompiledFmuRK4)
        system.set_extra_input("wheel.force_lateral", 1.0)
        assert type(rk4_for(system, h)) is RK4
        system.set_extra_input("wheel.force_lateral", 0.0)
        system.blocks["wheel"].md.numberOfEventIndicators = 1
        assert type(rk4_for(system, h)) is RK4
    finally:
        system.terminate()
