"""Which Kalker coefficients the thesis' Chapter 5 used (issue 26 item 1): the section of docs/validation.md.

The parametric cases of Table 5-1 ship with Table C-1's coefficients (scenarios/generators/
generate_thesis_scenarios.py, ``CHAPTER_5_KALKER``); the other reading, Kalker's table for the ellipse
Section 5.7.1 gives (a = b = 5 mm), is one extra run per case (``contact.creep_coefficients: null``), or the
sensitivity line of the same name where the validation report runs one.
"""

from __future__ import annotations

from pathlib import Path

#: the other reading: Kalker's table for the case's own ellipse (the default of a user scenario)
TABLE_LABEL = "Kalker's table for the actual ellipse"
TABLE_SET = {"contact.creep_coefficients": None}

def friction_curve(base, overrides: dict) -> dict:
    """Where the friction curve of a Chapter 5 case turns and how it slopes: for the lateral and the
    longitudinal creepage alone, the turning point (``cosim friction``'s) and d|mu|/dgamma at 0.005 (Cases 2, 4,
    6) and 0.02 (Cases 1, 3)."""
    import numpy as np

    from components.contact import friction_derivatives
    from cosim.analyses.friction_characteristic import characteristic_features
    from cosim.input.scenario import Scenario

    model = Scenario.load(base, overrides=overrides).contact_model()
    g = np.linspace(2e-4, 0.03, 150)
    out = {}
    for name, k in (("lateral", 1), ("longitudinal", 0)):
        creepages = np.zeros((len(g), 3))
        creepages[:, k] = g
        mu = np.array([model.mu(*c)[k] for c in creepages])
        slope = {}
        for at in (0.005, 0.02):
            c = np.zeros(3)
            c[k] = at
            d = friction_derivatives(model, c)
            slope[at] = float(np.sign(d.mu[k]) * d.d_mu_d_gamma[k, k])
        out[name] = {"turning_point": characteristic_features(g, mu)["turning_point"]["creepage"], "slope": slope}
    return out


def _curve_text(f: dict) -> str:
    lat, lon = f["lateral"], f["longitudinal"]
    return (f"turns at a creepage of {lat['turning_point']:.4f} laterally and {lon['turning_point']:.4f} "
            f"longitudinally; d|mu|/dgamma at 0.005 is {lat['slope'][0.005]:+.2f} (lateral) and "
            f"{lon['slope'][0.005]:+.2f} (longitudinal), at 0.02 {lat['slope'][0.02]:+.2f}")


def _case5_text(load, sens: list[dict]) -> str:
    """Case 5's lateral slope at its steady point and its wheel-only roots under either reading ('' without it)."""
    out = []
    for label, cid in (("Table C-1", "case05"), ("the table", table_reading_id("case05", sens))):
        s = load(cid, "stability")
        if s is None:
            return ""
        roots = [r["real_per_s"] for r in s["roots"]["wheel_only"]]
        out.append(f"{label}: d mu2/d gamma2 {s['steady_state']['d_mu_d_gamma'][1][1]:+.3f}, "
                   + (f"wheel-only roots up to {max(roots):.2g} 1/s" if roots else "no unstable wheel-only root"))
    return (" (" + "; ".join(out) + "; mu2 is negative here, so a falling |mu2| is a positive d mu2/d gamma2)")


def spectral_lines(f, amplitude, n: int = 3) -> list[float]:
    """The frequencies of the ``n`` largest local maxima of an amplitude spectrum, largest first."""
    a = amplitude
    peaks = [i for i in range(1, len(a) - 1) if a[i] > a[i - 1] and a[i] >= a[i + 1]]
    return [float(f[i]) for i in sorted(peaks, key=lambda i: -a[i])[:n]]


def _case2_text(out_dir) -> str:
    """Case 2's lateral lines, rail and wheel, in the last 0.5 s of its stored run ('' without it)."""
    import numpy as np

    from cosim.analyses.spectra import amplitude_spectrum

    npz = None if out_dir is None else Path(out_dir) / "cases" / "case02" / "run" / "time_histories.npz"
    if npz is None or not npz.exists():
        return ""
    z = np.load(npz)
    names = [str(x) for x in z["names"]]
    rail, wheel = (spectral_lines(*amplitude_spectrum(z["t"], z["y"][:, names.index(f"{body}.velocity_lateral")]))
                   for body in ("rail", "wheel"))
    return (" Case 2 with Table C-1's is a stick-slip like the thesis' (lines 3011-3015: \"a fundamental frequency "
            "at 140 Hz, corresponding to the (1,0) mode [...] The wheel response at the first two harmonics is also "
            "large; these correspond closely to the (0,0) mode and the (2,0) mode\"): the largest lines of the "
            "lateral velocity in the last 0.5 s are, for the rail, " + ", ".join(f"{x:.0f}" for x in rail)
            + " Hz, for the wheel " + ", ".join(f"{x:.0f}" for x in wheel) + " Hz (the (1,0), (0,0) and (2,0) "
            "modes are at 149, 273 and 418 Hz); the table's dominant line is the wheel's largest.")


