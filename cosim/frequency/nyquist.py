"""The frequency-domain stability of a loop: unstable frequencies, generalised Nyquist count and closed-loop roots.

Criterion (Eqs 5.108-5.109, generalised in Section 5.6.2): an eigenlocus q_k(omega) of the open
loop Q = H1 G + H2 that crosses the positive real axis beyond the critical point 1 + 0j marks an
unstable frequency; its real part there is the loop gain. The generalised Nyquist count is the
number of clockwise encirclements of the origin by det(I - Q(j omega)) for omega from -inf to inf
(from 0 to inf and its mirror image): the number of unstable closed-loop poles, to be compared
with the roots of the full linearised model.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy.optimize import linear_sum_assignment

from cosim.frequency.closed_loop import full_closed_loop, roots, wheel_only_closed_loop
from cosim.frequency.grid import refine_where, resonance_grid
from cosim.frequency.loop import LoopBlocks, OpenLoop, open_loop, siso_lateral

#: the length that makes the spin creepage comparable with the others when the dominant direction of
#: the wheel-only roots is chosen: a typical sqrt(ab) of 5 mm (the loop does not carry the ellipse)
TYPICAL_SQRT_AB_M = 0.005
#: the eigenloci (3 per contact) are tracked over all orderings for one or two contacts (6! = 720 orderings),
#: beyond by solving the same least-sum matching as an assignment problem
MAX_PERMUTED_LOCI = 6


def _resonances(blocks: LoopBlocks):
    fr = [np.asarray(blocks.wheel.resonances_hz())]
    bw = [np.asarray(blocks.wheel.half_power_bandwidths_hz())]
    if blocks.rail is not None:
        fr.append(np.asarray(blocks.rail.resonances_hz()))
        bw.append(np.asarray(blocks.rail.half_power_bandwidths_hz()))
    return np.concatenate(fr), np.concatenate(bw)


@njit(cache=True)
def _track(q_eigs, perms):
    out = np.empty_like(q_eigs)
    n, m = q_eigs.shape
    out[0] = q_eigs[0]
    cost = np.empty((m, m))
    for i in range(1, n):
        for j in range(m):
            for k in range(m):
                cost[j, k] = abs(q_eigs[i, j] - out[i - 1, k])
        best = 1e300
        kb = 0
        for p in range(perms.shape[0]):
            c = 0.0
            for k in range(m):
                c += cost[perms[p, k], k]
            if c < best:
                best = c
                kb = p
        for k in range(m):
            out[i, k] = q_eigs[i, perms[kb, k]]
    return out


def track_eigenloci(q_eigs: np.ndarray) -> np.ndarray:
    """Order the eigenvalues at each frequency so that each column is a continuous locus."""
    q = np.array(q_eigs, dtype=complex)
    m = q.shape[1]
    q[0] = q[0][np.argsort(-np.abs(q[0]))]
    if m <= MAX_PERMUTED_LOCI:
        return _track(q, np.array(list(itertools.permutations(range(m)))))
    # more contacts: the same least-sum matching as an assignment problem
    for i in range(1, len(q)):
        rows, cols = linear_sum_assignment(np.abs(q[i][:, None] - q[i - 1][None, :]))
        q[i, cols] = q[i, rows]
    return q


def real_axis_crossings(f: np.ndarray, loci: np.ndarray) -> list[dict]:
    """Crossings of the positive real axis by each locus: frequency and real part (interpolated)."""
    out = []
    for k in range(loci.shape[1]):
        q = loci[:, k]
        im = q.imag
        nz = np.nonzero(im != 0)[0]
        if len(nz) < 2:
            continue
        flips = np.nonzero(np.sign(im[nz[:-1]]) != np.sign(im[nz[1:]]))[0]
        for m in flips:
            i, j = nz[m], nz[m + 1]
            if j > i + 1:                      # a point exactly on the real axis in between
                c = i + 1
                re, fc = q[c].real, f[c]
            else:
                w = im[i] / (im[i] - im[j])
                re = q[i].real + w * (q[j].real - q[i].real)
                fc = f[i] + w * (f[j] - f[i])
            if re <= 0:
                continue
            out.append({"frequency_hz": float(fc), "loop_gain": float(re), "locus": int(k),
                        "direction": "up" if im[j] > im[i] else "down"})
    out.sort(key=lambda c: c["frequency_hz"])
    return out


def max_modulus_crossings(f: np.ndarray, loci: np.ndarray, crossings: list[dict]) -> list[dict]:
    """The ``crossings`` (real_axis_crossings) made by the eigenlocus of the largest modulus at their frequency.

    The thesis' reading of the eigenloci (Section 5.6.2: "only the eigenvalue with maximum modulus at each
    frequency is chosen to judge the stability"). A crossing beyond 1 by a smaller eigenvalue is an unstable
    closed-loop pole all the same (the encirclement count and the roots have it); this reading misses it.
    """
    out = []
    for c in crossings:
        i = min(max(int(np.searchsorted(f, c["frequency_hz"])), 1), len(f) - 1)
        if all(int(np.argmax(np.abs(loci[j]))) == c["locus"] for j in (i - 1, i)):
            out.append(c)
    return out


def nyquist_unstable_count(f: np.ndarray, det: np.ndarray) -> tuple[int, float]:
    """Clockwise encirclements of 0 by det(I - Q) over the whole frequency axis.

    ``det`` runs from ~0 Hz (where it is real) to a frequency where it is close to 1; the mirror
    image for negative frequencies doubles the phase change. Returns (count, raw value).
    """
    phase = np.unwrap(np.angle(det))
    tail = -np.angle(det[-1])                         # the rest of the way to det(inf) = 1
    head = np.angle(det[0]) - phase[0]
    delta = phase[-1] - phase[0] + tail + head        # from arg det(0) in (-pi, pi] to 2 pi k
    raw = -delta / math.pi
    return int(round(raw)), float(raw)


@dataclass
class StabilityResult:
    frequency_hz: np.ndarray
    loci: np.ndarray
    det: np.ndarray
    crossings: list
    unstable: list
    max_gain: dict
    nyquist_unstable_count: int
    nyquist_raw: float
    roots_full: np.ndarray
    roots_wheel_only: np.ndarray
    siso_lateral: np.ndarray | None
    siso_unstable: list
    open_loop: OpenLoop
    timings: dict = field(default_factory=dict)


def _mode_of(blocks, fhz):
    w = blocks.wheel
    i = w.nearest_mode(fhz)
    mid = w.mode_ids[i] if w.mode_ids else None
    return w.labels[i] if w.labels else f"mode {i + 1}", (int(mid) if mid is not None else None)


def _grid(blocks: LoopBlocks, f_lo: float, f_hi: float, density: float) -> np.ndarray:
    fr, bw = _resonances(blocks)
    return resonance_grid(f_lo, f_hi, fr, bw, density=density)


def _tail_frequency(blocks: LoopBlocks, f_start: float) -> float:
    """A frequency above which the open loop is small (|q| < 0.05): Q falls as 1/f there."""
    f = f_start
    for _ in range(12):
        ql = open_loop(blocks, [f])
        m = np.abs(ql.eigenvalues()).max()
        if m < 0.05:
            return f
        f *= max(2.0, m / 0.05)
    return f


def analyse(blocks: LoopBlocks, frequency_range_hz=(0.0, 5000.0), density: float = 1.0,
            dominant_direction: int | None = None) -> StabilityResult:
    """Frequency-domain stability (Sections 5.6, 5.7) and closed-loop roots: one contact (LoopBlocks) or
    more (cosim/frequency/multi_contact.MultiContactBlocks; the lateral-only SISO loop is then not formed:
    ``siso_lateral`` None, ``siso_unstable`` empty)."""
    t0 = time.perf_counter()
    f_lo = max(float(frequency_range_hz[0]), 1e-2)
    f_hi = float(frequency_range_hz[1])
    fr, _ = _resonances(blocks)
    f_tail = _tail_frequency(blocks, max(f_hi, 2.0 * float(np.max(fr, initial=f_hi))))
    grid = _grid(blocks, 1e-2, f_hi, density)
    # above the analysis range (for the Nyquist count only): a log grid and the resonance clusters
    if f_tail > f_hi:
        fr_all, bw_all = _resonances(blocks)
        above = resonance_grid(f_hi, f_tail, fr_all, bw_all, base_step_hz=f_tail, density=density)
        grid = np.unique(np.concatenate([grid, np.geomspace(f_hi, f_tail, int(400 * density)), above]))

    def values(ff):
        # det(I - Q) and the coefficients of the characteristic polynomial of Q: smooth, and
        # independent of the order in which eigenvalues come out
        q = open_loop(blocks, ff).q
        tr = np.trace(q, axis1=1, axis2=2)
        c2 = 0.5 * (tr ** 2 - np.trace(q @ q, axis1=1, axis2=2))
        return np.column_stack([np.linalg.det(np.eye(q.shape[-1])[None] - q), tr, c2, np.linalg.det(q)])

    f, v = refine_where(grid, values)
    t1 = time.perf_counter()
    det = v[:, 0]
    ql = open_loop(blocks, f)
    loci = track_eigenloci(ql.eigenvalues())
    in_range = (f >= f_lo) & (f <= f_hi)
    crossings = [c for c in real_axis_crossings(f, loci) if f_lo <= c["frequency_hz"] <= f_hi]
    for c in crossings:
        c["mode"], c["wheel_mode_id"] = _mode_of(blocks, c["frequency_hz"])
    unstable = [c for c in crossings if c["loop_gain"] > 1.0]
    if crossings:
        mg = max(crossings, key=lambda c: c["loop_gain"])
        max_gain = {k: mg[k] for k in ("frequency_hz", "loop_gain", "mode", "wheel_mode_id")}
    else:
        i = int(np.argmax(np.where(in_range[:, None], np.abs(loci), -1).max(axis=1)))
        label, mid = _mode_of(blocks, f[i])
        max_gain = {"frequency_hz": float(f[i]), "loop_gain": 0.0, "max_modulus": float(np.abs(loci[i]).max()),
                    "mode": label, "wheel_mode_id": mid,
                    "note": "no eigenlocus crosses the positive real axis; frequency of the largest modulus"}
    count, raw = nyquist_unstable_count(f, det)
    t2 = time.perf_counter()
    a_full, nw = full_closed_loop(blocks)
    r_full = roots(a_full, nw).eigenvalues
    if dominant_direction is None:
        g = np.abs(np.asarray(blocks.derivatives.creepages, dtype=float))
        g[2] *= TYPICAL_SQRT_AB_M             # spin [1/m] times a length, to compare with gamma1, gamma2
        dominant_direction = int(np.argmax(g)) if g.max() > 0 else 1
    r_wheel = np.linalg.eigvals(wheel_only_closed_loop(blocks, (dominant_direction,)))
    t3 = time.perf_counter()
    q_siso, siso_unstable = None, []
    if blocks.n_contacts == 1:
        q_siso = siso_lateral(blocks, f)
        siso_cross = [c for c in real_axis_crossings(f, q_siso[:, None]) if f_lo <= c["frequency_hz"] <= f_hi]
        for c in siso_cross:
            c["mode"], c["wheel_mode_id"] = _mode_of(blocks, c["frequency_hz"])
        siso_unstable = [c for c in siso_cross if c["loop_gain"] > 1.0]
    return StabilityResult(f, loci, det, crossings, unstable, max_gain, count, raw, r_full, r_wheel, q_siso,
                           siso_unstable, ql,
                           timings={"grid_s": t1 - t0, "nyquist_s": t2 - t1, "roots_s": t3 - t2,
                                    "n_frequencies": int(len(f))})


def unstable_mask(lam: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Which closed-loop roots are unstable: a real part above ``tol`` of their modulus (at least 1 1/s)."""
    lam = np.asarray(lam)
    return lam.real > tol * np.maximum(np.abs(lam), 1.0)


def unstable_roots(blocks, lam: np.ndarray, tol: float = 1e-9) -> list[dict]:
    out = []
    for z in np.asarray(lam)[unstable_mask(lam, tol) & (np.asarray(lam).imag >= 0)]:
        fhz = z.imag / (2 * np.pi)
        label, mid = _mode_of(blocks, fhz)
        out.append({"frequency_hz": float(fhz), "real_per_s": float(z.real), "mode": label, "wheel_mode_id": mid})
    out.sort(key=lambda r: r["frequency_hz"])
    return out


def count_unstable(lam: np.ndarray, tol: float = 1e-9) -> int:
    """Unstable closed-loop poles, counting each complex pair twice and real ones once."""
    return int(np.sum(unstable_mask(lam, tol)))


__all__ = ["TYPICAL_SQRT_AB_M", "MAX_PERMUTED_LOCI", "track_eigenloci", "real_axis_crossings", "max_modulus_crossings",
           "nyquist_unstable_count", "StabilityResult", "analyse", "unstable_mask", "unstable_roots",
           "count_unstable"]
