"""A modal wheel identified from measured mobilities at the contact point (experimental modal analysis).

Input: a uniform frequency grid and the point and cross mobilities Y_jk (response j, force k) between the
contact directions 1 (longitudinal), 2 (lateral), 3 (vertical) and 6 (spin) that were measured; output: the
modes in the band (natural frequency, damping ratio, mass-normalised modeshape at the contact) and the
residual terms of the modes outside it. The estimators are the SDyPy library sdypy-EMA's:

1. poles by LSCF, ``Model.get_poles`` (the least-squares complex-frequency estimator with a common
   denominator; polyMAX is its poly-reference, matrix-denominator form, which sdypy-EMA does not have) for
   the model orders 2, 4, ..., 2 ``max_order``, in segments about ``segment_hz`` wide tiling the band, each
   fitted over a quarter of its width more on either side and shifted to start at 0 Hz (a zoom), each FRF
   scaled to unit RMS there (neither changes the poles of a common-denominator model);
2. the stabilisation diagram, read automatically (:class:`StabilityCriteria`): a pole of order n is stable
   in frequency when the pole of order n - 2 nearest in frequency lies within ``frequency_tolerance``
   (relative) of it or, for a heavily damped pole, within ``bandwidth_fraction`` zeta f (a quarter of its
   half-power bandwidth 2 zeta f, with the damping of order n), in damping when its damping ratio is also
   within ``damping_tolerance`` (relative), in
   participation when the vectors of their residues over all the FRFs (a local LSFD fit about each pole)
   also have a MAC above ``mac_minimum``. The poles stable in all three are grouped by frequency (neighbours
   within ``frequency_tolerance``); a group is a mode when it holds stable poles of at least
   ``minimum_stable_orders`` model orders, its pole that of the highest order; a segment keeps the modes of
   its own part of the band;
3. each chosen pole refined (:func:`_refine`): its frequency and damping by least squares over five
   half-power bandwidths about it, the residues by LSFD inside the fit (the LSCF damping of a mode of
   damping 1e-4 is 10-60 % too high at the orders the chart reaches);
4. the residues A_jkr of the chosen poles by LSFD over the band with the lower and upper residual terms
   (``sdypy.EMA.EMA.LSFD``, ``frf_form='mobility'``), then the modal constants (below). A pole is a real
   mode when its constants are (``maximum_rank1_error``, ``maximum_complexity``) and it stands out of the
   fit's misfit (``minimum_prominence``, :func:`_prominence`); the others are dropped, their neighbours
   refined again and all fitted again, until every pole is a mode;
5. each pole dropped judged again beside the modes alone (:func:`_second_look`), the poles dropped for good
   named in the notes; the modes refined once more, the modes near each held (:func:`_choose`).

Residues to modal constants. The modal wheel's mobility (components/structures/modal.py, Eqs 5.3-5.6):
    Y_jk(omega) = sum_r j omega phi_jr phi_kr / (omega_r^2 - omega^2 + 2 j zeta_r omega_r omega),
phi the mass-normalised modeshape. With the poles s_r = -zeta_r omega_r + j omega_dr, omega_dr = omega_r
sqrt(1 - zeta_r^2), omega_r^2 - omega^2 + 2 j zeta_r omega_r omega = (j omega - s_r)(j omega - s_r*) and
    1 / ((j omega - s_r)(j omega - s_r*)) = [1/(j omega - s_r) - 1/(j omega - s_r*)] / (2 j omega_dr),
so Y_jk = j omega sum_r [A_jkr / (j omega - s_r) + A_jkr* / (j omega - s_r*)] with A_jkr = phi_jr phi_kr /
(2 j omega_dr): the form LSFD fits to a mobility. Hence the modal constant
    R_jkr = phi_jr phi_kr = 2 j omega_dr A_jkr,
real for real (proportionally damped) modes; its imaginary part against its real part is the mode's
complexity. The modeshape and its ``rank1_error`` (how well phi phi^T reproduces the measured constants R_jk,
0: exactly) are the least-squares rank-1 fit of components/structures/modal_constants.py.

Residual terms. LSFD adds to each FRF a lower residual LR / (j omega) (mass-like: modes below the band, rigid
modes, seen as 1 / mass) and an upper residual j omega UR (spring-like: modes above the band, a compliance).
They are not modes: a modal wheel definition has no place for them, so :func:`fitted_structure` leaves them
out and the fitted wheel has only the modes in the band; the residuals are reported (:class:`ModalFit`) to
show how much of the measured mobility in the band came from modes outside it. A wheel definition fitted in
1 - 5 kHz lacks the modes below 1 kHz (the rigid and axle modes, the (1,0), (0,0), (2,0) of a Class 158):
the loop's low-frequency behaviour needs them from elsewhere (docs/own-wheel.md).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from components.structures.modal import ModalStructure, modal_mobility
from components.structures.modal_constants import modal_constants
from components.structures.transform import CONTACT_DIRECTIONS, DIRECTION_NAMES

#: the rows of a 6-entry modeshape (translations 1, 2, 3; rotations about 1, 2, 3) for directions 1, 2, 3, 6
_MODESHAPE_ROW = {1: 0, 2: 1, 3: 2, 6: 5}


@dataclass(frozen=True)
class StabilityCriteria:
    """How the stabilisation diagram is read (module docstring, step 2)."""

    segment_hz: float = 500.0                # the band is fitted in segments about this wide (a zoom each)
    max_order: int = 30                      # LSCF model orders 2, 4, ..., 2 max_order in each segment
    frequency_tolerance: float = 0.002       # relative change of frequency between orders n - 2 and n,
    bandwidth_fraction: float = 0.5          # or (if wider) this times zeta f: a quarter of the half-power band
    damping_tolerance: float = 0.2           # relative change of damping ratio
    mac_minimum: float = 0.95                # MAC of the residue vectors (participation)
    minimum_stable_orders: int = 5           # stable poles of at least this many orders make a mode
    maximum_damping: float = 0.2             # poles more damped than this are noise, not modes
    maximum_rank1_error: float = 0.3         # a mode's constants R_jk must be phi_j phi_k within this (relative)
    maximum_complexity: float = 0.3          # and nearly real: |Im R| / |Re R| at most this
    minimum_prominence: float = 10.0         # its own mobility against the fit's residual about it (RMS)


@dataclass(frozen=True)
class StabilisationChart:
    """The poles of every model order in the band: order, frequency [Hz], damping ratio [-] and how stable
    (0 new or unstable, 1 stable in frequency, 2 and damping, 3 and participation)."""

    order: np.ndarray
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    status: np.ndarray


@dataclass(frozen=True)
class FittedMode:
    frequency_hz: float
    damping_ratio: float
    modeshape: dict                 # direction (1, 2, 3, 6) -> mass-normalised phi at the contact [1/sqrt(kg)]
    complexity: float               # |Im R| / |Re R| of the largest modal constant (0: a real mode)
    rank1_error: float              # ||R - phi phi^T|| / ||R|| over the measured pairs
    stable_orders: int              # model orders at which the mode was stable
    signs_known: bool               # every sign came from a cross FRF


@dataclass(frozen=True)
class ModalFit:
    modes: tuple
    band_hz: tuple
    pairs: tuple                    # the measured (response, force) direction pairs, as fitted
    frequency_hz: np.ndarray        # the grid of the band
    measured: np.ndarray            # (pairs, frequencies)
    reconstructed: np.ndarray       # the LSFD fit with the residual terms
    lower_residual: np.ndarray      # per pair: the term LR / (j omega) [1/kg for translations]
    upper_residual: np.ndarray      # per pair: the term j omega UR [m/N for translations]
    chart: StabilisationChart
    criteria: StabilityCriteria
    notes: list = field(default_factory=list)

    def modes_only(self) -> np.ndarray:
        """The mobilities of the fitted modes alone (no residual terms), as the fitted wheel has them."""
        if not self.modes:
            return np.zeros_like(self.measured)
        wr = 2 * np.pi * np.array([m.frequency_hz for m in self.modes])
        zeta = np.array([m.damping_ratio for m in self.modes])
        dirs = sorted({d for p in self.pairs for d in p})
        phi = np.array([[m.modeshape.get(d, 0.0) for m in self.modes] for d in dirs])
        y = modal_mobility(wr, zeta, phi, 2 * np.pi * self.frequency_hz)
        return np.array([y[:, dirs.index(j), dirs.index(k)] for j, k in self.pairs])


def _sdypy():
    """sdypy.EMA, imported when needed: it imports matplotlib, which must not pick a screen backend."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    import sdypy.EMA.EMA as ema

    return ema