def decision(table: dict, c1: dict, case5: str = "", case2: str = "") -> str:
    """The decision paragraph, with the friction curves of either reading (:func:`friction_curve`), Case 5's
    slope and roots (:func:`_case5_text`) and Case 2's lines (:func:`_case2_text`)."""
    return (
        "**Decision: Chapter 5 used the coefficients of Table C-1** (C11 5.2, C22 5.0, C23 2.7, C33 0.82, which "
        "are Kalker's table for a = 10 mm, b = 5 mm) with the ellipse a = b = 5 mm of Section 5.7.1; the "
        "parametric scenarios ship so (scenarios/generators/generate_thesis_scenarios.py, `CHAPTER_5_KALKER`). "
        "The text does not name Chapter 5's coefficients: Section 5.7.1 gives \"The semi-axes of the contact "
        "ellipse are a = b = 5 mm\" (OCR lines 2875-2876; Table 5-1's nominal parameters, line 2897) and nothing "
        "else of the contact; the only coefficients the thesis prints are Table C-1's (Appendix C, lines "
        "4842-4853, \"Parameters for non-dimensional friction force curves\", P = 42 kN, the load of Chapter 4, "
        "line 1701), which Chapter 2 uses for its FASTSIM curves (lines 603-605, 672). The outcomes decide it. "
        f"With Kalker's table for a = b = 5 mm the friction curve (mu0 0.3, lambda 0.3, kappa 0.005) "
        f"{_curve_text(table)}: 0.005, the creepage of Cases 2, 4 and 6, lies on its rising side, and Cases 2 "
        f"and 4 are stable. With Table C-1's it {_curve_text(c1)}: 0.005 lies past the turning point, on a "
        "falling slope steeper than at 0.02. The thesis says of Case 2 (Section 5.7.3.1, lines 3024-3026): \"the "
        "stability analysis suggests a greater instability (in mode (2,0)) than the higher creepage Case (1) "
        "[...] This is due to the higher slope of the friction curve close to the turning point\"; of Cases 3 "
        "and 4 (Section 5.7.3.2, lines 3038-3040): \"both with two unstable circumferential modes, (0,c) and "
        "(2,c) [...] also predicted in the roots of the closed loop of the wheel system\"; of Case 7 (Section "
        "5.7.3.4, lines 3078-3082): \"fewer unstable modes than Case (1) [...] The unstable (3,0) mode can still "
        "develop the large amplitude vibration, producing the squeal noise as loud as 92 dB(A), but it develops "
        "more slowly\"; and Section 5.7.6.2 (lines 3227-3228) calls small steady creepages \"close to the "
        "saturation zone\". In the table above Table C-1's coefficients agree with these statements in Cases 2, "
        "4 and 7 and Kalker's table for a = b = 5 mm does not; the other cases (the large creepages 0.02, past "
        "the turning point either way) answer the same with either to within what the columns show, but for one "
        "detail that goes the other way: Case 5's wheel-only roots. The thesis finds none unstable there (Section "
        "5.7.3.3, lines 3056-3058) and says that the longitudinal creepage 0.005 can \"even remove the falling "
        "tendency at the steady-state point\" (lines 3048-3049); with Kalker's table for a = b = 5 mm it does, "
        "with Table C-1's a slight falling slope is left" + case5 + ". That margin is small against Cases 2 and 4 "
        "(stable against unstable, slopes of several units) and Case 7 (7 against 3 unstable modes); we read it "
        "as the weaker evidence. Not "
        "decided by this (docs/mode-competition.md explains both): Case 6, stable by the thesis' Nyquist and "
        "unstable at (0,c) in ours with either reading, and Case 8's dominant mode." + case2 + " The bogie study "
        "(scenarios/bogie_squeal_class158*.yaml, Chapter 7) and the twin-disc rig (scenarios/twin_disc_*.yaml, "
        "Chapter 6) keep Kalker's table for their own ellipse (from the curving; from Hertz at 2.2 kN): their "
        "chapters give or imply each contact's ellipse (Tables 7-1/7-2; the discs of Section 6.2) and no "
        "coefficients, and no outcome of theirs was found to ask for Table C-1's (the bogie's Tables 7-4 to 7-6 are "
        "withheld from our copy; the twin-disc rig was not tried with them). A user scenario does the same unless it "
        "sets `contact.creep_coefficients`.")


