"""`cosim curving`: steady-state curving of the 17-DOF vehicle (thesis Chapter 3, Tables 7-1/7-2).

Pipeline: contact table of S1002 on UIC 60 or of measured profiles (components.geometry.contact_geometry,
components.geometry.measured_profiles; with a fine grid over the flange root), then the steady state of Eq
3.21: by default (integration.solver newton) Newton's iteration from the track centre, continued in the curve,
and the RK4 path only where that fails (said in the summary); with solver rk4, RK4 from rest at the track
centre for `settle` seconds (Section 3.4), then Newton's iteration, its settling history kept and plotted
(Figures 3-17, 3-20). The residual and whether the RK4 had already converged are reported. Per contact of
the leading bogie: the columns of Tables 7-1/7-2 in the thesis' vehicle-dynamics sign (its frame is ours turned by 180
deg about x: lateral and spin creepages and the right wheel's contact angle change sign, wheel/rail
lateral positions are mirrored).
"""

from __future__ import annotations

import time

import numpy as np

from components.contact.hertz_validity import check_contact
from components.curving.patch_forces import patch_state
from components.curving.patch_table import solve_wheel
from components.curving.vehicle import (
    CONTACT_COLUMNS,
    CONTACTS,
    COORDINATES,
    Vehicle,
    VehicleParameters,
    curving_results_contacts,
    find_contacts,
)
from components.curving.wheelset import CONFORMAL_CURVATURE_FLOOR, ContactTable, CurveConditions
from components.geometry.contact_geometry import ContactGeometry, TrackGeometry
from components.geometry.measured_profiles import as_rail, as_wheel, describe
from components.geometry.profile_formats import notes_line
from components.structures.definitions import read_shipped
from cosim.analyses.patch_table_cache import cached_contact_table, cached_patch_table
from cosim.input.curving import CurvingScenario
from cosim.output.plotting import figure
from cosim.output.results import ResultsFolder

COLUMNS = CONTACT_COLUMNS


class NoEquilibrium(RuntimeError):
    """No steady state near the settled RK4 state (the results folder holds the settling history,
    marked incomplete)."""


def thesis_row(radius, speed, friction, cant_deg=None):
    """The matching rows of Tables 7-1/7-2 (shipped as components/data/thesis_curving_results.yaml), or None;
    with ``cant_deg``, only if the thesis' curve of that radius and speed has that cant."""
    table = read_shipped("thesis_curving_results.yaml")
    rows = curving_results_contacts(table, "the thesis' Tables 7-1/7-2")
    if cant_deg is not None and not any(
            abs(c["curve"]["R_m"] - radius) < 1e-6 and abs(c["curve"]["V_m_s"] - speed) < 1e-6
            and abs(c["curve"].get("cant_deg", 0.0) - cant_deg) < 1e-9 for c in table["cases"]):
        return None
    return find_contacts(rows, radius, speed, friction)


def hertz_validity(geometry: ContactGeometry, point, state) -> dict:
    """Whether Hertz and Kalker's table hold at a curving contact (components/contact/hertz_validity.py):
    {valid, flags, semi_axis_ratio, curvature_change, text}. ``point``: the geometry's contact point at
    the wheelset's lateral shift; a, b those of the contact ``state`` at its load."""
    floored = point.curvature_transverse < CONFORMAL_CURVATURE_FLOOR * point.curvature_rolling
    v = check_contact(state.semi_axis_a, state.semi_axis_b, geometry.transverse_curvature_near(point),
                      conformal=floored)
    return {"valid": v.valid, "flags": list(v.flags), "semi_axis_ratio": v.semi_axis_ratio,
            "curvature_change": v.curvature_change if np.isfinite(v.curvature_change) else None,
            "text": v.text()}


