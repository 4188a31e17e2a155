"""`cosim report validation`: the thesis' parametric study and twin-disc rig, side by side with ours.

Runs every case (stability and 1 s of time domain, or the time domain until the limit cycle with the switch
``STUDIES_RUN_UNTIL_LIMIT_CYCLE`` of cosim/analyses/time_domain.py; native blocks, on a local Dask cluster;
complete cases are reused) and writes ``validation.md`` (``--out docs``: the checkout's ``docs/validation.md``)
with, per case, what the thesis text states (section and figure numbers; outcomes withheld from our
copy are marked so and ours reported without comment) next to our unstable modes, closed-loop roots,
time-domain dominant frequency, mode and direction, and sound pressure level; the Chapter 5 cases again
with the other reading of Kalker's coefficients (cosim/studies/validation_kalker.py); and a sensitivity
study of what moves the answer. Plots are copied next to the document (``validation/``).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

from cosim.analyses import time_domain
from cosim.analyses.acoustics import wheel_sound
from cosim.input.bogie import load_bogie_squeal
from cosim.input.scenario import Scenario
from cosim.studies.bogie_squeal import cell, run_bogie_squeal, tables_markdown
from cosim.studies.executor import execute
from cosim.studies.validation_kalker import TABLE_LABEL, TABLE_SET, kalker_cases, kalker_section
from cosim.studies.validation_sound import sound_file_section, stored_velocities
from scenarios import SCENARIO_DIR as SCEN

W = "withheld from our copy"

# what the thesis text says (Section 5.7, Chapter 6), quoted in short; None = not stated
THESIS = {
    "case01": ("5.7.2, Fig. 5-18 to 5-23", W, W, W),
    "case02": ("5.7.3.1, Fig. 5-24 to 5-26", "unstable modes; the largest gain at (2,0), greater than in Case 1",
               "stick-slip, fundamental 140 Hz (1,0), harmonics near (0,0) and (2,0)", W + " (lower than Case 1)"),
    "case03": ("5.7.3.2, Fig. 5-27", "two unstable circumferential modes, (0,c) and (2,c)", "(2,c), 4924 Hz",
               "about 87 dB(A)"),
    "case04": ("5.7.3.2, Fig. 5-28, 5-29", "(0,c) and (2,c) unstable, also in the wheel-only roots",
               "stick-slip at (0,c), 70 Hz", "70 dB(A), dominated by (2,c)"),
    "case05": ("5.7.3.3, Fig. 5-30, 5-31", "Nyquist: unstable modes; wheel-only roots: none unstable",
               "unstable, develops very slowly", None),
    "case06": ("5.7.3.3, Fig. 5-32, 5-33", "stable (Nyquist)", "unstable at (0,c), 70 Hz, longitudinal and lateral",
               "very low"),
    "case07": ("5.7.3.4, Fig. 5-34", "fewer unstable modes than Case 1", "(3,0), develops more slowly than Case 1",
               "92 dB(A)"),
    "case08": ("5.7.4.1, Fig. 5-36", None, "(6,0), 3977 Hz", None),
    "case09": ("5.7.4.1, Fig. 5-37", None, "(2,0), 418 Hz", None),
    "case10": ("5.7.4.2, Fig. 5-38, 5-39", "three unstable modes just over 1", "squeal, develops very slowly", None),
    "case11": ("5.7.4.3, Fig. 5-40", "all modes stable", "stable", None),
    "case12": ("5.7.5.1, Fig. 5-41, 5-42", "the more damping, the fewer unstable modes", W, W),
    "case12_x10": ("5.7.5.1", "fewer unstable modes", W, W),
    "case12_x50": ("5.7.5.1", "fewer unstable modes", W, W),
    "case12_x100": ("5.7.5.1", "fewer unstable modes", W, W),
    "case13": ("5.7.5.2, Fig. 5-43, 5-44", "less damping needed than Case 12", "(3,0)", None),
    "case13_x10": ("5.7.5.2", None, "(3,0)", "95 dB(A)"),
    "case13_x50": ("5.7.5.2", "almost stable", "amplitude increases very slowly", None),
    "twin_dry_0.005": ("6.3, 6.4.5, Fig. 6-25, 6-26", None, "not a typical squeal case (measured)",
                       "adhering zone: below 70 dB(A) (measured)"),
    "twin_dry_0.01": ("6.3", None, None, "falling zone: 70 to 85 dB(A) (measured)"),
    "twin_dry_0.015": ("6.3", None, None, "sliding zone: about 90 dB(A) (measured)"),
    "twin_dry_0.02": ("6.4, Fig. 6-21 to 6-24", W, W, "about 90 dB(A) measured; simulated " + W),
    "twin_dry_0.025": ("6.3", None, None, "about 90 dB(A) (measured)"),
    "twin_watered": ("6.4.1", None, None, None),
    "twin_lubricated": ("6.4.1", "no falling friction: no squeal expected", None, "no squeal (measured)"),
    "twin_dry_original_masses": ("6.2, Tables 6-1, 6-2", None, None, None),
}


def validation_cases() -> list[dict]:
    cases = []
    for n in range(1, 14):
        cases.append({"id": f"case{n:02d}", "base": str(SCEN / f"case{n:02d}.yaml"), "set": {}})
    for f in (10, 50, 100):
        cases.append({"id": f"case12_x{f}", "base": str(SCEN / "case12.yaml"),
                      "set": {"wheel.damping_factor": float(f), "wheel.damping_cap": 0.01}})
    for f in (10, 50):
        cases.append({"id": f"case13_x{f}", "base": str(SCEN / "case13.yaml"),
                      "set": {"wheel.damping_factor": float(f), "wheel.damping_cap": 0.01}})
    for g in (0.005, 0.01, 0.015, 0.02, 0.025):
        cases.append({"id": f"twin_dry_{g}", "base": str(SCEN / "twin_disc_dry.yaml"),
                      "set": {"contact.creepages.lateral": g}})
    for name in ("watered", "lubricated", "dry_original_masses"):
        cases.append({"id": f"twin_{name}", "base": str(SCEN / f"twin_disc_{name}.yaml"), "set": {}})
    for c in cases:
        c["set"].setdefault("time_domain.blocks", "native")
        c["set"] = time_domain.study_run_settings(c["set"])
    return cases


SENSITIVITY = {
    "time step 2e-5 s": {"time_domain.time_step_s": 2e-5},
    "time step 5e-6 s": {"time_domain.time_step_s": 5e-6},
    "flexible modeshapes -5 %": {"wheel.flexible_modeshape_factor": 0.95},
    "flexible modeshapes +5 %": {"wheel.flexible_modeshape_factor": 1.05},
    "falling law inside FASTSIM (local)": {"contact.friction.variant": "local"},
    "rigid rail": {"rail.definition": None},
    "contact stiffness x 0.1": {"contact.hertz_stiffness_N_m": 1.5e8},
    "contact stiffness x 10": {"contact.hertz_stiffness_N_m": 1.5e10},
    TABLE_LABEL: TABLE_SET,
    "FASTSIM directional slip rule": {"contact.slip_rule": "directional"},
    "1 s simulated, not until the limit cycle": {"time_domain.duration_s": 1.0},
    "longitudinal pulse instead of lateral": {"time_domain.disturbance.target": "wheel.force_longitudinal"},
}


SENSITIVITY_BASES = ("case01", "case02", "case03", "case08")


def sensitivity_cases(bases=SENSITIVITY_BASES) -> list[dict]:
    out = []
    for b in bases:
        for k, (name, s) in enumerate(SENSITIVITY.items()):
            out.append({"id": f"sens_{b}_{k:02d}", "base": str(SCEN / f"{b}.yaml"), "label": name, "of": b,
                        "set": time_domain.study_run_settings({"time_domain.blocks": "native", **s})})
    return out


# sound only: recomputed from the stored time histories of the case (the same vibration)
_SOUND_CHANGES = (("axial mean-square ratio 0.25 (0.5 shipped)", {"acoustics.axial_mean_square_ratio": 0.25}),
                  ("axial mean-square ratio 1.0", {"acoustics.axial_mean_square_ratio": 1.0}),
                  ("radiation ratio 1 for every mode", {"acoustics.radiation_ratio": "unity"}),
                  ("radiation ratio onset an octave higher", {"acoustics.radiation_ratio": "late_onset"}))
SOUND_SENSITIVITY = {
    "case01": _SOUND_CHANGES + (("dipole directivity, receiver on the axle axis (before: the default)",
                                 {"acoustics.directivity": True, "acoustics.angle_deg": 0.0}),),
    "twin_dry_0.02": _SOUND_CHANGES + (("point source, no directivity", {"acoustics.directivity": False}),
                                       ("dipole directivity, receiver on the axle axis (before)",
                                        {"acoustics.angle_deg": 0.0})),
}


def sound_sensitivity(out_dir, cases: list[dict]) -> list[tuple]:
    """(case, change, SPL dB, SPL dB(A), distance) for SOUND_SENSITIVITY, from each case's stored run."""
    by_id = {c["id"]: c for c in cases}
    rows = []
    for cid, changes in SOUND_SENSITIVITY.items():
        npz = Path(out_dir) / "cases" / cid / "run" / "time_histories.npz"
        if cid not in by_id or not npz.exists():
            continue
        t, lat, ver = stored_velocities(npz)
        for label, extra in (("(as shipped)", {}),) + changes:
            sc = Scenario.load(by_id[cid]["base"], overrides={**by_id[cid]["set"], **extra})
            snd = wheel_sound(sc, t, lat, ver)
            rows.append((cid, label, snd["spl_db"], snd["spl_dba"], snd["distance_m"]))
    return rows


