"""`cosim mitigate`'s second threshold: where the lever stops audible squeal (docs/mitigation.md).

Linear stability asks every mode to be stable; the studies call a contact squealing only when its
time-domain run does not decay and its A-weighted SPL at the receiver exceeds the squeal threshold
(cosim/analyses/verdict.py). A mode that stays unstable may be an 80 Hz axle mode at 47 dB(A): not
squeal. So the lever's "no audible squeal" threshold comes from time-domain runs (native blocks):

1. a run at the scenario's own value: if it does not squeal, nothing is needed;
2. a run at a quiet end: the stable side of the linear-stability threshold (a linearly stable contact
   decays), or, where the lever never stabilises every mode, the value with the smallest largest loop
   gain (the flexible modes' stable side when they have a threshold);
3. a run is quiet when it does not squeal by that criterion and is not still growing at its end (its
   envelope growing by more than 10 % over the run's second half: its SPL is a transient's, a lower
   bound of its limit cycle's, so it is not taken as quiet, and the summary lists it); if the quiet end
   is not quiet, the lever does not stop audible squeal in its range (the SPL there is
   given); otherwise the bracket [scenario's value, quiet end] is bisected by runs (in the lever's own
   coordinate) until it is narrower than SQUEAL_TOLERANCE of its value or MAX_BISECTION_RUNS more runs
   were made, after the runs already made inside it (the time-domain check's, 10 % either side of the
   linear threshold) have narrowed it. The threshold is the bracket's midpoint, the bracket with its two
   runs is reported.

A run is about 15 s (1 s of a Class 158 wheel at 10 us steps): the bisection is coarse on purpose and
finds one change of the criterion, the one between the scenario's value and the quiet end.
"""

from __future__ import annotations

import math
from pathlib import Path

from cosim.studies.criteria import CRITERION_TEXT, DEFAULT_SQUEAL_THRESHOLD_DBA, run_squeals

#: relative width of the final bracket of the audible-squeal threshold
SQUEAL_TOLERANCE = 0.02
#: at most this many bisection runs beyond the two ends
MAX_BISECTION_RUNS = 4

#: a run still grows when its envelope grows by more than 10 % over its second half (where the growth rate
#: is fitted): its SPL is then a transient's, whatever the classifier calls it (a slowly growing vibration
#: can pass its steady-amplitude test)
STILL_GROWING_LOG = math.log(1.1)

#: how a named lever is said in a sentence
LEVER_WORDS = {"damping": "damping factor", "falling_ratio": "falling ratio", "friction": "mu0"}


def boundary_text(lever_name: str, path: str, value: float, stable_side: str, what: str = "stable") -> str:
    """The boundary worded by its direction: 'stable below falling ratio 0.0222'."""
    return f"{what} {stable_side} {LEVER_WORDS.get(lever_name, path)} {value:.3g}"


class RunCache:
    """Time-domain runs of the scenario at lever values, each once, into ``out_dir/time_domain_<tag>/``;
    each judged by the criterion at ``threshold_dba``. ``runs`` (as those of another cache) are reused. The
    runs with a tag (the scenario's value, either side of the threshold, the quiet end) have their plots
    when ``plots``; the bisection's runs none (the plots are most of a short run's time). ``scenario_at``:
    value -> scenario (default: the field ``path`` set to the value)."""

    def __init__(self, scenario, path: str, out_dir, threshold_dba: float = DEFAULT_SQUEAL_THRESHOLD_DBA,
                 quiet: bool = True, runs: dict | None = None, plots: bool = True, scenario_at=None):
        self.scenario, self.path, self.out_dir, self.quiet = scenario, path, Path(out_dir), quiet
        self.scenario_at = scenario_at or (lambda v: scenario.with_overrides({path: v}))
        self.plots = plots
        self.threshold_dba = threshold_dba
        self.raw: dict = runs if runs is not None else {}
        self.runs: dict = {}                 # the runs this cache was asked for, judged

    def run(self, value: float, tag: str | None = None) -> dict:
        key = float(value)
        if key not in self.raw:
            from cosim.analyses.time_domain import run_time_domain

            folder = self.out_dir / f"time_domain_{tag or f'{len(self.raw):02d}'}"
            sc = self.scenario_at(key)
            s = run_time_domain(sc, folder, blocks="native", quiet=self.quiet, write_sound=False,
                                plots=self.plots and tag is not None)
            self.raw[key] = {"value": key, "folder": folder.name, "response": s.get("response"),
                             "stable": s.get("stable"), "dominant_frequency_hz": s.get("dominant_frequency_hz"),
                             "dominant_mode": s.get("dominant_mode"), "spl_dba": s.get("spl_dba"),
                             "growth_rate_per_s": s.get("growth_rate_per_s"),
                             "duration_s": s.get("duration_s") or sc.time_domain.duration_s}
        r = dict(self.raw[key])
        r["squeals"] = run_squeals(r["spl_dba"], r["stable"], self.threshold_dba)
        g = r["growth_rate_per_s"]
        r["still_growing"] = bool(not r["stable"] and (r["response"] == "growing" or (
            g is not None and g * 0.5 * r["duration_s"] > STILL_GROWING_LOG)))
        r["quiet"] = r["squeals"] is False and not r["still_growing"]
        self.runs[key] = r
        return r


