"""`cosim network LINE.yaml`: which curves of a line squeal, over the operating speeds and friction states
(issue 28; docs/network.md).

Pipeline:
1. every curve of the line at every operating speed becomes a curving scenario (``OUT/curves/<name>.yaml``),
   named by what it is (radius, cant, speed, rail inclination, profiles), so that identical curves of a line
   share one curving and one set of squeal cases;
2. these curves at every friction state are a bogie squeal study (``OUT/bogie_study.yaml``, run into
   ``OUT/bogie/`` by cosim/studies/bogie_squeal.py on the Dask cluster: curving, the contacts of the leading
   bogie as squeal cases, stability and the time domain, resumable, with progress and an ETA);
3. per curve, from the study's base cases: the squeal probability over the weighted speeds and friction
   states, the wheels that squeal, the dominant frequency and mode, the largest and the probability-weighted
   level;
4. with ``mitigation: true``, per squealing curve the value of each lever of ``mitigation_levers`` that stops it
   (cosim/studies/network_mitigation.py, ``OUT/mitigation/``).

Probabilities. An operating case is one speed (weight w_s, normalised over the speeds) in one friction state
(probability p_f): P(s, f) = w_s p_f, summed to 1 over a curve's cases. A case squeals when one of its wheels
squeals (the bogie study's criterion, cosim/analyses/verdict.py); the curve's squeal probability is the sum of
P over its squealing cases; a case with a wheel that has no verdict (failed) counts into ``unknown_probability``
instead, never into either. The model is deterministic: one operating case either squeals or not, so the
probability is that of the operating conditions, not the pass-to-pass scatter of the field (docs/network.md).

Levels. The largest level is the loudest squealing wheel's SPL at 7.5 m over the curve's cases; the
probability-weighted level is the energy mean over the operating cases, 10 lg(sum P 10^(L/10)), with L the loudest
squealing wheel's SPL of a squealing case and a quiet case contributing no squeal energy: the mean squeal level
a receiver meets over many passes. Both are None where the curve never squeals.
"""

from __future__ import annotations

import hashlib
import math
import time
from pathlib import Path

from components.io.yamlio import safe_dump_text
from cosim.analyses.verdict import CRITERION_TEXT, case_verdict
from cosim.input.bogie import SQUEAL, load_bogie_squeal
from cosim.input.curving import curving_document
from cosim.input.network import NetworkStudy, operating_speed
from cosim.output.plotting import figure
from cosim.output.report import table as html_table
from cosim.output.results import ResultsFolder
from cosim.studies.bogie_squeal import curving_case_id, run_bogie_squeal
from cosim.studies.bogie_verdict import verdict_text
from cosim.studies.executor import dask_client
from cosim.studies.network_mitigation import curve_stops, run_network_mitigation

#: the verdict table's heading of what stops a curve, per lever of mitigation_levers
LEVER_COLUMNS = {"damping": "wheel damping factor", "falling_ratio": "falling ratio (friction modifier)",
                 "friction": "mu0"}
HEADER = "# Written by `cosim network` (cosim/studies/network.py) from the line file and its curves' CSV.\n"
#: the curves shown in the ranked bar chart and the verdict's table
RANKED = 20
CURVE_COLUMNS = ("curve_id", "radius_m", "cant_deg", "line_speed_m_s", "length_m", "squeal_probability",
                 "unknown_probability", "squealing_wheels", "dominant_frequency_hz", "dominant_mode",
                 "max_spl_dBA", "weighted_spl_dBA", "operating_cases", "curving")
CASE_COLUMNS = ("curve_id", "radius_m", "cant_deg", "speed_m_s", "speed_weight", "friction", "mu0",
                "friction_probability", "probability", "contact", "squeal", "frequency_hz", "mode", "direction",
                "spl_dBA", "why", "time_domain_skipped", "status", "reason", "case_id")


def _fmt(v: float) -> str:
    return f"{v:g}".replace("-", "m").replace(".", "p")