def _load(out, cid, analysis):
    p = Path(out) / "cases" / cid / analysis / "summary.json"
    return json.loads(p.read_text()) if p.exists() else None


def _stab_text(s):
    if s is None:
        return "failed"
    u = s["unstable"]
    modes = ", ".join(f"{x['mode']} {x['frequency_hz']:.0f} Hz ({x['loop_gain']:.3g})" for x in u[:8])
    more = f" +{len(u) - 8} more" if len(u) > 8 else ""
    return (f"{len(u)} unstable: {modes}{more}; Nyquist {s['nyquist_unstable_count']}, full roots "
            f"{s['unstable_root_count']['full']}, wheel-only roots {s['unstable_root_count']['wheel_only']}"
            if u else f"stable (Nyquist {s['nyquist_unstable_count']}, full roots {s['unstable_root_count']['full']},"
                      f" wheel-only roots {s['unstable_root_count']['wheel_only']})")


def _run_text(r):
    if r is None:
        return "failed"
    if not r.get("complete", True):
        return f"incomplete: {r.get('reason')}"
    state = r.get("response", "limit cycle" if r["limit_cycle"]["reached"] else "")
    if state == "growing":
        state = f"growing ({r['growth_rate_per_s']:.3g} 1/s)"
    return (f"{r['dominant_frequency_hz']:.0f} Hz {r['dominant_mode']} ({r['dominant_direction']}), {state}, "
            f"amplitude {r['limit_cycle_amplitude']:.3g} m/s" if r.get("dominant_frequency_hz") else state)


