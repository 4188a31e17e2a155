"""When a case squeals, and the one-line answer of each command (thesis Table 7-4, Section 7.3.2).

The criterion (the one of every study and command): a case with a time-domain run squeals when its
A-weighted SPL at the receiver exceeds the threshold and its vibration does not decay (its response is
not "decaying", cosim/analyses/response.py); a case with only the frequency domain squeals when the
generalised Nyquist count finds unstable closed-loop poles. The default threshold is the input
layer's (cosim.input.bogie.DEFAULT_SQUEAL_THRESHOLD_DBA, 80 dB(A) at 7.5 m), which study files can
change. cosim/studies/criteria.py re-exports it for the studies.

The verdicts are written into the summaries (``"verdict": {"squeal", "text", "criterion"}``), so that
the console, report.html and a user's script read one answer.
"""

from __future__ import annotations

import math

from cosim.input.bogie import DEFAULT_SQUEAL_THRESHOLD_DBA
from cosim.output.report import receiver_text

#: the criterion in words (for summaries and reports)
CRITERION_TEXT = "a time-domain run squeals when it does not decay and its SPL at the receiver exceeds {thr:g} dB(A)"


def undecided(spl_dba: float | None, response: str | None, growth_rate_per_s: float | None, horizon_s: float | None,
              threshold_dba: float = DEFAULT_SQUEAL_THRESHOLD_DBA) -> bool:
    """A run still growing at its end, below the threshold, that would pass it if it went on growing as fast for
    another ``horizon_s`` (its own length, ``max_duration_s`` or ``duration_s``): its level is no answer either way.
    The linear growth bounds the growth of a self-excited mode (the friction's saturation only slows it), so one
    that would stay below the threshold even so does not squeal within twice the run's horizon. A growth rate or a
    horizon not known: undecided."""
    if response != "growing" or spl_dba is None or spl_dba > threshold_dba:
        return False
    if growth_rate_per_s is None or horizon_s is None:
        return True
    return spl_dba + 20.0 * math.log10(math.e) * max(growth_rate_per_s, 0.0) * horizon_s > threshold_dba


def run_squeals(spl_dba: float | None, decays: bool | None,
                threshold_dba: float = DEFAULT_SQUEAL_THRESHOLD_DBA, still_open: bool = False) -> bool | None:
    """A time-domain run squeals: it does not decay (its ``stable`` classification) and its A-weighted SPL
    exceeds ``threshold_dba``; None without an SPL, and None for a run ``still_open`` below the threshold (one
    still growing that may pass it: ``undecided``)."""
    if spl_dba is None:
        return None
    if spl_dba > threshold_dba and not decays:
        return True
    return None if still_open else False


def squeals(row: dict, threshold_dba: float = DEFAULT_SQUEAL_THRESHOLD_DBA) -> bool | None:
    """True / False for a complete case (a results row with ``run.spl_dba``, ``run.stable`` or
    ``stability.nyquist_unstable_count``), None when it is not complete or has neither, or its run is
    ``run.undecided`` (still growing below the threshold, fast enough to pass it)."""
    if row.get("status") != "complete":
        return None
    if row.get("run.spl_dba") is not None:
        return run_squeals(row["run.spl_dba"], row.get("run.stable"), threshold_dba, bool(row.get("run.undecided")))
    if row.get("stability.nyquist_unstable_count") is not None:
        return bool(row["stability.nyquist_unstable_count"] > 0)
    return None


def squeal_text(frequency_hz: float, mode: str | None, direction: str | None, spl_dba: float,
                receiver: str) -> str:
    """'1100 Hz, wheel mode (3,0), lateral, 98.8 dB(A) at 7.5 m (point source)'."""
    parts = [f"{frequency_hz:.0f} Hz"] + ([f"wheel mode {mode}"] if mode else []) + ([direction] if direction else [])
    return ", ".join(parts + [f"{spl_dba:.1f} dB(A) {receiver}"])


