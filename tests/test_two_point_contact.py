"""Two-point contact in the frequency domain (cosim/frequency/multi_contact.py): the loop of N contacts on one
wheel and one rail reduces to the single contact, its structures are reciprocal and passive, its closed-loop
roots are the zeros of det(I - Q), and it does not depend on how the contacts or the wheel side are named."""

import numpy as np
import pytest

from components.contact import FrictionDerivatives
from components.structures.transform import CONTACT_ROWS, rigid_transformation
from cosim.analyses.stability import blocks_from_scenario, operating_point_problems
from cosim.frequency.closed_loop import full_closed_loop, roots
from cosim.frequency.loop import g_matrix, h2_matrix, open_loop
from cosim.frequency.multi_contact import ContactPoint, multi_contact_blocks
from cosim.frequency.nyquist import count_unstable
from cosim.input.scenario import Scenario

from .conftest import SCENARIOS

F = np.geomspace(20.0, 5000.0, 600)

#: Case 11 (flange contact at -30 deg, 30 mm to the flange side) with a tread patch at the nominal point
TREAD = {"normal_load_N": 30000.0, "semi_axes_m": {"a": 0.006, "b": 0.004}, "contact_angle_deg": 2.0,
         "creepages": {"longitudinal": -0.001, "lateral": 0.006, "spin_per_m": 0.4},
         "wheel_contact_position_m": {"lateral": 0.004, "vertical": 0.001},
         "rail_contact_position_m": {"lateral": 0.002, "vertical": 0.0005}}


@pytest.fixture(scope="module")
def case11():
    return Scenario.load(SCENARIOS / "case11.yaml")


@pytest.fixture(scope="module")
def two_point(case11):
    return case11.with_overrides({"contact.second_patch": TREAD})


def _single_as_multi(b, extra=()):
    return multi_contact_blocks([b.wheel] + [e[0] for e in extra], [b.rail] + [e[1] for e in extra],
                                [ContactPoint(b.hertz_stiffness, b.derivatives)] + [e[2] for e in extra],
                                b.rolling_speed)


def test_one_contact_is_the_single_contact_loop_of_case_1():
    """N = 1 through the multi-point structures gives today's Q and closed-loop matrix of Case 1 to round-off."""
    b = blocks_from_scenario(Scenario.load(SCENARIOS / "case01.yaml"))
    m = _single_as_multi(b)
    q1, qm = open_loop(b, F).q, open_loop(m, F).q
    assert np.abs(qm - q1).max() < 1e-12 * np.abs(q1).max()
    a1, am = full_closed_loop(b)[0], full_closed_loop(m)[0]
    assert np.abs(am - a1).max() < 1e-12 * np.abs(a1).max()


def test_a_second_contact_without_load_or_friction_changes_nothing():
    """A second point with no friction and a vanishing contact spring (N0 -> 0, k_H ~ N0^(1/3) -> 0): the
    same det(I - Q) (so the same encirclements), eigenloci plus three zeros, and the same unstable roots."""
    b = blocks_from_scenario(Scenario.load(SCENARIOS / "case01.yaml"))
    z3 = np.zeros(3)
    idle = ContactPoint(1e-4, FrictionDerivatives((0.0, 0.0, 0.0), 0.0, z3, np.zeros((3, 3)), z3))
    w2 = b.wheel.at_contact(0.01, 0.002, np.radians(3.0))
    r2 = b.rail.at_contact(0.005, 0.0, np.radians(3.0))
    m = _single_as_multi(b, [(w2, r2, idle)])
    q1, q2 = open_loop(b, F).q, open_loop(m, F).q
    d1, d2 = np.linalg.det(np.eye(3) - q1), np.linalg.det(np.eye(6) - q2)
    np.testing.assert_allclose(d2, d1, rtol=1e-6)
    e1 = np.sort(np.abs(np.linalg.eigvals(q1)), axis=1)
    e2 = np.sort(np.abs(np.linalg.eigvals(q2)), axis=1)
    np.testing.assert_allclose(e2[:, 3:], e1, rtol=1e-5, atol=1e-9 * e1.max())
    assert e2[:, :3].max() < 1e-6 * e1.max()
    lam1, lam2 = roots(*full_closed_loop(b)).eigenvalues, roots(*full_closed_loop(m)).eigenvalues
    assert count_unstable(lam1) > 0
    assert count_unstable(lam2) == count_unstable(lam1)
    u1 = np.sort_complex(lam1[lam1.real > 1e-6])
    u2 = np.sort_complex(lam2[lam2.real > 1e-6])
    np.testing.assert_allclose(u2, u1, rtol=1e-6)