def _spl_text(r):
    if r is None or r.get("spl_dba") is None:
        return "-"
    level = f" ({r['level_from']})" if time_domain.STUDIES_RUN_UNTIL_LIMIT_CYCLE and r.get("level_from") else ""
    return f"{r['spl_dba']:.1f} dB(A) at {r['sound']['distance_m']:g} m{level}"


def _run_length_text() -> str:
    """How long each case's time domain runs (the switch in cosim/analyses/time_domain.py)."""
    if time_domain.STUDIES_RUN_UNTIL_LIMIT_CYCLE:
        return "each run until its limit cycle (at most the scenario's time_domain.max_duration_s)"
    return "1 s simulated per case"


CURVING_COLUMNS = (("gamma1_pct", "gamma1 %"), ("gamma2_pct", "gamma2 %"), ("gamma6_per_m", "gamma6 1/m"),
                   ("N0_kN", "N kN"), ("a_mm", "a mm"), ("b_mm", "b mm"), ("delta_deg", "delta deg"),
                   ("wheel_ly_mm", "wheel ly mm"), ("wheel_lz_mm", "wheel lz mm"), ("rail_ly_mm", "rail ly mm"),
                   ("rail_lz_mm", "rail lz mm"))


def _curving_section(study: dict, folder: Path) -> list[str]:
    """Tables 7-1/7-2 side by side, from the curving runs of the bogie study."""
    import json

    lines = ["", "## Steady-state curving (Tables 7-1/7-2)", "",
             "Class 158, S1002 on UIC 60 at 1:20 (`scenarios/curving_*.yaml`, `cosim curving`), ours with the "
             "thesis' value in brackets, in the thesis' vehicle-dynamics sign. Our profiles are the nominal ones "
             "(the thesis used measured Class 158 profiles); docs/curving.md discusses the differences.", "",
             "| curve | mu0 | contact | " + " | ".join(h for _, h in CURVING_COLUMNS) + " |",
             "|---|---|---|" + "---|" * len(CURVING_COLUMNS)]
    for path in study.curve_paths:
        for mu in study.frictions:
            f = folder / "curving" / f"{Path(path).stem}_mu{mu:g}" / "summary.json"
            s = json.loads(f.read_text()) if f.exists() else None
            if not s or "contacts" not in s:
                lines.append(f"| {Path(path).stem} | {mu:g} | (curving failed) |" + " |" * len(CURVING_COLUMNS))
                continue
            th = s.get("thesis_tables_7_1_7_2") or {}
            c = s["curve"]
            for name, row in s["contacts"].items():
                t = th.get(name, {})
                cells = [f"{row[k]:.2f} ({t[k]:g})" if k in t else f"{row[k]:.2f}" for k, _ in CURVING_COLUMNS]
                lines.append(f"| R {c['radius_m']:g} m, {c['speed_m_s']:g} m/s | {mu:g} | {name} | "
                             + " | ".join(cells) + " |")
    return lines


