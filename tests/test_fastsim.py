"""FASTSIM against Kalker's linear theory, the continuum limit and its symmetries."""

import math

import numpy as np
import pytest

from components.contact import creep_coefficients, fastsim

G, NU = 7.9e10, 0.27
A, B, N, MU = 0.010, 0.005, 42e3, 0.3
KW = dict(a=A, b=B, normal_load=N, mu=MU, shear_modulus=G, poisson=NU)


def coeffs(a=A, b=B):
    return creep_coefficients(a, b, NU)


@pytest.mark.parametrize("a,b", [(0.010, 0.005), (0.005, 0.005), (0.004, 0.008)])
def test_linear_limit_matches_kalker(a, b):
    c = coeffs(a, b)
    g = 1e-7
    kw = {**KW, "a": a, "b": b}
    f1 = fastsim(g, 0, 0, **kw)[0]
    f2 = fastsim(0, g, 0, **kw)[1]
    f2_spin = fastsim(0, 0, g, **kw)[1]
    assert f1 == pytest.approx(-G * a * b * c.c11 * g, rel=3e-3)
    assert f2 == pytest.approx(-G * a * b * c.c22 * g, rel=3e-3)
    assert f2_spin == pytest.approx(-G * (a * b) ** 1.5 * c.c23 * g, rel=3e-3)


def test_linear_limit_converges_with_grid():
    c = coeffs()
    g = 1e-7
    exact = -G * A * B * c.c11 * g
    errs = [abs(fastsim(g, 0, 0, nx=n, ny=n, **KW)[0] / exact - 1) for n in (10, 40, 160)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-4


# continuum limit of FASTSIM for pure longitudinal creepage (shared/reference)
CONTINUUM = [(0.1, 0.159977), (0.25, 0.365226), (0.5, 0.625269), (1.0, 0.907157), (1.5, 0.991607), (2.5, 1.0)]


@pytest.mark.parametrize("ux,expected", CONTINUUM)
def test_pure_longitudinal_continuum_values_converge(ux, expected):
    c = coeffs()
    gamma = ux * 16 * MU * N / (3 * math.pi * A * B * G * c.c11)
    errs = []
    for n in (30, 100, 400):
        f1 = fastsim(gamma, 0, 0, nx=n, ny=n, **KW)[0]
        errs.append(abs(-f1 / (MU * N) - expected))
    assert errs[-1] < 2e-4
    assert errs[-1] < errs[0]
    # the default grid is within 1 % of the continuum
    f_default = -fastsim(gamma, 0, 0, **KW)[0] / (MU * N)
    assert f_default == pytest.approx(expected, abs=0.01)


@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
@pytest.mark.parametrize("rule", ["bound_scaling", "directional"])
def test_saturation_at_mu_n_in_full_sliding(bound, rule):
    g1, g2 = 0.3, 0.4
    f1, f2, _ = fastsim(g1, g2, 0.0, nx=200, ny=200, bound=bound, slip_rule=rule, **KW)
    assert math.hypot(f1, f2) == pytest.approx(MU * N, rel=2e-3)
    assert f1 < 0 and f2 < 0
    c = coeffs()
    if rule == "directional":
        # the traction opposes the slip, which tends to the rigid creepage
        assert f1 / f2 == pytest.approx(g1 / g2, rel=1e-5)
    else:
        # Eqs C.14-C.15 keep the direction of (gamma1/L1, gamma2/L2): the known FASTSIM artefact
        assert f1 / f2 == pytest.approx(g1 * c.c11 / (g2 * c.c22), rel=1e-5)


def test_slip_rules_agree_in_stick_and_for_equal_flexibilities():
    small = (2e-6, -1e-6, 1e-4)
    np.testing.assert_allclose(fastsim(*small, **KW), fastsim(*small, slip_rule="directional", **KW), rtol=1e-9)
    c = coeffs()
    override = (c.c22, c.c22, c.c23)        # L1 = L2: both rules are the same algorithm
    for g in [(0.004, 0.01, 0.2), (0.02, -0.003, -1.0)]:
        np.testing.assert_allclose(fastsim(*g, creep_coefficients_override=override, **KW),
                                   fastsim(*g, creep_coefficients_override=override, slip_rule="directional",
                                           **KW), rtol=1e-9, atol=1e-9)


def test_odd_symmetry_and_mirror_symmetry():
    for g in [(0.001, 0.002, 0.3), (0.004, -0.01, 1.2), (-0.02, 0.001, -0.5)]:
        f = np.array(fastsim(*g, **KW))
        fm = np.array(fastsim(*(-x for x in g), **KW))
        np.testing.assert_allclose(fm, -f, rtol=0, atol=1e-9 * MU * N)
        # mirror y -> -y: gamma2 and spin change sign; F1 keeps, F2 and Mz change sign
        fr = np.array(fastsim(g[0], -g[1], -g[2], **KW))
        np.testing.assert_allclose(fr, f * np.array([1, -1, -1]), rtol=0, atol=1e-9 * MU * N)


def test_pure_spin_gives_a_lateral_force_and_no_longitudinal_force():
    f1, f2, mz = fastsim(0.0, 0.0, 0.5, **KW)
    assert abs(f1) < 1e-9 * MU * N
    assert f2 < 0                       # same sign as -C23 gamma6 of the linear theory
    assert abs(f2) < MU * N
    # large spin: the lateral force peaks and then falls as more of the patch turns about its centre
    big = [fastsim(0.0, 0.0, s, **KW)[1] for s in (0.5, 2.0, 20.0, 200.0)]
    assert abs(big[-1]) < max(abs(x) for x in big)


def test_creep_coefficients_reproduce_kalker_table_and_table_c1():
    # a table node at nu = 0.25 exactly
    c = creep_coefficients(0.005, 0.010, 0.25)   # a/b = 0.5
    assert c.as_tuple() == pytest.approx((3.62, 3.01, 0.929, 1.93), rel=1e-12)
    # Table C-1 of the thesis quotes (5.2, 5.0, 2.7, 0.82) for a = 10 mm, b = 5 mm, nu = 0.27
    c = creep_coefficients(0.010, 0.005, 0.27)
    assert c.as_tuple() == pytest.approx((5.2, 5.0, 2.7, 0.82), abs=0.06)


@pytest.mark.parametrize("bad", [dict(a=0.0), dict(b=-1.0), dict(normal_load=0.0), dict(mu=float("nan"))])
def test_bad_input_raises(bad):
    with pytest.raises(ValueError):
        fastsim(0.001, 0.0, 0.0, **{**KW, **bad})
    with pytest.raises(ValueError):
        fastsim(float("nan"), 0.0, 0.0, **KW)


def test_interleaved_default_path_equals_the_scalar_path():
    """The fast strip-interleaved kernel and the element-by-element one are the same algorithm."""
    from components.contact.fastsim import _fastsim_scalar, _fastsim_strips

    c = coeffs()
    for g in [(0.0, 1e-4, 0.0), (0.001, 0.02, 0.1), (-0.004, 0.002, -1.3), (0.02, 0.0, 0.0)]:
        for bound in (0, 1):
            args = (*g, A, B, N, MU, G, c.c11, c.c22, c.c23, 30, 20, bound)
            np.testing.assert_allclose(_fastsim_strips(*args), _fastsim_scalar(*args, 0.0, 0.0, 0), rtol=1e-12,
                                       atol=1e-9)
