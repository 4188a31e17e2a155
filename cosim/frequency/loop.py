"""The self-excited loop in the frequency domain (thesis Sections 5.3.2, 5.4.2, 5.6).

All blocks come from ``components``: wheel and rail mobilities at the contact, the contact spring
k_H and the friction derivatives. Directions 1, 2, 3, 6; forces positive on the rail, sliding
velocity rail minus wheel (docs/conventions.md).

    Y = Y_wheel + Y_rail + Y_contact,  Y_contact,33 = j omega / k_H          (Eqs 5.45-5.50)
    V3 = 0 (no sliding normal to the contact) -> F3 = -(Y31 F1 + Y32 F2 + Y36 F6)/Y33   (Eq 5.52)
    G_ij = Y_ij - Y_i3 Y_3j / Y33,  i, j in (1, 2, 6)                          (Eqs 5.53-5.58)
    F_i = (N0/V0) sum_j dmu_i/dgamma_j V_j + (mu_i + N0 dmu_i/dN) F3           (Eqs 5.59-5.61)
    H1 = (N0/V0) [dmu_i/dgamma_j]                                               (Eq 5.64)
    H2 = -[mu_i + N0 dmu_i/dN] [Y31 Y32 Y36] / Y33                              (Eq 5.65)
    Q = H1 G + H2: open loop, positive feedback, critical point 1 + 0j          (Eq 5.69)
The closed-loop characteristic function is det(I - Q) = det(M)/Y33, where M is the 4 x 4 system
of friction law and normal constraint; Y33, a sum of passive point mobilities, has no zeros in
the right half-plane, so det(I - Q) has no unstable poles and the number of unstable closed-loop
poles is the number of clockwise encirclements of the origin by det(I - Q(j omega)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from components.contact import FrictionDerivatives

TANGENTIAL = np.array([0, 1, 3])     # indices of directions 1, 2, 6 in (1, 2, 3, 6)
NORMAL = 2


@dataclass
class LoopBlocks:
    """What the loop needs, from the components (any object with ``mobility(omega)``)."""

    wheel: object
    rail: object | None            # None: rigid rail
    hertz_stiffness: float
    derivatives: FrictionDerivatives
    rolling_speed: float

    @property
    def normal_load(self) -> float:
        return self.derivatives.normal_load

    def h1(self) -> np.ndarray:
        """Eq 5.64: frictional impedance (N0/V0) dmu/dgamma, 3 x 3 in (1, 2, 6) [N s/m]."""
        return self.normal_load / self.rolling_speed * self.derivatives.d_mu_d_gamma

    def normal_force_gain(self) -> np.ndarray:
        """mu_i + N0 dmu_i/dN (Eq 5.61): change of friction force per unit normal force."""
        d = self.derivatives
        return d.mu + self.normal_load * d.d_mu_d_normal_load

    def mobilities(self, omega: np.ndarray) -> dict:
        omega = np.asarray(omega, dtype=float)
        yw = self.wheel.mobility(omega)
        yr = self.rail.mobility(omega) if self.rail is not None else np.zeros_like(yw)
        yc = np.zeros_like(yw)
        yc[:, NORMAL, NORMAL] = 1j * omega / self.hertz_stiffness
        return {"wheel": yw, "rail": yr, "contact": yc, "total": yw + yr + yc}


def g_matrix(y_total: np.ndarray) -> np.ndarray:
    """Eqs 5.53-5.58: G (..., 3, 3) from the total mobility (..., 4, 4)."""
    t = TANGENTIAL
    y_ff = y_total[..., t[:, None], t[None, :]]
    y_f3 = y_total[..., t, NORMAL]
    y_3f = y_total[..., NORMAL, t]
    y33 = y_total[..., NORMAL, NORMAL]
    return y_ff - y_f3[..., :, None] * y_3f[..., None, :] / y33[..., None, None]


def h2_matrix(y_total: np.ndarray, normal_force_gain: np.ndarray) -> np.ndarray:
    """Eq 5.65: H2 (..., 3, 3) = -(mu + N0 dmu/dN) [Y31 Y32 Y36] / Y33."""
    t = TANGENTIAL
    y_3f = y_total[..., NORMAL, t]
    y33 = y_total[..., NORMAL, NORMAL]
    return -normal_force_gain[None, :, None] * y_3f[..., None, :] / y33[..., None, None]


@dataclass
class OpenLoop:
    frequency_hz: np.ndarray
    q: np.ndarray                   # (f, 3, 3)
    g: np.ndarray
    h1: np.ndarray
    h2: np.ndarray
    mobilities: dict

    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.q)


def open_loop(blocks: LoopBlocks, frequency_hz: np.ndarray) -> OpenLoop:
    """Q = H1 G + H2 (Eq 5.69) at the given frequencies."""
    f = np.asarray(frequency_hz, dtype=float)
    mob = blocks.mobilities(2 * np.pi * f)
    y = mob["total"]
    g = g_matrix(y)
    h1 = blocks.h1()
    h2 = h2_matrix(y, blocks.normal_force_gain())
    q = np.einsum("ij,fjk->fik", h1, g) + h2
    return OpenLoop(f, q, g, h1, h2, mob)


def siso_lateral(blocks: LoopBlocks, frequency_hz: np.ndarray) -> np.ndarray:
    """The lateral-only loop (Eqs 5.104-5.107): q = H1_22 G22 + H2_22."""
    f = np.asarray(frequency_hz, dtype=float)
    y = blocks.mobilities(2 * np.pi * f)["total"]
    g22 = y[:, 1, 1] - y[:, 1, NORMAL] * y[:, NORMAL, 1] / y[:, NORMAL, NORMAL]
    h1_22 = blocks.h1()[1, 1]
    h2_22 = -blocks.normal_force_gain()[1] * y[:, NORMAL, 1] / y[:, NORMAL, NORMAL]
    return h1_22 * g22 + h2_22


__all__ = ["TANGENTIAL", "NORMAL", "LoopBlocks", "g_matrix", "h2_matrix", "OpenLoop", "open_loop", "siso_lateral"]