def _symmetric_pairs(frf: dict) -> tuple[tuple, np.ndarray]:
    """The measured pairs (j <= k) and their FRFs; Y_jk and Y_kj both measured are averaged (reciprocity)."""
    merged: dict = {}
    for (j, k), y in frf.items():
        if j not in CONTACT_DIRECTIONS or k not in CONTACT_DIRECTIONS:
            raise ValueError(f"direction pair ({j}, {k}): directions are 1, 2, 3 and 6")
        merged.setdefault((min(j, k), max(j, k)), []).append(np.asarray(y, dtype=complex))
    pairs = tuple(sorted(merged))
    return pairs, np.array([np.mean(merged[p], axis=0) for p in pairs])


def _local_vector(ema, poles, i, frf, freq, max_half_width_hz):
    """The residue vector (over the FRFs) of pole ``i`` by LSFD in a window about it (five half-power
    bandwidths either side, at least 20 frequency steps, at most ``max_half_width_hz``), with the order's other
    poles there and residual terms: its participation in the measured FRFs."""
    f_pole = poles.imag / (2 * np.pi)
    df = freq[1] - freq[0]
    half = min(max(10.0 * (-poles[i].real / abs(poles[i])) * f_pole[i], 20.0 * df), max_half_width_hz)
    idx = np.flatnonzero(np.abs(freq - f_pole[i]) <= half)
    near = np.flatnonzero(np.abs(f_pole - f_pole[i]) <= half)
    a = ema.LSFD(poles[near], frf[:, idx], freq[idx], True, True, 0, len(idx), "mobility")[0]
    return a[:, int(np.flatnonzero(near == i)[0])]