def contact_row(state, side: str) -> dict:
    s = -1.0   # our frame -> the thesis' (y inward, z down)
    mirror = -1e3 if side == "left" else 1e3
    row = {"gamma1_pct": 100 * state.longitudinal_creepage, "gamma2_pct": s * 100 * state.lateral_creepage,
            "gamma6_per_m": s * state.spin_creepage, "N0_kN": state.normal_load / 1e3,
            "a_mm": state.semi_axis_a * 1e3, "b_mm": state.semi_axis_b * 1e3,
            "delta_deg": float(np.degrees(state.contact_angle)) * (1.0 if side == "left" else -1.0),
            "wheel_ly_mm": mirror * state.wheel_lateral_position, "rail_ly_mm": mirror * state.rail_lateral_position,
            "wheel_lz_mm": 1e3 * state.wheel_vertical_position, "rail_lz_mm": 1e3 * state.rail_vertical_position}
    return {k: float(v) for k, v in row.items()}


#: the columns of patches.csv (contact.model non_hertzian): one row per patch of each wheel of the leading bogie
PATCH_COLUMNS = ("share", "contact_angle_deg", "normal_force_kN", "pmax_MPa", "area_mm2", "length_mm", "width_mm",
                 "half_space_doubtful")


def patch_rows(state, side: str) -> list[dict]:
    """The patches of a wheel's contact (components.curving.patch_forces.PatchContactState), field side
    first, in the units of PATCH_COLUMNS (the contact angle in our frame: + towards the flange); ``row``: the
    patch's own contact row (contact_row: the columns of Tables 7-1/7-2), from which a squeal case takes a
    second patch (cosim/studies/bogie_cases.py)."""
    return [{"share": p["share"], "contact_angle_deg": float(np.degrees(p["contact_angle"])),
             "normal_force_kN": p["normal_load"] / 1e3, "pmax_MPa": p["max_pressure"] / 1e6,
             "area_mm2": p["area"] * 1e6, "length_mm": p["length"] * 1e3, "width_mm": p["width"] * 1e3,
             "half_space_doubtful": bool(p["half_space_doubtful"]), "row": contact_row(patch_state(p), side)}
            for p in state.patches]


def patches_at_steady_yaw(cg: ContactGeometry, veh: Vehicle, q, forces) -> dict:
    """The table checked: each wheel of the leading bogie solved directly at its steady lateral shift and
    yaw under its steady vertical load (the table interpolates in both, at its reference load):
    {contact: [{contact_angle_deg, vertical_load_kN, normal_force_kN}]} per patch, field side first."""
    ws, out = veh.wheelset, {}
    for name, w, side in CONTACTS:
        vertical = sum(p["normal_load"] * np.cos(p["contact_angle"]) for p in forces[w].contacts[side].patches)
        y, psi = (float(q[COORDINATES.index(f"{k}{w}")]) for k in ("y", "psi"))
        patches, _roll = solve_wheel(cg, y, psi, side, vertical, ws.shear_modulus, ws.poisson)
        out[name] = [{"contact_angle_deg": float(np.degrees(p.contact_angle)),
                      "vertical_load_kN": p.normal_force * np.cos(p.contact_angle) / 1e3,
                      "normal_force_kN": p.normal_force / 1e3} for p in patches]
    return out


def contact_table(curving: CurvingScenario, cg: ContactGeometry, veh: Vehicle):
    """(the contact table of the scenario's contact.model, whether it was read from the cache): the Hertz
    ContactTable (a fine grid over the flange root) or the PatchTable of the non-Hertzian patches at half
    the axle load per wheel, both kept in the user's cache (cosim/analyses/patch_table_cache.py)."""
    if curving.contact.model == "non_hertzian":       # built once per profiles and steel (the user's cache)
        ws = veh.wheelset
        return cached_patch_table(curving, cg, cg.geometry.nominal_rolling_radius, 0.5 * ws.axle_load,
                                  ws.shear_modulus, ws.poisson)
    return cached_contact_table(curving, cg, cg.geometry.nominal_rolling_radius, max_shift=0.012, step=2e-4,
                                fine_zone=(6.0e-3, 6.8e-3, 5e-6))


_STYLE = {"leading_outer": "-", "leading_inner": ":", "trailing_outer": "--", "trailing_inner": "-."}