def run_verdict(summary: dict, threshold_dba: float = DEFAULT_SQUEAL_THRESHOLD_DBA) -> dict:
    """The verdict of a time-domain run's summary: {squeal: True / False / None, text, criterion}."""
    s = summary
    spl, decays, response = s.get("spl_dba"), s.get("stable"), s.get("response")
    horizon = s.get("max_duration_s") or s.get("duration_s")
    open_ = undecided(spl, response, s.get("growth_rate_per_s"), horizon, threshold_dba)
    squeal = run_squeals(spl, decays, threshold_dba, open_)
    receiver = receiver_text(s.get("sound") or {})
    level_from = s.get("level_from") or response or "not analysed"
    if response == "diverged":
        squeal, text = None, f"no verdict: the run {level_from} (a divergence, not a level)"
    elif spl is None:
        text = "no verdict: the run is too short to give a sound level"
    elif squeal:
        text = "SQUEAL: " + squeal_text(s["dominant_frequency_hz"], s.get("dominant_mode"),
                                        s.get("dominant_direction"), spl, receiver)
        if response != "limit cycle":           # the level is not that of a saturated vibration: say so
            text += f"; {level_from}"
    elif decays:
        text = "no squeal: the vibration decays (stable)"
    elif open_:
        text = (f"no verdict yet: {level_from}, {spl:.1f} dB(A) {receiver}, below the {threshold_dba:g} dB(A) "
                "threshold so far (a longer run tells: --until limit_cycle, or a longer time_domain.max_duration_s)")
    elif response == "growing":
        text = (f"no squeal: {level_from}, but at {spl:.1f} dB(A) {receiver}: growing as fast for another "
                f"{horizon:g} s it would stay below the {threshold_dba:g} dB(A) threshold")
    else:
        text = (f"no squeal: the vibration does not decay ({level_from}) but stays at {spl:.1f} dB(A) {receiver}, "
                f"not above the {threshold_dba:g} dB(A) threshold")
    return {"squeal": squeal, "text": text, "criterion": CRITERION_TEXT.format(thr=threshold_dba),
            "undecided": bool(open_)}


def _mode(entry: dict) -> str:
    return f"{entry['frequency_hz']:.0f} Hz {entry.get('mode') or ''}".strip()


def stability_verdict(summary: dict) -> dict:
    """The verdict of a stability summary: the unstable modes (eigenlocus crossings beyond 1) and the largest
    loop gain; unstable when the generalised Nyquist count finds unstable poles (the studies' criterion)."""
    s = summary
    n = s["nyquist_unstable_count"]
    mg = s.get("max_gain") or {}
    if mg.get("loop_gain"):
        largest = f"largest loop gain {mg['loop_gain']:.3g} at {_mode(mg)}"
    else:
        largest = "no eigenlocus crosses the positive real axis"
    modes = ", ".join(f"{u.get('mode') or '?'} {u['frequency_hz']:.0f} Hz" for u in s["unstable"])
    k = len(s["unstable"])
    poles = f"generalised Nyquist: {n} unstable closed-loop pole{'s' if n != 1 else ''}"
    if n > 0:
        what = (f"{k} unstable mode{'s' if k != 1 else ''}, {modes}" if k
                else "no eigenlocus crosses beyond 1 in the frequency range")
        text = f"UNSTABLE: {what}; {largest}; {poles}"
    elif modes:
        text = f"stable ({poles}), though eigenloci cross beyond 1 at {modes}; {largest}"
    else:
        text = f"stable: no unstable mode; {largest}; {poles}"
    return {"squeal": n > 0, "text": text,
            "criterion": "unstable when the generalised Nyquist count finds unstable closed-loop poles"}


def case_verdict(row: dict, threshold_dba: float = DEFAULT_SQUEAL_THRESHOLD_DBA) -> dict:
    """One case of a study (a results row, ``run.*`` / ``stability.*``) as a verdict row: squeal "yes" / "no" /
    "failed", and the frequency, mode, direction and SPL of a squeal ("-" for a case that does not squeal:
    the dominant line of a decaying run is no squeal frequency), with the reason of a "no"."""
    empty = {"frequency": "-", "mode": "-", "direction": "-", "spl": "-"}
    if row.get("status") != "complete":
        return {"squeal": "failed", **empty, "why": str(row.get("reason") or "not run")}
    sq = squeals(row, threshold_dba)
    spl = row.get("run.spl_dba")
    if sq is None:
        if spl is not None and row.get("run.undecided"):
            return {"squeal": "?", **empty, "why": f"still growing at the run's end, {spl:.0f} dB(A), below "
                                                   f"{threshold_dba:g} so far"}
        return {"squeal": "?", **empty, "why": "no time-domain level"}
    if spl is None:                                 # frequency domain only
        why = f"{row['stability.nyquist_unstable_count']} unstable closed-loop poles"
        if row.get("run.skipped"):
            why = f"stable ({why}); time domain skipped"
        return {"squeal": "yes" if sq else "no", **empty, "why": why}
    if sq:
        return {"squeal": "yes", "frequency": f"{row['run.dominant_frequency_hz']:.0f} Hz",
                "mode": row.get("run.dominant_mode") or "-", "direction": row.get("run.dominant_direction") or "-",
                "spl": f"{spl:.1f} dB(A)", "why": "" if row.get("run.response") == "limit cycle"
                else str(row.get("run.response") or "")}
    if row.get("run.stable"):
        return {"squeal": "no", **empty, "why": "decays (stable)"}
    return {"squeal": "no", **empty, "why": f"{row.get('run.response') or 'not decaying'}, {spl:.0f} dB(A), "
                                            f"not above {threshold_dba:g}"}


__all__ = ["DEFAULT_SQUEAL_THRESHOLD_DBA", "CRITERION_TEXT", "undecided", "run_squeals", "squeals", "squeal_text",
           "run_verdict", "stability_verdict", "case_verdict"]
