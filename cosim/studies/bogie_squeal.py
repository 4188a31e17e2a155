"""`cosim bogie-squeal FILE`: squeal of the four wheels of the leading bogie (thesis Sections 7.3-7.5).

Pipeline, everything on one Dask cluster (local, or ``--scheduler``):

1. steady-state curving of the 17-DOF vehicle for every curve x friction level (`cosim curving`);
2. each contact of the leading bogie as a squeal case (cosim/studies/bogie_cases.py: creepages sign-flipped,
   left wheels mirrored, contact positions and angle through the rigid transformation, flange
   contacts included); the case files are written to ``OUT/scenarios/`` and can be run on their own
   with `cosim stability` / `cosim run`;
3. per case the frequency-domain stability and a time-domain run with its A-weighted SPL at 7.5 m,
   plus the variants (damping treatments, falling ratio) on the friction levels they name;
4. the table of Table 7-4 (dominant frequency, mode, SPL, squeal when the SPL exceeds the threshold
   and the vibration does not decay), one comparison table per variant (Tables 7-5, 7-6), plots.

A curving case is one curve at one friction level (:func:`curving_cases`, :func:`curving_case_id`); the
executor runs it (cosim/studies/executor.py), this module plans the study and reads its results.
Re-running resumes: complete curving and squeal cases are reused.
"""

from __future__ import annotations

import contextlib
import json
import time
from pathlib import Path

import numpy as np

from components.curving.vehicle import find_contacts
from components.curving.wheelset import STEEL_POISSON, STEEL_SHEAR_MODULUS
from components.io.yamlio import safe_dump_text
from cosim.analyses.time_domain import study_run_settings
from cosim.input.bogie import BogieStudy
from cosim.input.curving import load_curving
from cosim.output.results import ResultsFolder
from cosim.studies.bogie_cases import SIDES, contact_scenario, second_patch_row
from cosim.studies.bogie_verdict import bogie_verdict, cases_html, verdict_text
from cosim.studies.criteria import squeals
from cosim.studies.curving_cases import run_curving_cases
from cosim.studies.executor import dask_client, execute

HEADER = "# Written by `cosim bogie-squeal` from the steady-state curving result (cosim/studies/bogie_cases.py).\n"


def curving_cases(study: BogieStudy) -> list[tuple[str, float]]:
    """The curving cases of a study, in its order: every curve (its curving scenario's path) at every friction."""
    return [(str(p), mu) for p in study.curve_paths for mu in study.frictions]


def curving_case_id(curving_path: str, friction: float) -> str:
    """The id of a curving case: its folder ``OUT/curving/<id>/`` and the prefix of its squeal cases."""
    return f"{Path(curving_path).stem}_mu{friction:g}"


def curving_overrides(study: BogieStudy, friction: float | None = None) -> dict:
    """The overrides a study gives each curving (the study's contact model wins over a curving file's own
    contact.model, so that the report names one model; with ``curving_histories`` the RK4 path, unless the study's
    own --set names the solver), with curve.friction when ``friction`` is given."""
    out = {**({"integration.solver": "rk4"} if study.curving_histories else {}), **study.curve_overrides,
           "contact.model": study.contact_model}
    return out if friction is None else {**out, "curve.friction": friction}


def tabulated_curving(study: BogieStudy, curving_path: str, friction: float) -> dict:
    """The curving summary of a curving case whose contacts are the study's contact table's (contacts_from:
    table) for the radius and speed of the curving scenario at this friction, or {status: failed, reason}."""
    cur = load_curving(curving_path, {**study.curve_overrides, "curve.friction": friction})
    radius, speed = cur.curve.radius_m, cur.curve.speed_m_s
    table = study.contact_rows
    rows = find_contacts(table.rows, radius, speed, friction)
    if rows is None:
        return {"status": "failed", "reason": f"no contacts for R {radius:g} m, {speed:g} m/s, mu0 {friction:g} "
                                              f"in {table.source}"}
    missing = [c for c in study.contacts if c not in rows]
    if missing:
        return {"status": "failed", "reason": f"{table.source} has no {', '.join(missing)} for R {radius:g} m, "
                                              f"{speed:g} m/s, mu0 {friction:g}"}

    return {"analysis": "curving", "complete": True, "vehicle": f"contacts from {table.source}",
            "curve": {"radius_m": radius, "speed_m_s": speed, "cant_deg": cur.curve.cant_deg},
            "contacts": rows, "roll_balance": True, "residual_max_N": 0.0, "tabulated": True,
            "material": {"shear_modulus_Pa": STEEL_SHEAR_MODULUS, "poisson_ratio": STEEL_POISSON}}