def _mac(u, v) -> float:
    return float(abs(np.vdot(u, v)) ** 2 / max(np.vdot(u, u).real * np.vdot(v, v).real, 1e-300))


def _segments(freq, band, width):
    """Cores tiling the band (about ``width`` wide) and the segments fitted for them: the core and a quarter
    of its width on either side, as far as the data go."""
    lo, hi = band
    n = max(1, int(np.ceil((hi - lo) / width - 1e-9)))
    edges = np.linspace(lo, hi, n + 1)
    margin = 0.25 * (hi - lo) / n
    return [((a, b), (max(freq[0], a - margin), min(freq[-1], b + margin))) for a, b in zip(edges[:-1], edges[1:],
                                                                                            strict=True)]


def _segment_poles(ema, freq, frf, fit_range, order):
    """LSCF poles per model order in ``fit_range``, the range shifted to start at 0 Hz before the fit (a
    zoom: the band then fills the estimator's unit circle) and the poles shifted back. Each FRF is scaled to
    unit RMS there first: a constant factor per FRF leaves the poles of a common-denominator model as they
    are, and keeps an FRF in larger units (spin, rad/(N m s)) or of larger peaks from outweighing the others."""
    inside = (freq >= fit_range[0]) & (freq <= fit_range[1])
    shifted = freq[inside] - freq[inside][0]
    y = frf[:, inside]
    y = y / np.maximum(np.sqrt(np.mean(np.abs(y) ** 2, axis=1, keepdims=True)), 1e-300)
    model = ema.Model(frf=y, freq=shifted, lower=0.0, upper=shifted[-1], pol_order_high=order,
                      frf_form="mobility")
    model.get_poles(method="lscf", show_progress=False)
    # sdypy's LSCF returns each pole pair as |sigma| +- j omega' (the sign of its real part is that of -log z):
    # the pole of positive frequency, its real part negative, moved back up by the shift
    return [-np.abs(p.real) + 1j * p.imag + 2j * np.pi * freq[inside][0]
            for p in (np.asarray(q) for q in model.all_poles) for p in [p[p.imag > 0]]], y, freq[inside]


