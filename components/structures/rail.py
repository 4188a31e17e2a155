"""Rail at the contact point from the equivalent systems of Table L-1 (thesis Section 5.2.2).

Four point mobilities at the nominal contact point, longitudinal Y11, lateral Y22, vertical Y33
and spin Y66, each a rational function (Eq 5.7); no cross mobility at the nominal point. The
MIMO state-space model is their block-diagonal assembly (Eqs 5.15-5.20), each block in the
well-conditioned modal form of :mod:`components.structures.rational` instead of the companion form of
Eq 5.11. An extra integrator state gives the normal (vertical) displacement at the contact,
needed by the Hertz contact spring.

At a shifted or rotated contact (flange contact) the rail is transformed rigidly (Eq 5.26),
which creates lateral-vertical (and spin) cross terms.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from components.structures.modal import StateSpace
from components.structures.rational import RationalFunction
from components.structures.transform import CONTACT_ROWS, rigid_transformation

DIRECTION_KEYS = ("longitudinal", "lateral", "vertical", "spin")


@dataclass(frozen=True)
class RationalRail:
    """Rail point mobilities as rational functions, optionally at a transformed contact."""

    functions: dict                      # direction key -> RationalFunction
    transformation: np.ndarray = field(default_factory=lambda: np.eye(6))
    name: str = "rail"
    source: str = ""
    meta: dict = field(default_factory=dict)

    def _t_sub(self) -> np.ndarray:
        return self.transformation[np.ix_(CONTACT_ROWS, CONTACT_ROWS)]

    def nominal_mobility(self, omega) -> np.ndarray:
        """Diagonal (len(omega), 4, 4) mobility at the nominal contact point."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        y = np.zeros((omega.size, 4, 4), dtype=complex)
        for i, key in enumerate(DIRECTION_KEYS):
            y[:, i, i] = self.functions[key].evaluate(1j * omega)
        return y

    def mobility(self, omega) -> np.ndarray:
        """Mobility at the (possibly transformed) contact, (len(omega), 4, 4), Eq 5.26."""
        t = self._t_sub()
        return t @ self.nominal_mobility(omega) @ t.T

    def nominal_state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(A, B0, C0) at the nominal point: the four point mobilities block-diagonal (Eqs 5.15-5.20)."""
        blocks = [self.functions[k].realisation() for k in DIRECTION_KEYS]
        n = sum(b[0].shape[0] for b in blocks)
        a = np.zeros((n, n))
        b = np.zeros((n, 4))
        c0 = np.zeros((4, n))
        i = 0
        for d, (ba, bb, bc) in enumerate(blocks):
            k = ba.shape[0]
            a[i:i + k, i:i + k] = ba
            b[i:i + k, d] = bb
            c0[d, i:i + k] = bc
            i += k
        return a, b, c0

    def state_space(self) -> StateSpace:
        a0, b0, c0 = self.nominal_state_space()
        n = a0.shape[0]
        a = np.zeros((n + 1, n + 1))
        a[:n, :n] = a0
        b = np.zeros((n + 1, 4))
        b[:n] = b0
        c0 = np.hstack([c0, np.zeros((4, 1))])
        t = self._t_sub()
        b = b @ t.T                 # nominal-point forces from contact forces: f0 = T^T f1
        c = t @ c0                  # contact velocities from nominal-point ones: v1 = T v0
        a[n, :] = c[2]              # integrator: d(normal displacement)/dt = normal velocity
        cd = np.zeros(n + 1)
        cd[n] = 1.0
        return StateSpace(a, b, c, cd)

    def at_contact(self, lateral_offset: float = 0.0, vertical_offset: float = 0.0,
                   contact_angle_rad: float = 0.0) -> RationalRail:
        t = rigid_transformation(lateral_offset, vertical_offset, contact_angle_rad)
        return replace(self, transformation=t @ self.transformation)

    def poles(self) -> np.ndarray:
        return np.concatenate([self.functions[k].poles_residues()[0] for k in DIRECTION_KEYS])

    def resonances_hz(self) -> np.ndarray:
        p = self.poles()
        p = p[p.imag > 0]
        return np.abs(p) / (2 * np.pi)

    def half_power_bandwidths_hz(self) -> np.ndarray:
        p = self.poles()
        p = p[p.imag > 0]
        return -2.0 * p.real / (2 * np.pi)


def rational_rail_from_coefficients(coefficients: dict, **kwargs) -> RationalRail:
    funcs = {k: RationalFunction(np.asarray(coefficients[k]["denominator"], dtype=float),
                                 np.asarray(coefficients[k]["numerator"], dtype=float))
             for k in DIRECTION_KEYS}
    return RationalRail(funcs, **kwargs)


__all__ = ["DIRECTION_KEYS", "RationalRail", "rational_rail_from_coefficients"]