SECTION_7_6 = ("squeal is prone to occur at the leading wheels of a bogie, mainly due to the large lateral "
               "steady-state creepage. The leading outer wheel in the flange contact has less possibility for squeal "
               "than the leading inner one. The trailing wheels with large longitudinal steady-state creepage may "
               "squeal if the dominant mode of self-excited vibration is at a high frequency mode. Both damping "
               "treatments and friction modification can be used to control the squeal, but will not always be "
               "effective.")


def _squeal_counts(table) -> dict:
    """{contact: [base cases, squealing]}."""
    counts = {}
    for e in table:
        if e["variant"] == "base":
            counts.setdefault(e["contact"], [0, 0])
            counts[e["contact"]][0] += 1
            counts[e["contact"]][1] += bool(e["squeal"])
    return counts


def _per_wheel(counts: dict) -> str:
    """_squeal_counts as text: "leading outer 0/8, leading inner 6/8, ..."."""
    return ", ".join(f"{k.replace('_', ' ')} {v[1]}/{v[0]}" for k, v in counts.items())


def _bogie_section(out_dir, figs: Path, scheduler=None, workers=None, quiet=False) -> list[str]:
    """Curving (Tables 7-1/7-2) and bogie squeal (Tables 7-4 to 7-6) of the shipped study."""

    study = load_bogie_squeal(SCEN / "bogie_squeal_class158.yaml")
    folder = Path(out_dir) / "bogie"
    s = run_bogie_squeal(study, folder, scheduler=scheduler, workers=workers, quiet=quiet)
    lines = _curving_section(study, folder)
    table = s["cases"]
    counts = _squeal_counts(table)
    md = tables_markdown(study, table).splitlines()
    lines += ["", "## Squeal of the four wheels of the leading bogie (Tables 7-4 to 7-6)", "",
              "`cosim bogie-squeal scenarios/bogie_squeal_class158.yaml` (docs/bogie-squeal.md): each contact of "
              "the curving solutions above as a squeal case (lambda 0.3, kappa 0.005, Section 7.3.1), stability "
              "and " + ("the time domain until the limit cycle" if time_domain.STUDIES_RUN_UNTIL_LIMIT_CYCLE else
                        "1 s of time domain") + ". The thesis' Tables 7-4, 7-5 and 7-6 and its bogie example "
              "(Section 7.3.2, "
              "Figures 7-1/7-2) are withheld from our copy: ours is reported without comment. The thesis' "
              f"summary (Section 7.6) says: \"{SECTION_7_6}\"", "",
              "Ours, base case: squeal in " + _per_wheel(counts) + " curve/friction cases.",
              f"{s['n_complete']}/{s['n_cases']} cases complete; {s['wall_time_s'] / 60:.1f} min for this report "
              "(complete cases are reused; `cosim bench --only bogie` times the base table from scratch).", ""]
    lines += [ln.replace("## ", "### ") for ln in md[2:]]
    for name in ("squeal_table.png", "bogie_example.png", "curving_comparison.png"):
        p = folder / name
        if p.exists():
            shutil.copy2(p, figs / f"bogie_{name}")
    lines += ["Plots: `validation/bogie_squeal_table.png` (the tables as colour maps), "
              "`validation/bogie_bogie_example.png` (Figures 7-1/7-2 for R 150 m, 10 m/s, mu0 0.3), "
              "`validation/bogie_curving_comparison.png` (Figure 3-21).", ""]
    # the same squeal analysis on the thesis' own contacts (Tables 7-1/7-2): which half moves an answer
    tab_study = load_bogie_squeal(SCEN / "bogie_squeal_class158.yaml", contacts_from="table")
    tab_study = dataclasses.replace(tab_study, variants=())
    tab_folder = Path(out_dir) / "bogie_table"
    st = run_bogie_squeal(tab_study, tab_folder, scheduler=scheduler, workers=workers, quiet=quiet)
    tab_counts = _squeal_counts(st["cases"])
    lines += ["", "## The same squeal analysis on the thesis' contacts (Tables 7-1/7-2 as input)", "",
              "`cosim bogie-squeal bogie_squeal_class158 --contacts-from table`: the creepages, N, a, b, delta and "
              "the contact positions of each wheel are taken from Tables 7-1/7-2 instead of from our curving; the "
              "squeal model, the wheel and rail and the criterion are the same. Where the two tables differ, the "
              "curving half moves the answer; where they agree but differ from the thesis, the squeal half does.", "",
              "Squeal per wheel position (base case, curve/friction cases): ours "
              + _per_wheel(counts) + "; on the thesis' contacts " + _per_wheel(tab_counts) + ".", ""]
    md_t = tables_markdown(tab_study, st["cases"]).splitlines()
    lines += [ln.replace("## ", "### ") for ln in md_t[2:]]
    lines += ["", "### Side by side (base case): our curving -> the thesis' contacts", "",
              "| curve | mu0 | " + " | ".join(c.replace("_", " ") for c in study.contacts) + " |",
              "|---|---|" + "---|" * len(study.contacts)]
    ours = {(e["curve_id"], e["friction"], e["contact"]): e for e in table if e["variant"] == "base"}
    theirs = {(e["curve_id"], e["friction"], e["contact"]): e for e in st["cases"] if e["variant"] == "base"}
    keys = list(dict.fromkeys((k[0], k[1]) for k in ours))
    for cid, mu in keys:
        lines.append(f"| {cid} | {mu:g} | " + " | ".join(
            f"{cell(ours.get((cid, mu, c)))} -> {cell(theirs.get((cid, mu, c)))}" for c in study.contacts) + " |")
    lines.append("")
    if (tab_folder / "squeal_table.png").exists():
        shutil.copy2(tab_folder / "squeal_table.png", figs / "bogie_table_squeal_table.png")
        lines += ["Plot: `validation/bogie_table_squeal_table.png` (the thesis' contacts).", ""]
    return lines + _hertz_section(out_dir, figs, study, ours, theirs, counts, tab_counts, scheduler, workers, quiet)


