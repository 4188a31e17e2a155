"""Central-difference Jacobians: the one implementation used by the contact's linearisation
(components/contact/linearise.py), the master's ``InterconnectedSystem.linearize`` and the
linearised third-party FMU (cosim/master/fmu_linear.py).

    J[:, k] = (f(x + h_k e_k) - f(x - h_k e_k)) / (2 h_k)

exact for a quadratic f, error O(h^2) otherwise.
"""

from __future__ import annotations

import numpy as np

__all__ = ["central_difference_jacobian"]


def central_difference_jacobian(f, x0, steps) -> np.ndarray:
    """d f / d x at ``x0`` (f: R^n -> R^m, returns an array) with steps ``steps`` (a number or n)."""
    x0 = np.asarray(x0, dtype=float)
    h = np.broadcast_to(np.asarray(steps, dtype=float), x0.shape)
    if not np.all(h > 0):
        raise ValueError("difference steps must be positive")
    cols = []
    for k in range(x0.size):
        xp, xm = x0.copy(), x0.copy()
        xp[k] += h[k]
        xm[k] -= h[k]
        cols.append((np.asarray(f(xp), dtype=float) - np.asarray(f(xm), dtype=float)) / (2.0 * h[k]))
    if not cols:
        return np.zeros((np.asarray(f(x0)).size, 0))
    return np.stack(cols, axis=1)