def plot_behaviour(res, t, qs, q_steady, label):
    """Figure 3-17: lateral displacement and yaw of the leading bogie's wheelsets, its frame and the
    body during the RK4 from rest (markers: the Newton steady state)."""
    fig, axs = figure(2, 1, figsize=(9, 7), sharex=True, layout="constrained")
    for ax, names, unit in ((axs[0], ("y1", "y2", "yb", "yc"), "lateral displacement [mm] (+ outward)"),
                            (axs[1], ("psi1", "psi2", "psib", "psic"), "yaw angle [mrad] (+ towards the outer rail)")):
        for name, style, text in zip(names, ("-", ":", "--", "-."), ("leading wheelset", "trailing wheelset",
                                                                     "leading bogie", "vehicle body"), strict=True):
            i = COORDINATES.index(name)
            line, = ax.plot(t, qs[:, i] * 1e3, style, label=f"{text} ({name})")
            if q_steady is not None:
                ax.plot([t[-1]], [q_steady[i] * 1e3], "o", color=line.get_color(), ms=4)
        ax.set_ylabel(unit)
        ax.legend(ncol=2, fontsize=8)
    axs[1].set_xlabel("time [s] (RK4 from rest; " + ("dots: Newton steady state)" if q_steady is not None
                                                     else "no Newton steady state found)"))
    axs[0].set_title(f"Curving behaviour (Figure 3-17): {label}")
    res.save_figure("curving_behaviour.png", fig)


def plot_contact_histories(res, veh, table, curve, t, qs, steady_rows, label, samples: int = 120):
    """Figures 3-18 to 3-20 along the RK4 history: creepages, normal forces and the contact positions
    in the track frame of the four contacts of the leading bogie (velocities by central differences
    of the recorded positions, zero at the start; markers: the Newton steady state). Also written to
    contact_history.csv."""
    idx = np.unique(np.linspace(0, len(t) - 1, min(samples, len(t))).astype(int))
    qd = np.gradient(qs, t, axis=0) if len(t) > 2 else np.zeros_like(qs)
    qd[0] = 0.0                                  # the RK4 starts from rest
    hist = {n: {k: [] for k in ("gamma1_pct", "gamma2_pct", "gamma6_per_m", "N0_kN", "track_y_mm")}
            for n, _, _ in CONTACTS}
    for i in idx:
        forces = veh.generalised_forces(table, curve, qs[i], qd[i], roll_coupling=False)[1]
        for name, w, side in CONTACTS:
            st = forces[w].contacts[side]
            row = contact_row(st, side)
            for k in ("gamma1_pct", "gamma2_pct", "gamma6_per_m", "N0_kN"):
                hist[name][k].append(row[k])
            y, psi = (float(qs[i, COORDINATES.index(f"{k}{w}")]) for k in ("y", "psi"))
            at = table.at(y) if isinstance(table, ContactTable) else table.at(y, psi)     # the patches: and yaw
            hist[name]["track_y_mm"].append(-1e3 * at[f"{side}_track_lateral_position"])   # thesis: y right
    tt = t[idx]
    cols, data = ["time_s"], [tt]
    for name in hist:
        for k, v in hist[name].items():
            cols.append(f"{name}.{k}")
            data.append(np.array(v))
    res.write_csv("contact_history.csv", cols, np.column_stack(data))
    fig, axs = figure(3, 1, figsize=(9, 9), sharex=True, layout="constrained")
    for ax, k, unit in zip(axs, ("gamma1_pct", "gamma2_pct", "gamma6_per_m"),
                           ("longitudinal creepage [%]", "lateral creepage [%]", "spin creepage [1/m]"), strict=True):
        for name, h in hist.items():
            line, = ax.plot(tt, h[k], _STYLE[name], label=name.replace("_", " "))
            ax.plot([tt[-1]], [steady_rows[name][k]], "o", color=line.get_color(), ms=4)
        ax.set_ylabel(unit)
    axs[0].legend(ncol=4, fontsize=8)
    axs[2].set_xlabel("time [s]")
    axs[0].set_title(f"Creepages, vehicle-dynamics sign (Figure 3-18): {label}")
    res.save_figure("creepages.png", fig)
    fig, ax = figure(figsize=(9, 4.5), layout="constrained")
    for name, h in hist.items():
        line, = ax.plot(tt, h["N0_kN"], _STYLE[name], label=name.replace("_", " "))
        ax.plot([tt[-1]], [steady_rows[name]["N0_kN"]], "o", color=line.get_color(), ms=4)
    ax.set_ylabel("normal force [kN]")
    ax.set_xlabel("time [s]")
    ax.legend(ncol=4, fontsize=8)
    ax.set_title(f"Normal contact forces, Appendix F (Figure 3-19): {label}", fontsize=9)
    res.save_figure("normal_forces.png", fig)
    fig, axs = figure(2, 1, figsize=(9, 6), sharex=True, layout="constrained")
    for ax, pair, text in ((axs[0], ("leading_outer", "leading_inner"), "leading wheelset"),
                           (axs[1], ("trailing_outer", "trailing_inner"), "trailing wheelset")):
        for name in pair:
            side = next(sd for n, _w, sd in CONTACTS if n == name)
            y0 = -1e3 * table.at(0.0)[f"{side}_track_lateral_position"]
            ax.plot(tt, np.array(hist[name]["track_y_mm"]) - y0, _STYLE[name],
                    label=f"{name.replace('_', ' ')} (centred: {y0:+.0f} mm)")
        ax.set_ylabel(f"{text}\ncontact y - centred [mm]\n(track frame, + right)")
        ax.legend(fontsize=8)
    axs[1].set_xlabel("time [s]")
    axs[0].set_title(f"Contact positions in the track frame (Figure 3-20): {label}", fontsize=9)
    res.save_figure("contact_positions.png", fig)