def _hertz_section(out_dir, figs: Path, study, ours: dict, theirs: dict, counts: dict, tab_counts: dict,
                   scheduler, workers, quiet) -> list[str]:
    """The base bogie study again with one Hertz ellipse per wheel (contact_model hertz), side by side with
    the non-Hertzian patches (the shipped study) and the thesis' contacts (issue 23, docs/contact-patches.md)."""
    h_study = load_bogie_squeal(SCEN / "bogie_squeal_class158_hertz.yaml")
    h_folder = Path(out_dir) / "bogie_hertz"
    sh = run_bogie_squeal(h_study, h_folder, scheduler=scheduler, workers=workers, quiet=quiet)
    hertz = {(e["curve_id"], e["friction"], e["contact"]): e for e in sh["cases"] if e["variant"] == "base"}
    h_counts = _squeal_counts(sh["cases"])
    curves = list(dict.fromkeys((k[0], k[1]) for k in ours))
    agree = {name: sum(bool(m.get((k[0], k[1], c), {}).get("squeal")) == bool(theirs.get((k[0], k[1], c), {})
                                                                               .get("squeal"))
                       for k in curves for c in study.contacts) for name, m in (("hertz", hertz), ("patches", ours))}
    lines = ["", "## The two contact models and the thesis' contacts side by side", "",
             "The study above takes each wheel's contact from the half-space patches on the S1002 / UIC 60 profiles "
             "(`contact_model: non_hertzian`, the default: two-point contact where tread and flange both touch; "
             "docs/contact-patches.md, \"Curving with the patches\"); each wheel's squeal contact is its patch of "
             "the largest normal force, as its equivalent ellipse; the wheel's most loaded other patch excites the "
             "wheel and the rail too, in the frequency domain and in the time domain whose level decides the "
             "verdict (docs/contact-patches.md, \"Two-point contact in the squeal model\"). "
             "`cosim bogie-squeal bogie_squeal_class158_hertz` is the same base case with one Hertz ellipse per "
             "wheel at the rigid contact point, the thesis' own contact model, which on new profiles is outside "
             "Hertz's assumptions at every contact.", "",
             f"Squeal per wheel position (base case): Hertz ellipses {_per_wheel(h_counts)}; non-Hertzian patches "
             f"{_per_wheel(counts)}; the thesis' contacts {_per_wheel(tab_counts)}. The same verdict as on the "
             f"thesis' contacts: Hertz {agree['hertz']}/{len(curves) * len(study.contacts)}, patches "
             f"{agree['patches']}/{len(curves) * len(study.contacts)}. "
             f"{sh['n_complete']}/{sh['n_cases']} Hertz cases complete.", "",
             "| curve | mu0 | " + " | ".join(c.replace("_", " ") for c in study.contacts) + " |",
             "|---|---|" + "---|" * len(study.contacts)]
    for cid, mu in curves:
        lines.append(f"| {cid} | {mu:g} | " + " | ".join(
            f"{cell(hertz.get((cid, mu, c)))} / {cell(ours.get((cid, mu, c)))} / {cell(theirs.get((cid, mu, c)))}"
            for c in study.contacts) + " |")
    lines += ["", "Each cell: Hertz ellipse / non-Hertzian patches / the thesis' contacts.", "",
              "The leading outer (flanging) wheel's contact per curve, Hertz -> non-Hertzian (main patch): ", ""]
    for cid, mu in curves:
        h, n = hertz.get((cid, mu, "leading_outer")), ours.get((cid, mu, "leading_outer"))
        if h and n and h.get("normal_load_N") and n.get("normal_load_N"):
            lines.append(f"- {cid}, mu0 {mu:g}: N {h['normal_load_N'] / 1e3:.1f} -> {n['normal_load_N'] / 1e3:.1f} kN, "
                         f"contact angle {h['contact_angle_deg']:.1f} -> {n['contact_angle_deg']:.1f} deg; "
                         f"{cell(h)} -> {cell(n)}")
    lines.append("")
    if (h_folder / "squeal_table.png").exists():
        shutil.copy2(h_folder / "squeal_table.png", figs / "bogie_hertz_squeal_table.png")
        lines += ["Plot: `validation/bogie_hertz_squeal_table.png`.", ""]
    return lines