def _curve_label(c: dict) -> str:
    return f"R {c['radius_m']:g} m, {c['speed_m_s']:g} m/s"


def plan(study: BogieStudy, curvings: dict, out_dir) -> tuple[list, list]:
    """The squeal cases of a study from the curving summaries of its curving cases {(curve path, mu): summary}.

    Returns (cases for executor.execute, meta per case)."""
    sq = study.squeal
    start = {} if sq.run_start == "pulse" else {"time_domain.start": sq.run_start}    # every case's run start
    cases, meta = [], []
    scen_dir = Path(out_dir) / "scenarios"
    scen_dir.mkdir(parents=True, exist_ok=True)
    for (cpath, mu), s in curvings.items():
        cid = curving_case_id(cpath, mu)
        for contact in study.contacts:
            base = {"curve_id": cid, "curving": Path(cpath).name, "friction": mu, "contact": contact,
                    "side": SIDES[contact]}
            if s.get("status") == "failed" or "contacts" not in s:
                meta.append({**base, "id": f"{cid}_{contact}", "variant": "base", "status": "failed",
                             "reason": f"curving: {s.get('reason')}"})
                continue
            c = s["curve"]
            base.update({"radius_m": c["radius_m"], "speed_m_s": c["speed_m_s"], "cant_deg": c["cant_deg"],
                         "curving_roll_balance": s["roll_balance"]})
            hz = (s.get("hertz_validity") or {}).get(contact)
            if hz is not None:
                base["hertz_valid"], base["hertz"] = hz["valid"], hz["text"]
            patches = (s.get("patches") or {}).get(contact)
            if patches:                     # non-Hertzian curving: the patches and their own limit
                doubt = any(p["half_space_doubtful"] for p in patches)
                base["hertz"] = (f"non-Hertzian, {len(patches)} patch{'es' if len(patches) > 1 else ''}; "
                                 f"half-space {'in doubt' if doubt else 'holds'}")
                base["patches"] = [{k: p[k] for k in ("contact_angle_deg", "normal_force_kN", "pmax_MPa")}
                                   for p in patches]
            row = s["contacts"][contact]
            second = second_patch_row(patches, row)
            doc = contact_scenario(
                row, contact, speed=c["speed_m_s"], friction=mu,
                title=f"{contact.replace('_', ' ')} wheel, {_curve_label(c)}, mu0 {mu:g} ({s['vehicle']})",
                source=f"steady-state curving ({Path(cpath).name}, mu0 {mu:g}); squeal model of Section 7.3.1",
                wheel_definition=sq.wheel_definition, rail_definition=sq.rail_definition,
                falling_ratio=sq.falling_ratio, saturation_coefficient=sq.saturation_coefficient,
                shear_modulus=s["material"]["shear_modulus_Pa"], poisson=s["material"]["poisson_ratio"],
                curving=None if s.get("tabulated") else {"scenario": str(cpath), "overrides": curving_overrides(study),
                                                         "contact": contact}, second_patch=second)
            path = scen_dir / f"{cid}_{contact}.yaml"
            text = HEADER + safe_dump_text(doc, sort_keys=False)
            if not path.exists() or path.read_text() != text:
                path.write_text(text)      # a changed file makes its cases run again (their key)
            base["squeal_creepages"] = doc["contact"]["creepages"]
            base["normal_load_N"] = doc["contact"]["normal_load_N"]
            base["contact_angle_deg"] = doc["contact"]["contact_angle_deg"]
            base["two_point_stability"] = second is not None    # both patches in the frequency domain
            variants = [("base", {})] + [(v.name, v.set) for v in study.variants
                                         if v.frictions is None or any(abs(mu - f) < 1e-12 for f in v.frictions)]
            for name, extra in variants:
                case_id = f"{cid}_{contact}" + ("" if name == "base" else f"_{name}")
                cases.append({"id": case_id, "base": str(path),
                              "set": study_run_settings({**start, **sq.set, **extra})})
                meta.append({**base, "id": case_id, "variant": name, "scenario": str(path)})
    return cases, meta


