"""The contact block in the time domain: wheel and rail motion -> dynamic contact forces (Eq 5.43).

Inputs (contact frame, docs/conventions.md): wheel and rail velocities at the contact in the
directions 1, 2, 3, 6 and their normal displacements. Outputs: the dynamic contact forces on the
rail (f1, f2, f3, f6); the wheel receives minus these (the sign flip sits on the connection).

    sliding velocity  v_s,i = v_rail,i - v_wheel,i                      (Eq 5.35)
    total creepages   gamma_i = gamma_i0 + v_s,i / V0,  i = 1, 2, 6     (Eqs 5.37-5.38)
    normal force      f3 = k_H (x3_wheel - x3_rail)                    (Eqs 5.32, 5.41)
                      N = N0 + f3, clipped at 0 (the wheel lifts off: no tension in the contact)
    friction          f_i = N mu_i(gamma, N) - N0 mu_i(gamma0, N0)     (Eqs 5.39, 5.42, 5.43)
The Hertz spring is linearised about N0 as in the thesis (Eq 5.41).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from .fastsim import BOUNDS, SLIP_RULES
from .friction import CREEP_MODELS, VARIANTS, ContactModel, contact_forces_kernel
from .hertz import semi_axes_at_load

#: order of the packed contact parameters used by the kernels
PARAMETER_NAMES = ("gamma10", "gamma20", "gamma60", "normal_load", "rolling_speed", "hertz_stiffness",
                   "a0", "b0", "ellipse_scaling", "mu0", "falling_ratio", "saturation_coefficient", "variant",
                   "spin_in_resultant", "shear_modulus", "c11", "c22", "c23", "c33", "nx", "ny", "bound",
                   "creep_model", "slip_rule", "f1_steady", "f2_steady", "f6_steady")
# their positions, by name (module constants: numba compiles them in)
GAMMA10 = PARAMETER_NAMES.index("gamma10")
GAMMA20 = PARAMETER_NAMES.index("gamma20")
GAMMA60 = PARAMETER_NAMES.index("gamma60")
NORMAL_LOAD = PARAMETER_NAMES.index("normal_load")
ROLLING_SPEED = PARAMETER_NAMES.index("rolling_speed")
HERTZ_STIFFNESS = PARAMETER_NAMES.index("hertz_stiffness")
A0 = PARAMETER_NAMES.index("a0")
B0 = PARAMETER_NAMES.index("b0")
ELLIPSE_SCALING = PARAMETER_NAMES.index("ellipse_scaling")
MU0 = PARAMETER_NAMES.index("mu0")
FALLING_RATIO = PARAMETER_NAMES.index("falling_ratio")
SATURATION_COEFFICIENT = PARAMETER_NAMES.index("saturation_coefficient")
VARIANT = PARAMETER_NAMES.index("variant")
SPIN_IN_RESULTANT = PARAMETER_NAMES.index("spin_in_resultant")
SHEAR_MODULUS = PARAMETER_NAMES.index("shear_modulus")
C11 = PARAMETER_NAMES.index("c11")
C22 = PARAMETER_NAMES.index("c22")
C23 = PARAMETER_NAMES.index("c23")
C33 = PARAMETER_NAMES.index("c33")
NX = PARAMETER_NAMES.index("nx")
NY = PARAMETER_NAMES.index("ny")
BOUND = PARAMETER_NAMES.index("bound")
CREEP_MODEL = PARAMETER_NAMES.index("creep_model")
SLIP_RULE = PARAMETER_NAMES.index("slip_rule")
F1_STEADY = PARAMETER_NAMES.index("f1_steady")
F2_STEADY = PARAMETER_NAMES.index("f2_steady")
F6_STEADY = PARAMETER_NAMES.index("f6_steady")


@njit(cache=True, error_model="numpy")
def _total_forces(g1, g2, g6, n, p):
    if p[ELLIPSE_SCALING] > 0.5 and n > 0.0:
        a, b = semi_axes_at_load(p[A0], p[B0], p[NORMAL_LOAD], n)
    else:
        a, b = p[A0], p[B0]
    return contact_forces_kernel(g1, g2, g6, a, b, n, p[MU0], p[FALLING_RATIO], p[SATURATION_COEFFICIENT],
                                 int(p[VARIANT]), p[SPIN_IN_RESULTANT] > 0.5, p[SHEAR_MODULUS], p[C11], p[C22],
                                 p[C23], p[C33], int(p[NX]), int(p[NY]), int(p[BOUND]), int(p[CREEP_MODEL]),
                                 int(p[SLIP_RULE]))


@njit(cache=True, error_model="numpy")
def contact_dynamics_kernel(v_wheel, x3_wheel, v_rail, x3_rail, p, out):
    """Dynamic contact forces on the rail into ``out`` (4: f1, f2, f3, f6); returns the total
    normal load. ``v_wheel``, ``v_rail``: velocities in 1, 2, 3, 6; ``p``: packed parameters."""
    v0 = p[ROLLING_SPEED]
    g1 = p[GAMMA10] + (v_rail[0] - v_wheel[0]) / v0
    g2 = p[GAMMA20] + (v_rail[1] - v_wheel[1]) / v0
    g6 = p[GAMMA60] + (v_rail[3] - v_wheel[3]) / v0
    n0 = p[NORMAL_LOAD]
    n = n0 + p[HERTZ_STIFFNESS] * (x3_wheel - x3_rail)
    if n <= 0.0:
        out[0] = -p[F1_STEADY]
        out[1] = -p[F2_STEADY]
        out[2] = -n0
        out[3] = -p[F6_STEADY]
        return 0.0
    f1, f2, f6 = _total_forces(g1, g2, g6, n, p)
    out[0] = f1 - p[F1_STEADY]
    out[1] = f2 - p[F2_STEADY]
    out[2] = n - n0
    out[3] = f6 - p[F6_STEADY]
    return n


@njit(cache=True, error_model="numpy")
def contact_outputs_kernel(u, p, y):
    """All outputs of the contact block into ``y`` (8): forces f1, f2, f3, f6 on the rail, total
    creepages gamma1, gamma2, gamma6 and the total normal load, from the inputs ``u`` (10): wheel
    velocities (1, 2, 3, 6), wheel normal displacement, rail velocities, rail normal displacement."""
    f = y[:4]
    n = contact_dynamics_kernel(u[0:4], u[4], u[5:9], u[9], p, f)
    v0 = p[ROLLING_SPEED]
    y[4] = p[GAMMA10] + (u[5] - u[0]) / v0
    y[5] = p[GAMMA20] + (u[6] - u[1]) / v0
    y[6] = p[GAMMA60] + (u[8] - u[3]) / v0
    y[7] = n


@dataclass(frozen=True)
class ContactDynamics:
    """The contact block: a friction law at a steady state with rolling speed and contact spring."""

    model: ContactModel
    steady_creepages: tuple
    rolling_speed: float
    hertz_stiffness: float

    def __post_init__(self):
        if not (self.rolling_speed > 0 and self.hertz_stiffness > 0):
            raise ValueError("rolling speed and contact stiffness must be positive")

    def parameters(self) -> np.ndarray:
        """The packed parameter vector of :func:`contact_dynamics_kernel` (PARAMETER_NAMES)."""
        m = self.model
        fr = m.friction
        g0 = [float(x) for x in self.steady_creepages]
        steady = m.forces(*g0, m.nominal_normal_load)
        c11, c22, c23, c33 = m.coefficients
        values = {"gamma10": g0[0], "gamma20": g0[1], "gamma60": g0[2], "normal_load": m.nominal_normal_load,
                  "rolling_speed": self.rolling_speed, "hertz_stiffness": self.hertz_stiffness,
                  "a0": m.semi_axes[0], "b0": m.semi_axes[1], "ellipse_scaling": m.ellipse_scaling == "hertz",
                  "mu0": fr.mu0, "falling_ratio": fr.falling_ratio, "saturation_coefficient": fr.saturation_coefficient,
                  "variant": VARIANTS.index(fr.variant), "spin_in_resultant": fr.spin_in_resultant,
                  "shear_modulus": m.shear_modulus, "c11": c11, "c22": c22, "c23": c23, "c33": c33, "nx": m.nx,
                  "ny": m.ny, "bound": BOUNDS[m.bound], "creep_model": CREEP_MODELS.index(m.creep_model),
                  "slip_rule": SLIP_RULES[m.slip_rule], "f1_steady": steady[0], "f2_steady": steady[1],
                  "f6_steady": steady[2]}
        return np.array([float(values[k]) for k in PARAMETER_NAMES])

    def forces(self, wheel_velocity, wheel_normal_displacement, rail_velocity, rail_normal_displacement):
        """Dynamic forces on the rail (f1, f2, f3, f6) and the total normal load."""
        out = np.zeros(4)
        n = contact_dynamics_kernel(np.asarray(wheel_velocity, dtype=float), float(wheel_normal_displacement),
                                    np.asarray(rail_velocity, dtype=float), float(rail_normal_displacement),
                                    self.parameters(), out)
        return out, n


__all__ = ["PARAMETER_NAMES", "GAMMA10", "GAMMA20", "GAMMA60", "NORMAL_LOAD", "ROLLING_SPEED", "HERTZ_STIFFNESS",
           "A0", "B0", "ELLIPSE_SCALING", "MU0", "FALLING_RATIO", "SATURATION_COEFFICIENT", "VARIANT",
           "SPIN_IN_RESULTANT", "SHEAR_MODULUS", "C11", "C22", "C23", "C33", "NX", "NY", "BOUND", "CREEP_MODEL",
           "SLIP_RULE", "F1_STEADY", "F2_STEADY", "F6_STEADY", "contact_dynamics_kernel", "contact_outputs_kernel",
           "ContactDynamics"]
