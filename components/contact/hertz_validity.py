"""Where Hertz and Kalker's tables stop describing a wheel/rail contact (thesis Appendix B, Section 2.3).

Hertz theory takes the gap between the bodies as a quadratic form, A x^2 + B y^2, over the whole
contact ellipse: constant relative curvatures. Across the profile (lateral, y) the curvature of a
wheel and rail is piecewise: at a flange root the wheel's concave root radius meets the rail's
gauge-corner radius and the relative curvature B changes over a few millimetres; a nearly conformal
contact (B -> 0) gives a laterally long ellipse over which B is anything but constant. Kalker's
creep coefficients are tabulated for semi-axis ratios down to 0.1 (components/contact/kalker.py
clamps below). A curving contact is flagged, never altered, when

- **kalker_ratio**: min(a/b, b/a) < 0.1, outside Kalker's table;
- **curvature**: the relative transverse curvature B = (kappa_wheel + kappa_rail)/2 changes by more
  than `curvature_tolerance` (default 0.5) of its value at the contact point anywhere within +-b of
  it on the two profiles;
- **conformal**: B was raised to the floor 1e-3 A used to make an ellipse at all (the profiles are
  conformal or the wheel is more concave than the rail is convex).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

KALKER_MIN_RATIO = 0.1
DEFAULT_CURVATURE_TOLERANCE = 0.5


@dataclass(frozen=True)
class HertzValidity:
    flags: tuple = field(default_factory=tuple)     # names of the failed checks
    semi_axis_ratio: float = 1.0                     # min(a/b, b/a)
    curvature_change: float = 0.0                    # max |B(y) - B(0)| / |B(0)| over |y| <= b

    @property
    def valid(self) -> bool:
        return not self.flags

    def text(self) -> str:
        if not self.flags:
            return "Hertz valid"
        out = []
        if "kalker_ratio" in self.flags:
            out.append(f"b/a ratio {self.semi_axis_ratio:.3g} outside Kalker's table (>= {KALKER_MIN_RATIO:g})")
        if "curvature" in self.flags:
            out.append(f"curvature changes by {100 * self.curvature_change:.0f} % across 2b")
        if "conformal" in self.flags:
            out.append("conformal profiles (B at its floor)")
        return "; ".join(out)


def check_contact(a: float, b: float, transverse_curvature, conformal: bool = False,
                  curvature_tolerance: float = DEFAULT_CURVATURE_TOLERANCE, samples: int = 41) -> HertzValidity:
    """a, b: semi-axes (m, rolling direction and lateral); transverse_curvature(y): the relative
    transverse curvature B (1/m) at lateral distance y (m, array) from the contact point, along both
    profiles; conformal: B was floored to make the ellipse."""
    ratio = min(a / b, b / a)
    y = np.linspace(-b, b, samples)
    bs = np.asarray(transverse_curvature(y), dtype=float)
    b0 = float(np.asarray(transverse_curvature(np.array([0.0])), dtype=float)[0])
    change = float(np.max(np.abs(bs - b0)) / abs(b0)) if b0 != 0 else float("inf")
    flags = []
    if ratio < KALKER_MIN_RATIO - 1e-12:
        flags.append("kalker_ratio")
    if change > curvature_tolerance:
        flags.append("curvature")
    if conformal:
        flags.append("conformal")
    return HertzValidity(tuple(flags), float(ratio), change)


__all__ = ["KALKER_MIN_RATIO", "DEFAULT_CURVATURE_TOLERANCE", "HertzValidity", "check_contact"]