def quiet_end(m, margin: float) -> float:
    """Where the lever should be quiet: the stable side of the linear threshold (``margin`` beyond it), or,
    the lever never stabilising every mode, the flexible modes' stable side or the least-gain value."""
    b = m.threshold or m.flexible_threshold
    if b is not None:
        v = b.value * (1 + margin) if b.stable_side == "above" else b.value * (1 - margin)
        if b.value == 0.0:
            v = margin * (m.lever.high - m.lever.low) * (1 if b.stable_side == "above" else -1)
        return min(max(v, m.lever.low), m.lever.high)
    return m.least_gain().value


def find_squeal_threshold(m, cache: RunCache, margin: float) -> dict:
    """The "no audible squeal" threshold of a Mitigation ``m`` (module docstring), as a summary section."""
    lv = m.lever
    out = {"criterion": CRITERION_TEXT.format(thr=cache.threshold_dba), "threshold_dBA": cache.threshold_dba,
           "method": f"time-domain runs (native blocks): the scenario's value, a quiet end, then bisection to "
                     f"{SQUEAL_TOLERANCE:g} of the value or {MAX_BISECTION_RUNS} more runs",
           "threshold": None, "quiet_side": None, "text": None, "squeals_at_current": None,
           "squeals_over_range": False, "bracket": None,
           "quiet_means": "decays, or neither louder than the threshold nor still growing at the run's end (its "
                          "envelope more than 10 % up over the run's second half)"}
    if m.current.stable:
        out.update(squeals_at_current=False, text="no audible squeal: linearly stable at the scenario's value")
        out["runs"] = []
        return out
    cur = cache.run(m.current_value, "current")
    out["squeals_at_current"] = cur["squeals"]
    if cur["quiet"]:
        out["text"] = (f"no audible squeal at the scenario's value ({_run_words(cur)}, "
                       f"threshold {cache.threshold_dba:g} dB(A))")
    else:
        q = cache.run(quiet_end(m, margin), "quiet_end")
        if not q["quiet"]:
            out["squeals_over_range"] = True
            what = "audible squeal" if q["squeals"] else "squeal not ruled out (still growing)"
            out["text"] = (f"{what} over the whole range: at {LEVER_WORDS.get(lv.name, lv.path)} "
                           f"{q['value']:.4g}, the quietest end, {_run_words(q)}")
        else:
            loud, calm = _narrowed(cache, cur, q)
            for _ in range(MAX_BISECTION_RUNS):
                if abs(calm["value"] - loud["value"]) <= SQUEAL_TOLERANCE * max(abs(calm["value"]), abs(loud["value"])):
                    break
                r = cache.run(lv.midpoint(loud["value"], calm["value"]))
                if not r["quiet"]:
                    loud = r
                else:
                    calm = r
            side = "above" if calm["value"] > loud["value"] else "below"
            value = lv.midpoint(loud["value"], calm["value"])
            out.update(threshold=value, quiet_side=side, bracket={"not_quiet": loud, "quiet": calm},
                       text=(boundary_text(lv.name, lv.path, value, side, "no audible squeal")
                             + f" (at {loud['value']:.4g}: {_run_words(loud)}; at {calm['value']:.4g}: "
                               f"{_run_words(calm)})"))
    out["runs"] = sorted(cache.runs.values(), key=lambda r: r["value"])
    out["still_growing_not_quiet"] = [r["value"] for r in out["runs"] if r["still_growing"] and not r["squeals"]]
    return out


def _narrowed(cache: RunCache, loud: dict, calm: dict) -> tuple[dict, dict]:
    """The bracket [loud, calm] narrowed by the runs already made inside it (the time-domain check's), taken
    from the loud end: the first quiet one is the new quiet end, the one before it the loud end."""
    lo, hi = sorted((loud["value"], calm["value"]))
    inside = sorted((v for v in cache.raw if lo < v < hi), key=lambda v: abs(v - loud["value"]))
    for v in inside:
        r = cache.run(v)
        if r["quiet"]:
            return loud, r
        loud = r
    return loud, calm


def _run_words(r: dict) -> str:
    spl = "no SPL" if r.get("spl_dba") is None else f"{r['spl_dba']:.0f} dB(A)"
    f = r.get("dominant_frequency_hz")
    at = "" if f is None else f", {r.get('dominant_mode') or 'mode'} {f:.0f} Hz"
    end = " at the run's end, still growing" if r.get("still_growing") else ""
    return f"{r.get('response')}{at}, {spl}{end}"


__all__ = ["STILL_GROWING_LOG", "SQUEAL_TOLERANCE", "MAX_BISECTION_RUNS", "LEVER_WORDS", "boundary_text", "RunCache",
           "quiet_end", "find_squeal_threshold"]
