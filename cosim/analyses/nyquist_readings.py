"""How else a Nyquist assessment could read the same loop (issue 26, docs/mode-competition.md).

`cosim stability` (cosim/frequency/nyquist.py) counts every eigenlocus crossing of the positive real axis
beyond 1 on a grid that resolves every resonance, and the encirclements of the origin by det(I - Q) from
~0 Hz to where Q is small; the roots of the full linearised loop check both. A thesis-era assessment
could differ in three ways, each of which this module tries on the same loop:

* the grid: a uniform step (1, 2, 4 Hz ...; Section 5.7.2.1's spectra have 4 Hz) from a start frequency
  to the top of the range (5000 Hz), where the count stops;
* the start: a range that starts above a low mode leaves its crossing out;
* the reading: only the eigenvalue of the largest modulus at each frequency (Section 5.6.2,
  max_modulus_crossings) rather than every eigenlocus.

``python -m cosim.analyses.nyquist_readings case06`` prints the grid table of docs/mode-competition.md,
``... --fine-only case01 case02 ...`` the one-row-per-case table of the two readings.
"""

from __future__ import annotations

import argparse

import numpy as np

from cosim.analyses.stability import blocks_from_scenario
from cosim.frequency.loop import open_loop
from cosim.frequency.nyquist import (
    analyse,
    count_unstable,
    max_modulus_crossings,
    nyquist_unstable_count,
    real_axis_crossings,
    track_eigenloci,
)

#: the uniform steps tried [Hz]: finer than, as fine as and coarser than the 4 Hz of the thesis' spectra
STEPS_HZ = (0.25, 1.0, 4.0, 10.0)
#: the start frequencies tried [Hz]: ~0 (the rigid modes in), above the rigid modes, above the (0,c) mode
STARTS_HZ = (0.0, 50.0, 100.0)


def uniform_grid(start_hz: float, end_hz: float, step_hz: float) -> np.ndarray:
    """start, start + step, ... end [Hz]; a start of 0 becomes 0.01 Hz (Q is singular at 0)."""
    f = np.arange(start_hz, end_hz + 0.5 * step_hz, step_hz)
    f[0] = max(f[0], 1e-2)
    return f


def reading(blocks, f: np.ndarray) -> dict:
    """The assessment on the grid ``f``: unstable crossings (every eigenlocus, and the largest-modulus one only)
    and the encirclement count of det(I - Q) over ``f`` closed to det = 1 beyond it."""
    ql = open_loop(blocks, f)
    loci = track_eigenloci(ql.eigenvalues())
    unstable = [c for c in real_axis_crossings(f, loci) if c["loop_gain"] > 1.0]
    count, raw = nyquist_unstable_count(f, np.linalg.det(np.eye(3)[None] - ql.q))
    return {"unstable": unstable, "max_modulus_unstable": max_modulus_crossings(f, loci, unstable),
            "encirclements": count, "encirclements_raw": raw}


def fine_reading(blocks, frequency_range_hz) -> dict:
    """The same on `cosim stability`'s grid (resonances resolved, count carried on to where Q is small), with the
    number of unstable roots of the full linearised loop."""
    r = analyse(blocks, frequency_range_hz)
    return {"unstable": r.unstable, "max_modulus_unstable": max_modulus_crossings(r.frequency_hz, r.loci, r.unstable),
            "encirclements": r.nyquist_unstable_count, "encirclements_raw": r.nyquist_raw,
            "unstable_roots": count_unstable(r.roots_full)}


def _labelled(blocks, crossings) -> str:
    wheel = blocks.wheel
    return ", ".join(f"{wheel.labels[wheel.nearest_mode(c['frequency_hz'])]} {c['frequency_hz']:.1f} Hz "
                     f"({c['loop_gain']:.2f})" for c in crossings) or "none: stable"


def table(scenario, steps=STEPS_HZ, starts=STARTS_HZ) -> str:
    """The readings of a scenario's loop as a Markdown table (fine grid first)."""
    blocks = blocks_from_scenario(scenario)
    lo, hi = scenario.frequency.range_hz
    fine = fine_reading(blocks, (lo, hi))
    lines = ["| grid | every eigenlocus: unstable (loop gain) | largest-modulus eigenvalue only | encirclements |",
             "|---|---|---|---|",
             f"| `cosim stability`'s ({fine['unstable_roots']} unstable roots) | {_labelled(blocks, fine['unstable'])} "
             f"| {_labelled(blocks, fine['max_modulus_unstable'])} | {fine['encirclements']} |"]
    for start in starts:
        for step in steps:
            r = reading(blocks, uniform_grid(start, hi, step))
            lines.append(f"| {step:g} Hz from {start:g} Hz | {_labelled(blocks, r['unstable'])} | "
                         f"{_labelled(blocks, r['max_modulus_unstable'])} | {r['encirclements']} "
                         f"({r['encirclements_raw']:.2f}) |")
    return "\n".join(lines)


def fine_table(scenarios: dict) -> str:
    """One row per {name: scenario}: the unstable crossings on `cosim stability`'s grid read both ways."""
    lines = ["| case | every eigenlocus: unstable (loop gain) | largest-modulus eigenvalue only | encirclements "
             "| unstable roots |", "|---|---|---|---|---|"]
    for name, sc in scenarios.items():
        blocks = blocks_from_scenario(sc)
        r = fine_reading(blocks, sc.frequency.range_hz)
        lines.append(f"| {name} | {_labelled(blocks, r['unstable'])} | {_labelled(blocks, r['max_modulus_unstable'])} "
                     f"| {r['encirclements']} | {r['unstable_roots']} |")
    return "\n".join(lines)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(prog="python -m cosim.analyses.nyquist_readings", description=__doc__.split("\n")[0])
    p.add_argument("scenarios", nargs="+", help="scenario files or names of shipped ones")
    p.add_argument("--fine-only", action="store_true",
                   help="one row per scenario: `cosim stability`'s grid only, read both ways")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help="override a scenario field")
    a = p.parse_args(argv)
    from components.io.yamlio import read_yaml_value
    from cosim.input.scenario import Scenario
    from scenarios import shipped_scenario

    overrides = {k.strip(): read_yaml_value(v, k.strip()) for k, v in (s.split("=", 1) for s in a.set)}
    loaded = {name: Scenario.load(shipped_scenario(name) or name, overrides) for name in a.scenarios}
    if a.fine_only:
        print(fine_table(loaded))
        return
    for sc in loaded.values():
        print(sc.title)
        print(table(sc))


if __name__ == "__main__":
    main()


__all__ = ["STEPS_HZ", "STARTS_HZ", "uniform_grid", "reading", "fine_reading", "table", "fine_table", "main"]
