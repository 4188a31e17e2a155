"""`mitigation: true` in a network study (issue 28 item 1; docs/network.md, "What stops it"): per squealing
curve, how far each lever of `cosim mitigate` (docs/mitigation.md) must move to stop it.

After the network's bogie study, every wheel case that squeals (base variant) becomes a mitigation case: the
threshold finder of cosim/studies/mitigation.py (scan, then bisection; frequency domain: every mode stable by the
generalised Nyquist count, the full closed-loop roots agreeing) on the same contact scenario, one Dask task each,
for each lever of ``mitigation_levers`` (damping: the wheel's damping factor; falling_ratio: a friction modifier's
falling ratio; friction: a lower mu0, its curving re-solved at each value). The curvings are the network's own,
reused from ``OUT/bogie/curving``; the cases go to ``OUT/mitigation/<lever>/``.

A curve is stopped by a lever value that makes every one of its squealing cases stable: the largest threshold of
a lever that stabilises above it (damping), the smallest of one that stabilises below it (falling ratio, mu0). A
case the lever does not stabilise within its range leaves the curve "not in range". The thresholds are those of
linear stability (all modes): at least what stops the audible squeal, which the time-domain check of `cosim
mitigate` finds per contact (not run here: ``confirm`` off).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from cosim.studies.bogie_squeal import plan, study_curvings
from cosim.studies.executor import execute
from cosim.studies.mitigation import lever as make_lever


def squealing_case_ids(rows: list[dict]) -> list[str]:
    """The bogie case ids of the network's wheel cases that squeal, each once, in order."""
    return list(dict.fromkeys(r["case_id"] for r in rows if r["squeal"] is True and r["case_id"]))


def run_network_mitigation(study, bogie, rows: list[dict], out: Path, client, quiet: bool = False) -> dict:
    """{lever: {case_id: row}} of the mitigation cases of the squealing wheel cases ``rows`` (cases.csv's rows)
    of the network ``study`` whose bogie study ``bogie`` ran into ``out / "bogie"``, on the study's Dask
    ``client``."""
    ids = set(squealing_case_ids(rows))
    if not ids:
        return {name: {} for name in study.mitigation_levers}
    base = dataclasses.replace(bogie, variants=())
    result = {}
    curvings = study_curvings(base, out / "bogie", client, quiet=True)     # complete: read, not solved
    cases, _meta = plan(base, curvings, out / "mitigation")
    cases = [c for c in cases if c["id"] in ids]
    for name in study.mitigation_levers:
        lv = make_lever(name, 1.0)
        if not quiet:
            print(f"{study.title}: the {name} threshold of {len(cases)} squealing wheel case(s)", flush=True)
        result[name] = execute(cases, None, out / "mitigation" / name, ["mitigate"], quiet=quiet, client=client,
                               outputs="full", options={"mitigate": {
                                   "lever": name, "range": [lv.low, lv.high], "confirm": False,
                                   "squeal_threshold_dBA": study.squeal.squeal_threshold_dBA}})
    return result


def curve_stops(rows: list[dict], mitigations: dict) -> dict:
    """{curve_id: {lever: {"value", "text"}}}: the lever value that stops each squealing curve (module doc)."""
    out = {}
    for name, by_case in mitigations.items():
        curves = {}
        for r in rows:
            if r["squeal"] is True and r["case_id"] in by_case:
                curves.setdefault(r["curve_id"], {})[r["case_id"]] = by_case[r["case_id"]]
        for curve_id, cases in curves.items():
            out.setdefault(curve_id, {})[name] = _stop(list(cases.values()))
    return out


def _stop(cases: list[dict]) -> dict:
    """What stops every one of a curve's squealing cases (their mitigation rows). A case whose rigid or axle
    modes stay unstable (the damping lever treats the flexible modes) counts with its flexible modes' threshold,
    the squeal modes', and the text says so."""
    if any(c.get("status") != "complete" for c in cases):
        return {"value": None, "text": "failed"}
    needed = [c for c in cases if not c.get("mitigate.current_stable")]
    if not needed:                          # unstable in the time domain only: linearly stable already
        return {"value": None, "text": "stable already (linear)"}
    values, sides, flexible = [], set(), False
    for c in needed:
        if c.get("mitigate.threshold") is not None:
            values.append(c["mitigate.threshold"])
            sides.add(c.get("mitigate.stable_side"))
        elif c.get("mitigate.flexible_threshold") is not None:
            values.append(c["mitigate.flexible_threshold"])
            sides.add(c.get("mitigate.flexible_stable_side"))
            flexible = True
        else:
            return {"value": None, "text": "not in range"}
    note = " (flexible modes; rigid or axle modes stay unstable)" if flexible else ""
    if sides == {"above"}:
        return {"value": max(values), "text": f"above {max(values):.3g}{note}"}
    if sides == {"below"}:
        return {"value": min(values), "text": f"below {min(values):.3g}{note}"}
    return {"value": None, "text": "no single value (the cases stabilise on different sides)"}


__all__ = ["squealing_case_ids", "run_network_mitigation", "curve_stops"]