def curve_name(curve, speed: float) -> str:
    """The curving scenario's name of a curve at a speed: what it is, so that identical curves share it."""
    name = (f"R{_fmt(curve.radius_m)}_cant{_fmt(curve.cant_deg)}_V{_fmt(round(speed, 6))}"
            f"_inc{_fmt(curve.rail_inclination)}")
    if curve.wheel_profile or curve.rail_profile:
        h = hashlib.sha256()
        for p in (curve.wheel_profile, curve.rail_profile):
            h.update(b"\0nominal\0" if p is None else Path(p).read_bytes())
        name += f"_profiles{h.hexdigest()[:10]}"
    return name


def _write(path: Path, text: str) -> None:
    if not path.exists() or path.read_text() != text:
        path.write_text(text)          # unchanged files keep their cases' keys (resumed)


def operating_cases(study: NetworkStudy) -> list[dict]:
    """Every curve x speed x friction state: {curve, speed_m_s, speed_weight, friction, probability, name}."""
    total = sum(s.weight for s in study.speeds)
    out = []
    for c in study.line_curves:
        for s in study.speeds:
            v = operating_speed(c, s)
            for f in study.frictions:
                out.append({"curve": c, "speed_m_s": v, "speed_weight": s.weight / total, "friction": f.name,
                            "mu0": f.mu0, "friction_probability": f.probability,
                            "probability": s.weight / total * f.probability, "name": curve_name(c, v)})
    return out


def write_bogie_study(study: NetworkStudy, cases: list[dict], out: Path) -> Path:
    """The curving scenarios and the bogie squeal study of a network study (module doc, steps 1-2)."""
    folder = out / "curves"
    folder.mkdir(parents=True, exist_ok=True)
    names = []
    for case in cases:
        c, name = case["curve"], case["name"]
        if name in names:
            continue
        names.append(name)
        fields = {"vehicle.parameters": study.vehicle.parameters, "curve.radius_m": c.radius_m,
                  "curve.cant_deg": c.cant_deg, "curve.speed_m_s": case["speed_m_s"],
                  "curve.friction": case["mu0"], "track.rail_inclination": c.rail_inclination,
                  "track.wheel_profile": c.wheel_profile, "track.rail_profile": c.rail_profile,
                  "contact.model": study.contact_model, "integration.solver": "newton"}
        doc = curving_document(fields, source=f"{study.file} (curves {study.curves_file})")
        doc["title"] = (f"{study.vehicle.parameters}, R {c.radius_m:g} m, cant {c.cant_deg:g} deg, "
                        f"{case['speed_m_s']:g} m/s, 1:{c.rail_inclination:g}")
        _write(folder / f"{name}.yaml", HEADER + safe_dump_text(doc, sort_keys=False))
    sq = study.squeal
    bogie = {"title": f"{study.title}: the bogie squeal cases", "source": study.source, "kind": "bogie_squeal",
             "curves": [f"curves/{n}.yaml" for n in names],
             "frictions": sorted({f.mu0 for f in study.frictions}),
             "contacts": list(study.contacts), "contact_model": study.contact_model,
             "curving_histories": False,           # the curves' own solver: Newton
             "plots": False,                       # its own network.png: the bogie plots are serial client time
             # the network's squeal section is the bogie study's (its defaults aside): every field passed on
             "squeal": {k: dict(getattr(sq, k)) if k == "set" else getattr(sq, k) for k in SQUEAL.fields}}
    path = out / "bogie_study.yaml"
    _write(path, HEADER + safe_dump_text(bogie, sort_keys=False))
    return path