def _chart_rows(ema, all_poles, frf, freq, c: StabilityCriteria):
    """The poles of each order in the fitted range and their stability against the order below (module
    docstring)."""
    window = (freq[0], freq[-1])
    max_half = 0.04 * (freq[-1] - freq[0])
    rows, previous = [], None
    for k, poles in enumerate(all_poles):
        f = poles.imag / (2 * np.pi)
        zeta = -poles.real / np.abs(poles)
        keep = (f > window[0]) & (f < window[1]) & (zeta > 0) & (zeta < c.maximum_damping)
        here, f, zeta = poles[keep], f[keep], zeta[keep]
        status = np.zeros(len(f), dtype=int)
        vectors: dict = {}
        if previous is not None and len(previous[1]) and len(f):
            p_poles, p_f, p_zeta, p_vectors = previous
            nearest = np.argmin(np.abs(f[:, None] - p_f[None, :]), axis=1)
            f_ok = np.abs(f - p_f[nearest]) < np.maximum(c.frequency_tolerance, c.bandwidth_fraction * zeta) * f
            z_ok = f_ok & (np.abs(zeta - p_zeta[nearest]) < c.damping_tolerance * zeta)
            status[f_ok] = 1
            status[z_ok] = 2
            for i in np.flatnonzero(z_ok):
                j = int(nearest[i])
                if j not in p_vectors:
                    p_vectors[j] = _local_vector(ema, p_poles, j, frf, freq, max_half)
                vectors[i] = _local_vector(ema, here, i, frf, freq, max_half)
                status[i] = 3 if _mac(vectors[i], p_vectors[j]) > c.mac_minimum else 2
        rows.append((np.full(len(f), 2 * (k + 1)), f, zeta, status, here))
        previous = (here, f, zeta, vectors)
    return rows


def _stack(rows):
    order, f, zeta, status, poles = (np.concatenate(x) for x in zip(*rows, strict=True))
    return StabilisationChart(order.astype(int), f, zeta, status.astype(int)), poles


def _pick_modes(chart: StabilisationChart, poles, core, c: StabilityCriteria):
    """Groups of fully stable poles (neighbours within the frequency tolerance) holding at least
    ``minimum_stable_orders`` orders, their highest-order pole in ``core``; each gives that pole and its
    number of orders."""
    stable = np.flatnonzero(chart.status == 3)
    stable = stable[np.argsort(chart.frequency_hz[stable])]
    groups, current = [], []
    for i in stable:
        f = chart.frequency_hz[i]
        if current and f - chart.frequency_hz[current[-1]] > c.frequency_tolerance * f:
            groups.append(current)
            current = []
        current.append(i)
    if current:
        groups.append(current)
    picked = []
    for g in groups:
        orders = set(chart.order[g].tolist())
        top = max(g, key=lambda i: chart.order[i])
        if len(orders) >= c.minimum_stable_orders and core[0] <= chart.frequency_hz[top] < core[1]:
            picked.append((poles[top], len(orders)))
    return picked


