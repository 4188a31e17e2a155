"""Curve-squeal co-simulation: scenarios, master algorithm, frequency domain, results.

Python API (the same as the command line)::

    from cosim import Scenario
    sc = Scenario.load("scenarios/case01.yaml")
    result = sc.curve("results/case01-curve")
"""

__version__ = "0.1.0"

from .scenario import Scenario  # noqa: E402

__all__ = ["Scenario", "__version__"]
