"""Wheel/rail contact: Hertz, Kalker's coefficients, FASTSIM, falling friction, linearisation."""

from .fastsim import fastsim
from .friction import ContactModel, FallingFriction
from .hertz import HertzContact, hertz_contact, relative_curvatures
from .kalker import CreepCoefficients, creep_coefficients
from .linearise import FrictionDerivatives, friction_derivatives


def shen_hedrick_elkins(gamma1, gamma2, gamma6, *, a, b, normal_load, mu, shear_modulus, poisson):
    """Shen-Hedrick-Elkins creep forces (F1, F2, Mz) on the rail (Appendix A.6, Eqs A.13-A.19)."""
    from .friction import _she_kernel

    c = creep_coefficients(a, b, poisson)
    return _she_kernel(float(gamma1), float(gamma2), float(gamma6), float(a), float(b), float(normal_load),
                       float(mu), float(shear_modulus), c.c11, c.c22, c.c23, c.c33)


__all__ = ["fastsim", "ContactModel", "FallingFriction", "HertzContact", "hertz_contact",
           "relative_curvatures", "CreepCoefficients", "creep_coefficients", "FrictionDerivatives",
           "friction_derivatives", "shen_hedrick_elkins"]