def _window(freq, pole, max_half_width_hz, min_steps=20):
    """The frequencies within five half-power bandwidths of ``pole`` (at least ``min_steps`` steps, at most
    ``max_half_width_hz``)."""
    f = pole.imag / (2 * np.pi)
    half = min(max(10.0 * (-pole.real / abs(pole)) * f, min_steps * (freq[1] - freq[0])), max_half_width_hz)
    return np.flatnonzero(np.abs(freq - f) <= half)


def _refine(ema, chosen, frf, freq, max_half_width_hz, which=None, hold_beyond=0.0):
    """Each chosen pole refined by non-linear least squares on its frequency and damping, the residues by
    LSFD (with residual terms) inside the fit, over its window (:func:`_window`), the other chosen poles there
    (and ``hold_beyond`` times its half-width beyond) held: the LSCF poles of a lightly damped mode converge
    slowly with the model order (its damping too high at the orders the chart reaches), the refined one fits
    the measured peak. A search that ends on its
    lowest damping (a twentieth of the start's) has not converged: it goes on from there (at most twice more)."""
    out = chosen.copy()
    sweeps = [*range(len(chosen))] * 2 if which is None else [*which]   # two: close modes settle together
    for r in sweeps:
        for _ in range(3):
            z0 = -out[r].real / abs(out[r])
            out[r] = _refine_one(ema, out, r, frf, freq, max_half_width_hz, hold_beyond)
            if -out[r].real / abs(out[r]) > 0.051 * z0:
                break
    return out


def _refine_one(ema, poles_now, r, frf, freq, max_half_width_hz, hold_beyond):
    """Pole ``r`` refined once (:func:`_refine`), the others held."""
    from scipy.optimize import minimize

    idx = _window(freq, poles_now[r], max_half_width_hz)
    if len(idx) < 8:                              # moved out of the band: left as it is (and dropped)
        return poles_now[r]
    beyond = hold_beyond * (freq[idx[-1]] - freq[idx[0]]) / 2
    lo, hi = freq[idx[0]] - beyond, freq[idx[-1]] + beyond
    others = [q for i, q in enumerate(poles_now) if i != r and lo <= q.imag / (2 * np.pi) <= hi]
    y = frf[:, idx]
    scale = np.maximum(np.sqrt(np.mean(np.abs(y) ** 2, axis=1, keepdims=True)), 1e-300)
    w0, z0 = abs(poles_now[r]), -poles_now[r].real / abs(poles_now[r])

    def cost(x):
        w, z = w0 * (1 + z0 * x[0]), z0 * np.exp(x[1])
        poles = np.array([-z * w + 1j * w * np.sqrt(1 - z * z), *others])
        h = ema.LSFD(poles, y, freq[idx], True, True, 0, len(idx), "mobility")[1]
        return float(np.sum(np.abs((h - y) / scale) ** 2))

    # the cost is sharp in the damping: start from the best of a coarse scan of it (a quarter to twice),
    # then a simplex search in (frequency in half-power bandwidths, log damping)
    scan = np.linspace(np.log(0.25), np.log(2.0), 9)
    start = scan[int(np.argmin([cost(np.array([0.0, v])) for v in scan]))]
    x = minimize(cost, np.array([0.0, start]), method="Nelder-Mead",
                 bounds=[(-2.0, 2.0), (np.log(0.05), np.log(min(4.0, 0.5 / z0)))],
                 options={"initial_simplex": [[0.0, start], [0.3, start], [0.0, start + 0.1]],
                          "xatol": 1e-2, "fatol": 1e-9, "maxfev": 60}).x
    w, z = w0 * (1 + z0 * x[0]), z0 * np.exp(x[1])
    return -z * w + 1j * w * np.sqrt(1 - z * z)


def _distinct(poles, n_orders, c: StabilityCriteria):
    """The refined poles less those that settled on another's frequency and damping (within the chart's
    tolerances): the one stable over more orders stays."""
    keep: list = []
    for i in np.argsort(-n_orders, kind="stable"):
        if all(abs(abs(poles[i]) / abs(poles[j]) - 1) >= c.frequency_tolerance
               or abs(poles[i].real / poles[j].real - 1) >= c.damping_tolerance for j in keep):
            keep.append(i)
    keep = np.sort(np.array(keep, dtype=int))
    return poles[keep], n_orders[keep]


