"""Falling friction (Eqs 2.28-2.29), its two variants, Shen-Hedrick-Elkins and the derivatives."""

import numpy as np
import pytest

from components.contact import (
    ContactModel,
    FallingFriction,
    fastsim,
    friction_derivatives,
    shen_hedrick_elkins,
)

KW = dict(a=0.010, b=0.005, normal_load=42e3, mu=0.3, shear_modulus=7.9e10, poisson=0.27)


def model(variant="weighting", lam=0.3, kappa=0.005, **kw):
    return ContactModel((0.005, 0.005), 62e3, FallingFriction(0.3, lam, kappa, variant), **kw)


def test_falling_factor_limits():
    f = FallingFriction(0.3, 0.4, 0.005)
    assert f.factor(0.0) == pytest.approx(1.0)
    assert f.factor(1e9) == pytest.approx(0.6, rel=1e-6)
    assert f.factor(0.005) == pytest.approx(1 - 0.4 / np.e)


def test_weighting_tends_to_the_kinetic_coefficient():
    m = model(lam=0.3)
    mu_big = -m.mu(0.0, 5.0, 0.0)[1]
    assert mu_big == pytest.approx(0.3 * (1 - 0.3 * np.exp(-0.005 / 5.0)), rel=2e-3)


def test_variants_equal_fastsim_without_falling_and_agree_in_full_sliding():
    plain = model("none")
    for v in ("weighting", "local"):
        m0 = model(v, lam=0.0)
        for g in [(0.0, 0.001, 0.0), (0.002, 0.004, 0.5)]:
            np.testing.assert_allclose(m0.forces(*g), plain.forces(*g), rtol=1e-12, atol=1e-9)
    w, loc = model("weighting", lam=0.4), model("local", lam=0.4)
    # in full sliding every element slips at about the rigid creepage
    mw, ml = w.mu(0.0, 0.05, 0.0)[1], loc.mu(0.0, 0.05, 0.0)[1]
    assert ml == pytest.approx(mw, rel=0.02)
    # ... and they differ near the turning point, where only part of the patch slips
    g = np.linspace(0.001, 0.015, 57)
    dw = w.curve(g)[:, 1]
    dl = loc.curve(g)[:, 1]
    assert np.max(np.abs(dw - dl)) > 1e-3


def test_falling_curve_has_a_turning_point_and_negative_slope_beyond():
    m = model(lam=0.3)
    g = np.linspace(1e-4, 0.05, 500)
    mu = -m.curve(g)[:, 1]
    i = int(np.argmax(mu))
    assert 0 < i < len(g) - 1
    assert np.all(np.diff(mu[i + 5:]) < 0)
    assert mu[-1] < mu[i]


def test_shen_hedrick_elkins_linear_limit_saturation_and_agreement_with_fastsim():
    from components.contact import creep_coefficients

    c = creep_coefficients(KW["a"], KW["b"], KW["poisson"])
    g = 1e-7
    f = shen_hedrick_elkins(g, 0, 0, **KW)
    # F' = mu N (t - t^2/3 + ...): the relative deviation from the linear force is t/3
    assert f[0] == pytest.approx(-KW["shear_modulus"] * KW["a"] * KW["b"] * c.c11 * g, rel=1e-4)
    f = shen_hedrick_elkins(0.0, 1.0, 0.0, **KW)
    assert -f[1] == pytest.approx(0.3 * 42e3, rel=1e-12)
    # without spin the two creep models both approximate Kalker's exact theory (Fig. 2-7)
    gs = np.linspace(-0.05, 0.05, 201)
    fs = np.array([fastsim(0, x, 0, nx=100, ny=100, **KW)[1] for x in gs])
    sh = np.array([shen_hedrick_elkins(0, x, 0, **KW)[1] for x in gs])
    assert np.max(np.abs(fs - sh)) / (0.3 * 42e3) < 0.02


def _fd(m, g0, k, h):
    gp, gm = list(g0), list(g0)
    gp[k] += h
    gm[k] -= h
    return (m.mu(*gp) - m.mu(*gm)) / (2 * h)


@pytest.mark.parametrize("g0", [(0.0, 0.001, 0.0), (0.0, 0.005, 0.0), (0.0, 0.02, 0.0), (0.005, 0.005, 0.0),
                                (0.0, 0.02, 1.5)])
def test_derivatives_are_converged_in_grid_and_step(g0):
    """FASTSIM is piecewise smooth: the slopes must not be noise of the discretisation."""
    ref_model = model(nx=300, ny=300)
    ref = friction_derivatives(ref_model, g0).d_mu_d_gamma
    scale = np.max(np.abs(ref))
    for grid in [(30, 20), (100, 100)]:
        m = model(nx=grid[0], ny=grid[1])
        for h in (3e-6, 1e-5, 3e-5):
            steps = [h, h, h / 0.005, 1e-4 * 62e3]
            d = friction_derivatives(m, g0, steps=steps).d_mu_d_gamma
            assert np.max(np.abs(d - ref)) < 0.02 * scale, (grid, h)


def test_derivative_is_the_slope_of_the_curve_and_odd_symmetric():
    m = model()
    g = np.linspace(0.001, 0.03, 300)
    curve = m.curve(g)[:, 1]
    slope = np.gradient(curve, g)
    for x in (0.004, 0.01, 0.02):
        d = friction_derivatives(m, (0.0, x, 0.0)).d_mu_d_gamma[1, 1]
        assert d == pytest.approx(np.interp(x, g, slope), rel=0.03, abs=0.05)
        dm = friction_derivatives(m, (0.0, -x, 0.0)).d_mu_d_gamma[1, 1]
        assert dm == pytest.approx(d, rel=1e-6)      # mu odd -> slope even


def test_falling_regime_gives_negative_friction_damping():
    """Beyond the turning point |mu| falls: d mu2/d gamma2 > 0 in the sign convention (mu opposes gamma)."""
    d = friction_derivatives(model(), (0.0, 0.02, 0.0))
    assert d.mu[1] < 0
    assert d.d_mu_d_gamma[1, 1] > 0
    # the transverse slope in full sliding: mu1 ~ mu gamma1/|gamma| C11/C22 (bound scaling)
    c = model().coefficients
    assert d.d_mu_d_gamma[0, 0] == pytest.approx(d.mu[1] / 0.02 * c[0] / c[1], rel=0.02)


def test_load_derivative_in_the_linear_regime():
    """F = G a b C gamma: fixed ellipse -> mu ~ 1/N; Hertz ellipse (ab ~ N^(2/3)) -> mu ~ N^(-1/3)."""
    g0 = (0.0, 1e-6, 0.0)
    for scaling, power in (("fixed", -1.0), ("hertz", -1.0 / 3.0)):
        m = model(ellipse_scaling=scaling)
        d = friction_derivatives(m, g0)
        assert d.d_mu_d_normal_load[1] == pytest.approx(power * d.mu[1] / 62e3, rel=2e-3)
    # in full sliding mu does not depend on the load
    d = friction_derivatives(model(lam=0.0), (0.0, 0.05, 0.0))
    assert abs(d.d_mu_d_normal_load[1]) < 1e-6 * 0.3 / 62e3
