"""The 17-DOF curving's non-Hertzian contacts (issue 23 item 3; components/curving/patch_table.py and
patch_forces.py): the nearly Hertzian tread contact against the Hertz path, two-point contact at the
flange root, mirror symmetry and evenness in the yaw, the table against direct solves at an in-between
shift and yaw, the wheelset's force balance, the load scaling against a direct solve."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.optimize import brentq

from components.contact.normal_problem import combined_modulus
from components.curving.patch_table import TABLE_GRID, PatchTable, solve_wheel
from components.curving.patches import wheel_patches
from components.curving.vehicle import Vehicle, VehicleParameters
from components.curving.wheelset import (
    GRAVITY,
    SIDE_SIGN,
    ContactTable,
    CurveConditions,
    contact_forces,
)
from components.geometry.contact_geometry import ContactGeometry, TrackGeometry
from components.geometry.gap import WheelRailGap, WheelsetPose

ROOT = 6.1e-3      # S1002 / UIC 60 1:20: the left wheel's tread, flange-root and root patches all touch


@pytest.fixture(scope="module")
def setup():
    params = VehicleParameters.load("class158")
    ws = Vehicle(params).wheelset
    track = TrackGeometry(rail_inclination=1 / 20, nominal_rolling_radius=params.p["nominal_wheel_radius"])
    cg = ContactGeometry(track)
    half = np.array([1e-3, 3e-3, 5e-3, 5.8e-3, 5.9e-3, 6.0e-3, 6.05e-3, ROOT])
    shifts = np.round(np.r_[-half[::-1], 0.0, half], 9)
    # both wheels solved (mirror=False), so that the mirror symmetry below is the geometry's, not the table's;
    # one yawed row (10 mrad) over the flange zone, the default's first
    patches = PatchTable.build(cg, 0.5 * ws.axle_load, ws.shear_modulus, ws.poisson, shifts=shifts,
                               yaws=(0.0, 10e-3), mirror=False)
    hertz = ContactTable.build(cg, max_shift=0.012, step=2e-4)
    return ws, cg, patches, hertz


def test_one_tread_patch_per_wheel_agrees_with_hertz(setup):
    ws, _cg, patches, hertz = setup
    curve = CurveConditions(300.0, 10.0)
    for y, psi in ((0.0, 0.0), (1e-3, 2e-3), (-1e-3, -1e-3)):
        fh, fp = contact_forces(ws, hertz, curve, y, psi), contact_forces(ws, patches, curve, y, psi)
        for side in SIDE_SIGN:
            h, p = fh.contacts[side], fp.contacts[side]
            assert len(p.patches) == 1 and abs(p.contact_angle) < np.radians(2.0)
            assert p.normal_load == pytest.approx(h.normal_load, rel=0.01)
            mu_n = ws.friction * h.normal_load
            assert abs(p.longitudinal_force - h.longitudinal_force) < 0.05 * mu_n
            assert abs(p.lateral_force - h.lateral_force) < 0.05 * mu_n
            # the same kinematics: the creepages of the real patch's centroid and of the rigid point
            assert p.longitudinal_creepage == pytest.approx(h.longitudinal_creepage, abs=2e-4)
            assert p.lateral_creepage == pytest.approx(h.lateral_creepage, abs=1e-5)
        assert abs(fp.lateral - fh.lateral) < 0.05 * ws.friction * ws.axle_load
        assert abs(fp.yaw_moment - fh.yaw_moment) < 0.05 * abs(fh.yaw_moment) + 50.0


def _wheelset_balance(forces, y):
    """(vertical, roll moment about the axle centre) of all patch forces on the wheelset, from the force
    vectors in the track frame: normal N (0, -sgn sin d, cos d), lateral creep T2 (0, cos d, sgn sin d),
    at (y_c - y, -r) from the axle centre."""
    vertical = roll = 0.0
    for side, sgn in SIDE_SIGN.items():
        for p in forces.contacts[side].patches:
            d, n, t2 = p["contact_angle"], p["normal_load"], p["forces"][1]
            fy = -sgn * n * np.sin(d) + t2 * np.cos(d)
            fz = n * np.cos(d) + sgn * t2 * np.sin(d)
            vertical += fz
            roll += (p["track_lateral_position"] - y) * fz + p["rolling_radius"] * fy
    return vertical, roll


def test_two_point_contact_at_the_flange_root(setup):
    ws, _cg, patches, _hertz = setup
    curve = CurveConditions(150.0, 6.0)
    f = contact_forces(ws, patches, curve, ROOT, 5e-3, roll_moment=2.0e3)
    left = f.contacts["left"].patches
    angles = sorted(np.degrees(p["contact_angle"]) for p in left)
    assert len(left) >= 2 and angles[0] < 3.0 and angles[-1] > 15.0       # tread and flange root together
    assert sum(p["share"] for p in left) == pytest.approx(1.0, abs=1e-12)
    assert min(p["normal_load"] for p in left) > 0.05 * f.contacts["left"].normal_load
    assert len(f.contacts["right"].patches) == 1                           # the inner wheel on its tread
    # one rigid wheel, two rolling radii: the patch on the larger radius (the flange root) slips forward
    # against the tread's, their longitudinal creepages apart by the radius difference over the radius
    # (plus the curve's difference in lateral position over R0; no yaw rate here)
    tread, root = min(left, key=lambda p: p["contact_angle"]), max(left, key=lambda p: p["contact_angle"])
    r_mean = patches.at(ROOT, 5e-3)["mean_rolling_radius"]
    assert root["rolling_radius"] - tread["rolling_radius"] > 3e-3
    expected = (-(root["rolling_radius"] - tread["rolling_radius"]) / r_mean
                + (root["track_lateral_position"] - tread["track_lateral_position"]) / curve.radius)
    assert root["creepages"][0] - tread["creepages"][0] == pytest.approx(expected, rel=1e-6)
    assert root["forces"][0] * tread["forces"][0] < 0.0                    # opposite longitudinal creep forces
    assert f.roll_balance
    vertical, roll = _wheelset_balance(f, ROOT)
    load = ws.axle_load * np.cos(curve.cant)
    assert vertical == pytest.approx(load, rel=1e-3)                      # Eq F.1
    assert roll == pytest.approx(-2.0e3, abs=1e-3 * load * 0.75)            # Eq F.2 with M_wb


def test_mirror_symmetry_of_the_table(setup):
    ws, cg, patches, _hertz = setup
    mirrored = PatchTable.build(cg, 0.5 * ws.axle_load, ws.shear_modulus, ws.poisson, shifts=[-ROOT, 0.0, ROOT],
                                yaws=(0.0, 10e-3))
    for y, psi in ((-ROOT, 0.0), (0.0, 0.0), (ROOT, 0.0), (-ROOT, 7e-3), (-ROOT, -7e-3)):
        # mirror=True (the default) gives the solved right wheel, at zero yaw and in the yawed row
        solved, copied = patches.at(y, psi)["right_patches"], mirrored.at(y, psi)["right_patches"]
        assert len(solved) == len(copied)
        for a, b in zip(solved, copied, strict=True):
            for key in ("share", "contact_angle", "normal_force", "track_lateral_position", "semi_axis_b"):
                assert b[key] == pytest.approx(a[key], rel=1e-6, abs=1e-9), (y, psi, key)
    for y, psi in ((3e-3, 0.0), (ROOT, 0.0), (ROOT, 7e-3)):
        plus, minus = patches.at(y, psi), patches.at(-y, -psi)
        left, right = plus["left_patches"], minus["right_patches"]
        assert len(left) == len(right) >= 1
        for a, b in zip(left, right, strict=True):
            for key in ("share", "contact_angle", "normal_force", "area", "length", "width", "rolling_radius",
                        "wheel_lateral_position"):
                assert b[key] == pytest.approx(a[key], rel=1e-6, abs=1e-9), (y, key)
            assert b["track_lateral_position"] == pytest.approx(-a["track_lateral_position"], abs=1e-9)
        assert minus["roll_angle"] == pytest.approx(-plus["roll_angle"], abs=1e-9)


def test_patches_even_in_the_yaw_and_mirrored(setup):
    """The wheel a surface of revolution about its axle, the rail a prism along x: the wheelset yawed by
    -psi is the one yawed by +psi reflected in x (the same patches, their x reversed), and the right
    wheel at (-y, -psi) the left one at (y, psi) reflected in y (the same patches, their x kept)."""
    ws, cg, _patches, _hertz = setup
    y, psi, load = 6.2e-3, 12e-3, 0.5 * ws.axle_load
    ref, _ = solve_wheel(cg, y, psi, "left", load, ws.shear_modulus, ws.poisson)
    assert len(ref) == 3 and min(abs(p.position[0]) for p in ref) > 5e-3       # three patches, off x = 0 by the yaw
    for side, shift, yaw, lead in (("left", y, -psi, -1.0), ("right", -y, -psi, +1.0), ("right", -y, psi, -1.0)):
        other, _ = solve_wheel(cg, shift, yaw, side, load, ws.shear_modulus, ws.poisson)
        assert len(other) == len(ref)
        for a, b in zip(ref, other, strict=True):
            assert b.normal_force == pytest.approx(a.normal_force, rel=1e-6)
            assert b.area == pytest.approx(a.area, rel=1e-6)
            assert b.region.contact_angle == pytest.approx(a.region.contact_angle, abs=1e-9)
            assert b.position[0] == pytest.approx(lead * a.position[0], abs=1e-8)
            assert abs(b.position[1]) == pytest.approx(abs(a.position[1]), abs=1e-8)


def _slot_shares(table_patches, direct, load):
    """{slot: share} of the table's patches and of a direct solve's (each assigned to the table's slot of
    the nearest wheel lateral position S)."""
    tab = {p["slot"]: p["share"] for p in table_patches}
    out = {}
    for d in direct:
        k = min(table_patches, key=lambda p: abs(p["wheel_lateral_position"] - d.region.wheel_lateral_position))
        out[k["slot"]] = out.get(k["slot"], 0.0) + d.normal_force * d.region.vertical_cosine / load
    return tab, out


def test_table_against_a_direct_solve_at_an_in_between_shift_and_yaw(setup):
    """On the default table's flange-root grid (0.05 mm, yaws 0/10/15/20 mrad), between the rows in both:
    the shares of the tread, hollow and flange-root patches within 0.02 and the main patch's contact
    angle within 0.3 deg of a direct solve (measured 0.005 and 0.01 deg), where the zero-yaw row is 0.04
    or more off in a share: the yaw matters there and the table has it."""
    ws, cg, _patches, _hertz = setup
    load = 0.5 * ws.axle_load
    table = PatchTable.build(cg, load, ws.shear_modulus, ws.poisson, shifts=[-6.25e-3, -6.2e-3, 6.2e-3, 6.25e-3])
    y, psi = 6.225e-3, 12.5e-3
    direct, _ = solve_wheel(cg, y, psi, "left", load, ws.shear_modulus, ws.poisson)
    at = table.at(y, psi)["left_patches"]
    tab, ref = _slot_shares(at, direct, load)
    assert len(tab) == len(ref) == 3
    assert max(abs(tab[k] - ref[k]) for k in ref) < 0.02
    main = max(at, key=lambda p: p["share"])
    main_direct = max(direct, key=lambda p: p.normal_force * p.region.vertical_cosine)
    assert np.degrees(abs(main["contact_angle"] - main_direct.region.contact_angle)) < 0.3
    zero, ref0 = _slot_shares(table.at(y, 0.0)["left_patches"], direct, load)
    assert max(abs(zero[k] - ref0[k]) for k in ref0) > 0.04
    # beyond the last yaw the last row (clamped, and noted)
    assert table.at(y, -30e-3)["left_patches"] == table.at(y, 20e-3)["left_patches"]
    assert table.largest_yaw_beyond == pytest.approx(30e-3)


def test_tread_patch_barely_depends_on_the_yaw(setup):
    """Away from the flange (3 mm) the table's yawed rows are the zero-yaw patch: a direct solve at
    20 mrad has the same contact angle within 0.05 deg, area within 4 % (3.2 % measured: the patch of a
    yawed wheel is a little smaller), rolling radius within 5 um."""
    ws, cg, patches, _hertz = setup
    tab = patches.at(3e-3, 20e-3)["left_patches"]
    direct, _ = solve_wheel(cg, 3e-3, 20e-3, "left", patches.reference_load, ws.shear_modulus, ws.poisson)
    assert len(tab) == len(direct) == 1
    assert np.degrees(abs(tab[0]["contact_angle"] - direct[0].region.contact_angle)) < 0.05
    assert tab[0]["area"] == pytest.approx(direct[0].area, rel=0.04)
    assert tab[0]["rolling_radius"] == pytest.approx(direct[0].region.rolling_radius, abs=5e-6)


def test_steady_state_of_a_wheelset_held_in_yaw_balances_the_forces(setup):
    ws, _cg, patches, _hertz = setup
    curve = CurveConditions(1000.0, 15.0, cant=np.radians(1.0))
    external = ws.mass * curve.lateral_acceleration

    def lateral(y):
        return contact_forces(ws, patches, curve, y, 0.0, roll_moment=1.5e3).lateral + external

    # the wheelset held at zero yaw (the yaw moment goes to its bogie): the lateral equilibrium, where the
    # cant deficiency's force is taken by the patches of the outer wheel's tread and flange root
    y = brentq(lateral, 1e-3, ROOT, xtol=1e-10)
    f = contact_forces(ws, patches, curve, y, 0.0, roll_moment=1.5e3)
    assert len(f.contacts["left"].patches) >= 2 and f.roll_balance
    assert abs(f.lateral + external) < 1e-6 * ws.axle_load
    vertical, roll = _wheelset_balance(f, y)
    load = ws.axle_load * (np.cos(curve.cant) + curve.speed ** 2 / (curve.radius * GRAVITY) * np.sin(curve.cant))
    assert vertical == pytest.approx(load, rel=1e-3)
    assert roll == pytest.approx(-1.5e3, abs=1e-3 * load * ws.half_gauge)


def test_load_scaling_against_a_direct_solve(setup):
    ws, cg, patches, _hertz = setup
    gaps = WheelRailGap(cg)
    e_star = combined_modulus(shear_modulus=ws.shear_modulus, poisson=ws.poisson)
    ref = patches.reference_load
    for y, load in ((0.0, 1.3 * ref), (0.0, 0.7 * ref)):
        rigid = cg.solve(y)
        pose = WheelsetPose(y, 0.0, rigid.roll_angle, gaps.r0 - rigid.axle_drop)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            direct = wheel_patches(gaps, pose, +1, load, e_star, grid=TABLE_GRID)
        assert len(direct) == 1
        tab = patches.at(y)["left_patches"][0]
        s = (direct[0].normal_force / tab["normal_force"]) ** (1.0 / 3.0)
        assert direct[0].max_pressure == pytest.approx(tab["max_pressure"] * s, rel=0.03)
        assert direct[0].area == pytest.approx(tab["area"] * s * s, rel=0.06)


def test_every_patch_of_a_two_point_contact_is_a_squeal_contact_with_the_curving_forces(setup):
    """Each patch's contact row (summary.json patches[].row) as the squeal case's main contact or its
    contact.second_patch: without the falling law its steady forces on the rail (squeal frame, rail minus
    wheel) are minus the curving's forces on the wheel at that patch, for the left (mirrored) wheel's tread
    and flange-root patches alike, and the loop of both patches is trusted."""
    import yaml

    from cosim.analyses.curving import patch_rows
    from cosim.analyses.stability import blocks_from_scenario, operating_point_problems
    from cosim.input.scenario import Scenario
    from cosim.studies.bogie_cases import contact_scenario, second_patch_row

    from .conftest import SCENARIOS

    ws, _cg, patches, _hertz = setup
    f = contact_forces(ws, patches, CurveConditions(300.0, 10.0), ROOT, 2e-3)
    st = f.contacts["left"]
    rows = patch_rows(st, "left")
    assert len(rows) >= 2
    main = next(p["row"] for p in rows if p["normal_force_kN"] == max(q["normal_force_kN"] for q in rows))
    kw = dict(speed=10.0, friction=ws.friction, title="t", source="t", wheel_definition="class158_wheel_right.yaml",
              rail_definition="uic60_rail.yaml", falling_ratio=0.0, saturation_coefficient=0.005,
              shear_modulus=ws.shear_modulus, poisson=ws.poisson)
    second = second_patch_row(rows, main)
    assert second is not None and second != main
    for p, patch in zip(rows, st.patches, strict=True):
        if p["row"] == main:
            continue
        doc = contact_scenario(main, "leading_outer", **kw, second_patch=p["row"])
        doc["contact"]["fastsim"] = {"nx": ws.fastsim_grid[0], "ny": ws.fastsim_grid[1]}
        sc = Scenario.from_text(yaml.safe_dump(doc), name="case.yaml", base_dir=SCENARIOS)
        got = sc.contact_model(1).forces(*sc.steady_creepages(1))
        f1, f2, mz = patch["forces"]
        scale = ws.friction * patch["normal_load"]
        np.testing.assert_allclose(np.asarray(got)[:3] / scale, np.array([-f1, f2, mz]) / scale, atol=1e-6)
        assert operating_point_problems(sc, blocks_from_scenario(sc)) == []