def write_validation(doc_dir, out_dir, scheduler=None, workers=None, quiet=False, with_sensitivity=True) -> Path:
    """Run the cases into ``out_dir`` and write ``doc_dir/validation.md`` with its plots in
    ``doc_dir/validation/`` (``doc_dir = docs`` regenerates the checkout's docs/validation.md)."""
    doc_path = Path(doc_dir) / "validation.md"
    cases = validation_cases()
    sens = sensitivity_cases() if with_sensitivity else []
    kalker = kalker_cases(cases, sens)            # the other reading of Chapter 5's coefficients
    rows = execute(cases + sens + kalker, None, out_dir, ["stability", "run"], scheduler, workers, quiet)
    figs = Path(doc_path).parent / "validation"
    figs.mkdir(parents=True, exist_ok=True)
    lines = ["# Validation against the thesis", "",
             "Generated by `cosim report validation --out docs` (native blocks, RK4 at the default step, "
             f"{_run_length_text()}; the FMU runs give the same results to round-off, tests/test_fmus.py). For "
             "each case: what the "
             "thesis text states, with its section and figures, and what this model gives. Outcomes the thesis reports "
             "but our copy withholds are marked \"withheld\": ours is reported there without comment. Plots of each "
             "case are in `validation/` (`<case>_eigenloci.png` next to the thesis' modulus-of-eigenloci figure, "
             "`<case>_spectra.png` next to its spectra, `<case>_sound.png` next to its band levels).", "",
             "| case | thesis (section, figures) | thesis: stability | ours: stability (Nyquist; gain) | "
             "thesis: time domain | ours: time domain (dominant, state) | thesis: SPL | ours: SPL |",
             "|---|---|---|---|---|---|---|---|"]
    for c in cases:
        cid = c["id"]
        sec, t_stab, t_td, t_spl = THESIS.get(cid, ("", None, None, None))
        s, r = _load(out_dir, cid, "stability"), _load(out_dir, cid, "run")
        if rows.get(cid, {}).get("status") != "complete" and r is None:
            r = {"complete": False, "reason": rows.get(cid, {}).get("reason")}
        lines.append(f"| {cid} | {sec} | {t_stab or '-'} | {_stab_text(s)} | {t_td or '-'} | {_run_text(r)} | "
                     f"{t_spl or '-'} | {_spl_text(r)} |")
        for src, dst in (("stability/eigenloci_modulus.png", "eigenloci"), ("run/spectra.png", "spectra"),
                         ("run/sound_bands.png", "sound")):
            p = Path(out_dir) / "cases" / cid / src
            if p.exists():
                shutil.copy2(p, figs / f"{cid}_{dst}.png")
    lines += kalker_section(lambda cid, analysis: _load(out_dir, cid, analysis), cases, sens, THESIS, out_dir)
    if sens:
        lines += ["", "## What moves the answer", "",
                  "Each line changes one thing in one case (nothing is tuned to the thesis).", "",
                  "| case | change | stability (Nyquist) | time domain | SPL |", "|---|---|---|---|---|"]
        for b in SENSITIVITY_BASES:
            s, r = _load(out_dir, b, "stability"), _load(out_dir, b, "run")
            lines.append(f"| {b} | (as shipped) | {_stab_text(s)} | {_run_text(r)} | {_spl_text(r)} |")
            for c in [x for x in sens if x["of"] == b]:
                s, r = _load(out_dir, c["id"], "stability"), _load(out_dir, c["id"], "run")
                if r is None and rows.get(c["id"], {}).get("status") != "complete":
                    r = {"complete": False, "reason": rows.get(c["id"], {}).get("reason")}
                lines.append(f"| {b} | {c['label']} | {_stab_text(s)} | {_run_text(r)} | {_spl_text(r)} |")
    snd = sound_sensitivity(out_dir, cases)
    if snd:
        lines += ["", "## What moves the sound level", "",
                  "The same vibration (the stored time histories of the case), radiated differently: the web/tyre "
                  "mean-square axial velocity ratio (an assumption, Eq G.6), the radiation-ratio approximation "
                  "(components/acoustics/radiation.py) and the receiver. Shipped: Case 1 a point source at 7.5 m "
                  "without directivity (Section 5.7.2.3); the twin-disc rig 1 m from the contact, 30 deg to the disc "
                  "planes (60 deg from the axle, Section 6.2), with the dipole directivity of axial modes.", "",
                  "| case | change | SPL | SPL A-weighted |", "|---|---|---|---|"]
        lines += [f"| {c} | {label} | {db:.1f} dB | {dba:.1f} dB(A) at {dist:g} m |" for c, label, db, dba, dist in snd]
    lines += _bogie_section(out_dir, figs, scheduler, workers, quiet)
    lines += sound_file_section(out_dir)
    lines += ["", "## Notes", "",
              "- Material: Table 5-1 does not give G and nu; the scenarios use Table C-1's (79 GPa, 0.27), and "
              "Table C-1's Kalker coefficients (those of his table for a = 10 mm, b = 5 mm) with the ellipse a = b = "
              "5 mm: the reading the outcomes of Cases 2, 4 and 7 decide (\"Which Kalker coefficients Chapter 5 "
              "used\"). With his table for a = b = 5 mm the friction curve turns later and Cases 2 and 4 are "
              "stable. The bogie and twin-disc scenarios keep his table for their own ellipse.",
              "- Time step: the default 1e-5 s gives the same limit cycle as 5e-6 s (sensitivity table); 2e-5 s "
              "keeps the dominant mode but lowers the amplitude by about 5 %.",
              ("- Each time-domain run goes on until its limit cycle (`time_domain.until: limit_cycle`): the SPL "
               "column says whether its level is that of the limit cycle or of a vibration still growing (or "
               "decaying) when the run stopped." if time_domain.STUDIES_RUN_UNTIL_LIMIT_CYCLE else
               "- A time-domain run that has not reached its limit cycle within 1 s (slow growth) reports a low SPL: "
               "the growth rate is given; longer runs (`--duration`, or `--until limit_cycle`) show the saturated "
               "level."),
              "- Sound: radiation ratios are an approximation (components/acoustics/radiation.py), not Thompson & "
              "Jones' formulae (see \"What moves the sound level\"). The parametric and bogie cases are a point "
              "source at 7.5 m without directivity, as Section 5.7.2.3 defines them; the twin-disc receiver is where "
              "Section 6.2 put the sound level meter, 1 m away at 30 deg to the disc planes.",
              "- Curving creepages are the rigid-body velocity of the wheel at its contact point (docs/curving.md): "
              "the lateral creepage at a contact angle delta is -psi / cos(delta), not the OCR's -psi cos(delta), "
              "which makes the leading outer flange contact's 1.6 times larger at 37 deg; the longitudinal one uses "
              "the contact's own lateral position (the thesis' l0 is its approximation).",
              "- Bogie: on the Hertz path ‡ marks contacts outside Hertz or Kalker's table (docs/curving.md); on "
              "new S1002 / UIC 60 all are (nearly conformal flange roots; tread contacts beside the R80/R300 "
              "junction of the rail). The non-Hertzian path flags only what it cannot do (a patch wide against the "
              "profile's radius of curvature, docs/contact-patches.md). The leading outer wheel's squeal is decided "
              "by its contact patch (docs/bogie-squeal.md): the side-by-side section gives it per contact model.",
              ""]
    Path(doc_path).write_text("\n".join(lines))
    return Path(doc_path)


__all__ = ["W", "THESIS", "validation_cases", "SENSITIVITY", "SENSITIVITY_BASES", "sensitivity_cases",
           "SOUND_SENSITIVITY", "sound_sensitivity", "CURVING_COLUMNS", "SECTION_7_6", "write_validation"]
