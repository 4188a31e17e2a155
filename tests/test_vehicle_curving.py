"""17-DOF bogied vehicle (thesis Eq 3.21): assembled matrices and the steady state in a tight curve."""

import json

import numpy as np
import pytest

from components.curving.vehicle import COORDINATES, Vehicle, VehicleParameters
from components.curving.wheelset import ContactTable, CurveConditions
from components.geometry.contact_geometry import ContactGeometry, TrackGeometry

IDX = {n: i for i, n in enumerate(COORDINATES)}


@pytest.fixture(scope="module")
def vehicle():
    return Vehicle(VehicleParameters.load("class158"))


def test_blank_table_entries_need_overrides():
    with pytest.raises(ValueError, match="body_yaw_inertia"):
        VehicleParameters.load("wickens")
    assert VehicleParameters.load("wickens", {"body_yaw_inertia": 1.0e6, "secondary_roll_stiffness": 0.25e6})


def test_stiffness_and_damping_are_symmetric_positive_semidefinite(vehicle):
    for m in (vehicle.stiffness, vehicle.damping):
        np.testing.assert_allclose(m, m.T, atol=1e-9 * np.abs(m).max())
        assert np.linalg.eigvalsh(m).min() > -1e-9 * np.abs(m).max()


def test_rigid_vehicle_motions_do_not_load_the_suspension(vehicle):
    """Lateral translation and a small rigid yaw (y = x theta for every body) leave all springs relaxed."""
    x = vehicle.x
    translation = np.array([1.0 if n.startswith("y") else 0.0 for n in COORDINATES])
    theta = 1e-3
    yaw = np.zeros(len(COORDINATES))
    for n in COORDINATES:
        body = n[-1]
        if n.startswith("y"):
            yaw[IDX[n]] = x[body] * theta
        elif n.startswith("psi"):
            yaw[IDX[n]] = theta
    np.testing.assert_allclose(vehicle.stiffness @ translation, 0.0, atol=1e-6)
    np.testing.assert_allclose(vehicle.stiffness @ yaw, 0.0, atol=1e-3)


def test_bodies_following_the_curve_without_deflection_carry_no_suspension_force(vehicle):
    """In local track coordinates a body at x from its parent, held without deflection, sits at
    y_parent + x psi_parent + x^2/(2R) and yaws by psi_parent + x/R (the curve terms of {F_v})."""
    radius = 250.0
    q = np.zeros(len(COORDINATES))
    x = vehicle.x
    for j in ("b", "d"):
        q[IDX[f"y{j}"]] = x[j] ** 2 / (2 * radius)
        q[IDX[f"psi{j}"]] = x[j] / radius
    for w, j in (("1", "b"), ("2", "b"), ("3", "d"), ("4", "d")):
        dx = x[w] - x[j]
        q[IDX[f"y{w}"]] = q[IDX[f"y{j}"]] + dx * q[IDX[f"psi{j}"]] + dx ** 2 / (2 * radius)
        q[IDX[f"psi{w}"]] = q[IDX[f"psi{j}"]] + dx / radius
    suspension = -(vehicle.stiffness @ q) + vehicle.curve_force / radius
    np.testing.assert_allclose(suspension, 0.0, atol=1e-6 * np.abs(vehicle.curve_force / radius).max())


@pytest.fixture(scope="module")
def table_1_in_20():
    geo = TrackGeometry(rail_inclination=1 / 20, nominal_rolling_radius=0.42)
    return ContactTable.build(ContactGeometry(geo), max_shift=0.012, step=2e-4, fine_zone=(6.0e-3, 6.8e-3, 5e-6))


def test_steady_state_balances_the_whole_vehicle_in_a_tight_curve(vehicle, table_1_in_20):
    """R = 150 m, 6 m/s (Table 7-1's first curve): after 0.5 s of RK4 and Newton iteration the vehicle
    is in equilibrium; the suspension is internal, so the lateral contact forces of the four wheelsets
    balance the cant deficiency of the whole vehicle. The leading wheelset runs at the outer flange
    root pointing at the outer rail, the trailing one at the inner flange root (Section 3.4.2)."""
    table = table_1_in_20
    curve = CurveConditions(150.0, 6.0, np.radians(1.4))
    _, qs, _ = vehicle.integrate(table, curve, duration=0.5)
    q, forces = vehicle.steady_state(table, curve, qs[-1])
    gen = vehicle.generalised_forces(table, curve, q)[0]
    assert np.max(np.abs(gen)) < 1e-6 * vehicle.wheelset.axle_load
    total_contact = sum(f.lateral for f in forces.values())
    total_mass = float(vehicle.lateral_mass.sum())
    tol = 1e-6 * vehicle.wheelset.axle_load
    assert total_contact == pytest.approx(-total_mass * curve.lateral_acceleration, abs=tol)
    assert all(f.roll_balance for f in forces.values())
    lead, trail = forces["1"].contacts, forces["2"].contacts
    assert q[IDX["y1"]] > 0 > q[IDX["y2"]]
    assert q[IDX["psi1"]] > 0
    assert lead["left"].contact_angle > np.radians(20) and trail["right"].contact_angle > np.radians(10)
    assert lead["left"].longitudinal_creepage < 0 < trail["left"].longitudinal_creepage
    # the other path to it: Newton from the track centre, continued in the curve, no RK4 (integration.solver
    # newton): the same equilibrium within 1e-6 m and 1e-6 rad (issue 28 item 2)
    q_newton, _forces, solves = vehicle.steady_state_from_centre(table, curve)
    assert solves >= 1
    assert np.max(np.abs(q_newton - q)) < 1e-6