def test_structures_are_reciprocal_passive_and_eq_5_26_between_points(two_point):
    """Y(P1, P2) = Y(P2, P1)^T, the Hermitian part of Y positive semi-definite at every frequency, each point
    block the body moved to that point alone, and the wheel's cross block T1 Y(P0) T2^T (Eq 5.26) from the
    nominal 6 x 6 modal mobility."""
    b = blocks_from_scenario(two_point)
    w = 2 * np.pi * F
    for body in (b.wheel, b.rail):
        y = body.mobility(w)
        assert y.shape == (len(F), 8, 8)
        np.testing.assert_allclose(y[:, :4, 4:], np.swapaxes(y[:, 4:, :4], 1, 2), rtol=1e-12, atol=1e-18)
        herm = 0.5 * (y + np.conj(np.swapaxes(y, 1, 2)))
        ev = np.linalg.eigvalsh(herm)
        assert ev.min() >= -1e-9 * np.abs(ev).max()
        for k, p in enumerate(body.points):
            np.testing.assert_allclose(y[:, 4 * k:4 * k + 4, 4 * k:4 * k + 4], p.mobility(w), rtol=1e-10,
                                       atol=1e-12 * np.abs(y).max())
    # the wheel's cross block from the wheel at P0 (the main point's modeshapes moved back), all six directions
    p = [two_point.patches()[k] for k in (0, 1)]
    t = [rigid_transformation(q.wheel_position.lateral, q.wheel_position.vertical, np.radians(q.contact_angle_deg))
         for q in p]
    ws = two_point.wheel_structure()
    t0_inv = np.linalg.inv(t[0])               # wheel_structure() is the P0 wheel moved to the main point
    phi0 = t0_inv @ ws.mass_normalised_modeshape
    h = 1j * w[:, None] / (ws.omega ** 2 - w[:, None] ** 2 + 2j * ws.damping_ratio * ws.omega * w[:, None])
    y0 = np.einsum("in,fn,jn->fij", phi0, h, phi0)                      # 6 x 6 at P0
    cross = (t[0] @ y0 @ t[1].T)[:, CONTACT_ROWS[:, None], CONTACT_ROWS[None, :]]
    np.testing.assert_allclose(b.wheel.mobility(w)[:, :4, 4:], cross, rtol=1e-9, atol=1e-12 * np.abs(cross).max())


def _transfer(ss, s):
    return np.stack([ss.c @ np.linalg.solve(z * np.eye(ss.n_states) - ss.a, ss.b) for z in s])


def test_two_contact_roots_are_zeros_of_det_i_minus_q(two_point):
    """The state-space closed loop of two contacts (4N forces) has its roots where det(I - Q(s)) vanishes, Q from
    the frequency-domain formulas on the structures' own state spaces (not their mobility())."""
    b = blocks_from_scenario(two_point)
    assert operating_point_problems(two_point, b) == []
    lam = np.linalg.eigvals(full_closed_loop(b)[0])
    lam = lam[(lam.imag > 2 * np.pi * 100) & (lam.imag < 2 * np.pi * 3000)][:8]
    s = np.concatenate([lam, lam + 2j * np.pi * 7.0])
    y = _transfer(b.wheel.state_space(), s) + _transfer(b.rail.state_space(), s)
    for k, kh in enumerate(b.hertz_stiffnesses()):
        y[:, 4 * k + 2, 4 * k + 2] += s / kh
    q = np.einsum("ij,fjk->fik", b.h1(), g_matrix(y)) + h2_matrix(y, b.normal_force_gain())
    d = np.abs(np.linalg.det(np.eye(6)[None] - q))
    n = len(lam)
    assert np.all(d[:n] < 1e-6 * d[n:])
    # G is the Schur complement: its inverse is the tangential block of Y^-1 (block inversion)
    t = np.array([0, 1, 3, 4, 5, 7])
    np.testing.assert_allclose(np.linalg.inv(g_matrix(y)), np.linalg.inv(y)[:, t[:, None], t[None, :]], rtol=1e-7)


