"""The verdict of a bogie squeal study (thesis Table 7-4): per wheel of the leading bogie, whether it squeals,
and at what frequency, mode and level; the readable table of every case for the report.

The criterion is the studies' one (cosim/analyses/verdict.py): a wheel squeals when its time-domain run does
not decay and its SPL at 7.5 m exceeds the study's threshold. A wheel that does not squeal shows "-" for
frequency, mode and level (the dominant line of a decaying run is no squeal), with the reason beside it.
"""

from __future__ import annotations

from cosim.analyses.verdict import CRITERION_TEXT, case_verdict
from cosim.output.report import table as html_table

#: where the levels of the bogie's contact cases are taken (cosim/studies/bogie_cases.py)
RECEIVER = "at 7.5 m (point source)"
VERDICT_COLUMNS = ["wheel", "squeals", "frequency", "wheel mode", "direction", f"SPL {RECEIVER}", "why not / note"]


def _curve(e: dict) -> str:
    if "radius_m" not in e:
        return e["curve_id"]
    return f"R {e['radius_m']:g} m, {e['speed_m_s']:g} m/s, cant {e['cant_deg']:g} deg"


def _wheel(contact: str) -> str:
    return contact.replace("_", " ")


def bogie_verdict(table: list[dict], threshold_dba: float) -> dict:
    """The study's verdict ({squeal, text, criterion, table: {columns, rows}}) from its base cases: one row per
    wheel, with the curve and friction in front when the study has more than one curve x friction."""
    base = [e for e in table if e.get("variant") == "base"]
    curves = list(dict.fromkeys((_curve(e), e["friction"]) for e in base))
    several = len(curves) > 1
    rows, squealing = [], []
    for e in base:
        v = case_verdict(e, threshold_dba)
        row = [_wheel(e["contact"]), v["squeal"], v["frequency"], v["mode"], v["direction"], v["spl"], v["why"]]
        rows.append([_curve(e), f"{e['friction']:g}", *row] if several else row)
        if v["squeal"] == "yes":
            squealing.append(e)
    where = "" if several or not curves else f" on {curves[0][0]}, mu0 {curves[0][1]:g}"
    if squealing:
        names = ", ".join(dict.fromkeys(_wheel(e["contact"]) for e in squealing))
        text = f"SQUEAL at {len(squealing)} of {len(base)} wheel{'s' if len(base) != 1 else ''}{where}: {names}"
    elif any(case_verdict(e, threshold_dba)["squeal"] != "no" for e in base):
        text = f"no squeal found{where}, but not every wheel was analysed (see the table)"
    else:
        text = f"no squeal at any of the {len(base)} wheels{where}"
    columns = (["curve", "mu0"] if several else []) + VERDICT_COLUMNS
    return {"squeal": bool(squealing), "text": text, "criterion": CRITERION_TEXT.format(thr=threshold_dba),
            "table": {"columns": columns, "rows": rows}}


def verdict_text(verdict: dict) -> str:
    """The verdict as the console prints it: its line, then the table in aligned columns."""
    tab = verdict["table"]
    cells = [tab["columns"], *tab["rows"]]
    widths = [max(len(str(r[i])) for r in cells) for i in range(len(tab["columns"]))]
    lines = [verdict["text"]]
    lines += ["  " + "  ".join(str(c).ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in cells]
    return "\n".join(lines + [f"  ({verdict['criterion']})"])


def _gain(e: dict) -> str:
    g = e.get("stability.max_gain")
    if g is None:
        return "-"
    if not g:                       # no eigenlocus crosses the positive real axis
        return "no crossing"
    return f"{g:.3g} at {e['stability.max_gain_hz']:.0f} Hz {e.get('stability.max_gain_mode') or ''}".strip()


#: the columns of the report's cases table: (header, value of a case entry as text)
CASE_COLUMNS = (
    ("curve", lambda e, _v: _curve(e)), ("mu0", lambda e, _v: f"{e['friction']:g}"),
    ("wheel", lambda e, _v: _wheel(e["contact"])), ("variant", lambda e, _v: e["variant"]),
    ("unstable poles (Nyquist)", lambda e, _v: e.get("stability.nyquist_unstable_count")),
    ("largest loop gain", lambda e, _v: _gain(e)),
    ("response", lambda e, _v: e.get("run.response") or "-"),
    ("squeals", lambda _e, v: v["squeal"]), ("frequency", lambda _e, v: v["frequency"]),
    ("mode", lambda _e, v: v["mode"]), (f"SPL {RECEIVER}", lambda _e, v: v["spl"]),
)


def cases_html(table: list[dict], threshold_dba: float) -> str:
    """Every case of the study (variants included) as the report's table: readable headers with units."""
    rows = []
    for e in table:
        v = case_verdict(e, threshold_dba)
        rows.append(["-" if (x := get(e, v)) is None else x for _name, get in CASE_COLUMNS])
    return html_table(rows, [name for name, _get in CASE_COLUMNS])


__all__ = ["RECEIVER", "VERDICT_COLUMNS", "bogie_verdict", "verdict_text", "CASE_COLUMNS", "cases_html"]