def case_rows(study: NetworkStudy, cases: list[dict], bogie_cases: list[dict]) -> list[dict]:
    """cases.csv: every curve x speed x friction x wheel, with the verdict of its squeal case."""
    thr = study.squeal.squeal_threshold_dBA
    by_key = {(e["curve_id"], e["contact"]): e for e in bogie_cases if e.get("variant") == "base"}
    rows = []
    for case in cases:
        c = case["curve"]
        for contact in study.contacts:
            e = by_key.get((curving_case_id(case["name"], case["mu0"]), contact)) or {
                "status": "failed", "reason": "not run", "id": None}
            v = case_verdict(e, thr)
            rows.append({"curve_id": c.curve_id, "radius_m": c.radius_m, "cant_deg": c.cant_deg,
                         "speed_m_s": case["speed_m_s"], "speed_weight": case["speed_weight"],
                         "friction": case["friction"], "mu0": case["mu0"],
                         "friction_probability": case["friction_probability"], "probability": case["probability"],
                         "contact": contact, "squeal": e.get("squeal"),
                         "frequency_hz": _rounded(e.get("run.dominant_frequency_hz"), 1) if e.get("squeal") else None,
                         "mode": e.get("run.dominant_mode") if e.get("squeal") else None,
                         "direction": e.get("run.dominant_direction") if e.get("squeal") else None,
                         "spl_dBA": _rounded(e.get("run.spl_dba"), 2) if e.get("squeal") else None, "why": v["why"],
                         "time_domain_skipped": e.get("run.skipped"), "status": e.get("status"),
                         "reason": e.get("reason"), "case_id": e.get("id"), "curving": case["name"]})
    return rows


def _rounded(v: float | None, digits: int) -> float | None:
    return None if v is None else round(float(v), digits)


def energy_mean(levels_and_weights) -> float | None:
    """10 lg(sum w 10^(L/10)) over (L, w); None for none."""
    pairs = list(levels_and_weights)
    if not pairs:
        return None
    return 10.0 * math.log10(sum(w * 10.0 ** (level / 10.0) for level, w in pairs))


def curve_rows(study: NetworkStudy, rows: list[dict]) -> list[dict]:
    """curves.csv: per curve its squeal probability, wheels, frequency and levels (module doc)."""
    out = []
    for c in study.line_curves:
        mine = [r for r in rows if r["curve_id"] == c.curve_id]
        groups = {}
        for r in mine:
            groups.setdefault((r["speed_m_s"], r["friction"]), []).append(r)
        p_squeal = p_unknown = 0.0
        energy, loudest = [], None
        wheels = {}
        for group in groups.values():
            p = group[0]["probability"]
            squealing = [r for r in group if r["squeal"] is True]
            if squealing:
                p_squeal += p
                top = max(squealing, key=lambda r: r["spl_dBA"])
                energy.append((top["spl_dBA"], p))
                if loudest is None or top["spl_dBA"] > loudest["spl_dBA"]:
                    loudest = top
                for r in squealing:
                    wheels[r["contact"]] = wheels.get(r["contact"], 0.0) + p
            elif any(r["squeal"] is None for r in group):
                p_unknown += p
        out.append({"curve_id": c.curve_id, "radius_m": c.radius_m, "cant_deg": c.cant_deg,
                    "line_speed_m_s": c.line_speed_m_s, "length_m": c.length_m,
                    "squeal_probability": round(p_squeal, 12), "unknown_probability": round(p_unknown, 12),
                    "squealing_wheels": "; ".join(f"{w.replace('_', ' ')} {p:.2g}" for w, p in wheels.items()),
                    "dominant_frequency_hz": _rounded(loudest["frequency_hz"] if loudest else None, 1),
                    "dominant_mode": loudest["mode"] if loudest else None,
                    "max_spl_dBA": _rounded(loudest["spl_dBA"] if loudest else None, 2),
                    "weighted_spl_dBA": _rounded(energy_mean(energy), 2), "operating_cases": len(groups),
                    "curving": "; ".join(dict.fromkeys(r["curving"] for r in mine))})
    return out


