"""Frequency-domain loop and closed-loop roots: analytic limits and independent paths agree."""

import dataclasses

import numpy as np
import pytest
import yaml

from components.contact import FrictionDerivatives
from cosim.analyses.stability import blocks_from_scenario, operating_point_problems
from cosim.frequency.closed_loop import full_closed_loop, wheel_only_closed_loop
from cosim.frequency.loop import LoopBlocks, g_matrix, h2_matrix, open_loop, siso_lateral
from cosim.frequency.nyquist import analyse, count_unstable
from cosim.input.scenario import Scenario

from .conftest import SCENARIOS, unchecked

ALL_SCENARIOS = sorted(p.name for p in SCENARIOS.glob("*.yaml")
                       if yaml.safe_load(p.read_text()).get("kind", "contact") == "contact")


def load_blocks(name, **overrides):
    sc = Scenario.load(SCENARIOS / name, overrides=overrides or None)
    return sc, blocks_from_scenario(sc)


# ---- the single-mode wheel (Chapter 4) ----------------------------------------------------

@pytest.mark.parametrize("gamma20", [0.5e-3, 1.5e-3, 2.5e-3, 3.0e-3, 5e-3, 1e-2, 2e-2])
def test_single_mode_wheel_boundary_c_e_plus_c1(gamma20):
    """Eq 4.25: stable iff c_e + c1 > 0; SISO Nyquist, roots and the formula agree."""
    sc, b = load_blocks("single_mode_wheel_unstable.yaml", **{"contact.creepages.lateral": gamma20})
    w = b.wheel
    m, zeta, omega = w.modal_mass_kg[0], w.damping_ratio[0], w.omega[0]
    c1 = 2 * zeta * m * omega
    c_e = -b.normal_load / b.rolling_speed * b.derivatives.d_mu_d_gamma[1, 1]      # Eq 4.29
    analytic_unstable = c_e + c1 < 0
    r = analyse(b, (0.0, 500.0))
    assert (len(r.siso_unstable) == 1) == analytic_unstable
    assert (count_unstable(r.roots_full) == 2) == analytic_unstable
    assert r.nyquist_unstable_count == count_unstable(r.roots_full)
    # exact for one mode: at omega_r the open loop is real, q = -c_e/c1
    q_r = siso_lateral(b, [w.frequency_hz[0]])[0]
    assert q_r.real == pytest.approx(-c_e / c1, rel=1e-9)
    assert abs(q_r.imag) < 1e-9 * abs(q_r)
    if analytic_unstable:
        assert r.siso_unstable[0]["loop_gain"] == pytest.approx(-c_e / c1, rel=1e-3)
    # the closed loop is m s^2 + (c1 + c_e) s + k = 0 (Eq 4.19)
    expected = np.sort_complex(np.roots([m, c1 + c_e, m * omega ** 2]))
    np.testing.assert_allclose(np.sort_complex(r.roots_full), expected, rtol=1e-7)


def test_single_mode_stable_below_turning_point_and_damping_cures_it():
    assert analyse(load_blocks("single_mode_wheel_stable.yaml")[1], (0, 500)).nyquist_unstable_count == 0
    assert analyse(load_blocks("single_mode_wheel_unstable.yaml")[1], (0, 500)).nyquist_unstable_count == 2
    assert analyse(load_blocks("single_mode_wheel_damped.yaml")[1], (0, 500)).nyquist_unstable_count == 0


# ---- MIMO loop ------------------------------------------------------------------------------

def lateral_only(b: LoopBlocks) -> LoopBlocks:
    d = b.derivatives
    j = np.zeros((3, 3))
    j[1, 1] = d.d_mu_d_gamma[1, 1]
    mu = np.array([0.0, d.mu[1], 0.0])
    dn = np.array([0.0, d.d_mu_d_normal_load[1], 0.0])
    return dataclasses.replace(b, derivatives=FrictionDerivatives(d.creepages, d.normal_load, mu, j, dn))


def test_lateral_only_eigenvalue_equals_siso_q():
    _, b = load_blocks("case01.yaml")
    bl = lateral_only(b)
    f = np.linspace(50, 5000, 2000)
    q = open_loop(bl, f)
    e = q.eigenvalues()
    big = e[np.arange(len(f)), np.argmax(np.abs(e), axis=1)]
    np.testing.assert_allclose(big, siso_lateral(bl, f), rtol=1e-9, atol=1e-12)
    assert np.abs(np.sort(np.abs(e), axis=1)[:, :2]).max() < 1e-9 * np.abs(big).max()


def _transfer(ss, s):
    """C (sI - A)^-1 B at complex s, from a block's state space (independent of mobility())."""
    return np.stack([ss.c @ np.linalg.solve(z * np.eye(ss.n_states) - ss.a, ss.b) for z in s])


def test_full_roots_are_zeros_of_det_i_minus_q():
    """The state-space roots make det(I - Q(s)) vanish, Q from the frequency-domain formulas."""
    _, b = load_blocks("case11.yaml", **{"contact.creepages.lateral": 0.02})
    a, _ = full_closed_loop(b)
    lam = np.linalg.eigvals(a)
    lam = lam[(lam.imag > 2 * np.pi * 100) & (lam.imag < 2 * np.pi * 3000)][:8]
    s = np.concatenate([lam, lam + 2j * np.pi * 7.0])       # roots, and points beside them
    y = _transfer(b.wheel.state_space(), s) + _transfer(b.rail.state_space(), s)
    y[:, 2, 2] += s / b.hertz_stiffness
    q = np.einsum("ij,fjk->fik", b.h1(), g_matrix(y)) + h2_matrix(y, b.normal_force_gain())
    d = np.abs(np.linalg.det(np.eye(3)[None] - q))
    n = len(lam)
    # |det| at a root is tiny compared with its value 7 Hz away
    assert np.all(d[:n] < 1e-6 * d[n:])