def fit_modal_set(frequency_hz, frf: dict, band_hz=None, criteria: StabilityCriteria | None = None) -> ModalFit:
    """Identify the modes in ``band_hz`` (default: the whole grid) from the mobilities ``frf``: a mapping
    (response direction, force direction) -> complex mobility over ``frequency_hz`` (uniform, ascending),
    directions 1, 2, 3, 6, units m/(N s) (rad/(N m s) for spin)."""
    c = criteria or StabilityCriteria()
    freq = np.asarray(frequency_hz, dtype=float)
    if freq.ndim != 1 or len(freq) < 16:
        raise ValueError("the frequency grid needs at least 16 points")
    steps = np.diff(freq)
    if np.any(steps <= 0) or np.ptp(steps) > 1e-3 * np.mean(steps):
        raise ValueError("the frequency grid must be uniform and ascending (LSCF works on a uniform grid)")
    pairs, y = _symmetric_pairs(frf)
    if y.shape[1] != len(freq):
        raise ValueError(f"each FRF needs {len(freq)} values, one per frequency (got {y.shape[1]})")
    if not np.all(np.isfinite(y)):
        raise ValueError("the FRFs hold values that are not finite")
    lo, hi = (float(freq[0]), float(freq[-1])) if band_hz is None else (float(band_hz[0]), float(band_hz[1]))
    half_step = 0.5 * float(np.mean(steps))
    if not freq[0] - half_step <= lo < hi <= freq[-1] + half_step:
        raise ValueError(f"the band {lo:g}-{hi:g} Hz must lie inside the measured {freq[0]:g}-{freq[-1]:g} Hz")
    if not any(j == k for j, k in pairs):
        raise ValueError("at least one point mobility (Y_11, Y_22, Y_33 or Y_66) is needed to scale the modeshapes")
    from threadpoolctl import threadpool_limits

    # thousands of small least-squares problems: one BLAS thread each is several times faster than many
    # threads that wait for each other (6 s against 47 s for the 1-5 kHz test fit on a shared 2-core machine)
    with threadpool_limits(limits=1, user_api="blas"):
        return _fit(freq, pairs, y, lo, hi, c)


def _fit(freq, pairs, y, lo, hi, c: StabilityCriteria) -> ModalFit:
    ema = _sdypy()
    rows, picked = [], []
    for core, window in _segments(freq, (lo, hi), c.segment_hz):
        seg_chart, seg_poles = _stack(_chart_rows(ema, *_segment_poles(ema, freq, y, window, c.max_order), c))
        picked += _pick_modes(seg_chart, seg_poles, core, c)
        in_core = (seg_chart.frequency_hz >= core[0]) & (seg_chart.frequency_hz < core[1])
        rows.append((seg_chart.order[in_core], seg_chart.frequency_hz[in_core], seg_chart.damping_ratio[in_core],
                     seg_chart.status[in_core], seg_poles[in_core]))
    chart, _ = _stack(rows)
    inside = (freq >= lo) & (freq <= hi)
    freq_b, y_b = freq[inside], y[:, inside]
    chosen, n_orders, notes = _choose(ema, picked, y_b, freq_b, pairs, (lo, hi), c)
    modes, lr, ur, h = [], np.zeros(len(pairs), complex), np.zeros(len(pairs), complex), np.zeros_like(y_b)
    if len(chosen):
        (a, h, lr, ur), shapes, _, _ = _judge(ema, chosen, y_b, freq_b, pairs, c)
        for pole, n, (phi, complexity, err, signs) in zip(chosen, n_orders, shapes, strict=True):
            wr = abs(pole)
            modes.append(FittedMode(float(wr / (2 * np.pi)), float(-pole.real / wr), phi, complexity, err, int(n),
                                    signs))
            if not signs:
                notes.append(f"mode at {wr / (2 * np.pi):.1f} Hz: no cross FRF links every direction, some signs "
                             "are guesses")
    if not modes:
        notes.append("no stable poles in the band: no modes")
    return ModalFit(tuple(modes), (lo, hi), pairs, freq_b, y_b, np.asarray(h), np.asarray(lr), np.asarray(ur),
                    chart, c, notes)