def ranked(curves: list[dict]) -> list[dict]:
    """The curves from the worst: squeal probability, then the weighted level."""
    return sorted(curves, key=lambda r: (-r["squeal_probability"], -(r["weighted_spl_dBA"] or -math.inf),
                                         r["curve_id"]))


def radius_thresholds(study: NetworkStudy, rows: list[dict]) -> list[dict]:
    """Per friction state and speed: the largest radius that squeals and the smallest quiet radius above it."""
    out = []
    for f in study.frictions:
        speeds = sorted({r["speed_m_s"] for r in rows if r["friction"] == f.name})
        by_curve = {}
        for r in rows:
            if r["friction"] == f.name:
                by_curve.setdefault(r["curve_id"], []).append(r)
        loud = [g[0]["radius_m"] for g in by_curve.values() if any(r["squeal"] is True for r in g)]
        quiet = [g[0]["radius_m"] for g in by_curve.values() if all(r["squeal"] is False for r in g)]
        largest = max(loud) if loud else None
        above = [r for r in quiet if largest is not None and r > largest]
        out.append({"friction": f.name, "mu0": f.mu0, "speeds_m_s": speeds, "largest_squealing_radius_m": largest,
                    "smallest_quiet_radius_above_m": min(above) if above else None,
                    "squealing_curves": len(loud), "quiet_curves": len(quiet)})
    return out


