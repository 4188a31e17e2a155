"""Analytical point mobilities of a ballasted track (thesis Section 5.2.2, Appendices E and K).

The rail is an infinite beam on a continuous two-layer support: rail pad (stiffness k_p per metre,
loss factor eta_p), sleeper mass m_s per metre, ballast (k_b, eta_b). The support's dynamic
stiffness per metre is the pad in series with the sleeper on the ballast (after Wu & Thompson):
    k_f(omega) = k_p* (k_b* - m_s omega^2) / (k_p* + k_b* - m_s omega^2),  k* = k (1 + j eta).
Rail bending: Timoshenko beam (Eqs K.19, K.21) with E* = E (1 + j eta_r), G* = G (1 + j eta_r),
shear coefficient kappa. With w, psi ~ exp(j omega t - j k x) the force-driven beam gives
    W(k) = -F D(k) / P(k),  D = E*I k^2 + kappa G*A - rho I omega^2,
    P(k) = -kappa G*A E*I k^4 + (kappa G*A rho I omega^2 + s E*I) k^2 + s (kappa G*A - rho I omega^2),
    s = rho A omega^2 - k_f,
and the point receptance is the sum of the residues of the two poles in the upper half plane
(contour integration, Eqs K.33-K.36):  alpha = -j sum D(k_j) / P'(k_j).  Moment excitation about the
bending axis gives the rotation receptance  beta = j sum (s - kappa G*A k_j^2) / P'(k_j); about the
vertical axis of the rail (lateral bending) that is the spin receptance of Appendix K.
Longitudinal: a rod on the longitudinal support, P = -E*A k^2 + s, alpha = -j sum 1/P'(k_j).
Mobility = j omega x receptance. Euler-Bernoulli limits: kappa G A -> infinity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Track:
    youngs_modulus: float = 2.1e11
    shear_modulus: float = 8.1e10
    density: float = 7860.0
    area: float = 7.7e-3
    rail_loss_factor: float = 0.02
    second_moment_vertical: float = 3.05e-5     # I_y (vertical bending)
    second_moment_lateral: float = 5.1e-6       # I_z (lateral bending)
    shear_coefficient: float = 0.4
    sleeper_mass_per_m: float = 270.0
    pad_stiffness: dict = None                  # per metre: longitudinal, lateral, vertical [N/m^2]
    pad_loss_factor: float = 0.25
    ballast_stiffness: dict = None
    ballast_loss_factor: float = 1.0

    @classmethod
    def from_definition(cls, d: dict) -> Track:
        """From components/data/uic60_track.yaml (Table E-1)."""
        r, s, p, b = d["rail"], d["sleeper"], d["pad"], d["ballast"]
        return cls(r["youngs_modulus_Pa"], r["shear_modulus_Pa"], r["density_kg_m3"], r["cross_section_area_m2"],
                   r["loss_factor"], r["second_moment_vertical_Iy_m4"], r["second_moment_lateral_Iz_m4"],
                   r["timoshenko_shear_coefficient"], s["mass_per_metre_of_rail_kg_m"],
                   {"longitudinal": p["longitudinal_N_m2"], "lateral": p["lateral_N_m2"],
                    "vertical": p["vertical_N_m2"]},
                   p["loss_factor"], {"longitudinal": b["longitudinal_N_m2"], "lateral": b["lateral_N_m2"],
                                      "vertical": b["vertical_N_m2"]}, b["loss_factor"])

    def support_stiffness(self, omega, direction: str) -> np.ndarray:
        w = np.asarray(omega, dtype=float)
        kp = self.pad_stiffness[direction] * (1 + 1j * self.pad_loss_factor)
        kb = self.ballast_stiffness[direction] * (1 + 1j * self.ballast_loss_factor)
        lower = kb - self.sleeper_mass_per_m * w ** 2
        return kp * lower / (kp + lower)


def _upper_roots(c4, c2, c0):
    """The two roots k with Im k > 0 of c4 k^4 + c2 k^2 + c0 = 0 (arrays over frequency)."""
    disc = np.sqrt(c2 * c2 - 4 * c4 * c0)
    out = []
    for sgn in (1, -1):
        k2 = (-c2 + sgn * disc) / (2 * c4)
        k = np.sqrt(k2)
        out.append(np.where(k.imag >= 0, k, -k))
    return out


def _beam(track: Track, omega, second_moment: float, direction: str, timoshenko: bool = True):
    w = np.asarray(omega, dtype=float)
    e = track.youngs_modulus * (1 + 1j * track.rail_loss_factor)
    g = track.shear_modulus * (1 + 1j * track.rail_loss_factor)
    rho, a, i_ = track.density, track.area, second_moment
    s = rho * a * w ** 2 - track.support_stiffness(w, direction)
    ga = track.shear_coefficient * g * a if timoshenko else 1e30 * (1 + 0j) * np.ones_like(w)
    ei = e * i_
    rot = rho * i_ * w ** 2 if timoshenko else 0.0 * w
    c4 = -ga * ei
    c2 = ga * rot + s * ei
    c0 = s * (ga - rot)
    return s, ga, ei, rot, c4, c2, c0


def point_receptance(track: Track, omega, direction: str, timoshenko: bool = True) -> np.ndarray:
    """Force receptance (m/N) at the driving point: 'vertical', 'lateral' (beams), 'longitudinal' (rod)."""
    w = np.asarray(omega, dtype=float)
    if direction == "longitudinal":
        e = track.youngs_modulus * (1 + 1j * track.rail_loss_factor)
        s = track.density * track.area * w ** 2 - track.support_stiffness(w, "longitudinal")
        k = np.sqrt(s / (e * track.area) + 0j)
        k = np.where(k.imag >= 0, k, -k)
        return -1j / (-2 * e * track.area * k)
    i_ = track.second_moment_vertical if direction == "vertical" else track.second_moment_lateral
    s, ga, ei, rot, c4, c2, c0 = _beam(track, w, i_, direction, timoshenko)
    total = 0
    for k in _upper_roots(c4, c2, c0):
        d = ei * k ** 2 + ga - rot
        dp = 4 * c4 * k ** 3 + 2 * c2 * k
        total = total + d / dp
    return -1j * total


def spin_receptance(track: Track, omega, timoshenko: bool = True) -> np.ndarray:
    """Rotation receptance (rad/(N m)) about the vertical axis: moment on the laterally bending rail
    (Appendix K, Eqs K.29-K.36)."""
    w = np.asarray(omega, dtype=float)
    s, ga, ei, rot, c4, c2, c0 = _beam(track, w, track.second_moment_lateral, "lateral", timoshenko)
    total = 0
    for k in _upper_roots(c4, c2, c0):
        dp = 4 * c4 * k ** 3 + 2 * c2 * k
        total = total + (s - ga * k ** 2) / dp
    return 1j * total


def point_mobilities(track: Track, omega, timoshenko: bool = True) -> dict:
    """Point mobilities (m/(N s); rad/(N m s) for spin) in the four contact directions."""
    w = np.asarray(omega, dtype=float)
    return {"longitudinal": 1j * w * point_receptance(track, w, "longitudinal"),
            "lateral": 1j * w * point_receptance(track, w, "lateral", timoshenko),
            "vertical": 1j * w * point_receptance(track, w, "vertical", timoshenko),
            "spin": 1j * w * spin_receptance(track, w, timoshenko)}