def kalker_cases(cases: list[dict], sens: list[dict]) -> list[dict]:
    """One run per Chapter 5 case with Kalker's table for the actual ellipse, except where a sensitivity line of
    the report is that run already (the same overrides)."""
    have = {c["of"] for c in sens if c["label"] == TABLE_LABEL}
    return [{"id": f"kalker_table_{c['id']}", "base": c["base"], "of": c["id"], "set": {**c["set"], **TABLE_SET}}
            for c in cases if c["id"].startswith("case") and c["id"] not in have]


def table_reading_id(cid: str, sens: list[dict]) -> str:
    """The case id whose folder holds ``cid`` with Kalker's table for the actual ellipse."""
    for c in sens:
        if c["of"] == cid and c["label"] == TABLE_LABEL:
            return c["id"]
    return f"kalker_table_{cid}"


def reading_text(s: dict | None, r: dict | None) -> str:
    """A case under one reading: unstable modes and the largest loop gain; the time domain; the SPL."""
    if s is None or r is None:
        return "failed"
    u = s["unstable"]
    if u:
        m = max(u, key=lambda x: x["loop_gain"])
        stab = f"{len(u)} unstable ({', '.join(x['mode'] for x in u)}), max gain {m['mode']} {m['loop_gain']:.3g}"
    else:
        stab = "stable" + (f" (max gain {s['max_gain']['mode']} {s['max_gain']['loop_gain']:.2g})"
                           if s.get("max_gain") else "")
    stab += f", wheel-only roots {s['unstable_root_count']['wheel_only']}"
    if not r.get("complete", True) or r.get("dominant_frequency_hz") is None:
        return f"{stab}; time domain: {r.get('reason') or r.get('response')}"
    state = r.get("response", "")
    if state == "growing":
        state = f"growing ({r['growth_rate_per_s']:.3g} 1/s)"
    spl = f"; {r['spl_dba']:.1f} dB(A)" if r.get("spl_dba") is not None else ""
    return f"{stab}; {r['dominant_frequency_hz']:.0f} Hz {r['dominant_mode']} ({r['dominant_direction']}), {state}{spl}"


def kalker_section(load, cases: list[dict], sens: list[dict], thesis: dict, out_dir=None) -> list[str]:
    """The section's lines: per Chapter 5 case the thesis' statement and ours with either reading, and the
    decision. ``load(case_id, analysis)``: a case's summary or None; ``cases``: the report's, each with
    ``base`` and ``set``; ``out_dir``: the report's results, for Case 2's spectra."""
    lines = ["", "## Which Kalker coefficients Chapter 5 used", "",
             "Each case of Table 5-1 twice: with Kalker's table for the actual ellipse, a = b = 5 mm (C11 4.19, "
             "C22 3.69, C23 1.48, C33 1.19), and with Table C-1's coefficients (C11 5.2, C22 5.0, C23 2.7, C33 0.82; "
             "as shipped). Ours: unstable modes and the largest loop gain; the time domain's dominant line and state; "
             "the SPL. The thesis' statements are those of the first table; the wheel-only roots are the unstable "
             "roots of the reduced loop of Section 5.5 (rigid rail, the dominant direction only).", "",
             "| case | thesis: stability; time domain; SPL | ours, Kalker's table for a = b = 5 mm | "
             "ours, Table C-1 (shipped) |",
             "|---|---|---|---|"]
    for c in cases:
        cid = c["id"]
        if not cid.startswith("case"):
            continue
        _, t_stab, t_td, t_spl = thesis.get(cid, ("", None, None, None))
        said = "; ".join(x or "-" for x in (t_stab, t_td, t_spl))
        other = table_reading_id(cid, sens)
        lines.append(f"| {cid} | {said} | {reading_text(load(other, 'stability'), load(other, 'run'))} | "
                     f"{reading_text(load(cid, 'stability'), load(cid, 'run'))} |")
    first = next(c for c in cases if c["id"].startswith("case"))
    table = friction_curve(first["base"], {**first["set"], **TABLE_SET})
    return lines + ["", decision(table, friction_curve(first["base"], first["set"]), _case5_text(load, sens),
                                 _case2_text(out_dir))]


__all__ = ["TABLE_LABEL", "TABLE_SET", "friction_curve", "spectral_lines", "decision", "kalker_cases",
           "table_reading_id", "reading_text", "kalker_section"]