def test_naming_the_contacts_the_other_way_round_or_mirroring_the_wheel_changes_no_root(case11, two_point):
    """The roots do not depend on which patch is called the main one, nor on the side: the left-hand mirror
    image (lateral positions, contact angles, lateral and spin creepages reversed) has the same roots."""
    lam = np.sort_complex(roots(*full_closed_loop(blocks_from_scenario(two_point))).eigenvalues)
    c = case11.contact
    main = {"normal_load_N": c.normal_load_N, "semi_axes_m": {"a": c.semi_axes_m.a, "b": c.semi_axes_m.b},
            "hertz_stiffness_N_m": c.hertz_stiffness_N_m, "contact_angle_deg": c.contact_angle_deg,
            "creepages": {"longitudinal": c.creepages.longitudinal, "lateral": c.creepages.lateral,
                          "spin_per_m": c.creepages.spin_per_m},
            "wheel_contact_position_m": {"lateral": case11.wheel.contact_position_m.lateral, "vertical": 0.0},
            "rail_contact_position_m": {"lateral": case11.rail.contact_position_m.lateral, "vertical": 0.0}}

    def as_main(p, sign=1.0):
        return {"contact.normal_load_N": p["normal_load_N"], "contact.semi_axes_m": p["semi_axes_m"],
                "contact.hertz_stiffness_N_m": p.get("hertz_stiffness_N_m"),
                "contact.contact_angle_deg": sign * p["contact_angle_deg"],
                "contact.creepages": {"longitudinal": p["creepages"]["longitudinal"],
                                      "lateral": sign * p["creepages"]["lateral"],
                                      "spin_per_m": sign * p["creepages"]["spin_per_m"]},
                "wheel.contact_position_m": {"lateral": sign * p["wheel_contact_position_m"]["lateral"],
                                             "vertical": p["wheel_contact_position_m"]["vertical"]},
                "rail.contact_position_m": {"lateral": sign * p["rail_contact_position_m"]["lateral"],
                                            "vertical": p["rail_contact_position_m"]["vertical"]}}

    def mirrored(p):
        m = as_main(p, -1.0)
        return {"normal_load_N": p["normal_load_N"], "semi_axes_m": p["semi_axes_m"],
                "hertz_stiffness_N_m": m["contact.hertz_stiffness_N_m"],
                "contact_angle_deg": m["contact.contact_angle_deg"], "creepages": m["contact.creepages"],
                "wheel_contact_position_m": m["wheel.contact_position_m"],
                "rail_contact_position_m": m["rail.contact_position_m"]}

    swapped = case11.with_overrides({**as_main(TREAD), "contact.second_patch": main})
    left = case11.with_overrides({**as_main(main, -1.0), "wheel.side": "left",
                                  "contact.second_patch": mirrored(TREAD)})
    for other in (swapped, left):
        lam_o = np.sort_complex(roots(*full_closed_loop(blocks_from_scenario(other))).eigenvalues)
        big = lam[np.abs(lam) > 1.0]
        near = np.array([lam_o[np.argmin(np.abs(lam_o - z))] for z in big])
        np.testing.assert_allclose(near, big, rtol=1e-8)
    assert count_unstable(lam) > 0