def study_curvings(study: BogieStudy, out: Path, client, quiet: bool = False) -> dict:
    """The curving summary of every curving case of a study {(curve path, mu0): summary}: solved on the
    cluster (complete ones reused), or read from the study's contact table (contacts_from: table)."""
    cases = curving_cases(study)
    if study.contacts_from == "table":
        solved = {}
        if not quiet:
            print(f"  contacts from {study.contact_rows.source} (no curving)", flush=True)
    else:
        ids = {case: curving_case_id(*case) for case in cases}
        by_id = run_curving_cases(client, {ids[(p, mu)]: (p, curving_overrides(study, mu)) for p, mu in cases},
                                  out / "curving", quiet)
        solved = {case: by_id[ids[case]] for case in cases}
    curvings = {}
    for k, case in enumerate(cases, start=1):
        curvings[case] = solved[case] if case in solved else tabulated_curving(study, *case)
        if not quiet:
            s = curvings[case]
            if s.get("status") == "failed":
                state = "failed: " + s["reason"]
            elif s.get("tabulated"):
                state = "contacts from the table"
            else:
                state = f"steady state, residual {s['residual_max_N']:.1e} N" + \
                    ("" if s["roll_balance"] else ", NO ROLL BALANCE")
            print(f"  curving [{k}/{len(cases)}] {Path(case[0]).stem} mu0 {case[1]:g}: {state}", flush=True)
    return curvings


def run_bogie_squeal(study: BogieStudy, out_dir, scheduler: str | None = None, workers: int | None = None,
                     quiet: bool = False, client=None) -> dict:
    """The study into ``out_dir``; its summary. On ``client`` (a Dask client the caller keeps open, e.g. a network
    study's for its mitigation after it), else on ``scheduler`` or a local cluster of ``workers`` opened here."""
    t0 = time.perf_counter()
    out = Path(out_dir)
    res = ResultsFolder(out)
    res.write_text("study.yaml", Path(study.file).read_text())
    n_curving = len(curving_cases(study))
    n_cases = n_curving * len(study.contacts) * (1 + len(study.variants))
    with (contextlib.nullcontext(client) if client is not None else
          dask_client(scheduler, workers, n_cases, quiet=quiet)) as client:
        if not quiet:
            print(f"{study.title}: {n_curving} curving solution(s), then up to {n_cases} squeal case(s)",
                  flush=True)
        curvings = study_curvings(study, out, client, quiet)
        t_curving = time.perf_counter() - t0
        cases, meta = plan(study, curvings, out)
        rows = execute(cases, None, out, ["stability", "run"], quiet=quiet, client=client,
                       outputs=study.squeal.case_outputs,
                       options={"run": {"sounds": study.squeal.case_sounds,
                                        "skip_when_stable": study.squeal.skip_stable_time_domain,
                                        "squeal_threshold_dBA": study.squeal.squeal_threshold_dBA}})
    thr = study.squeal.squeal_threshold_dBA
    table = []
    for m in meta:
        r = rows.get(m["id"], {"status": m.get("status", "failed"), "reason": m.get("reason", "not run")})
        entry = {**m, **r}
        entry["squeal"] = squeals(entry, thr)
        table.append(entry)
    res.write_records("table.csv", table)
    md = tables_markdown(study, table)
    res.write_text("tables.md", md)

    res.write_text("table.html", cases_html(table, thr))
    if study.plots:
        plot_squeal_tables(res, study, table)
        plot_example(res, study, table, out)
        plot_curving_comparison(res, study, curvings, out)
    failed = [{"id": e["id"], "reason": e.get("reason")} for e in table if e.get("status") != "complete"]
    summary = {"analysis": "bogie_squeal", "title": study.title, "squeal_threshold_dBA": thr,
               "verdict": bogie_verdict(table, thr),
               "contacts_from": study.contacts_from if study.contacts_from == "curving"
               else f"table: {study.contact_rows.source}",
               "contact_model": study.contact_model if study.contacts_from == "curving" else None,
               "n_curving": n_curving, "n_cases": len(table),
               "n_complete": sum(1 for e in table if e.get("status") == "complete"),
               "n_squeal": sum(1 for e in table if e["squeal"]), "failed": failed,
               "cases": [{k: e.get(k) for k in ("id", "curve_id", "radius_m", "speed_m_s", "cant_deg", "friction",
                                                "contact", "side", "variant", "squeal_creepages", "normal_load_N",
                                                "contact_angle_deg", "curving_roll_balance", "hertz_valid", "hertz",
                                                "patches", "status", "reason",
                                                "stability.nyquist_unstable_count", "stability.max_gain_hz",
                                                "stability.max_gain_mode", "stability.max_gain",
                                                "run.dominant_frequency_hz", "run.dominant_mode",
                                                "run.dominant_direction", "run.response", "run.spl_dba", "run.stable",
                                                "run.skipped", "squeal")} for e in table],
               "wall_time_s_curving": t_curving, "wall_time_s": time.perf_counter() - t0}
    res.write_summary(summary, complete=not failed, reason=f"{len(failed)} case(s) failed" if failed else None)
    return summary


