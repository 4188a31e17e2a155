"""What a time-domain run did: decaying, limit cycle, growing, sustained or intermittent.

The classification reads the RMS envelope of the wheel's lateral velocity, one value per window of
the limit-cycle detector (``LimitCycleDetector.history``), over the second half of the run (the first
half holds the response to the pulse, often dominated by well-damped low modes):

* limit cycle: a detector found a steady amplitude (consecutive window RMS within its tolerance);
* decaying: the envelope has died out (below DIED_OUT of its largest value, where round-off wobbles
  are no bursts), or it falls through the second half (negative growth rate, no window above
  NO_BURST x the one at mid-run) by DECAY_DROP or more of its mid-run value;
* growing: positive growth rate, ending within NO_BURST of its largest value;
* sustained: within a factor SUSTAINED_BAND over the second half without settling to the detector's
  tolerance (a modulated limit cycle);
* intermittent otherwise (bursts, beating);
* diverged, before all of these, when the run was stopped by a divergence or the envelope is not
  finite (an overflowed window has an RMS of inf or NaN: no envelope that died out).

Only "decaying" counts as stable (cosim/analyses/verdict.py); a diverged run is never stable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the envelope has died out below this fraction of its largest value
DIED_OUT = 1e-3
#: a decaying envelope ends at most (1 - DECAY_DROP) of its mid-run value
DECAY_DROP = 0.2
#: no window of a decaying (or at the end of a growing) envelope above this factor of the reference
NO_BURST = 1.05
#: a sustained envelope stays within this factor over the second half
SUSTAINED_BAND = 2.0

RESPONSES = ("limit cycle", "decaying", "growing", "sustained", "intermittent", "diverged")


@dataclass(frozen=True)
class Response:
    kind: str                        # one of RESPONSES
    growth_rate_per_s: float | None  # of the RMS envelope over the second half (log-linear fit)

    @property
    def stable(self) -> bool:
        return self.kind == "decaying"


def envelope_growth_rate(envelope: np.ndarray, window_s: float) -> float | None:
    """Growth rate [1/s] of an RMS envelope (one value per window) over its second half, or None."""
    k = len(envelope)
    if k < 4:
        return None
    tt = np.arange(k) * window_s
    sel = (np.arange(k) >= k // 2) & (envelope > 0)
    return float(np.polyfit(tt[sel], np.log(envelope[sel]), 1)[0]) if sel.sum() >= 2 else None


def classify_response(envelope, window_s: float, limit_cycle_reached: bool, diverged: bool = False) -> Response:
    """The response of a run from its RMS envelope (module docstring); ``diverged``: the run was
    stopped by a divergence."""
    hist = np.asarray(envelope, dtype=float)
    if diverged or not np.all(np.isfinite(hist)):
        return Response("diverged", None)
    growth = envelope_growth_rate(hist, window_s)
    half = hist[len(hist) // 2:] if len(hist) >= 4 else hist
    died_out = len(half) > 0 and half[-1] <= DIED_OUT * hist.max()
    if limit_cycle_reached:
        kind = "limit cycle"
    elif died_out or (growth is not None and growth < 0 and len(half) and half.max() <= NO_BURST * half[0]
                      and half[-1] <= (1.0 - DECAY_DROP) * half[0]):
        kind = "decaying"
    elif growth is not None and growth > 0 and len(half) and half[-1] >= half.max() / NO_BURST:
        kind = "growing"
    elif len(half) and half[0] / SUSTAINED_BAND <= half[-1] <= SUSTAINED_BAND * half[0] and \
            half.max() <= SUSTAINED_BAND * half.min():
        kind = "sustained"
    else:
        kind = "intermittent"
    return Response(kind, growth)


__all__ = ["DIED_OUT", "DECAY_DROP", "NO_BURST", "SUSTAINED_BAND", "RESPONSES", "Response", "envelope_growth_rate",
           "classify_response"]