def test_the_grouped_jacobian_is_the_full_difference_jacobian(vehicle, table_1_in_20):
    """Vehicle.equilibrium_jacobian differentiates the contact forces of all four wheelsets at once per group of
    coordinates (a wheelset's contacts see only its own y, psi and its bogie's roll): against central differences
    of the whole generalised forces, one coordinate at a time, at a state with every wheelset off the centre
    (two of them at a flange) and the bogies rolled. A contact that saw another wheelset's coordinate would show
    here as a missing entry."""
    curve = CurveConditions(150.0, 6.0, np.radians(1.4))
    q = np.zeros(len(COORDINATES))
    for name, value in (("y1", 6.5e-3), ("psi1", 4e-3), ("y2", -5.5e-3), ("psi2", 1e-3), ("y3", 3e-3),
                        ("psi3", 2e-3), ("y4", -2e-3), ("psi4", -1e-3), ("phib", 2e-3), ("phid", -1e-3),
                        ("yb", 1e-3), ("psib", 1e-3), ("yc", 5e-3)):
        q[IDX[name]] = value
    jac = vehicle.equilibrium_jacobian(table_1_in_20, curve, q)
    full = np.empty_like(jac)
    h = 1e-7
    for i in range(len(q)):
        up, down = q.copy(), q.copy()
        up[i] += h
        down[i] -= h
        full[:, i] = (vehicle.generalised_forces(table_1_in_20, curve, up)[0]
                      - vehicle.generalised_forces(table_1_in_20, curve, down)[0]) / (2 * h)
    scale = np.abs(full).max(axis=1, keepdims=True)
    assert np.max(np.abs(jac - full) / scale) < 2e-2
    # the contact forces do enter (their entries are no small part of the rows of the wheelsets' coordinates)
    contact = full + vehicle.stiffness
    assert np.abs(contact[IDX["y1"], IDX["y1"]]) > 0.1 * np.abs(vehicle.stiffness[IDX["y1"], IDX["y1"]])


def test_a_newton_curving_that_fails_falls_back_to_the_rk4_and_says_so(tmp_path, monkeypatch):
    """integration.solver newton: where Newton's continuation from the track centre finds no equilibrium (forced
    here), `cosim curving` runs the RK4 from rest and its Newton polish, and the summary says which path ran and
    why; the steady state is the RK4 path's."""
    import components.curving.vehicle as vehicle_module
    from cosim.analyses.curving import run_curving
    from cosim.input.curving import load_curving

    from .conftest import SCENARIOS

    def no_newton(self, table, curve, **_):
        raise RuntimeError("Newton from the track centre stopped at 0.25 of the curve after 24 solves (forced)")

    path = SCENARIOS / "curving_R150_V6.yaml"
    rk4 = run_curving(load_curving(path, {"contact.model": "hertz", "integration.solver": "rk4"}), tmp_path / "rk4")
    monkeypatch.setattr(vehicle_module.Vehicle, "steady_state_from_centre", no_newton)
    s = run_curving(load_curving(path, {"contact.model": "hertz", "integration.solver": "newton"}), tmp_path / "n")
    assert s["roll_balance"] and s["solver"].startswith("rk4 from rest, then Newton (the fallback: Newton from the")
    assert "forced" in s["solver"] and (tmp_path / "n" / "history.csv").exists()
    assert s["steady_state"] == rk4["steady_state"]


def test_curving_scenarios_load_and_refuse_bad_fields(tmp_path):
    from components.io.errors import InputError
    from cosim.input.curving import load_curving
    from cosim.input.scenario import Scenario

    from .conftest import SCENARIOS

    d = load_curving(SCENARIOS / "curving_R150_V6.yaml", {"curve.friction": 0.4})
    assert d.curve.radius_m == 150.0 and d.curve.friction == 0.4
    with pytest.raises(InputError, match="cosim curving"):
        Scenario.load(SCENARIOS / "curving_R150_V6.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text((SCENARIOS / "curving_R150_V6.yaml").read_text().replace("radius_m: 150.0", "radius_m: -5"))
    with pytest.raises(InputError, match="radius_m"):
        load_curving(bad)


def test_a_curving_without_equilibrium_keeps_its_settling_history_marked_incomplete(tmp_path, monkeypatch):
    """No Newton equilibrium near the RK4 state (here forced: the solver fails as fsolve does when the
    settle was too short): `cosim curving` exits 1 and the folder holds the settling history, the thesis
    row and a summary marked incomplete that says why (it used to leave no folder at all). On the Hertz
    path: the failure handling is the same on both, and the Hertz table is the quicker to build."""
    import components.curving.vehicle as vehicle_module
    from cosim.cli import main

    def no_equilibrium(self, table, curve, guess):
        raise RuntimeError("no vehicle equilibrium found: The iteration is not making good progress")

    monkeypatch.setattr(vehicle_module.Vehicle, "steady_state", no_equilibrium)
    out = tmp_path / "curv"
    assert main(["curving", "curving_R150_V6", "--solver", "rk4", "--settle", "0.01", "--contact-model", "hertz",
                 "--out", str(out), "--quiet"]) == 1
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is False and "no vehicle equilibrium" in s["reason"] and "--settle" in s["reason"]
    assert s["thesis_tables_7_1_7_2"]["leading_outer"]["delta_deg"] == 39.0
    history = np.loadtxt(out / "history.csv", delimiter=",", skiprows=1)
    assert history[-1, 0] == pytest.approx(0.01, abs=2e-3) and set(s["rk4_final_state"]) >= {"y1", "psi1"}
    assert "steady_state" not in s
