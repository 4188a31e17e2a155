"""The non-Hertzian contact patches of a wheelset tabulated against its lateral shift and yaw, for the
17-DOF curving (issue 23 item 3; docs/contact-patches.md, "Curving with the patches").

At each shift of the grid and each yaw of DEFAULT_YAWS, each wheel is pressed onto its rail by the
reference vertical load (half the axle load) at the rigid contact search's roll angle
(components.curving.patches.wheel_patches, tread and flange regions sharing one vertical approach).

The yaw. A yawed wheel touches its rail ahead of or behind its axle (the contact-point lead), which at
the flange moves the contact and changes the gap: at 13.6 mrad and 6.36 mm the leading outer wheel of
the R 150 m case has tread, hollow and flange patches where the zero-yaw wheel has one on the flange
root. The patches are even in the yaw: the wheel is a surface of revolution about its axle and the rail
a prism along x, so the wheelset yawed by -psi is the one yawed by +psi reflected in x (the same
patches, their lead reversed; tested). So the table holds yaws from 0 up and is interpolated linearly
in the yaw's square (yaw_weight), which follows the leading even term; beyond the last yaw (20 mrad)
it keeps the last row (clamped; PatchTable.largest_yaw_beyond records the largest |yaw| asked), where
the shift raises: a yaw beyond 20 mrad is a transient of the RK4 from rest, not a derailment. The yawed
rows are solved only where the shift towards the wheel's flange lies in YAW_ZONE (5.0-7.5 mm, S1002 on
UIC 60), where the flange root and the flange touch; elsewhere the patch of the tread (or of the flange
beyond 7.5 mm) barely depends on the yaw (at 20 mrad: the contact angle within 0.05 deg on the tread,
0.5 deg on the flange, the area within 3.5 %) and the yawed rows are the zero-yaw row. The mirror
shortcut holds with the yaw: the right wheel at (y, psi) is the left at (-y, -psi) reflected in y, by
the evenness the left at (-y, psi).

Slots. The patches are stored in fixed slots per wheel so that interpolation in the shift and the yaw
is meaningful: every patch found anywhere in the table (all shifts and yaws) is placed by its wheel
lateral position S, and the S values of all patches of a wheel, sorted, are cut into clusters wherever
two neighbours lie more than SLOT_GAP apart (tread, hollow, flange root, flange on S1002). One cluster
is one slot, ordered from the field side to the flange (S decreasing). Where a slot has no patch its
load share is 0 and its other quantities are those of the nearest shift of the same yaw where it has
one, so that a share interpolated towards a vanishing patch goes linearly to 0 with the patch's own
geometry. Two patches of one shift in one slot (not met on S1002 / UIC 60) are merged: forces summed,
the rest weighted by the vertical load.

Per slot: the vertical load share (N_i cos(delta_i) / the wheel's vertical load), the contact angle of
the patch's region, the pressure centroid's lateral position in the track frame, the wheel's and the
rail's lateral positions and the wheel's rolling radius at the region's point, the rail depth there,
the normal force, pmax, area, length and width at the reference load, the equivalent ellipse of Kik
& Piotrowski (components.contact.patch_tangential.strip_patch) and the half-space ratio
(components.curving.patches).

Load dependence (PatchTable.at gives the table at the reference load): the shares are kept and each
patch's dimensions scale as (N / N_ref)^(1/3), as the Hertz path's semi-axes
(components.contact.hertz.semi_axes_at_load). Exact for one quadric patch; in two-point contact a
heavier wheel moves load towards the second patch, which this ignores (measured in
tests/test_curving_patches.py and docs/contact-patches.md).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from components.contact.normal_problem import combined_modulus
from components.contact.patch_tangential import strip_patch
from components.curving.patches import HALF_SPACE_RATIO_LIMIT, wheel_patches
from components.geometry.contact_geometry import ContactGeometry
from components.geometry.gap import WheelRailGap, WheelsetPose

#: patches of one wheel whose wheel lateral positions S lie farther apart than this are different slots
SLOT_GAP = 2.0e-3
#: the normal problem's grid for the table (elements along, across): 16 x 16 keeps the build at ~0.07 s per
#: wheel and shift; the patches then have 60-250 elements in contact (the share and the size to ~1 %)
TABLE_GRID = (16, 16)
#: the shift grid: +-12 mm every 0.25 mm, and every 0.025 mm over |y| in [5.5, 7.0] mm (S1002 on UIC 60's
#: flange root, where two-point contact starts and the load moves from the tread to the flange)
DEFAULT_SHIFTS = dict(max_shift=0.012, step=2.5e-4, fine_zone=(5.5e-3, 7.0e-3, 5e-5))
#: the yaw values (rad) of the table, from 0 (the patches are even in the yaw, module doc), and the zone of shifts
#: towards each wheel's flange (m) where the yawed rows are solved (elsewhere the zero-yaw patches hold)
DEFAULT_YAWS = (0.0, 10e-3, 15e-3, 20e-3)
YAW_ZONE = (5.0e-3, 7.5e-3)
SIDES = {"left": +1, "right": -1}
#: the per-slot quantities (m, rad, N, Pa, m^2); "share" is the vertical load share
SLOT_KEYS = ("share", "contact_angle", "track_lateral_position", "wheel_lateral_position", "rail_lateral_position",
             "rolling_radius", "wheel_vertical_position", "rail_vertical_position", "normal_force", "max_pressure",
             "area", "length", "width", "semi_axis_a", "semi_axis_b", "half_space_ratio")
_SUMMED = ("share", "normal_force", "area")


def shift_grid(max_shift: float, step: float, fine_zone: tuple | None) -> np.ndarray:
    """The symmetric shift grid (m) of the table: +-max_shift every step, plus fine_zone = (from, to,
    step) on both sides."""
    shifts = np.arange(-max_shift, max_shift + step / 2, step)
    if fine_zone is not None:
        lo, hi, fine = fine_zone
        zone = np.arange(lo, hi + fine / 2, fine)
        shifts = np.concatenate([shifts, zone, -zone])
    return np.unique(np.round(shifts, 9))


def _patch_row(cg: ContactGeometry, patch, side: int, vertical_load: float) -> dict:
    r = patch.region
    y_track = float(patch.position[1])
    depth = float(np.interp(side * y_track * 1e3, cg._rail_eta, cg._rail_depth_local)) * 1e-3
    a, b = strip_patch(patch.solution).ellipse
    return {"share": patch.normal_force * r.vertical_cosine / vertical_load, "contact_angle": r.contact_angle,
            "track_lateral_position": y_track, "wheel_lateral_position": r.wheel_lateral_position,
            "rail_lateral_position": r.rail_lateral_position, "rolling_radius": r.rolling_radius,
            "wheel_vertical_position": r.rolling_radius - cg.geometry.nominal_rolling_radius,
            "rail_vertical_position": depth, "normal_force": patch.normal_force, "max_pressure": patch.max_pressure,
            "area": patch.area, "length": patch.length, "width": patch.width, "semi_axis_a": a, "semi_axis_b": b,
            "half_space_ratio": patch.half_space_ratio}


def _merge(rows: list[dict]) -> dict:
    """Two patches of one shift in one slot: forces and areas summed, the rest weighted by the share."""
    w = np.array([r["share"] for r in rows])
    w = w / w.sum()
    out = {k: float(sum(wi * r[k] for wi, r in zip(w, rows, strict=True))) for k in SLOT_KEYS}
    out.update({k: float(sum(r[k] for r in rows)) for k in _SUMMED})
    out["max_pressure"] = max(r["max_pressure"] for r in rows)
    out["half_space_ratio"] = max(r["half_space_ratio"] for r in rows)
    return out


def _slots(per_shift: list[list[dict]]) -> np.ndarray:
    """Slot boundaries in S (decreasing): the midpoints of the gaps wider than SLOT_GAP."""
    s = np.sort(np.array([row["wheel_lateral_position"] for rows in per_shift for row in rows]))[::-1]
    cuts = [0.5 * (s[i] + s[i + 1]) for i in range(len(s) - 1) if s[i] - s[i + 1] > SLOT_GAP]
    return np.array(cuts)


def solve_wheel(geometry: ContactGeometry, lateral_shift: float, yaw: float, side: str, vertical_load: float,
                shear_modulus: float, poisson: float, *, grid: tuple = TABLE_GRID, gaps: WheelRailGap | None = None,
                rigid=None):
    """The patches of one wheel (components.curving.patches.wheel_patches) at a lateral shift and yaw,
    the roll angle from the rigid contact search (both wheels touching without yaw; ``rigid``: its solution at
    this shift, when known), under ``vertical_load``: what the table holds, solved directly (coarse-grid
    notices silenced)."""
    gaps = WheelRailGap(geometry) if gaps is None else gaps
    rigid = geometry.solve(float(lateral_shift)) if rigid is None else rigid
    pose = WheelsetPose(float(lateral_shift), float(yaw), rigid.roll_angle, gaps.r0 - rigid.axle_drop)
    e_star = combined_modulus(shear_modulus=shear_modulus, poisson=poisson)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return wheel_patches(gaps, pose, SIDES[side], vertical_load, e_star, grid=grid), rigid.roll_angle


def _fill(values: np.ndarray, present: np.ndarray) -> np.ndarray:
    """Each absent entry takes the value of the nearest present one."""
    idx = np.flatnonzero(present)
    nearest = idx[np.argmin(np.abs(np.arange(len(values))[:, None] - idx[None, :]), axis=1)]
    return values[nearest]


def _fill_rows(values: np.ndarray, present: np.ndarray) -> np.ndarray:
    """_fill along the shift in every yaw row (values, present: (yaws, shifts)) that has the slot somewhere;
    a yaw row without it takes the nearest yaw row's filled values."""
    have = np.flatnonzero(present.any(axis=1))
    out = values.copy()
    for i in have:
        out[i] = _fill(values[i], present[i])
    for i in np.flatnonzero(~present.any(axis=1)):
        out[i] = out[have[np.argmin(np.abs(have - i))]]
    return out


