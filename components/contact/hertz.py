"""Hertz contact of two steel bodies (thesis Appendix B; Johnson, Contact Mechanics, ch. 4).

Relative curvatures A (along the rolling direction x) and B (lateral, y) from the principal
radii (Eqs B.15-B.18); for the wheel on the rail with the rail's x-axis along the track:
    A = (1/r_wheel_rolling + 1/r_rail_longitudinal) / 2,
    B = (1/r_wheel_transverse + 1/r_rail_transverse) / 2
(a radius of 0 or inf stands for a flat direction; a concave wheel radius is negative).

With g the ratio of the minor to the major semi-axis and e^2 = 1 - g^2 (Eq B.25):
    min(A,B)/max(A,B) = (K(e) - E(e)) / (E(e)/g^2 - K(e))                 (Eq B.30)
    sqrt(a b) = (3 N rho E(e) / (4 pi E* sqrt(g)))^(1/3),  rho = 2/(A+B)   (Eq B.33)
    E* = E / (2 (1 - nu^2)) for two bodies of the same material            (Eq B.26)
    p0 = 3 N / (2 pi a b)                                                   (Eq B.28)
    approach delta = p0 b_minor K(e) / E*  (Johnson Eq 4.36)                (Eq B.32)
    k_H = dN/d(delta) = 3 N / (2 delta)      (N ~ delta^(3/2), Eq 2.30)
The major axis lies along the direction of the smaller relative curvature.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit
from scipy.optimize import brentq
from scipy.special import ellipe, ellipk


@dataclass(frozen=True)
class HertzContact:
    a: float                 # semi-axis along the rolling direction [m]
    b: float                 # lateral semi-axis [m]
    approach: float          # normal approach delta [m]
    max_pressure: float      # p0 [Pa]
    stiffness: float         # linearised normal stiffness k_H [N/m]
    normal_load: float       # [N]


def _curv(r: float) -> float:
    if r == 0 or math.isinf(r):
        return 0.0
    return 1.0 / r


def relative_curvatures(wheel_rolling_radius: float, wheel_transverse_radius: float = math.inf,
                        rail_transverse_radius: float = math.inf,
                        rail_longitudinal_radius: float = math.inf) -> tuple[float, float]:
    """(A, B) of Eqs B.17-B.18 for a wheel on a rail (radii in m, inf = flat, negative = concave)."""
    a_curv = 0.5 * (_curv(wheel_rolling_radius) + _curv(rail_longitudinal_radius))
    b_curv = 0.5 * (_curv(wheel_transverse_radius) + _curv(rail_transverse_radius))
    if a_curv <= 0 or b_curv <= 0:
        raise ValueError(f"non-conforming contact needs positive relative curvatures (A={a_curv}, B={b_curv})")
    return a_curv, b_curv


def ellipse_ratio(curvature_ratio: float) -> float:
    """Minor/major semi-axis ratio g for min(A,B)/max(A,B) (Eq B.30)."""
    r = float(curvature_ratio)
    if not 0 < r <= 1:
        raise ValueError("curvature ratio must lie in (0, 1]")
    if r > 1 - 1e-12:
        return 1.0

    def f(g):
        m = 1.0 - g * g
        return (ellipk(m) - ellipe(m)) / (ellipe(m) / g ** 2 - ellipk(m)) - r

    return float(brentq(f, 1e-6, 1.0 - 1e-12, xtol=1e-14, rtol=1e-14))


def hertz_contact(curvature_a: float, curvature_b: float, normal_load: float,
                  youngs_modulus: float = 2.1e11, poisson: float = 0.3) -> HertzContact:
    """Contact ellipse, approach, peak pressure and linearised stiffness (Appendix B)."""
    if not normal_load > 0:
        raise ValueError("normal load must be positive")
    if not (curvature_a > 0 and curvature_b > 0):
        raise ValueError("relative curvatures must be positive")
    e_star = youngs_modulus / (2.0 * (1.0 - poisson ** 2))
    g = ellipse_ratio(min(curvature_a, curvature_b) / max(curvature_a, curvature_b))
    m = 1.0 - g * g
    k_e, e_e = float(ellipk(m)), float(ellipe(m))
    rho = 2.0 / (curvature_a + curvature_b)
    c = (3.0 * normal_load * rho * e_e / (4.0 * math.pi * e_star * math.sqrt(g))) ** (1.0 / 3.0)
    major, minor = c / math.sqrt(g), c * math.sqrt(g)
    a, b = (major, minor) if curvature_a <= curvature_b else (minor, major)
    p0 = 3.0 * normal_load / (2.0 * math.pi * a * b)
    delta = p0 * minor * k_e / e_star
    return HertzContact(a=a, b=b, approach=delta, max_pressure=p0,
                        stiffness=1.5 * normal_load / delta, normal_load=normal_load)


def hertz_stiffness_from_ellipse(a: float, b: float, normal_load: float, youngs_modulus: float = 2.1e11,
                                 poisson: float = 0.3) -> float:
    """k_H = 3N/(2 delta) for a given ellipse: delta = p0 b_minor K(e)/E* (Eq B.32)."""
    e_star = youngs_modulus / (2.0 * (1.0 - poisson ** 2))
    minor, major = min(a, b), max(a, b)
    g = minor / major
    p0 = 3.0 * normal_load / (2.0 * math.pi * a * b)
    delta = p0 * minor * float(ellipk(1.0 - g * g)) / e_star
    return 1.5 * normal_load / delta


@njit(cache=True)
def semi_axes_at_load(a0, b0, reference_load, normal_load):
    """Semi-axes (a, b) of an ellipse (a0, b0) at ``reference_load`` when the load is ``normal_load``:
    with the curvatures fixed, both scale as N^(1/3) (Eq B.2; the ratio a/b, and so Kalker's
    coefficients, stay). The one copy of that rule: the contact FMU's kernel, the contact model and the
    curving's contacts call it."""
    s = (normal_load / reference_load) ** (1.0 / 3.0)
    return a0 * s, b0 * s


__all__ = ["HertzContact", "relative_curvatures", "ellipse_ratio", "hertz_contact", "hertz_stiffness_from_ellipse",
           "semi_axes_at_load"]