def run_curving(curving: CurvingScenario, out_dir, progress=None) -> dict:
    """`cosim curving` on a curving scenario (cosim.input.curving: load_curving, curving_from_fields):
    the steady state into ``out_dir`` (summary.json, contacts.csv, history.csv, the plots); the
    measured profiles are the scenario's points (None: S1002 / UIC 60)."""
    vehicle, radius, speed = curving.vehicle.parameters, curving.curve.radius_m, curving.curve.speed_m_s
    cant_deg, friction, settle = curving.curve.cant_deg, curving.curve.friction, curving.integration.settle_s
    rail_inclination = 1.0 / curving.track.rail_inclination
    t0 = time.perf_counter()
    res = ResultsFolder(out_dir)
    params = VehicleParameters.load(vehicle, dict(curving.vehicle.overrides))
    veh = Vehicle(params, friction=friction)
    geo = TrackGeometry(rail_inclination=rail_inclination, nominal_rolling_radius=params.p["nominal_wheel_radius"])
    smoothing = curving.track.profile_smoothing_mm
    wheel = as_wheel(curving.wheel_profile_points, smoothing)
    rail = as_rail(curving.rail_profile_points, smoothing)
    cg = ContactGeometry(geo, rail_profile=rail) if wheel is None else ContactGeometry(geo, wheel, rail)
    model = curving.contact.model
    table, table_reused = contact_table(curving, cg, veh)
    t_table = time.perf_counter() - t0
    curve = CurveConditions(radius, speed, np.radians(cant_deg))
    q = forces = None
    solver_text = "rk4 from rest, then Newton"
    if curving.integration.solver == "newton":   # Newton from the track centre; the RK4 from rest where it fails
        try:
            q, forces, solves = veh.steady_state_from_centre(table, curve)
            solver_text = f"newton from the track centre ({solves} Newton solve(s) along the continuation)"
        except RuntimeError as exc:
            solver_text = f"rk4 from rest, then Newton (the fallback: {exc})"
    rk4 = q is None                 # the RK4 path: its history is kept and plotted
    if rk4:
        t, qs, rk4_converged = veh.integrate(table, curve, duration=settle, progress=progress)
    thesis = thesis_row(radius, speed, friction, cant_deg)
    label = f"{vehicle}, R = {radius:g} m, V = {speed:g} m/s, cant {cant_deg:g} deg, mu0 = {friction:g}"
    summary = {"analysis": "curving",
               "title": curving.title,
               "vehicle": vehicle, "curve": {"radius_m": radius, "speed_m_s": speed, "cant_deg": cant_deg,
                                             "cant_deficiency_m_s2": curve.lateral_acceleration,
                                             "friction": friction, "rail_inclination": rail_inclination},
               "profiles": {"wheel": "S1002 (EN 13715)" if wheel is None else describe(wheel),
                            "rail": "UIC 60 (uic60)" if rail is None else describe(rail)},
               "material": {"shear_modulus_Pa": veh.wheelset.shear_modulus, "poisson_ratio": veh.wheelset.poisson},
               "fastsim_grid": list(veh.wheelset.fastsim_grid), "contact_model": model,
               "solver": solver_text,
               "rk4_settle_s": settle if rk4 else None,
               "rk4_converged": bool(rk4_converged) if rk4 else None,
               "thesis_tables_7_1_7_2": thesis,
               "sign_convention": "vehicle dynamics as in Tables 7-1/7-2 (wheel minus rail; y inward, z down)"}
    if rk4:
        res.write_csv("history.csv", ["time_s"] + list(COORDINATES), np.column_stack([t, qs]))
        try:
            q, forces = veh.steady_state(table, curve, qs[-1])
        except RuntimeError as exc:     # no equilibrium near the RK4 state: the settling history is kept
            reason = (f"{exc} (after {settle:g} s of RK4 from rest; a longer settling time, integration.settle_s "
                      "or --settle, brings the Newton iteration closer)"
                      + (f"; {solver_text}" if curving.integration.solver == "newton" else ""))
            plot_behaviour(res, t, qs, None, label)
            final = {k: float(v) for k, v in zip(COORDINATES, qs[-1], strict=True)}
            res.write_summary({**summary, "rk4_final_state": final}, complete=False, reason=reason)
            raise NoEquilibrium(reason) from None
    residual = veh.generalised_forces(table, curve, q)[0]
    rows = {name: contact_row(forces[w].contacts[side], side) for name, w, side in CONTACTS}
    if model == "hertz":
        points = {w: cg.solve(float(q[COORDINATES.index(f"y{w}")]))
                  for w in dict.fromkeys(w for _n, w, _s in CONTACTS)}
        hertz = {name: hertz_validity(cg, getattr(points[w], side), forces[w].contacts[side])
                 for name, w, side in CONTACTS}
        patches, flag = None, {n: hertz[n]["text"] for n, _w, _s in CONTACTS}
    else:           # the patches' own limit: the half-space assumption (components.curving.patches)
        hertz = None
        patches = {name: patch_rows(forces[w].contacts[side], side) for name, w, side in CONTACTS}
        summary["patches_at_steady_yaw"] = patches_at_steady_yaw(cg, veh, q, forces)
        summary["patch_table"] = {"yaw_mrad": [1e3 * v for v in table.yaw], "from_cache": table_reused,
                                  "largest_yaw_beyond_table_mrad": 1e3 * table.largest_yaw_beyond}
        flag = {n: ("half-space in doubt" if any(p["half_space_doubtful"] for p in patches[n]) else "half-space holds")
                for n in patches}
    roll_ok = all(f.roll_balance for f in forces.values())
    t_solution = time.perf_counter() - t0
    extra = ["hertz"] if patches is None else ["patches", "half_space"]
    lines = [",".join(["contact", "source"] + list(COLUMNS) + extra)]
    for n, _, _ in CONTACTS:
        count = [] if patches is None else [str(len(patches[n]))]
        lines.append(",".join([n, "ours"] + [f"{rows[n][k]:.6g}" for k in COLUMNS] + count
                              + ['"' + flag[n].replace('"', "'") + '"']))
        if thesis and n in thesis:
            lines.append(",".join([n, "thesis"] + [f"{thesis[n][k]:.6g}" if k in thesis[n] else "" for k in COLUMNS]
                                  + [""] * len(extra)))
    res.write_text("contacts.csv", "\n".join(lines) + "\n")
    if patches is not None:
        plines = [",".join(["contact", "patch"] + list(PATCH_COLUMNS))]
        plines += [",".join([n, str(i)] + [str(p[k]).lower() if isinstance(p[k], bool) else f"{p[k]:.6g}"
                                           for k in PATCH_COLUMNS]) for n in patches for i, p in enumerate(patches[n])]
        res.write_text("patches.csv", "\n".join(plines) + "\n")
    if rk4:                         # the RK4's history (Figures 3-17, 3-20); the Newton path has none
        plot_behaviour(res, t, qs, q, label)
        plot_contact_histories(res, veh, table, curve, t, qs, rows, label)
    summary.update({"steady_state": {k: float(v) for k, v in zip(COORDINATES, q, strict=True)},
                    "residual_max_N": float(np.max(np.abs(residual))), "roll_balance": roll_ok,
                    "contacts": rows, "hertz_validity": hertz, "patches": patches,
                    "wall_time_s_table": t_table, "wall_time_s_solution": t_solution,
                    "wall_time_s_curving": time.perf_counter() - t0})
    res.write_summary(summary)
    return summary