def _prominence(poles, residues, fitted, frf, freq, r, max_half_width_hz) -> float:
    """How far pole ``r`` stands out of the fit's misfit: in its window (:func:`_window`) the RMS of its own
    mobility j omega [A / (j omega - s) + A* / (j omega - s*)] over that of the residual (measured less
    fitted), in the FRF where it is largest. A pole that fits noise gives about 1."""
    idx = _window(freq, poles[r], max_half_width_hz)
    if not len(idx):                              # a pole outside these frequencies (a local fit)
        return 0.0
    jw = 2j * np.pi * freq[idx]
    own = jw * (residues[:, r, None] / (jw - poles[r]) + np.conj(residues[:, r, None]) / (jw - np.conj(poles[r])))
    misfit = frf[:, idx] - fitted[:, idx]
    return float(np.sqrt(np.max(np.mean(np.abs(own) ** 2, axis=1)
                                / np.maximum(np.mean(np.abs(misfit) ** 2, axis=1), 1e-300))))


def _judge(ema, poles, frf, freq, pairs, c: StabilityCriteria, which=None):
    """The LSFD of ``frf`` with ``poles`` and residual terms; each pole's (or each in ``which``'s) constants
    (modal_constants), prominence, and whether it is a real mode (constants nearly rank 1 and real, prominent)."""
    fit = ema.LSFD(poles, frf, freq, True, True, 0, len(freq), "mobility")
    which = range(len(poles)) if which is None else which
    shapes = modal_constants(fit[0][:, which], poles[which], pairs)
    prominence = [_prominence(poles, fit[0], fit[1], frf, freq, r, 0.25 * c.segment_hz) for r in which]
    good = np.array([err <= c.maximum_rank1_error and cx <= c.maximum_complexity and pr >= c.minimum_prominence
                     for (_, cx, err, _), pr in zip(shapes, prominence, strict=True)], dtype=bool)
    return fit, shapes, prominence, good


def _choose(ema, picked, frf, freq, pairs, band, c: StabilityCriteria):
    """The modes among the poles picked from the chart: refined, judged (:func:`_judge`) over the band, the
    poles that are no real modes dropped and their neighbours refined again, until all are modes; then each
    pole dropped judged again with the modes alone (:func:`_second_look`), and the modes refined once more.
    The poles, their stable orders and the notes on the poles dropped."""
    chosen = np.array([p for p, _ in picked], dtype=complex)
    n_orders = np.array([n for _, n in picked], dtype=int)
    rejected, which = [], None
    while len(chosen):       # refine, drop the poles that are no real modes, then refine their neighbours again
        chosen = _refine(ema, chosen, frf, freq, 0.25 * c.segment_hz, which)
        chosen, n_orders = _distinct(chosen, n_orders, c)
        inside = (chosen.imag >= 2 * np.pi * band[0]) & (chosen.imag <= 2 * np.pi * band[1])
        chosen, n_orders = chosen[inside], n_orders[inside]
        if not len(chosen):
            break
        _, shapes, prominence, good = _judge(ema, chosen, frf, freq, pairs, c)
        if np.all(good):
            break
        rejected += [(p, n, f"pole at {p.imag / (2 * np.pi):.1f} Hz (damping {-p.real / abs(p):.2g}) is stable in "
                      f"the chart, but not a real mode (rank-1 error {sh[2]:.2f}, complexity {sh[1]:.2f}, "
                      f"prominence {pr:.1f})")
                     for p, n, sh, pr, g in zip(chosen, n_orders, shapes, prominence, good, strict=True) if not g]
        dropped = chosen[~good].imag / (2 * np.pi)
        chosen, n_orders = chosen[good], n_orders[good]
        near = np.abs(chosen.imag[:, None] / (2 * np.pi) - dropped[None, :]) <= 0.25 * c.segment_hz
        which = np.flatnonzero(near.any(axis=1))
    chosen, n_orders, notes = _second_look(ema, chosen, n_orders, rejected, frf, freq, pairs, c)
    # the modes refined once more with the modes within twice each window's half-width held: a lightly damped
    # peak just outside a window is more than the residual terms can take (the (0,r), 44 Hz above the (5,0),
    # came out 6 % too damped, the (1,c) 9 %); during the choice, wider windows drag the noise poles otherwise
    chosen = _refine(ema, chosen, frf, freq, 0.25 * c.segment_hz, range(len(chosen)), hold_beyond=1.0)
    return chosen, n_orders, notes


