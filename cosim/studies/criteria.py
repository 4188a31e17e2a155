"""When a case squeals: the one criterion of the studies (thesis Table 7-4, Section 7.3.2).

The criterion lives in cosim/analyses/verdict.py, where `cosim run` and `cosim stability` give their
verdicts by it too; the studies import it from here. `cosim mitigate` uses the same criterion for its
"no audible squeal" threshold (cosim/studies/mitigation.py).
"""

from __future__ import annotations

from cosim.analyses.verdict import CRITERION_TEXT, DEFAULT_SQUEAL_THRESHOLD_DBA, run_squeals, squeals

__all__ = ["DEFAULT_SQUEAL_THRESHOLD_DBA", "CRITERION_TEXT", "run_squeals", "squeals"]