def summary_text(summary: dict, out) -> str:
    """What `cosim curving` prints for a summary of run_curving written to the folder ``out``: the
    residual, per contact of the leading bogie the columns of Tables 7-1/7-2 (the thesis' row below
    ours where it has one), the contacts outside Hertz's assumptions, the folder."""
    lines = [f"{summary['title']}: residual {summary['residual_max_N']:.2e} N, roll balance {summary['roll_balance']}"
             + (f"; {summary['solver']}" if summary.get("solver") else ""),
             "  contact          " + " ".join(f"{c:>12}" for c in COLUMNS)]
    th = summary["thesis_tables_7_1_7_2"] or {}
    for name, row in summary["contacts"].items():
        lines.append(f"  {name:16} " + " ".join(f"{row[c]:12.2f}" for c in COLUMNS))
        if name in th:
            lines.append(f"  {'  thesis':16} " + " ".join(f"{th[name][c]:12.2f}" if c in th[name] else f"{'':>12}"
                                                          for c in COLUMNS))
    flagged = {k: v for k, v in (summary.get("hertz_validity") or {}).items() if not v["valid"]}
    lines += [f"  {name}: outside Hertz: {v['text']}" for name, v in flagged.items()]
    for name, ps in (summary.get("patches") or {}).items():
        lines.append(f"  {name}: {len(ps)} patch{'es' if len(ps) > 1 else ''}: " + "; ".join(
            f"{p['contact_angle_deg']:.1f} deg {p['normal_force_kN']:.1f} kN {p['pmax_MPa']:.0f} MPa "
            f"{p['length_mm']:.1f} x {p['width_mm']:.1f} mm" + (" (half-space in doubt)" if p["half_space_doubtful"]
                                                                 else "") for p in ps))
    for name, ps in (summary.get("patches_at_steady_yaw") or {}).items():
        lines.append(f"  {name} solved directly at its steady shift and yaw: " + "; ".join(
            f"{p['contact_angle_deg']:.1f} deg {p['vertical_load_kN']:.1f} kN vertical" for p in ps))
    profiles = summary.get("profiles") or {}
    lines += [f"  {n}" for n in (notes_line(k, profiles.get(k)) for k in ("wheel", "rail")) if n]
    lines.append(f"  {out}")
    return "\n".join(lines)


__all__ = ["COLUMNS", "PATCH_COLUMNS", "NoEquilibrium", "patch_rows", "patches_at_steady_yaw",
           "contact_table", "thesis_row", "hertz_validity",
           "contact_row", "plot_behaviour",
           "plot_contact_histories", "run_curving", "summary_text"]