def cell(e: dict | None) -> str:
    """One contact as Table 7-4 shows it: dominant frequency, mode and SPL; bold when it squeals."""
    if e is None:
        return ""
    if e.get("status") != "complete":
        return "failed"
    mark = " ‡" if e.get("hertz_valid") is False else ""
    if e.get("curving_roll_balance") is False:
        return _cell(e) + mark + " (curving without roll balance)"
    return _cell(e) + mark


def _cell(e: dict) -> str:
    if e.get("run.skipped"):                   # squeal.skip_stable_time_domain: no unstable mode, no run
        return "stable (Nyquist 0, no time domain)"
    if e.get("run.stable"):
        n = e.get("stability.nyquist_unstable_count") or 0
        return "stable" + (f" (Nyquist {n})" if n else "")
    f, mode, spl = e.get("run.dominant_frequency_hz"), e.get("run.dominant_mode"), e.get("run.spl_dba")
    txt = f"{f:.0f} Hz {mode or ''} {spl:.0f} dB(A)".replace("  ", " ")
    return f"**{txt}**" if e.get("squeal") else txt


def rows_by_curve(study: BogieStudy, table: list[dict], variant: str) -> dict:
    """{(curve_id, mu): {contact: entry}} in study order."""
    out = {}
    for e in table:
        if e["variant"] == variant:
            out.setdefault((e["curve_id"], e["friction"]), {})[e["contact"]] = e
    return out


def curve_text(entries: dict) -> str:
    e = next(iter(entries.values()))
    if "radius_m" not in e:
        return e["curve_id"]
    return f"R {e['radius_m']:g} m, {e['speed_m_s']:g} m/s, cant {e['cant_deg']:g} deg"


