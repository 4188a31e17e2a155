"""Two-point contact in the time domain (cosim/master/assembly.py, compiled_rk4.py): the wheel and the rail touched
at the tread and the flange, one contact block per patch, coupled through the bodies' point and cross mobilities.
Held against the frequency domain of the same two patches (closed-loop roots), the block-by-block integrator, the
contact FMU and the one-patch loop."""

import numpy as np
import pytest

from cosim.analyses import mode_growth
from cosim.cli import main
from cosim.input.scenario import Scenario
from cosim.master.assembly import loop_system, native_system
from cosim.master.compiled_rk4 import can_run_fast, run_fast_rk4
from cosim.master.integrators import RK4
from cosim.master.manipulators import ForcePulse
from cosim.master.observers import Recorder

from .conftest import SCENARIOS

#: Case 11 (flange contact at -30 deg, 30 mm to the flange side) with a tread patch near the nominal point, as in
#: tests/test_two_point_contact.py: alone the flange contact is stable; with the tread patch (0,r) is not
TREAD = {"normal_load_N": 30000.0, "semi_axes_m": {"a": 0.006, "b": 0.004}, "contact_angle_deg": 2.0,
         "creepages": {"longitudinal": -0.001, "lateral": 0.006, "spin_per_m": 0.4},
         "wheel_contact_position_m": {"lateral": 0.004, "vertical": 0.001},
         "rail_contact_position_m": {"lateral": 0.002, "vertical": 0.0005}}
PULSE = [ForcePulse("wheel.force_lateral", 100.0, 0.0, 1e-4)]


@pytest.fixture(scope="module")
def two_point():
    return Scenario.load(SCENARIOS / "case11.yaml", {"contact.second_patch": TREAD, "time_domain.blocks": "native"})


def _record(run, system, duration):
    rec = Recorder()
    run(system, rec, duration)
    t, y, _ = rec.result()
    return t, y


def _compiled(system, rec, duration):
    run_fast_rk4(system, system.initial_states(), 0.0, duration, 1e-5, 5e-5, [rec], PULSE)


def _blocks(system, rec, duration):
    RK4(1e-5).run(system, system.initial_states(), 0.0, duration, 5e-5, [rec], PULSE)


def test_the_compiled_loop_of_two_patches_is_the_block_by_block_loop(two_point):
    """The fused compiled RK4 and the master's RK4 through the blocks and the connection table (two contact
    blocks, the wheel's and the rail's signals of both points): the same 36 signals to round-off over 10 ms."""
    system = native_system(two_point)
    assert can_run_fast(system)
    assert {"contact", "contact_patch2"} <= set(system.blocks)
    _, fast = _record(_compiled, system, 0.01)
    _, slow = _record(_blocks, system, 0.01)
    peak = np.abs(slow).max(axis=0)
    assert fast.shape == slow.shape == (201, 36)
    assert (np.abs(fast - slow).max(axis=0) <= 1e-9 * np.maximum(peak, 1e-300)).all()
    # both patches carry force: the second contact is in the loop, not a bystander
    names = system.signal_names()
    for block in ("contact", "contact_patch2"):
        assert peak[names.index(f"{block}.force_lateral")] > 1.0


def test_the_second_patch_destabilises_case_11_at_the_rate_of_its_closed_loop_root(two_point):
    """Alone, Case 11's flange contact decays after the pulse; with the tread patch the (0,r) mode at 2996 Hz is
    unstable in the frequency domain of both patches (its closed-loop root's real part), and the time domain
    grows at that rate: two independent paths (an eigenproblem of the linearised loop; the non-linear
    co-simulation), to 3 %."""
    root = mode_growth.mode_root(two_point, "(0,r)")
    assert root.growth_rate_per_s > 5.0 and abs(root.frequency_hz - 2996.0) < 10.0
    run = mode_growth.competition_run(two_point, 0.35)
    fit = mode_growth.mode_growth(run, {"(0,r)": root.frequency_hz})["(0,r)"]
    assert fit.growth_rate_per_s == pytest.approx(root.growth_rate_per_s, rel=0.03)
    assert run["summary"]["dominant_mode"] == "(0,r)"
    one = Scenario.load(SCENARIOS / "case11.yaml", {"time_domain.blocks": "native"})
    alone = mode_growth.competition_run(one, 0.35)
    t, v = alone["t"], alone["y"][:, alone["names"].index("wheel.velocity_lateral")]
    assert mode_growth.early_growth(t, v, root.frequency_hz, (0.05, 0.3)).growth_rate_per_s < -5.0


def test_a_second_patch_without_load_leaves_the_run_of_the_main_patch(two_point):
    """A second patch of 1 N, its ellipse Hertz's at that load (30 000 times less than TREAD's: semi-axes
    (1/30 000)^(1/3) of its), its contact spring 1 kN/m: its forces vanish against the main patch's 62 kN, and the
    main patch's signals are those of the one-patch run, to 1e-3 of their peak over 20 ms."""
    scale = (1.0 / TREAD["normal_load_N"]) ** (1.0 / 3.0)
    patch = {**TREAD, "normal_load_N": 1.0, "hertz_stiffness_N_m": 1.0e3,
             "semi_axes_m": {k: v * scale for k, v in TREAD["semi_axes_m"].items()}}
    idle = Scenario.load(SCENARIOS / "case11.yaml", {"contact.second_patch": patch, "time_domain.blocks": "native"})
    one = Scenario.load(SCENARIOS / "case11.yaml", {"time_domain.blocks": "native"})
    s2, s1 = native_system(idle), native_system(one)
    _, y2 = _record(_compiled, s2, 0.02)
    _, y1 = _record(_compiled, s1, 0.02)
    n1, n2 = s1.signal_names(), s2.signal_names()
    for name in n1:
        a, b = y1[:, n1.index(name)], y2[:, n2.index(name)]
        assert np.abs(b - a).max() <= 1e-3 * max(np.abs(a).max(), 1e-12), name


def test_contact_fmus_one_per_patch_give_the_native_loop(two_point):
    """The contact as FMUs, one instance per patch with its own parameters (the wheel and the rail native):
    the native loop's signals to round-off over 5 ms."""
    from fmus.builder import build_scenario_fmus

    paths = build_scenario_fmus(two_point, roles=["contact"])
    fmu = loop_system(two_point, {"wheel": "native", "rail": "native", "contact": "fmu"}, paths)
    native = native_system(two_point)
    try:
        assert [b.kind for b in fmu.blocks.values()].count("fmu") == 2
        _, yf = _record(_blocks, fmu, 0.005)
    finally:
        fmu.terminate()
    _, yn = _record(_compiled, native, 0.005)
    assert fmu.signal_names() == native.signal_names()
    peak = np.abs(yn).max(axis=0)
    assert (np.abs(yf - yn).max(axis=0) <= 1e-8 * np.maximum(peak, 1e-300)).all()


def test_a_second_patch_with_an_fmu_wheel_is_an_input_error(tmp_path, capsys):
    """Our wheel and rail FMUs have one contact point: a second patch with them is refused, naming the field."""
    f = tmp_path / "two.yaml"
    text = (SCENARIOS / "case11.yaml").read_text()
    f.write_text(text)
    rc = main(["run", str(f), "--out", str(tmp_path / "out"), "--duration", "0.001", "--quiet",
               "--set", "contact.second_patch=" + repr(TREAD).replace("'", ""), "--set", "time_domain.blocks=fmu"])
    err = capsys.readouterr().err
    assert rc == 2 and "time_domain.blocks" in err and "second contact patch" in err and "Traceback" not in err
