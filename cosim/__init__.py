"""Curve-squeal co-simulation: scenarios, master algorithm, frequency domain, analyses, studies.

Layers (each imports only those below it; pyproject.toml's import-linter contracts check it):

    cosim.cli                      the command line
    cosim.tools                    FMU conformance checks, benchmarks
    cosim.studies                  many cases on Dask: sweeps, the bogie squeal study, validation
    cosim.analyses                 one scenario: time domain, stability, friction characteristic, curving, ...
    cosim.master | cosim.frequency | cosim.input | cosim.output
                                   the co-simulation master; the frequency-domain loop; scenario input;
                                   results, reports and plots (independent of each other)
    components                     the physics (no FMI, no cosim)

Python API (the same as the command line; cosim/api.py, docs/python-api.md), each returning a typed result
(cosim/api_results.py: verdict, frequencies, levels, folder; a read-only mapping of the summary too)::

    import cosim
    sc = cosim.shipped("case01", {"time_domain.blocks": "native"})    # or cosim.Scenario.load(path)
    cosim.stability(sc, "results/case01-stability").unstable
    cosim.run(sc, "results/case01", duration=0.2).verdict
    cosim.curving(cosim.curve(radius=150, speed=6), "results/curving")
    cosim.bogie_squeal(cosim.curve(radius=150, speed=6), "results/bogie")
    cosim.mitigate(sc, "damping", "results/case01-mitigate")
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import components  # noqa: F401 - first: it points numba's cache at the user's cache folder (components/io/cache.py)

# light: the API loads its analyses only when a function is called
from cosim.api import (
    bogie_squeal,
    curve,
    curving,
    friction_characteristic,
    mitigate,
    run,
    shipped,
    stability,
)
from cosim.version import __version__

if TYPE_CHECKING:
    from cosim.input.scenario import Scenario

__all__ = ["Scenario", "__version__", "bogie_squeal", "curve", "curving", "friction_characteristic", "mitigate",
           "run", "shipped", "stability"]


def __getattr__(name: str):
    # cosim.Scenario on first use: importing the package (and so `cosim`'s command line) loads no
    # analysis, so that a Ctrl-C while they load lands in the command's own handler
    if name == "Scenario":
        from cosim.input.scenario import Scenario

        return Scenario
    raise AttributeError(f"module 'cosim' has no attribute {name!r}")


def friction_curve(scenario: Scenario, out_dir, **kwargs):
    """Deprecated: the old name of :func:`friction_characteristic` (kept so that scripts calling it still run)."""
    import warnings

    warnings.warn("cosim.friction_curve is deprecated: call cosim.friction_characteristic", DeprecationWarning,
                  stacklevel=2)
    return friction_characteristic(scenario, out_dir, **kwargs)
