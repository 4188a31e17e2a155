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

N contacts on one wheel and one rail (two-point contact, cosim/frequency/multi_contact.py) are the same
equations with blocks: Y is 4N x 4N (components/structures/multipoint.py: point and cross mobilities, each
contact in its own frame), Y33 the N x N block of the normal directions, Y_F3 the 3N x N block; the normal
constraint V3 = 0 at every contact gives F3 = -Y33^-1 Y_3F F_F and
    G = Y_FF - Y_F3 Y33^-1 Y_3F                        (3N x 3N; Eqs 5.53-5.58 for N = 1)
    H1 = blockdiag(H1_k), H2 = -K Y33^-1 Y_3F          (K: 3N x N, column k contact k's mu + N0 dmu/dN)
H2 couples the contacts through Y33^-1 even though each friction law sees its own contact only. The
Hermitian part of Y33(s) is positive definite for Re s > 0 (passive structures plus the contact springs
s / k_H), so det Y33 has no zeros there and the encirclement count holds for N contacts as for one. For
N = 1 these functions are those of the single contact.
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

    n_contacts = 1

    @property
    def normal_load(self) -> float:
        return self.derivatives.normal_load

    def hertz_stiffnesses(self) -> np.ndarray:
        """k_H per contact, (1,)."""
        return np.array([self.hertz_stiffness])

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


def contact_indices(n_contacts: int) -> tuple[np.ndarray, np.ndarray]:
    """(tangential, normal) indices into the 4N directions of N contacts, contact by contact: (3N,), (N,)."""
    k = 4 * np.arange(n_contacts)
    return (k[:, None] + TANGENTIAL[None, :]).ravel(), k + NORMAL


def _blocks(y_total: np.ndarray):
    """(Y_F3, Y33^-1 Y_3F, Y_FF) of the total mobility (..., 4N, 4N)."""
    t, n = contact_indices(y_total.shape[-1] // 4)
    y33 = y_total[..., n[:, None], n[None, :]]
    y_3f = y_total[..., n[:, None], t[None, :]]
    return y_total[..., t[:, None], n[None, :]], np.linalg.solve(y33, y_3f), y_total[..., t[:, None], t[None, :]]


def g_matrix(y_total: np.ndarray) -> np.ndarray:
    """Eqs 5.53-5.58: G (..., 3N, 3N) = Y_FF - Y_F3 Y33^-1 Y_3F from the total mobility (..., 4N, 4N)."""
    y_f3, y33_inv_y3f, y_ff = _blocks(y_total)
    return y_ff - y_f3 @ y33_inv_y3f


def h2_matrix(y_total: np.ndarray, normal_force_gain: np.ndarray) -> np.ndarray:
    """Eq 5.65: H2 (..., 3N, 3N) = -K Y33^-1 Y_3F; K (3N, N) (or (3,) for one contact): mu + N0 dmu/dN."""
    _, y33_inv_y3f, _ = _blocks(y_total)
    n = y33_inv_y3f.shape[-2]
    k = np.reshape(normal_force_gain, (3 * n, n))
    return -k @ y33_inv_y3f


@dataclass
class OpenLoop:
    frequency_hz: np.ndarray
    q: np.ndarray                   # (f, 3N, 3N)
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


__all__ = ["TANGENTIAL", "NORMAL", "contact_indices", "LoopBlocks",
           "g_matrix", "h2_matrix", "OpenLoop", "open_loop", "siso_lateral"]
