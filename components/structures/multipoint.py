"""One body seen at several contact points: point and cross mobilities (thesis Section 5.2.3, Eq 5.26).

A wheel in two-point contact (tread and flange) or the rail under it is one body excited at two points
P1, P2. Each point has its own contact frame, reached from the body's nominal point P0 by the rigid
transformation T_k of Eq 5.25 (its offsets and its contact angle). With the same assumption as Eq 5.26,
a cross-section that moves rigidly between P0 and the contact points, the mobility between them is

    Y(Pk, Pl) = T_k Y(P0) T_l^T            (Eq 5.26 with two points; k = l gives Eq 5.26 itself)

assembled for N points into a 4N x 4N matrix, in directions (1, 2, 3, 6) of each point's own frame,
point by point: rows 4k .. 4k + 3 are the velocities at point k, columns 4l .. 4l + 3 the forces at
point l. The assembled matrix is reciprocal, Y(Pk, Pl) = Y(Pl, Pk)^T, and passive.

- Wheel (modal): the modeshapes at each point are T_k phi (6 x n, all six rows known), so
  Y(Pk, Pl) = sum_r Phi_k,r Phi_l,r^T j omega / (omega_r^2 - omega^2 + 2 j zeta_r omega_r omega): the
  modal sum of components.structures.modal with one stacked modal matrix (4N x n).
- Rail (rational): only the four point mobilities at P0 are known (Section 5.2.2); the rotations about
  axes 1 and 2 at P0 are taken as zero, as in transform_mobility. So the rail's cross mobilities
  between the points come only from its translations and its spin at P0: a rail that rolls about its
  own axis (the roll of the head that separates tread from gauge corner) is not in it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from components.structures.modal import ModalStructure, StateSpace, modal_mobility, modal_state_matrices
from components.structures.rail import RationalRail

#: index of the normal direction (3) among (1, 2, 3, 6)
NORMAL_ROW = 2


@dataclass(frozen=True)
class MultiPointModal:
    """A modal wheel at N contact points: ``points`` are the same wheel moved to each point
    (ModalStructure.at_contact of one wheel, so the same modes), the main contact first."""

    points: tuple

    def __post_init__(self):
        first = self.points[0]
        for p in self.points[1:]:
            for name in ("frequency_hz", "damping_ratio", "modal_mass_kg"):
                if not np.array_equal(getattr(p, name), getattr(first, name)):
                    raise ValueError(f"the contact points are not the same wheel: their {name} differ")

    @property
    def main(self) -> ModalStructure:
        return self.points[0]

    @property
    def n_points(self) -> int:
        return len(self.points)

    @property
    def contact_modeshape(self) -> np.ndarray:
        """(4N, n): the mass-normalised modeshapes in directions 1, 2, 3, 6 at each point, stacked."""
        return np.vstack([p.contact_modeshape for p in self.points])

    def mobility(self, omega) -> np.ndarray:
        """Point and cross mobilities (len(omega), 4N, 4N) (module docstring)."""
        return modal_mobility(self.main.omega, self.main.damping_ratio, self.contact_modeshape, omega)

    def state_space(self) -> StateSpace:
        """Eqs 5.3-5.6 with the stacked modal matrix: B = [Phi^T; 0], C = [Phi, 0]; 4N inputs and outputs,
        ``c_displacement`` (N, states): the normal displacement at each point."""
        n = self.main.n_modes
        phi = self.contact_modeshape
        a, b, c = modal_state_matrices(self.main.omega, self.main.damping_ratio, phi)
        cd = np.zeros((self.n_points, 2 * n))
        cd[:, n:] = phi[NORMAL_ROW::4]
        return StateSpace(a, b, c, cd)

    # the main point's description of the modes (labels, resonances) serves all points
    def resonances_hz(self) -> np.ndarray:
        return self.main.resonances_hz()

    def half_power_bandwidths_hz(self) -> np.ndarray:
        return self.main.half_power_bandwidths_hz()

    def nearest_mode(self, frequency_hz: float) -> int:
        return self.main.nearest_mode(frequency_hz)

    @property
    def labels(self) -> tuple:
        return self.main.labels

    @property
    def mode_ids(self) -> tuple:
        return self.main.mode_ids


@dataclass(frozen=True)
class MultiPointRail:
    """A rational rail at N contact points: ``points`` are the same rail (same point mobilities at P0)
    moved to each point (RationalRail.at_contact), the main contact first."""

    points: tuple

    def __post_init__(self):
        first = self.points[0]
        same = all(np.array_equal(p.functions[k].denominator, first.functions[k].denominator)
                   and np.array_equal(p.functions[k].numerator, first.functions[k].numerator)
                   for p in self.points[1:] for k in first.functions)
        if not same:
            raise ValueError("the contact points are not the same rail: their point mobilities differ")

    @property
    def main(self) -> RationalRail:
        return self.points[0]

    @property
    def n_points(self) -> int:
        return len(self.points)

    def _t_stack(self) -> np.ndarray:
        """(4N, 4): the rows (1, 2, 3, 6) of each point's T_k, columns (1, 2, 3, 6) at P0 (rotations about
        1 and 2 at P0 dropped: module docstring)."""
        return np.vstack([p._t_sub() for p in self.points])

    def mobility(self, omega) -> np.ndarray:
        """(len(omega), 4N, 4N): T Y(P0) T^T with T the stacked transformations (Eq 5.26)."""
        t = self._t_stack()
        return t @ self.main.nominal_mobility(omega) @ t.T

    def state_space(self) -> StateSpace:
        """The nominal realisation with f0 = T^T f, v = T v0, and an integrator per point for its normal
        displacement (as RationalRail.state_space for one point)."""
        a0, b0, c0 = self.main.nominal_state_space()
        n, k = a0.shape[0], self.n_points
        t = self._t_stack()
        a = np.zeros((n + k, n + k))
        a[:n, :n] = a0
        b = np.zeros((n + k, 4 * k))
        b[:n] = b0 @ t.T
        c = np.zeros((4 * k, n + k))
        c[:, :n] = t @ c0
        a[n:, :] = c[NORMAL_ROW::4]
        cd = np.zeros((k, n + k))
        cd[:, n:] = np.eye(k)
        return StateSpace(a, b, c, cd)

    def resonances_hz(self) -> np.ndarray:
        return self.main.resonances_hz()

    def half_power_bandwidths_hz(self) -> np.ndarray:
        return self.main.half_power_bandwidths_hz()


__all__ = ["MultiPointModal", "MultiPointRail"]
