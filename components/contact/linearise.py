"""Derivatives of the friction law at a steady state, for the frequency domain (Eqs 5.59-5.65).

d mu_i / d gamma_j (i, j in 1, 2, 6) and d mu_i / d N by central differences of the very function
the time domain uses (same FASTSIM grid), so that the linearised time-domain model and the
frequency-domain loop see the same slopes.

FASTSIM is piecewise smooth in the creepages: an element switches from stick to slip at discrete
creepages, spaced about gamma_sat / (nx ny / 2) apart (~1e-5 at 30 x 20). The default steps
(1e-5 for gamma1, gamma2; 1e-5/sqrt(ab) for gamma6; 1e-4 N for the load) span such switches and
give derivatives that change by under 2 % from 30 x 20 to 300 x 300 elements and over steps from
1e-6 to 1e-4 (tests/test_friction.py, test_derivatives_are_converged_in_grid_and_step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from components.jacobian import central_difference_jacobian

from .friction import ContactModel


@dataclass(frozen=True)
class FrictionDerivatives:
    creepages: tuple             # (gamma10, gamma20, gamma60)
    normal_load: float           # N0
    mu: np.ndarray               # (mu1, mu2, mu6) at the steady state
    d_mu_d_gamma: np.ndarray     # 3 x 3, rows mu1, mu2, mu6; columns gamma1, gamma2, gamma6
    d_mu_d_normal_load: np.ndarray   # (3,) [1/N]


def default_steps(model: ContactModel, normal_load: float) -> np.ndarray:
    a, b = model.semi_axes_at(normal_load)
    return np.array([1e-5, 1e-5, 1e-5 / math.sqrt(a * b), 1e-4 * normal_load])


def friction_derivatives(model: ContactModel, creepages, normal_load: float | None = None,
                         steps=None) -> FrictionDerivatives:
    """Jacobian of (mu1, mu2, mu6) in (gamma1, gamma2, gamma6, N) at a steady state."""
    n0 = model.nominal_normal_load if normal_load is None else float(normal_load)
    g0 = np.asarray(creepages, dtype=float)
    if g0.shape != (3,) or not np.all(np.isfinite(g0)):
        raise ValueError("creepages must be three finite numbers (gamma1, gamma2, gamma6)")
    h = default_steps(model, n0) if steps is None else np.asarray(steps, dtype=float)
    jac = central_difference_jacobian(lambda x: model.mu(*x[:3], normal_load=x[3]), np.concatenate([g0, [n0]]), h)
    return FrictionDerivatives(tuple(g0), n0, model.mu(*g0, normal_load=n0), jac[:, :3], jac[:, 3])


__all__ = ["FrictionDerivatives", "default_steps", "friction_derivatives"]
