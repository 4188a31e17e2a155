"""Hertz contact against the worked example, the tabulated shortcut and the sphere."""

import math

import pytest

from components.contact import hertz_contact, relative_curvatures
from components.contact.hertz import hertz_stiffness_from_ellipse

E, NU = 210e9, 0.3


def test_worked_example_of_the_reference():
    a_c, b_c = relative_curvatures(0.46, rail_transverse_radius=0.30)
    assert (a_c, b_c) == pytest.approx((1.08696, 1.66667), rel=1e-5)
    h = hertz_contact(a_c, b_c, 80e3, E, NU)
    assert h.a == pytest.approx(6.65e-3, abs=0.006e-3)       # along the rolling direction (A < B)
    assert h.b == pytest.approx(5.00e-3, abs=0.006e-3)
    assert h.approach == pytest.approx(0.0897e-3, abs=0.0001e-3)
    assert h.max_pressure == pytest.approx(1149e6, rel=1e-3)
    assert h.stiffness == pytest.approx(1.34e9, rel=5e-3)
    assert hertz_stiffness_from_ellipse(h.a, h.b, 80e3, E, NU) == pytest.approx(h.stiffness, rel=1e-9)


# m, n of the tabulated shortcut for theta = 30, 35, ..., 90 deg
M = [2.731, 2.397, 2.136, 1.926, 1.754, 1.611, 1.486, 1.378, 1.284, 1.202, 1.128, 1.061, 1.0]
N_ = [0.493, 0.530, 0.567, 0.604, 0.641, 0.678, 0.717, 0.759, 0.802, 0.846, 0.893, 0.944, 1.0]


@pytest.mark.parametrize("k", range(13))
def test_tabulated_shortcut(k):
    theta = math.radians(30 + 5 * k)
    ratio = (1 - math.cos(theta)) / (1 + math.cos(theta))       # A/B from cos(theta) = (B-A)/(A+B)
    b_c = 1.0
    a_c = ratio * b_c
    load = 50e3
    h = hertz_contact(a_c, b_c, load, E, NU)
    scale = (3 * load * (1 - NU ** 2) / (2 * E * (a_c + b_c))) ** (1 / 3)
    assert h.a / scale == pytest.approx(M[k], rel=3e-3)
    assert h.b / scale == pytest.approx(N_[k], rel=3e-3)


def test_sphere_on_plane():
    r = 0.4
    h = hertz_contact(1 / (2 * r), 1 / (2 * r), 10e3, E, NU)
    e_star = E / (2 * (1 - NU ** 2))
    a = (3 * 10e3 * r / (4 * e_star)) ** (1 / 3)
    assert h.a == pytest.approx(a, rel=1e-9) and h.b == pytest.approx(a, rel=1e-9)
    assert h.approach == pytest.approx(a * a / r, rel=1e-9)


def test_load_scaling():
    a_c, b_c = relative_curvatures(0.42, rail_transverse_radius=0.3)
    h1 = hertz_contact(a_c, b_c, 60e3)
    h2 = hertz_contact(a_c, b_c, 8 * 60e3)
    assert h2.a == pytest.approx(2 * h1.a, rel=1e-9)
    assert h2.approach == pytest.approx(4 * h1.approach, rel=1e-9)
    # k_H = dN/d(delta) from a finite difference of N(delta)
    h3 = hertz_contact(a_c, b_c, 60e3 * 1.0001)
    assert (h3.normal_load - h1.normal_load) / (h3.approach - h1.approach) == pytest.approx(h1.stiffness, rel=1e-3)


def test_conforming_contact_is_refused():
    with pytest.raises(ValueError):
        relative_curvatures(0.42, wheel_transverse_radius=-0.3, rail_transverse_radius=0.3)