def plot_network(res: ResultsFolder, study: NetworkStudy, curves: list[dict], rows: list[dict]) -> None:
    """network.png: squeal probability against radius (marker colour the line speed), below it a row per friction
    state (filled: the curve squeals in it), and the ranked bar chart of the worst curves."""
    fig, axs = figure(1, 2, figsize=(13, 5.2), layout="constrained")
    ax = axs[0]
    radius = [c["radius_m"] for c in curves]
    speed = [c["line_speed_m_s"] if c["line_speed_m_s"] is not None else math.nan for c in curves]
    sc = ax.scatter(radius, [c["squeal_probability"] for c in curves], c=speed, cmap="viridis", s=46,
                    edgecolors="k", zorder=3, label="squeal probability (friction states and speeds weighted)")
    # each friction state on its own row below the axis: filled where the curve squeals in it (any speed)
    for k, f in enumerate(study.frictions):
        per = {}
        for r in rows:
            if r["friction"] == f.name:
                per.setdefault(r["curve_id"], []).append(r)
        y = -0.1 - 0.07 * k
        loud = [g[0]["radius_m"] for g in per.values() if any(x["squeal"] is True for x in g)]
        quiet = [g[0]["radius_m"] for g in per.values() if not any(x["squeal"] is True for x in g)]
        ax.scatter(loud, [y] * len(loud), marker="s", s=22, color="tab:red", zorder=3)
        ax.scatter(quiet, [y] * len(quiet), marker="s", s=22, facecolors="none", edgecolors="0.6", zorder=3)
        ax.text(1.01, y, f"{f.name} (mu0 {f.mu0:g})", transform=ax.get_yaxis_transform(), va="center", fontsize=7)
    ax.axhline(-0.05, color="0.8", lw=0.6)
    ax.set_xscale("log")
    ax.set_xlabel("curve radius [m]")
    ax.set_ylabel("squeal probability")
    ax.set_ylim(-0.12 - 0.07 * len(study.frictions), 1.05)
    ax.set_yticks([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="center right")
    if not all(math.isnan(v) for v in speed):
        fig.colorbar(sc, ax=ax, label="line speed [m/s]")
    ax.set_title(f"Squeal probability of {len(curves)} curves ({study.vehicle.parameters})", fontsize=10)
    ax = axs[1]
    worst = [c for c in ranked(curves) if c["squeal_probability"] > 0][:RANKED]
    if worst:
        labels = [f"{c['curve_id']} (R {c['radius_m']:g} m)" for c in worst][::-1]
        ax.barh(labels, [c["squeal_probability"] for c in worst][::-1], color="tab:red")
        for i, c in enumerate(worst[::-1]):
            ax.text(c["squeal_probability"] + 0.01, i, f"{c['weighted_spl_dBA']:.0f} dB(A), "
                    f"{c['dominant_frequency_hz']:.0f} Hz", va="center", fontsize=7)
        ax.set_xlim(0, 1.35)
    else:
        ax.text(0.5, 0.5, "no curve squeals", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("squeal probability (label: weighted SPL at 7.5 m, dominant frequency)")
    ax.set_title(f"The worst curves (at most {RANKED})", fontsize=10)
    res.save_figure("network.png", fig)


def verdict(study: NetworkStudy, curves: list[dict], limit: int | None = RANKED) -> dict:
    """The study's verdict: the curves that squeal, ranked, with their probabilities and levels (its table: at
    most ``limit`` of them, the quiet ones too where none squeals; None: every curve)."""
    loud = [c for c in ranked(curves) if c["squeal_probability"] > 0]
    unknown = [c for c in curves if c["unknown_probability"] > 0]
    if loud:
        text = (f"SQUEAL on {len(loud)} of {len(curves)} curves: "
                + ", ".join(f"{c['curve_id']} ({c['squeal_probability']:.0%})" for c in loud[:8])
                + (", ..." if len(loud) > 8 else ""))
    else:
        text = f"no squeal on any of the {len(curves)} curves"
    if unknown:
        text += f"; {len(unknown)} curve(s) with cases without a verdict (see cases.csv)"
    levers = study.mitigation_levers if study.mitigation else []
    rows = [[c["curve_id"], f"{c['radius_m']:g}", f"{c['squeal_probability']:.2f}", c["squealing_wheels"] or "-",
             "-" if c["dominant_frequency_hz"] is None else f"{c['dominant_frequency_hz']:.0f} Hz",
             c["dominant_mode"] or "-", "-" if c["max_spl_dBA"] is None else f"{c['max_spl_dBA']:.1f}",
             "-" if c["weighted_spl_dBA"] is None else f"{c['weighted_spl_dBA']:.1f}"]
            + [c.get(f"stops_{name}_text") or "-" for name in levers]
            for c in ((loud or ranked(curves)) if limit is not None else ranked(curves))[:limit]]
    return {"squeal": bool(loud), "text": text,
            "criterion": CRITERION_TEXT.format(thr=study.squeal.squeal_threshold_dBA),
            "table": {"columns": ["curve", "R [m]", "P(squeal)", "wheels (probability)", "frequency", "mode",
                                  "max SPL [dB(A)]", "weighted SPL [dB(A)]"]
                      + [f"stopped by {LEVER_COLUMNS[name]}" for name in levers], "rows": rows}}


def run_network(study: NetworkStudy, out_dir, scheduler: str | None = None, workers: int | None = None,
                quiet: bool = False) -> dict:
    """The network study into ``out_dir`` (module doc); its summary."""
    t0 = time.perf_counter()
    out = Path(out_dir)
    res = ResultsFolder(out)
    res.write_text("line.yaml", Path(study.file).read_text())
    res.write_text("curves_input.csv", Path(study.curves_file).read_text())
    cases = operating_cases(study)
    n_curvings = len({c["name"] for c in cases})
    if not quiet:
        print(f"{study.title}: {len(study.line_curves)} curves x {len(study.speeds)} speed(s) x "
              f"{len(study.frictions)} friction state(s) = {len(cases)} operating cases; {n_curvings} distinct "
              f"curve(s) and speed(s) to run", flush=True)
    bogie = load_bogie_squeal(write_bogie_study(study, cases, out))
    levers = study.mitigation_levers if study.mitigation else []
    mitigation = {}
    # one Dask cluster for the bogie study and the mitigation after it (a local one started once)
    with dask_client(scheduler, workers, n_curvings * len(study.contacts), quiet=quiet) as client:
        s = run_bogie_squeal(bogie, out / "bogie", quiet=quiet, client=client)
        rows = case_rows(study, cases, s["cases"])
        if levers:                  # what stops each squealing curve (cosim/studies/network_mitigation.py)
            mitigation = run_network_mitigation(study, bogie, rows, out, client, quiet=quiet)
    curves = curve_rows(study, rows)
    if levers:
        stops = curve_stops(rows, mitigation)
        for c in curves:
            for name in levers:
                stop = stops.get(c["curve_id"], {}).get(name) or {"value": None, "text": ""}
                c[f"stops_{name}"], c[f"stops_{name}_text"] = stop["value"], stop["text"]
    columns = list(CURVE_COLUMNS) + [k for name in levers for k in (f"stops_{name}", f"stops_{name}_text")]
    res.write_records("cases.csv", [{k: r[k] for k in CASE_COLUMNS} for r in rows])
    res.write_records("curves.csv", [{k: c[k] for k in columns} for c in curves])
    v = verdict(study, curves)
    every = verdict(study, curves, limit=None)["table"]      # every curve, from the worst
    res.write_text("table.html", html_table(every["rows"], every["columns"]))
    plot_network(res, study, curves, rows)
    failed = [r for r in rows if r["status"] != "complete"]
    skipped = sum(1 for r in rows if r["time_domain_skipped"])
    summary = {"analysis": "network", "title": study.title, "source": study.source, "verdict": v,
               "squeal_threshold_dBA": study.squeal.squeal_threshold_dBA, "contact_model": study.contact_model,
               "n_curves": len(study.line_curves), "n_operating_cases": len(cases), "n_curvings": n_curvings,
               "n_wheel_cases": len(rows), "n_failed": len(failed), "n_time_domain_skipped": skipped,
               "n_undecided": sum(1 for r in rows if r["status"] == "complete" and r["squeal"] is None),
               "n_squealing_curves": sum(1 for c in curves if c["squeal_probability"] > 0),
               "radius_thresholds": radius_thresholds(study, rows),
               "curves": curves, "bogie_study": "bogie/summary.json",
               "mitigation": {"levers": levers, "folders": [f"mitigation/{name}" for name in levers],
                              "cases": {name: len(rows_) for name, rows_ in mitigation.items()},
                              "failed": {name: sorted(k for k, r in rows_.items() if r.get("status") != "complete")
                                         for name, rows_ in mitigation.items()}} if levers else None,
               "wall_time_s_curving": s["wall_time_s_curving"], "wall_time_s_study": time.perf_counter() - t0}
    res.write_summary(summary, complete=not failed, reason=f"{len(failed)} wheel case(s) without a verdict"
                      if failed else None)
    return summary


def summary_text(s: dict, out) -> str:
    """What `cosim network` prints at the end."""
    lines = [verdict_text(s["verdict"])]
    for t in s["radius_thresholds"]:
        loud, quiet = t["largest_squealing_radius_m"], t["smallest_quiet_radius_above_m"]
        lines.append(f"  {t['friction']} (mu0 {t['mu0']:g}): largest squealing radius "
                     + ("-" if loud is None else f"{loud:g} m") + ", smallest quiet radius above it "
                     + ("-" if quiet is None else f"{quiet:g} m"))
    lines.append(f"{s['n_operating_cases']} operating cases, {s['n_wheel_cases']} wheel cases "
                 f"({s['n_time_domain_skipped']} time domains skipped as stable, {s['n_failed']} failed, "
                 f"{s['n_undecided']} still growing below the threshold without a verdict); "
                 f"curves.csv, cases.csv, network.png, report.html in {out}")
    return "\n".join(lines)


__all__ = ["HEADER", "RANKED", "CURVE_COLUMNS", "CASE_COLUMNS", "curve_name", "operating_cases", "write_bogie_study",
           "case_rows", "energy_mean", "curve_rows", "ranked", "radius_thresholds", "plot_network", "verdict",
           "run_network", "summary_text"]
