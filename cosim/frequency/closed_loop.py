"""Closed-loop roots: the linearised loop as one state-space eigenproblem.

(b) ``full_closed_loop``: wheel, rail, contact spring and friction in all directions (Figure 5-5
linearised). With the wheel states x_w, rail states x_r (their state spaces from components):
    f3  = k_H (d_w - d_r),  d = normal displacements (compression, Eq 5.41)
    f_F = H1 (v_r,F - v_w,F) + (mu + N0 dmu/dN) f3          (f_F = f1, f2, f6; Eq 5.61)
    x_w' = A_w x_w - B_w f,   x_r' = A_r x_r + B_r f        (forces positive on the rail)
(a) ``wheel_only_closed_loop``: the reduced loop of Section 5.5 (Eqs 5.70-5.77): rigid rail, the
friction in the chosen tangential directions (the thesis: the lateral one) and the normal force;
A_c = A_w + B K C. It ignores the rail and the coupling between directions, so its roots can
differ from (b): the thesis found Case 5 stable in (a) but unstable in the Nyquist analysis.
N contacts (cosim/frequency/multi_contact.py): the same with 4N forces, each contact its own spring and
friction law, the structures' state spaces with 4N inputs and outputs (components/structures/multipoint.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosim.frequency.loop import LoopBlocks, contact_indices


@dataclass
class Roots:
    eigenvalues: np.ndarray
    n_wheel_states: int


def _force_gains(blocks: LoopBlocks, ssw, ssr, directions):
    """Matrices Kw, Kr with f (1, 2, 3, 6 at each contact) = Kw x_w + Kr x_r; N contacts: 4N rows, the
    friction in ``directions`` (indices into (1, 2, 6)) at every contact."""
    n = blocks.n_contacts
    tan, nrm = contact_indices(n)
    kw = np.zeros((4 * n, ssw.n_states))
    kr = np.zeros((4 * n, ssr.n_states if ssr is not None else 0))
    k_h = blocks.hertz_stiffnesses()[:, None]
    # normal forces f3_k = k_H,k (d_w,k - d_r,k)
    kw[nrm] = k_h * np.reshape(ssw.c_displacement, (n, -1))
    if ssr is not None:
        kr[nrm] = -k_h * np.reshape(ssr.c_displacement, (n, -1))
    sel = np.zeros(3, dtype=bool)
    sel[list(directions)] = True
    sel = np.tile(sel, n)
    h1 = np.where(sel[:, None] & sel[None, :], blocks.h1(), 0.0)
    gain = np.where(sel[:, None], np.reshape(blocks.normal_force_gain(), (3 * n, n)), 0.0)
    kw[tan] = -h1 @ ssw.c[tan] + gain @ kw[nrm]
    if ssr is not None:
        kr[tan] = h1 @ ssr.c[tan] + gain @ kr[nrm]
    return kw, kr


def full_closed_loop(blocks: LoopBlocks) -> tuple[np.ndarray, int]:
    """A_cl of the full linearised loop; returns (A, number of wheel states)."""
    ssw = blocks.wheel.state_space()
    ssr = blocks.rail.state_space() if blocks.rail is not None else None
    kw, kr = _force_gains(blocks, ssw, ssr, (0, 1, 2))
    nw = ssw.n_states
    nr = ssr.n_states if ssr is not None else 0
    a = np.zeros((nw + nr, nw + nr))
    a[:nw, :nw] = ssw.a - ssw.b @ kw
    if ssr is not None:
        a[:nw, nw:] = -ssw.b @ kr
        a[nw:, :nw] = ssr.b @ kw
        a[nw:, nw:] = ssr.a + ssr.b @ kr
    return a, nw


def wheel_only_closed_loop(blocks: LoopBlocks, directions=(1,)) -> np.ndarray:
    """A_c = A_w + B K C of Section 5.5 (directions: indices into (1, 2, 6); default lateral)."""
    ssw = blocks.wheel.state_space()
    kw, _ = _force_gains(blocks, ssw, None, directions)
    return ssw.a - ssw.b @ kw


def roots(a: np.ndarray, n_wheel_states: int) -> Roots:
    lam = np.linalg.eig(a)[0]            # as before; eigvals would differ at round-off
    return Roots(lam, n_wheel_states)


__all__ = ["Roots", "full_closed_loop", "wheel_only_closed_loop", "roots"]
