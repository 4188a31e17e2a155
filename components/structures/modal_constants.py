"""Modal constants and mass-normalised modeshapes at the contact from the LSFD residues of a fitted pole
(components/structures/modal_fit.py, whose docstring derives R_jkr = phi_jr phi_kr = 2 j omega_dr A_jkr).

The modeshape phi of a real mode makes the matrix of its constants rank 1, R = phi phi^T. It is found as the
least-squares rank-1 fit to the real parts of the measured constants (the measured pairs only), started from
the direct estimate: |phi_j| = sqrt(R_jj) from each point FRF, the reference direction the one of the largest
R_jj (phi positive there), the signs of the others those of the cross constants R_ref,k (or, without that cross
FRF, R_ik with a direction i of known sign); a direction with a cross FRF to the reference and no point FRF
starts from phi_k = R_ref,k / phi_ref. The direct estimate alone spoils a direction in which the mode hardly
moves: noise eps in its R_jj gives phi_j = sqrt(eps), far more than eps, and with it every R_jk = phi_j phi_k;
the least-squares fit gives phi_j of the order of eps / phi_ref, as the cross constants have it. The mode's
``rank1_error`` is the fit's residual ||Re R - phi phi^T|| / ||Re R|| over the measured pairs (0: exactly
rank 1), its ``complexity`` |Im R| / |Re R| of its largest constant (0: a real, proportionally damped mode).
"""

from __future__ import annotations

import numpy as np


def _direct_modeshape(real: dict, directions) -> tuple[dict, bool]:
    """phi from the point constants' square roots and the cross constants' signs (module docstring), and
    whether every sign came from a cross constant."""
    points = {j: real[frozenset((j,))] for j in directions if frozenset((j,)) in real}
    ref = max(points, key=points.get)
    phi = {ref: np.sqrt(max(points[ref], 0.0))}
    todo = [d for d in directions if d != ref]
    progress = True
    while todo and progress:                                   # signs through the directions signed so far
        progress = False
        for d in list(todo):
            via = next((i for i in phi if frozenset((i, d)) in real and phi[i] != 0.0), None)
            if via is None:
                continue
            cross = real[frozenset((via, d))]
            if d in points:
                phi[d] = np.sqrt(max(points[d], 0.0)) * (1.0 if cross * phi[via] >= 0 else -1.0)
            else:
                phi[d] = cross / phi[via]
            todo.remove(d)
            progress = True
    for d in todo:                                             # no path of cross FRFs: sign unknown (+)
        phi[d] = np.sqrt(max(points.get(d, 0.0), 0.0))
    return phi, not todo


def _rank1_fit(measured: np.ndarray, rows: np.ndarray, cols: np.ndarray, start: np.ndarray) -> np.ndarray:
    """The vector x minimising sum_p (measured_p - x_rows[p] x_cols[p])^2, from ``start``."""
    from scipy.optimize import least_squares

    def residual(x):
        return x[rows] * x[cols] - measured

    def jacobian(x):
        jac = np.zeros((len(measured), len(x)))
        np.add.at(jac, (np.arange(len(measured)), rows), x[cols])
        np.add.at(jac, (np.arange(len(measured)), cols), x[rows])
        return jac

    scale = max(float(np.max(np.abs(start))), 1e-300)
    x = least_squares(lambda v: residual(v * scale) / scale ** 2, start / scale,
                      jac=lambda v: jacobian(v * scale) / scale, method="trf", xtol=1e-12, ftol=1e-12).x
    return x * scale


def modal_constants(residues: np.ndarray, poles: np.ndarray, pairs) -> list:
    """Mass-normalised modeshapes at the contact from the LSFD residues (module docstring): per pole a tuple
    (phi by direction, complexity, rank-1 error, signs known). ``pairs`` must hold a point FRF."""
    directions = sorted({d for p in pairs for d in p})
    rows = np.array([directions.index(j) for j, _ in pairs])
    cols = np.array([directions.index(k) for _, k in pairs])
    out = []
    for r in range(len(poles)):
        const = 2j * poles[r].imag * residues[:, r]               # R_jk = 2 j omega_d A_jk
        big = int(np.argmax(np.abs(const)))
        complexity = float(abs(const[big].imag) / max(abs(const[big].real), 1e-300))
        phi, signs = _direct_modeshape({frozenset(p): v for p, v in zip(pairs, const.real, strict=True)},
                                       directions)
        start = np.array([phi[d] for d in directions])
        x = _rank1_fit(const.real, rows, cols, start) if np.any(start) else start
        ref = int(np.argmax(np.abs(start)))
        x = x * (1.0 if x[ref] * start[ref] >= 0 else -1.0)      # the reference direction's sign as started
        err = float(np.linalg.norm(const.real - x[rows] * x[cols]) / max(np.linalg.norm(const.real), 1e-300))
        out.append(({d: float(v) for d, v in zip(directions, x, strict=True)}, complexity, err, signs))
    return out


__all__ = ["modal_constants"]
