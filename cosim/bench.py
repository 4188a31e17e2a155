"""`cosim bench`: speed figures as JSON (never timed tests)."""

from __future__ import annotations

import time


def _best_time(fn, number: int, repeat: int = 5) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def bench_fastsim() -> dict:
    from components.contact import fastsim

    kw = dict(a=0.005, b=0.005, normal_load=62e3, mu=0.3, shear_modulus=7.9e10, poisson=0.27, nx=30, ny=20)
    fastsim(0.001, 0.02, 0.1, **kw)  # compile / load cache
    t = _best_time(lambda: fastsim(0.001, 0.02, 0.1, **kw), 20000)
    t_adh = _best_time(lambda: fastsim(0.0, 0.001, 0.0, **kw), 20000)
    return {"fastsim_us": t * 1e6, "fastsim_adhesion_us": t_adh * 1e6, "fastsim_grid": [30, 20]}


def bench_stability() -> dict:
    from pathlib import Path

    from .scenario import Scenario
    from .stability import analyse, blocks_from_scenario

    sc = Scenario.load(Path(__file__).resolve().parent.parent / "scenarios" / "case01.yaml")

    def run():
        blocks = blocks_from_scenario(sc)
        return analyse(blocks, sc.data["frequency"]["range_hz"])

    r = run()  # compile / warm caches
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        r = run()
        best = min(best, time.perf_counter() - t0)
    return {"stability_case1_s": best, "stability_case1_frequencies": r.timings["n_frequencies"]}


BENCHES = {"fastsim": bench_fastsim, "stability": bench_stability}


def run_bench(only=None) -> dict:
    out = {}
    for name, fn in BENCHES.items():
        if only and name not in only:
            continue
        out.update(fn())
    return out