def yaw_weight(yaw: float, yaws: np.ndarray) -> tuple[int, float]:
    """(i, u): |yaw| between yaws[i] and yaws[i + 1] with weight u on the latter, linear in the yaw's square
    (the patches are even in the yaw, module doc); clamped to the last row beyond the table."""
    a = min(abs(yaw), yaws[-1])
    i = int(np.clip(np.searchsorted(yaws, a) - 1, 0, len(yaws) - 2))
    return i, (a * a - yaws[i] ** 2) / (yaws[i + 1] ** 2 - yaws[i] ** 2)


@dataclass
class PatchTable:
    """Contact patches per wheel in fixed slots against the lateral shift and the yaw (module doc).

    data: "roll_angle", "roll_per_shift" of shape (n,), "mean_rolling_radius" (the mean of the two wheels'
    share-weighted rolling radii, r_mean of Eqs 3.9-3.20) of shape (m, n), and f"{side}_{key}" of shape
    (slots, m, n), for the m yaw values ``yaw`` (rad, from 0 up) and the n shifts ``lateral_shift``.
    largest_yaw_beyond: the largest |yaw| asked of ``at`` beyond the table's last yaw (0 when none)."""
    lateral_shift: np.ndarray
    yaw: np.ndarray
    data: dict
    reference_load: float
    largest_yaw_beyond: float = field(default=0.0, compare=False)
    _stacks: dict | None = field(default=None, repr=False, compare=False)

    @classmethod
    def build(cls, geometry: ContactGeometry, reference_load: float, shear_modulus: float, poisson: float, *,
              shifts: np.ndarray | None = None, yaws=DEFAULT_YAWS, yaw_zone: tuple | None = YAW_ZONE,
              grid: tuple = TABLE_GRID, mirror: bool = True) -> PatchTable:
        """Patches of both wheels at ``reference_load`` (N, vertical, per wheel) at every shift (default the
        grid of DEFAULT_SHIFTS) and yaw (``yaws``, rad, 0 first, increasing), steel of ``shear_modulus`` and
        ``poisson``. The yawed rows are solved where the shift towards the wheel's flange, side * y, lies in
        ``yaw_zone`` (m; None: everywhere); elsewhere they are the zero-yaw row. mirror: on a grid symmetric
        about 0, the right wheel at (y, yaw) is the left wheel's at (-y, yaw) mirrored (the two sides of a
        ContactGeometry share their profiles; the patches are even in the yaw), which halves the build;
        False solves both."""
        shifts = shift_grid(**DEFAULT_SHIFTS) if shifts is None else np.asarray(shifts, dtype=float)
        yaws = np.asarray(yaws, dtype=float)
        if yaws[0] != 0.0 or np.any(np.diff(yaws) <= 0.0):
            raise ValueError(f"the yaw values must start at 0 and increase (the table is even in the yaw): {yaws}")
        mirror = mirror and np.allclose(shifts, -shifts[::-1], rtol=0.0, atol=1e-12)
        gaps = WheelRailGap(geometry)
        rows = {side: [[None] * len(shifts) for _ in yaws] for side in SIDES}
        roll = []
        for j, y in enumerate(shifts):
            rigid = geometry.solve(float(y))          # the roll angle of the shift, the same for every yaw
            for side, sgn in SIDES.items():
                if side == "right" and mirror:
                    continue
                yawed = yaw_zone is None or yaw_zone[0] <= sgn * y <= yaw_zone[1]
                for i, psi in enumerate(yaws):
                    if i and not yawed:
                        rows[side][i][j] = rows[side][0][j]
                        continue
                    patches, phi = solve_wheel(geometry, y, psi, side, reference_load, shear_modulus, poisson,
                                               grid=grid, gaps=gaps, rigid=rigid)
                    rows[side][i][j] = [_patch_row(geometry, p, sgn, reference_load) for p in patches]
            roll.append(phi)
        if mirror:
            rows["right"] = [[[{**r, "track_lateral_position": -r["track_lateral_position"]} for r in patches]
                              for patches in row[::-1]] for row in rows["left"]]
        roll = np.array(roll)
        data = {"roll_angle": roll, "roll_per_shift": np.gradient(roll, shifts)}
        shape = (len(yaws), len(shifts))
        for side in SIDES:
            cuts = _slots([patches for row in rows[side] for patches in row])
            n_slots = len(cuts) + 1
            table = {k: np.zeros((n_slots, *shape)) for k in SLOT_KEYS}
            present = np.zeros((n_slots, *shape), dtype=bool)
            for i, row in enumerate(rows[side]):
                for j, patches in enumerate(row):
                    by_slot = {}
                    for p in patches:
                        by_slot.setdefault(int(np.sum(p["wheel_lateral_position"] < cuts)), []).append(p)
                    for k, members in by_slot.items():
                        p = members[0] if len(members) == 1 else _merge(members)
                        for key in SLOT_KEYS:
                            table[key][k, i, j] = p[key]
                        present[k, i, j] = True
            for key in SLOT_KEYS:
                if key != "share":
                    for k in range(n_slots):
                        table[key][k] = _fill_rows(table[key][k], present[k])
                data[f"{side}_{key}"] = table[key]
        data["mean_rolling_radius"] = 0.5 * sum(np.sum(data[f"{s}_share"] * data[f"{s}_rolling_radius"], axis=0)
                                                / np.sum(data[f"{s}_share"], axis=0) for s in SIDES)
        return cls(shifts, yaws, data, float(reference_load))

    def at(self, shift: float, yaw: float = 0.0) -> dict:
        """The table at ``shift`` and ``yaw`` (rad): linear in the shift and in the yaw's square (yaw_weight;
        beyond the last yaw the last row, noted in largest_yaw_beyond; beyond the shifts a ValueError). The
        wheelset keys, f"{side}_patches" (a list of {key: value} per slot with a positive share) and, for the
        callers of the Hertz ContactTable's interface (the RK4 step's creep damping rate, the contact-position
        history), each wheel's f"{side}_track_lateral_position" (share-weighted) and f"{side}_semi_axis_a/b"
        (its largest share's equivalent ellipse)."""
        xs = self.lateral_shift
        if not xs[0] <= shift <= xs[-1]:
            raise ValueError(f"lateral shift {shift * 1e3:.2f} mm outside the patch table "
                             f"(+-{xs[-1] * 1e3:.1f} mm): flange climbing or divergence")
        j = int(np.clip(np.searchsorted(xs, shift) - 1, 0, len(xs) - 2))
        w = (shift - xs[j]) / (xs[j + 1] - xs[j])
        if len(self.yaw) > 1:
            if abs(yaw) > self.yaw[-1]:
                self.largest_yaw_beyond = max(self.largest_yaw_beyond, abs(yaw))
            i, u = yaw_weight(yaw, self.yaw)
        else:
            i, u = 0, 0.0
        i1 = min(i + 1, len(self.yaw) - 1)
        corners = ((i, j, (1 - u) * (1 - w)), (i, j + 1, (1 - u) * w), (i1, j, u * (1 - w)), (i1, j + 1, u * w))
        out = {k: float((1 - w) * self.data[k][j] + w * self.data[k][j + 1]) for k in ("roll_angle", "roll_per_shift")}
        out["mean_rolling_radius"] = float(sum(c * self.data["mean_rolling_radius"][a, b] for a, b, c in corners))
        if self._stacks is None:            # (yaws, shifts, keys, slots) per side: one interpolation for all
            self._stacks = {side: np.ascontiguousarray(np.stack([self.data[f"{side}_{k}"] for k in SLOT_KEYS])
                                                       .transpose(2, 3, 0, 1)) for side in SIDES}
        for side in SIDES:
            stack = self._stacks[side]
            vals = sum(c * stack[a, b] for a, b, c in corners)
            share = vals[0] / vals[0].sum()
            patches = []
            for k in np.flatnonzero(share > 1e-9):
                p = dict(zip(SLOT_KEYS, vals[:, k].tolist(), strict=True))
                p["share"], p["slot"] = float(share[k]), int(k)
                p["half_space_doubtful"] = p["half_space_ratio"] > HALF_SPACE_RATIO_LIMIT
                patches.append(p)
            out[f"{side}_patches"] = patches
            main = max(patches, key=lambda p: p["share"])
            out[f"{side}_track_lateral_position"] = float(sum(p["share"] * p["track_lateral_position"]
                                                              for p in patches))
            out[f"{side}_semi_axis_a"], out[f"{side}_semi_axis_b"] = main["semi_axis_a"], main["semi_axis_b"]
        return out


__all__ = ["SLOT_GAP", "TABLE_GRID", "DEFAULT_SHIFTS", "DEFAULT_YAWS", "YAW_ZONE", "SLOT_KEYS", "shift_grid",
           "solve_wheel", "yaw_weight", "PatchTable"]