def tables_markdown(study: BogieStudy, table: list[dict]) -> str:
    contacts = study.contacts
    thr = study.squeal.squeal_threshold_dBA
    head = "| curve | mu0 | " + " | ".join(c.replace("_", " ") for c in contacts) + " |"
    sep = "|---|---|" + "---|" * len(contacts)
    lines = [f"# {study.title}", "",
             f"Squeal of each wheel of the leading bogie (Table 7-4 of the thesis): time-domain dominant frequency, "
             f"wheel mode (n,m) and A-weighted SPL at 7.5 m; **bold** = squeal (SPL above {thr:g} dB(A) and not "
             f"decaying); 'stable' = the vibration decays (in brackets the Nyquist count if the frequency domain "
             f"still finds unstable poles). Last column: the energy sum of the wheels' levels, each taken at 7.5 m "
             f"(a rough figure for the bogie: the wheels are not at one point). ‡: Hertz or Kalker's table outside "
             f"its validity at this contact (the contact cases table says why).", "",
             "Contacts: " + (f"our steady-state curving of each curve (`cosim curving`), contact model "
                             f"{study.contact_model}."
                             if study.contacts_from == "curving" else
                             f"tabulated, from {study.contact_rows.source} (no curving run)."),
             "", "## Base case", "",
             head[:-1] + "| bogie (sum) |", sep + "---|"]
    for (_cid, mu), ent in rows_by_curve(study, table, "base").items():
        lines.append(f"| {curve_text(ent)} | {mu:g} | " + " | ".join(cell(ent.get(c)) for c in contacts)
                     + f" | {bogie_level(ent.values())} |")
    base = rows_by_curve(study, table, "base")
    multi = [(ent, c) for ent in base.values() for c in contacts
             if ent.get(c) and len(ent[c].get("patches") or ()) > 1]
    if multi:
        lines += ["", "Multi-point contact (non-Hertzian curving; the squeal case is the patch of the largest "
                      "normal force):", ""]
        lines += [f"- {curve_text(ent)}, mu0 {ent[c]['friction']:g}, {c.replace('_', ' ')}: " + "; ".join(
            f"{p['contact_angle_deg']:.1f} deg {p['normal_force_kN']:.1f} kN {p['pmax_MPa']:.0f} MPa"
            for p in ent[c]["patches"]) for ent, c in multi]
    for v in study.variants:
        vr = rows_by_curve(study, table, v.name)
        if not vr:
            continue
        sets = ", ".join(f"{k} = {val}" for k, val in v.set.items())
        lines += ["", f"## Variant {v.name} ({sets}) against the base case", "",
                  "Each cell: base -> variant.", "", head, sep]
        for key, ent in vr.items():
            b = base.get(key, {})
            lines.append(f"| {curve_text(ent)} | {key[1]:g} | "
                         + " | ".join(f"{cell(b.get(c))} -> {cell(ent.get(c))}" for c in contacts) + " |")
    lines += ["", "## The contact cases (squeal-model convention: rail minus wheel, docs/bogie-squeal.md)", "",
              "| curve | mu0 | contact | wheel | gamma1 | gamma2 | gamma6 [1/m] | N [kN] | delta [deg] | "
              "contact model check |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for (_cid, mu), ent in base.items():
        for c in contacts:
            e = ent.get(c)
            g = (e or {}).get("squeal_creepages")
            if not g:
                continue
            lines.append(f"| {curve_text(ent)} | {mu:g} | {c.replace('_', ' ')} | {e['side']} | "
                         f"{g['longitudinal']:.4f} | {g['lateral']:.4f} | {g['spin_per_m']:.3f} | "
                         f"{e['normal_load_N'] / 1e3:.1f} | {e['contact_angle_deg']:.1f} | "
                         f"{e.get('hertz') or 'not checked (tabulated)'} |")
    lines += ["", "Per case: `cases/<id>/stability` (eigenloci, Nyquist, roots) and `cases/<id>/run` (spectra, "
              "time histories, sound bands); the contact scenarios are in `scenarios/`.", ""]
    return "\n".join(lines)


def bogie_level(entries) -> str:
    """Energy sum of the wheels' A-weighted levels (complete runs only)."""
    levels = [e["run.spl_dba"] for e in entries if e and e.get("status") == "complete"
              and e.get("run.spl_dba") is not None]
    if not levels:
        return "-"
    return f"{10 * np.log10(np.sum(10 ** (np.asarray(levels) / 10))):.0f} dB(A)"


def plot_squeal_tables(res: ResultsFolder, study: BogieStudy, table: list[dict]) -> None:
    """SPL of every contact, one panel per variant: the squeal map of the study."""
    from cosim.output.plotting import figure

    variants = ["base"] + [v.name for v in study.variants if rows_by_curve(study, table, v.name)]
    contacts = study.contacts
    thr = study.squeal.squeal_threshold_dBA
    n_rows = len(rows_by_curve(study, table, "base"))
    fig, axs = figure(1, len(variants), figsize=(4.2 * len(variants) + 1.5, 0.55 * n_rows + 2.2), squeeze=False,
                      layout="constrained")
    im = None
    for ax, v in zip(axs[0], variants, strict=True):
        rows = rows_by_curve(study, table, v)
        keys = list(rows)
        grid = np.full((len(keys), len(contacts)), np.nan)
        for i, k in enumerate(keys):
            for j, c in enumerate(contacts):
                e = rows[k].get(c)
                if e and e.get("run.spl_dba") is not None:
                    grid[i, j] = e["run.spl_dba"]
                    txt = cell(e).replace("**", "").replace(" Hz ", " Hz\n").replace(") ", ")\n")
                    ax.text(j, i, txt, ha="center", va="center", fontsize=6,
                            fontweight="bold" if e.get("squeal") else "normal")
                elif e:
                    ax.text(j, i, cell(e), ha="center", va="center", fontsize=6)
        im = ax.imshow(grid, cmap="RdYlGn_r", vmin=thr - 40, vmax=thr + 30, aspect="auto")
        ax.set_xticks(range(len(contacts)))
        ax.set_xticklabels([c.replace("_", "\n") for c in contacts], fontsize=7)
        ax.set_yticks(range(len(keys)))
        ax.set_yticklabels([f"{curve_text(rows[k])}\nmu0 {k[1]:g}" for k in keys], fontsize=6)
        ax.set_title(v, fontsize=9)
    if im is not None:
        fig.colorbar(im, ax=axs[0].tolist(), label="SPL at 7.5 m [dB(A)]")
    fig.suptitle(f"{study.title}\nbold: squeal (> {thr:g} dB(A), not decaying)", fontsize=9)
    res.save_figure("squeal_table.png", fig)


def plot_example(res: ResultsFolder, study: BogieStudy, table: list[dict], out) -> None:
    """Figures 7-1/7-2 for the example curve: per contact the modulus of the eigenloci (unstable
    crossings marked), the spectra of wheel and rail velocity in the dominant direction, and the
    A-weighted band levels at 7.5 m."""
    from cosim.output.plotting import figure

    ex = study.example
    curve = Path(ex.curve or study.curves[0]).stem
    mu = ex.friction if ex.friction is not None else study.frictions[0]
    ents = [e for e in table if e["variant"] == "base" and e["curve_id"] == f"{curve}_mu{mu:g}"
            and e.get("status") == "complete"]
    if not ents:
        return
    fig, axs = figure(3, len(ents), figsize=(3.6 * len(ents), 8.5), squeeze=False, layout="constrained")
    for j, e in enumerate(ents):
        case = Path(out) / "cases" / e["id"]
        st = json.loads((case / "stability" / "summary.json").read_text())
        ax = axs[0, j]
        if (case / "stability" / "eigenloci.npz").exists():
            z = np.load(case / "stability" / "eigenloci.npz")
            ax.semilogy(z["frequency_hz"], np.abs(z["eigenloci"]), lw=0.7)
        else:                                      # squeal.case_outputs: summary keeps no arrays
            ax.set_yscale("log")
            ax.text(0.5, 0.5, f"eigenloci not kept:\ncase_outputs {study.squeal.case_outputs}", ha="center",
                    va="center", transform=ax.transAxes, fontsize=8)
        for u in st.get("unstable", []):
            ax.plot(u["frequency_hz"], max(u.get("loop_gain", 1.0), 1e-6), "r*", ms=6)
        ax.axhline(1.0, color="k", lw=0.5, ls=":")
        ax.set_xlim(*st.get("frequency_range_hz", (0.0, 5000.0)))
        ax.set_ylim(bottom=1e-3)
        ax.set_title(f"{e['contact'].replace('_', ' ')} ({e['side']})\n{cell(e).replace('**', '')}", fontsize=8)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("|eigenloci of Q|")
        run_summary = case / "run" / "summary.json"      # none where the time domain was skipped as stable
        run = json.loads(run_summary.read_text()) if run_summary.exists() else {}
        direction = run.get("dominant_direction") or "lateral"
        ax = axs[1, j]
        spectra = case / "run" / "spectra.csv"
        if not run:
            ax.text(0.5, 0.5, "time domain skipped:\nno unstable mode", ha="center", va="center",
                    transform=ax.transAxes, fontsize=8)
        elif spectra.exists():
            with open(spectra) as fh:
                head = fh.readline().strip().split(",")
            data = np.loadtxt(spectra, delimiter=",", skiprows=1, ndmin=2)
            for body, style in (("wheel", "-"), ("rail", "--")):
                col = f"{body}.velocity_{direction}"
                if col in head:
                    ax.semilogy(data[:, 0], np.maximum(data[:, head.index(col)], 1e-12), style, lw=0.7, label=body)
            top = ax.get_ylim()[1]
            ax.set_ylim(top * 1e-7, top)
            ax.legend(fontsize=7)
        else:       # a compact or summary case folder keeps no CSV (squeal.case_outputs)
            ax.text(0.5, 0.5, f"spectra not kept:\ncase_outputs {study.squeal.case_outputs}", ha="center", va="center",
                    transform=ax.transAxes, fontsize=8)
        ax.set_xlim(*st.get("frequency_range_hz", (0.0, 5000.0)))
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"{direction} velocity [m/s]")
        bands = run.get("sound", {}).get("bands")
        ax = axs[2, j]
        if bands:
            ax.bar(range(len(bands["centre_hz"])), bands["spl_dba"], color="tab:blue")
            ticks = list(range(0, len(bands["centre_hz"]), 4))
            ax.set_xticks(ticks)
            ax.set_xticklabels([f"{bands['centre_hz'][i]:.0f}" for i in ticks], fontsize=7, rotation=45)
            ax.set_ylim(0, max(110.0, max(bands["spl_dba"]) + 5))
            ax.axhline(study.squeal.squeal_threshold_dBA, color="k", lw=0.6, ls=":")
        ax.set_xlabel("1/3-octave band [Hz]")
        ax.set_ylabel("SPL at 7.5 m [dB(A)]")
    fig.suptitle(f"{study.title}: {curve}, mu0 {mu:g} (Figures 7-1/7-2)", fontsize=9)
    res.save_figure("bogie_example.png", fig)


