"""When a case squeals: the one criterion of the studies (thesis Table 7-4, Section 7.3.2).

A case with a time-domain run squeals when its A-weighted SPL exceeds the threshold and its vibration
does not decay; a case with only the frequency domain squeals when the generalised Nyquist count finds
unstable closed-loop poles. The default threshold is the input layer's
(cosim.input.bogie.DEFAULT_SQUEAL_THRESHOLD_DBA, 80 dB(A) at 7.5 m), which study files can change.
"""

from __future__ import annotations

from cosim.input.bogie import DEFAULT_SQUEAL_THRESHOLD_DBA

__all__ = ["DEFAULT_SQUEAL_THRESHOLD_DBA", "squeals"]


def squeals(row: dict, threshold_dba: float = DEFAULT_SQUEAL_THRESHOLD_DBA) -> bool | None:
    """True / False for a complete case (a results row with ``run.spl_dba``, ``run.stable`` or
    ``stability.nyquist_unstable_count``), None when it is not complete or has neither."""
    if row.get("status") != "complete":
        return None
    if row.get("run.spl_dba") is not None:
        return bool(row["run.spl_dba"] > threshold_dba and not row.get("run.stable"))
    if row.get("stability.nyquist_unstable_count") is not None:
        return bool(row["stability.nyquist_unstable_count"] > 0)
    return None
