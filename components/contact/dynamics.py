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

#: order of the packed contact parameters used by the kernels
PARAMETER_NAMES = ("gamma10", "gamma20", "gamma60", "normal_load", "rolling_speed", "hertz_stiffness",
                   "a0", "b0", "ellipse_scaling", "mu0", "falling_ratio", "saturation_coefficient", "variant",
                   "spin_in_resultant", "shear_modulus", "c11", "c22", "c23", "c33", "nx", "ny", "bound",
                   "creep_model", "slip_rule", "f1_steady", "f2_steady", "f6_steady")


@njit(cache=True, error_model="numpy")
def _total_forces(g1, g2, g6, n, p):
    a0 = p[6]
    b0 = p[7]
    if p[8] > 0.5 and n > 0.0:
        s = (n / p[3]) ** (1.0 / 3.0)
        a = a0 * s
        b = b0 * s
    else:
        a = a0
        b = b0
    return contact_forces_kernel(g1, g2, g6, a, b, n, p[9], p[10], p[11], int(p[12]), p[13] > 0.5, p[14],
                                 p[15], p[16], p[17], p[18], int(p[19]), int(p[20]), int(p[21]), int(p[22]),
                                 int(p[23]))


@njit(cache=True, error_model="numpy")
def contact_dynamics_kernel(v_wheel, x3_wheel, v_rail, x3_rail, p, out):
    """Dynamic contact forces on the rail into ``out`` (4: f1, f2, f3, f6); returns the total
    normal load. ``v_wheel``, ``v_rail``: velocities in 1, 2, 3, 6; ``p``: packed parameters."""
    v0 = p[4]
    g1 = p[0] + (v_rail[0] - v_wheel[0]) / v0
    g2 = p[1] + (v_rail[1] - v_wheel[1]) / v0
    g6 = p[2] + (v_rail[3] - v_wheel[3]) / v0
    n0 = p[3]
    n = n0 + p[5] * (x3_wheel - x3_rail)
    if n <= 0.0:
        out[0] = -p[24]
        out[1] = -p[25]
        out[2] = -n0
        out[3] = -p[26]
        return 0.0
    f1, f2, f6 = _total_forces(g1, g2, g6, n, p)
    out[0] = f1 - p[24]
    out[1] = f2 - p[25]
    out[2] = n - n0
    out[3] = f6 - p[26]
    return n


@njit(cache=True, error_model="numpy")
def contact_outputs_kernel(u, p, y):
    """All outputs of the contact block into ``y`` (8): forces f1, f2, f3, f6 on the rail, total
    creepages gamma1, gamma2, gamma6 and the total normal load, from the inputs ``u`` (10): wheel
    velocities (1, 2, 3, 6), wheel normal displacement, rail velocities, rail normal displacement."""
    f = y[:4]
    n = contact_dynamics_kernel(u[0:4], u[4], u[5:9], u[9], p, f)
    v0 = p[4]
    y[4] = p[0] + (u[5] - u[0]) / v0
    y[5] = p[1] + (u[6] - u[1]) / v0
    y[6] = p[2] + (u[8] - u[3]) / v0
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
        return np.array([g0[0], g0[1], g0[2], m.nominal_normal_load, self.rolling_speed, self.hertz_stiffness,
                         m.semi_axes[0], m.semi_axes[1], 1.0 if m.ellipse_scaling == "hertz" else 0.0, fr.mu0,
                         fr.falling_ratio, fr.saturation_coefficient, VARIANTS.index(fr.variant),
                         1.0 if fr.spin_in_resultant else 0.0, m.shear_modulus, c11, c22, c23, c33, m.nx, m.ny,
                         BOUNDS[m.bound], CREEP_MODELS.index(m.creep_model), SLIP_RULES[m.slip_rule],
                         steady[0], steady[1], steady[2]], dtype=float)

    def forces(self, wheel_velocity, wheel_normal_displacement, rail_velocity, rail_normal_displacement):
        """Dynamic forces on the rail (f1, f2, f3, f6) and the total normal load."""
        out = np.zeros(4)
        n = contact_dynamics_kernel(np.asarray(wheel_velocity, dtype=float), float(wheel_normal_displacement),
                                    np.asarray(rail_velocity, dtype=float), float(rail_normal_displacement),
                                    self.parameters(), out)
        return out, n
