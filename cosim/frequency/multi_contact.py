"""The self-excited loop with N contacts on one wheel and one rail (two-point contact: tread and flange).

Each contact k has its own frame (position and contact angle on the wheel and on the rail), its own
contact spring k_H,k, normal load N0,k, steady creepages and friction derivatives. The wheel and the
rail couple the contacts through their cross mobilities (components/structures/multipoint.py:
Y(Pk, Pl) = T_k Y(P0) T_l^T, Eq 5.26, a cross-section that moves rigidly between the contact points).

    Y = Y_wheel + Y_rail + Y_contact               (4N x 4N; Y_contact,33 = j omega / k_H,k at contact k)
    G = Y_FF - Y_F3 Y33^-1 Y_3F                    (3N x 3N; Eqs 5.53-5.58 with blocks)
    H1 = blockdiag(N0,k / V0 dmu_k/dgamma)         (Eq 5.64 per contact)
    H2 = -K Y33^-1 Y_3F, K = blockdiag(mu_k + N0,k dmu_k/dN)   (Eq 5.65 with blocks; K is 3N x N)
    Q = H1 G + H2, det(I - Q)                      (Eq 5.69)
These are the functions of cosim/frequency/loop.py, written for N contacts (their docstring); the
closed-loop roots are cosim/frequency/closed_loop.py's with 4N forces. For N = 1 this is the single
contact. ``cosim.frequency.nyquist.analyse`` takes a MultiContactBlocks of any N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import block_diag

from components.contact import FrictionDerivatives
from components.structures.multipoint import MultiPointModal, MultiPointRail
from cosim.frequency.loop import LoopBlocks, contact_indices


@dataclass(frozen=True)
class ContactPoint:
    """One contact of the loop: its contact spring and its linearised friction law."""

    hertz_stiffness: float
    derivatives: FrictionDerivatives

    @property
    def normal_load(self) -> float:
        return self.derivatives.normal_load


@dataclass
class MultiContactBlocks:
    """What the loop of N contacts needs: the wheel and the rail at the N points (the main one first)."""

    wheel: MultiPointModal
    rail: MultiPointRail | None            # None: rigid rail
    contacts: tuple
    rolling_speed: float

    def __post_init__(self):
        if self.wheel.n_points != len(self.contacts) or (self.rail is not None and
                                                         self.rail.n_points != len(self.contacts)):
            raise ValueError("the wheel, the rail and the contacts must have the same number of points")

    @property
    def n_contacts(self) -> int:
        return len(self.contacts)

    # the main contact's, for what describes the operating point (stability summaries, dominant direction)
    @property
    def derivatives(self) -> FrictionDerivatives:
        return self.contacts[0].derivatives

    @property
    def hertz_stiffness(self) -> float:
        return self.contacts[0].hertz_stiffness

    @property
    def normal_load(self) -> float:
        return self.contacts[0].normal_load

    def hertz_stiffnesses(self) -> np.ndarray:
        return np.array([c.hertz_stiffness for c in self.contacts])

    def _single(self, c: ContactPoint) -> LoopBlocks:
        return LoopBlocks(None, None, c.hertz_stiffness, c.derivatives, self.rolling_speed)

    def h1(self) -> np.ndarray:
        """(3N, 3N): Eq 5.64 of each contact on the diagonal."""
        return block_diag(*[self._single(c).h1() for c in self.contacts])

    def normal_force_gain(self) -> np.ndarray:
        """K (3N, N): column k holds mu_k + N0,k dmu_k/dN (Eq 5.61) in contact k's rows."""
        return block_diag(*[self._single(c).normal_force_gain()[:, None] for c in self.contacts])

    def mobilities(self, omega: np.ndarray) -> dict:
        omega = np.asarray(omega, dtype=float)
        yw = self.wheel.mobility(omega)
        yr = self.rail.mobility(omega) if self.rail is not None else np.zeros_like(yw)
        yc = np.zeros_like(yw)
        _, nrm = contact_indices(self.n_contacts)
        yc[:, nrm, nrm] = 1j * omega[:, None] / self.hertz_stiffnesses()[None, :]
        return {"wheel": yw, "rail": yr, "contact": yc, "total": yw + yr + yc}


def multi_contact_blocks(wheels, rails, contacts, rolling_speed: float) -> MultiContactBlocks:
    """The loop of N contacts from the wheel and the rail at each contact (ModalStructure, RationalRail or
    None for a rigid rail: the same body moved to each point, the main contact first) and their
    ContactPoints."""
    rail = None if rails is None or rails[0] is None else MultiPointRail(tuple(rails))
    return MultiContactBlocks(MultiPointModal(tuple(wheels)), rail, tuple(contacts), rolling_speed)


__all__ = ["ContactPoint", "MultiContactBlocks", "multi_contact_blocks"]