@pytest.mark.parametrize("name", ALL_SCENARIOS)
def test_nyquist_count_equals_full_root_count(name):
    sc, b = load_blocks(name)
    r = analyse(b, sc.frequency.range_hz)
    assert abs(r.nyquist_raw - r.nyquist_unstable_count) < 0.05
    assert r.nyquist_unstable_count == count_unstable(r.roots_full)


@pytest.mark.parametrize("name", ["case01.yaml", "case10.yaml", "twin_disc_dry.yaml"])
def test_refining_the_grid_does_not_change_the_unstable_set(name):
    sc, b = load_blocks(name)
    rng = sc.frequency.range_hz
    r1 = analyse(b, rng, density=1.0)
    r3 = analyse(b, rng, density=3.0)
    assert len(r1.unstable) == len(r3.unstable)
    for u1, u3 in zip(r1.unstable, r3.unstable, strict=True):
        assert u1["frequency_hz"] == pytest.approx(u3["frequency_hz"], abs=0.05)
        assert u1["loop_gain"] == pytest.approx(u3["loop_gain"], rel=0.01)
        assert u1["mode"] == u3["mode"]
    assert r1.nyquist_unstable_count == r3.nyquist_unstable_count


def test_rigid_rail_without_vertical_coupling_reduces_to_eq_5_92():
    """Lateral friction only, no normal force (k_H -> 0): mode i is unstable iff c_e + c_i < 0,
    c_i = 2 zeta_i omega_i / phi_2i^2 (Eqs 5.85-5.92), with roots -phi^2 (c_e + c_i)/2 +- j omega_i."""
    _, b = load_blocks("case01.yaml")
    bl = dataclasses.replace(lateral_only(b), hertz_stiffness=1e-6)
    lam = np.linalg.eigvals(wheel_only_closed_loop(bl, (1,)))
    w = b.wheel
    phi2 = w.contact_modeshape[1]
    c_e = -b.normal_load / b.rolling_speed * b.derivatives.d_mu_d_gamma[1, 1]
    flex = np.array([k == "flexible" for k in w.kinds]) & (np.abs(phi2) > 1e-3)
    for i in np.nonzero(flex)[0]:
        c_i = 2 * w.damping_ratio[i] * w.omega[i] / phi2[i] ** 2
        expected = -phi2[i] ** 2 * (c_e + c_i) / 2
        z = lam[np.argmin(np.abs(lam - (expected + 1j * w.omega[i])))]
        assert (z.real > 0) == (c_e + c_i < 0), w.labels[i]
        assert z.real == pytest.approx(expected, rel=0.15), w.labels[i]


def test_wheel_only_and_full_roots_can_differ_as_in_case_5():
    """Section 5.7.3.3: Case 5 unstable in the MIMO analysis, stable in the reduced lateral loop, where the
    longitudinal creepage 0.005 has removed the lateral falling slope at the steady point. So it is with Kalker's
    table for the actual ellipse; with Table C-1's coefficients (shipped, docs/validation.md "Which Kalker
    coefficients Chapter 5 used") a slight falling slope is left and the reduced loop is just unstable."""
    table = {"contact.creep_coefficients": None}
    sc, b = load_blocks("case05.yaml", **table)
    r = analyse(b, sc.frequency.range_hz)
    assert r.nyquist_unstable_count > 0
    assert count_unstable(r.roots_wheel_only) == 0
    from components.contact import friction_derivatives

    shipped = Scenario.load(SCENARIOS / "case05.yaml")
    slope = [friction_derivatives(s.contact_model(), s.steady_creepages()).d_mu_d_gamma[1, 1] for s in (sc, shipped)]
    assert slope[0] < 0 < slope[1]          # mu2 < 0: |mu2| rising with the table, falling with Table C-1's



def test_an_absurd_operating_point_gets_no_stable_verdict(tmp_path):
    """At N0 = 1e300 N the linearised loop (friction forces of a few 1e5 N on a 1e300 N load) says
    stable while the time domain diverges at once: the contact spring would be compressed by 1e291 m,
    far beyond the patch Hertz's theory describes. A non-finite contact stiffness gives NaN loops. Both
    are refused with the reason (results marked incomplete), never called stable; the shipped cases
    pass the same check."""
    from cosim.analyses.stability import StabilityUntrusted, run_stability

    base = Scenario.load(SCENARIOS / "case01.yaml")
    assert operating_point_problems(base, blocks_from_scenario(base)) == []
    for name, sc, words in (("load", unchecked(base, contact__normal_load_N=1e300), "compresses the contact"),
                            ("stiffness", unchecked(base, contact__hertz_stiffness_N_m=float("nan")), "not finite")):
        with pytest.raises(StabilityUntrusted, match=words):
            run_stability(sc, tmp_path / name, plots=False)
        s = yaml.safe_load((tmp_path / name / "summary.json").read_text())
        assert s["complete"] is False and s["trusted"] is False and words in s["reason"], name
        assert "unstable" not in s and "nyquist_unstable_count" not in s, name


@pytest.mark.parametrize("name", ALL_SCENARIOS)
def test_every_shipped_operating_point_is_trusted(name):
    sc, blocks = load_blocks(name)
    assert operating_point_problems(sc, blocks) == []