def plot_curving_comparison(res: ResultsFolder, study: BogieStudy, curvings: dict, out) -> None:
    """Figure 3-21: lateral displacement and yaw of the leading and trailing wheelsets of the leading
    bogie from rest to the steady state, for every curve of the study (at each friction level)."""
    from cosim.output.plotting import figure

    fig, axs = figure(2, 1, figsize=(9, 7), sharex=True, layout="constrained")
    n = 0
    for (cpath, mu), s in curvings.items():
        hist = Path(out) / "curving" / curving_case_id(cpath, mu) / "history.csv"
        if s.get("status") == "failed" or not hist.exists():
            continue
        with open(hist) as fh:
            head = fh.readline().strip().split(",")
        data = np.loadtxt(hist, delimiter=",", skiprows=1, ndmin=2)
        text = f"{_curve_label(s['curve'])}, mu0 {mu:g}"
        for ax, names in ((axs[0], ("y1", "y2")), (axs[1], ("psi1", "psi2"))):
            line, = ax.plot(data[:, 0], data[:, head.index(names[0])] * 1e3, "-", lw=1.0, label=f"leading, {text}")
            ax.plot(data[:, 0], data[:, head.index(names[1])] * 1e3, "--", lw=1.0, color=line.get_color(),
                    label=f"trailing, {text}")
        n += 1
    if not n:
        return
    axs[0].set_ylabel("lateral displacement [mm] (+ outward)")
    axs[1].set_ylabel("yaw angle [mrad] (+ towards the outer rail)")
    axs[1].set_xlabel("time [s] (RK4 from rest)")
    axs[0].legend(fontsize=6, ncol=2)
    axs[0].set_title(f"Curving of the leading bogie's wheelsets on the study's curves (Figure 3-21)\n{study.title}",
                     fontsize=9)
    res.save_figure("curving_comparison.png", fig)


def summary_text(summary: dict, out) -> str:
    """What `cosim bogie-squeal` prints for a summary of run_bogie_squeal written to the folder ``out``:
    the verdict table of its wheels, where the thesis' tables are, the counts, the failed cases."""
    s = summary
    lines = [verdict_text(s["verdict"]),
             f"Table 7-4 layout, variants and contact cases: {Path(out) / 'tables.md'}; report: "
             f"{Path(out) / 'report.html'}",
             f"{s['n_complete']}/{s['n_cases']} cases complete, {s['n_squeal']} squeal; {s['wall_time_s']:.0f} s; "
             f"{out}"]
    lines += [f"  failed {f['id']}: {f['reason']}" for f in s["failed"]]
    return "\n".join(lines)


__all__ = ["HEADER", "curving_cases", "curving_case_id", "tabulated_curving", "study_curvings", "plan",
           "run_bogie_squeal", "cell", "rows_by_curve", "curve_text", "tables_markdown", "bogie_level",
           "plot_squeal_tables", "plot_example", "plot_curving_comparison", "summary_text"]