def _second_look(ema, chosen, n_orders, rejected, frf, freq, pairs, c: StabilityCriteria):
    """Each pole dropped as no real mode (most stable orders first) judged again beside the accepted modes
    only: the constants of a real mode are spoilt by the noise poles beside it that are dropped in the same
    pass. It is judged first in its own window (:func:`_window`; all the modes held, with residual terms: a
    lightly damped peak just outside the window is more than the residual terms can take), then, if a mode
    there, over the band, where the other modes must stay modes; a pole that settles on a mode is left out."""
    notes = []
    for p, n, why in sorted(rejected, key=lambda x: -x[1]):
        trial = np.r_[chosen, p]
        if len(_distinct(trial, np.r_[n_orders, -1], c)[0]) < len(trial):
            continue
        idx = _window(freq, p, 0.25 * c.segment_hz)
        if len(idx) < 8 or not _judge(ema, trial, frf[:, idx], freq[idx], pairs, c, [len(chosen)])[3][0]:
            notes.append(why)
            continue
        if np.all(_judge(ema, trial, frf, freq, pairs, c)[3]):
            chosen, n_orders = trial, np.r_[n_orders, n]
        else:
            notes.append(why)
    order = np.argsort(chosen.imag)
    return chosen[order], n_orders[order], notes


def fitted_structure(fit: ModalFit, labels: dict | None = None, name: str = "fitted wheel",
                     side: str = "right", source: str = "") -> ModalStructure:
    """The fitted modes as a modal structure: mass-normalised (modal mass 1 kg), the rotations about 1 and 2
    (not measured at the contact) zero. ``labels`` maps a frequency [Hz] to a label: a mode takes that of
    the nearest frequency within 1 %."""
    n = len(fit.modes)
    phi = np.zeros((6, n))
    for r, m in enumerate(fit.modes):
        for d, v in m.modeshape.items():
            phi[_MODESHAPE_ROW[d], r] = v
    names = []
    for r, m in enumerate(fit.modes):
        label = f"mode {r + 1}"
        if labels:
            f0 = min(labels, key=lambda f: abs(f - m.frequency_hz))
            if abs(f0 - m.frequency_hz) <= 0.01 * f0:
                label = labels[f0]
        names.append(label)
    return ModalStructure(np.array([m.frequency_hz for m in fit.modes]),
                          np.array([m.damping_ratio for m in fit.modes]), np.ones(n), phi, tuple(names),
                          tuple(range(1, n + 1)), ("flexible",) * n, name=name, side=side, source=source)


def pair_name(pair) -> str:
    """'lateral-vertical' for the pair (2, 3) (response, force)."""
    return f"{DIRECTION_NAMES[pair[0]]}-{DIRECTION_NAMES[pair[1]]}"


__all__ = ["StabilityCriteria", "StabilisationChart", "FittedMode", "ModalFit", "modal_constants", "fit_modal_set",
           "fitted_structure", "pair_name"]
