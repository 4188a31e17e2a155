"""`cosim bench`: speed figures as JSON (never timed tests)."""

from __future__ import annotations

import dataclasses
import math
import os
import time
from pathlib import Path

from scenarios import SCENARIO_DIR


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


def bench_contact_patch(number: int = 5, repeat: int = 5) -> dict:
    """One non-Hertzian patch (issue 23 item 8; target 25 ms): the normal problem for a prescribed
    normal force at the default grid (32 x 32 elements, the stiffness included) plus FASTSIM strip by
    strip on it (the strips, one solve at a creepage halfway to saturation), on the Manchester A-2.2
    geometry (S1002 on the Manchester UIC 60 at 1:40, r0 460 mm, G 82 GPa, nu 0.28, 10 kN vertical):
    the left wheel's tread patch at 0 mm shift (contact_patch_ms) and its flange patch at 8 mm and
    19.2 mrad of yaw (contact_patch_flange_ms); the gap on the patch's final grid is set up outside
    the timing, as wheel_patches leaves it. Best of ``repeat`` runs of ``number`` solves."""
    import warnings

    from components.contact.normal_problem import combined_modulus, solve_normal
    from components.contact.patch_tangential import strip_patch
    from components.curving.patches import DEFAULT_GRID, wheelset_patches
    from components.geometry.contact_geometry import ContactGeometry, TrackGeometry

    shear, nu, mu = 82e9, 0.28, 0.3
    e_star = combined_modulus(shear_modulus=shear, poisson=nu)
    cg = ContactGeometry(TrackGeometry(nominal_rolling_radius=0.46, rail_inclination=1 / 40,
                                       rail_variant="uic60_manchester"))
    out = {"contact_patch_grid": list(DEFAULT_GRID)}
    for key, shift in (("contact_patch", 0.0), ("contact_patch_flange", 8e-3)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            patch = wheelset_patches(cg, shift, 10e3, e_star, yaw=2.4 * shift)[+1][-1]     # the flangemost
        region, force = patch.region, patch.normal_force
        sol = solve_normal(region, e_star, normal_force=force)
        strips = strip_patch(sol)
        a, b = math.sqrt(sol.area * sol.length / (math.pi * sol.width)), math.sqrt(sol.area * sol.width /
                                                                                   (math.pi * sol.length))
        # a creepage halfway to Kalker's saturation: 3 mu N / (G pi a b C22) / 2 with C22 about 3.5
        gamma2 = 0.5 * 3.0 * mu * force / (shear * math.pi * a * b * 3.5)

        out.update(_time_patch(key, region, force, sol, gamma2, e_star, (mu, shear, nu), number, repeat))
        out[f"{key}_elements_in_contact"] = sol.elements_in_contact
        out[f"{key}_contact_angle_deg"] = math.degrees(patch.contact_angle)
        out[f"{key}_cg_iterations"] = sol.iterations
        out[f"{key}_intervals"] = int(len(strips.y))
    return out


def _time_patch(key, region, force, sol, gamma2, e_star, material, number, repeat) -> dict:
    """{key_ms, key_normal_ms, key_tangential_ms} of bench_contact_patch for one patch."""
    from components.contact.normal_problem import solve_normal
    from components.contact.patch_tangential import patch_fastsim, strip_patch

    mu, shear, nu = material

    def normal():
        return solve_normal(region, e_star, normal_force=force)

    def tangential(solution=sol):
        return patch_fastsim(0.0, gamma2, 0.0, strip_patch(solution), mu=mu, shear_modulus=shear, poisson=nu)

    def both():
        return tangential(normal())

    tangential()                                  # compile / load the cache
    return {f"{key}_ms": _best_time(both, number, repeat) * 1e3,
            f"{key}_normal_ms": _best_time(normal, number, repeat) * 1e3,
            f"{key}_tangential_ms": _best_time(tangential, 4 * number, repeat) * 1e3}


def bench_stability() -> dict:
    from cosim.analyses.stability import blocks_from_scenario
    from cosim.frequency.nyquist import analyse
    from cosim.input.scenario import Scenario

    sc = Scenario.load(SCENARIO_DIR / "case01.yaml")

    def run():
        blocks = blocks_from_scenario(sc)
        return analyse(blocks, sc.frequency.range_hz)

    r = run()  # compile / warm caches
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        r = run()
        best = min(best, time.perf_counter() - t0)
    return {"stability_case1_s": best, "stability_case1_frequencies": r.timings["n_frequencies"]}


def bench_timedomain(fmu_seconds: float = 0.05) -> dict:
    """Case 1 with the default RK4 step: native compiled path (1 s) and three FMUs (a short run)."""
    import tracemalloc

    from cosim.input.scenario import Scenario
    from cosim.master.assembly import fmu_system, loop_system, native_system
    from cosim.master.compiled_rk4 import CompiledRK4
    from cosim.master.integrators import RK4
    from cosim.master.manipulators import ForcePulse
    from cosim.master.observers import Recorder
    from fmus.builder import build_scenario_fmus

    sc = Scenario.load(SCENARIO_DIR / "case01.yaml")
    td = sc.time_domain
    h, dt_out = td.time_step_s, td.output_interval_s
    pulse = [ForcePulse("wheel.force_lateral", 100.0, 0.0, 1e-4)]
    ns = native_system(sc)
    fast, generic = CompiledRK4(h), RK4(h)
    fast.run(ns, ns.initial_states(), 0.0, 0.01, dt_out, [Recorder()], pulse)   # compile
    wall_native = float("inf")
    for _ in range(2):
        t0 = time.perf_counter()
        fast.run(ns, ns.initial_states(), 0.0, 1.0, dt_out, [Recorder()], pulse)
        wall_native = min(wall_native, time.perf_counter() - t0)
    tracemalloc.start()                          # memory of recording 1 s of every output at 20 kHz
    rec = Recorder()
    fast.run(ns, ns.initial_states(), 0.0, 1.0, 5e-5, [rec], pulse)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    def generic_run(system):
        """Wall time of ``fmu_seconds`` on the generic master after a warm-up, and FMI calls per RHS."""
        try:
            generic.run(system, system.initial_states(), 0.0, 1e-3, dt_out, [Recorder()], pulse)      # warm up
            calls0 = sum(getattr(b, "call_count", 0) for b in system.blocks.values())
            t0 = time.perf_counter()
            _, st = generic.run(system, system.initial_states(), 0.0, fmu_seconds, dt_out, [Recorder()], pulse)
            wall = time.perf_counter() - t0
            calls = sum(getattr(b, "call_count", 0) for b in system.blocks.values()) - calls0
        finally:
            system.terminate()
        return wall, calls / st.n_rhs

    wall_fmu, fmi_calls_per_rhs = generic_run(fmu_system(sc, build_scenario_fmus(sc)))
    # a user's wheel FMU with our native rail and contact (time_domain.blocks: {wheel: fmu, ...})
    wall_mixed, _ = generic_run(loop_system(sc, {"wheel": "fmu", "rail": "native", "contact": "native"},
                                            build_scenario_fmus(sc, roles=("wheel",))))
    rt_native, rt_fmu, rt_mixed = 1.0 / wall_native, fmu_seconds / wall_fmu, fmu_seconds / wall_mixed
    return {"td_native_case1_rt": rt_native, "td_fmu_case1_rt": rt_fmu, "td_wheel_fmu_only_case1_rt": rt_mixed,
            **_c_wheel_fmu_rt(sc, pulse),
            "td_fmu_native_ratio": rt_fmu / rt_native,
            "td_fmi_calls_per_rhs": fmi_calls_per_rhs, "td_time_step_s": h,
            "td_recording_1s_20khz_peak_mb": peak / 2 ** 20}


C_WHEEL_BUILDER = SCENARIO_DIR.parent / "tests" / "fmu_sources" / "c_wheel" / "build_c_wheel.py"


def _c_wheel_fmu_rt(sc, pulse, seconds: float = 0.5) -> dict:
    """A third-party wheel FMU (the tests' C wheel, FMI 3.0, built by gcc as tests/test_third_party_fmu.py
    does) with the native rail and contact, Case 1: real-time factor of ``seconds`` on the path rk4_for picks
    (cosim.master.compiled_fmu) after a warm-up; or why not measured (no gcc, no tests folder)."""
    import importlib.util
    import shutil
    import tempfile

    import yaml

    from components.io.shipped import DATA_DIR
    from cosim.input.scenario import Scenario
    from cosim.master.assembly import loop_system
    from cosim.master.blocks import STRUCTURE_INPUTS, STRUCTURE_OUTPUTS
    from cosim.master.compiled_rk4 import rk4_for
    from cosim.master.observers import Recorder

    if shutil.which("gcc") is None or not C_WHEEL_BUILDER.is_file():
        return {"td_c_wheel_fmu_rt": None, "td_c_wheel_fmu_skipped": "gcc or tests/fmu_sources/c_wheel not found: "
                "the C wheel FMU cannot be built"}
    spec = importlib.util.spec_from_file_location("build_c_wheel", C_WHEEL_BUILDER)
    builder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(builder)
    kinds = {"wheel": "fmu", "rail": "native", "contact": "native"}
    with tempfile.TemporaryDirectory() as tmp:
        d = yaml.safe_load(sc.text)
        d["wheel"]["definition"] = str(DATA_DIR / d["wheel"]["definition"])
        d["rail"]["definition"] = str(DATA_DIR / d["rail"]["definition"])
        fmu = builder.build_c_wheel(d["wheel"]["definition"], tmp, fmi_version=3)
        names = dict(zip(STRUCTURE_INPUTS + STRUCTURE_OUTPUTS,
                         [n for n, _ in builder.INPUTS + builder.OUTPUTS], strict=True))
        d["wheel"].update({"fmu": str(fmu), "fmu_variables": names})
        d.setdefault("time_domain", {})["blocks"] = kinds
        p = Path(tmp) / "case01_c_wheel.yaml"
        p.write_text(yaml.safe_dump(d, sort_keys=False))
        c = Scenario.load(p)
        system = loop_system(c, kinds, {"wheel": fmu})
        try:
            solver = rk4_for(system, c.time_domain.time_step_s)
            dt_out = c.time_domain.output_interval_s
            solver.run(system, system.initial_states(), 0.0, 0.01, dt_out, [Recorder()], pulse)     # compile, warm
            t0 = time.perf_counter()
            solver.run(system, system.initial_states(), 0.0, seconds, dt_out, [Recorder()], pulse)
            wall = time.perf_counter() - t0
        finally:
            system.terminate()
    return {"td_c_wheel_fmu_rt": seconds / wall, "td_c_wheel_fmu_solver": solver.name}


def bench_curving() -> dict:
    """One 17-DOF curving case to steady state (R 150 m, 6 m/s, mu 0.3, the non-Hertzian patches; issue 28's
    target 1 s), the contact table cached: ``curving_case_s`` by `cosim curving`'s default path (Newton from the
    track centre), ``curving_case_history_s`` by the RK4 path from rest (integration.solver rk4: the settling
    history of Figures 3-17 to 3-21, a bogie study's curvings), and how far apart their steady states are."""
    import tempfile

    from cosim.analyses.curving import run_curving
    from cosim.input.curving import load_curving

    path = SCENARIO_DIR / "curving_R150_V6.yaml"            # cant 1.4 deg, 1:20
    with tempfile.TemporaryDirectory() as tmp:
        run_curving(load_curving(path), Path(tmp) / "warm")             # the patch table into the cache
        t0 = time.perf_counter()
        s = run_curving(load_curving(path), Path(tmp) / "newton")
        wall = time.perf_counter() - t0
        h = run_curving(load_curving(path, {"integration.solver": "rk4"}), Path(tmp) / "rk4")
    return {"curving_case_s": s["wall_time_s_solution"], "curving_case_with_outputs_s": wall,
            "curving_case_solver": s["solver"], "curving_residual_N": s["residual_max_N"],
            "curving_case_table_s": s["wall_time_s_table"], "curving_case_history_s": h["wall_time_s_solution"],
            "curving_newton_minus_rk4_max": max(abs(s["steady_state"][k] - h["steady_state"][k])
                                                for k in s["steady_state"])}


def bench_curving_patches() -> dict:
    """Issue 23 item 8: the curving case with non-Hertzian patches against the Hertz path (target at most 2
    times), like with like, in one process on an empty, temporary cache folder: each contact model once building
    its table (Hertz's contact table, the patch table) and once reading it from the cache, in the order Hertz
    building, non-Hertzian building, non-Hertzian cached, Hertz cached (a machine whose speed drifts shows it as
    the difference of the two ratios' halves). Each time is the run's own ``wall_time_s_curving`` (table, the
    solution, tables and plots), both by the RK4 path (integration.solver rk4). Only with
    `--only curving_patches`: about two minutes."""
    import tempfile
    from unittest import mock

    from components.io.cache import ENV
    from cosim.analyses.curving import run_curving
    from cosim.input.curving import load_curving

    path = SCENARIO_DIR / "curving_R150_V6.yaml"
    runs = {}
    with tempfile.TemporaryDirectory() as tmp, mock.patch.dict(os.environ, {ENV: str(Path(tmp) / "cache")}):
        for name, model in (("hertz_cold", "hertz"), ("non_hertzian_cold", "non_hertzian"),
                            ("non_hertzian_cached", "non_hertzian"), ("hertz_cached", "hertz")):
            s = run_curving(load_curving(path, {"contact.model": model, "integration.solver": "rk4"}),
                            Path(tmp) / name)
            runs[name] = s["wall_time_s_curving"]
    return {**{f"curving_{k}_s": v for k, v in runs.items()},
            "curving_non_hertzian_cold_ratio": runs["non_hertzian_cold"] / runs["hertz_cold"],
            "curving_non_hertzian_cached_ratio": runs["non_hertzian_cached"] / runs["hertz_cached"]}


def bench_bogie() -> dict:
    """The whole bogie table of Table 7-4 (scenarios/bogie_squeal_class158.yaml without its variants:
    4 curves x 2 friction levels x 4 contacts, curving + stability + the time domain until its limit cycle each) from
    scratch on a local Dask cluster (target 30 min). Only with `--only bogie`: it takes minutes."""
    import tempfile

    from cosim.input.bogie import load_bogie_squeal
    from cosim.studies.bogie_squeal import run_bogie_squeal

    study = load_bogie_squeal(SCENARIO_DIR / "bogie_squeal_class158.yaml")
    study = dataclasses.replace(study, variants=())
    with tempfile.TemporaryDirectory() as tmp:
        s = run_bogie_squeal(study, tmp, quiet=True)
    return {"bogie_table_s": s["wall_time_s"], "bogie_table_curving_s": s["wall_time_s_curving"],
            "bogie_table_cases": s["n_cases"], "bogie_table_complete": s["n_complete"]}


def bench_sweep(cases_per_worker: int = 6) -> dict:
    """Study throughput: cases per minute on a local cluster of 1 and of 2 single-threaded worker
    processes for the standard case (Case 1, native blocks: stability + 1 s of time domain), through
    the same executor as a real cluster (cases out as data, results back as data, written by the
    client): with compact case folders (summary and NPZ arrays, what a network study keeps) on 1 and 2
    workers, and with full ones (plots, report, CSV and MAT too) on 2. Each cluster first runs one
    case per worker (numba compilation, not counted). Only with `--only sweep`: about two minutes."""
    import tempfile

    from cosim.studies.executor import dask_client, execute

    base = SCENARIO_DIR / "case01.yaml"
    out = {}
    for n, outputs in ((1, "compact"), (2, "compact"), (2, "full")):
        with tempfile.TemporaryDirectory() as tmp, dask_client(workers=n) as client:
            warm = [{"id": f"warm{i}", "set": {"time_domain.blocks": "native", "time_domain.duration_s": 0.05,
                                               "wheel.damping_factor": 1.0 + 1e-3 * i}} for i in range(n)]
            execute(warm, str(base), Path(tmp) / "warm", ["stability", "run"], quiet=True, client=client,
                    outputs=outputs)
            cases = [{"id": f"c{i:03d}", "set": {"time_domain.blocks": "native", "time_domain.duration_s": 1.0,
                                                 "wheel.damping_factor": 1.0 + 1e-3 * i}}
                     for i in range(cases_per_worker * n)]
            t0 = time.perf_counter()
            rows = execute(cases, str(base), Path(tmp) / "sweep", ["stability", "run"], quiet=True, client=client,
                           outputs=outputs)
            wall = time.perf_counter() - t0
            size = sum(p.stat().st_size for p in (Path(tmp) / "sweep").rglob("*") if p.is_file())
        if any(r.get("status") != "complete" for r in rows.values()):
            raise RuntimeError("a benchmark case failed: " + str(rows))
        out[f"sweep_{outputs}_{n}_worker_cases_per_min"] = len(cases) / wall * 60.0
        out[f"sweep_{outputs}_case_disk_mb"] = size / len(cases) / 2 ** 20
    out["sweep_compact_speedup_2_workers"] = (out["sweep_compact_2_worker_cases_per_min"]
                                              / out["sweep_compact_1_worker_cases_per_min"])
    return out


def _network_figures(study, folder: Path, n: int, prefix: str) -> dict:
    """One run of the line into ``folder`` on ``n`` workers: its figures, named ``prefix``_..."""
    import csv
    import json

    from cosim.studies.network import run_network

    t0 = time.perf_counter()
    s = run_network(study, folder, workers=n, quiet=True)
    wall = time.perf_counter() - t0
    # {(wheel case, analysis folder): summary}: stability/, and run/ where the time domain ran
    summaries = {(p.parent.parent.name, p.parent.name): json.loads(p.read_text())
                 for p in (folder / "bogie" / "cases").glob("*/*/summary.json")}
    cases = list(summaries.values())
    out = {f"{prefix}_curves_per_min": s["n_curves"] / wall * 60.0, f"{prefix}_wall_s": wall,
           f"{prefix}_curving_s": s["wall_time_s_curving"],
           f"{prefix}_stability_case_s": sum(c.get("wall_time_s", 0.0) for c in cases
                                             if c.get("analysis") == "stability"),
           f"{prefix}_time_domain_case_s": sum(c.get("wall_time_s", 0.0) for c in cases
                                               if c.get("analysis") != "stability"),
           f"{prefix}_time_domain_simulated_s": sum(c.get("simulated_s", 0.0) for c in cases
                                                    if c.get("analysis") != "stability")}
    # per wheel case (issue 28's compact case: its stability, and its time domain where that finds an unstable
    # mode, until the limit cycle): the mean, and the median of those with a time domain
    per_case = {}
    for (case, _analysis), c in summaries.items():
        per_case[case] = per_case.get(case, 0.0) + c.get("wall_time_s", 0.0)
    with_run = sorted(per_case[case] for case, analysis in summaries if analysis == "run")
    out[f"{prefix}_compact_case_mean_s"] = sum(per_case.values()) / max(len(per_case), 1)
    out[f"{prefix}_unstable_case_median_s"] = with_run[len(with_run) // 2] if with_run else None
    out[f"{prefix}_folder_mb"] = sum(p.stat().st_size for p in folder.rglob("*") if p.is_file()) / 2 ** 20
    with open(folder / "curves.csv", newline="") as fh:
        curves = list(csv.DictReader(fh))
    out[f"{prefix}_squeal_probability"] = {c["curve_id"]: float(c["squeal_probability"]) for c in curves
                                           if float(c["squeal_probability"]) > 0}
    out[f"{prefix}_unknown_probability"] = {c["curve_id"]: float(c["unknown_probability"]) for c in curves
                                            if float(c["unknown_probability"]) > 0}
    out["network_squealing_curves"] = s["n_squealing_curves"]
    out["network_wheel_cases"] = s["n_wheel_cases"]
    out["network_time_domain_skipped"] = s["n_time_domain_skipped"]
    return out


def bench_network(workers=(1, 2)) -> dict:
    """Issue 28 item 3: the shipped example line (scenarios/example_line.yaml: 20 curves x 1 speed x 3 friction
    states, the four wheels of the leading bogie: curving by Newton, stability, the time domain where the
    frequency domain finds an unstable mode) from an empty study folder on a local cluster of 1 and of 2
    single-threaded workers, through `cosim network`'s own run_network: curves per minute each, and the speed-up.
    Before both, one curving of the line builds its patch table into the user's cache (content-keyed), so that
    neither run pays it; and one run on 1 worker with the thesis' pulse start of every time domain
    (``squeal.run_start: pulse``, the ``pulse_1_worker`` figures), the before of the network's default start
    after the linear growth, in the same bench. Also the time of the curvings, of the stability cases and of the
    time-domain cases (their own wall times, summed over the cases), the study folder's size and the curves'
    squeal (and unknown) probabilities. Only with `--only network`: about half an hour on this 2-core machine."""
    import tempfile

    from cosim.analyses.curving import run_curving
    from cosim.input.bogie import load_bogie_squeal
    from cosim.input.curving import load_curving
    from cosim.input.network import load_network
    from cosim.studies.network import operating_cases, write_bogie_study

    path = SCENARIO_DIR / "example_line.yaml"
    study = load_network(path)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        bogie = load_bogie_squeal(write_bogie_study(study, operating_cases(study)[:1], Path(tmp) / "warm"))
        run_curving(load_curving(bogie.curve_paths[0]), Path(tmp) / "warm" / "curving")
        out.update(_network_figures(load_network(path, {"squeal.run_start": "pulse"}), Path(tmp) / "pulse", 1,
                                    "network_pulse_1_worker"))
        for n in workers:
            out.update(_network_figures(study, Path(tmp) / f"line_{n}", n, f"network_{n}_worker"))
    if len(workers) == 2:
        out["network_speedup_2_workers"] = (out[f"network_{workers[1]}_worker_curves_per_min"]
                                            / out[f"network_{workers[0]}_worker_curves_per_min"])
    return out


def _case_of_size(n_bytes: int) -> dict:
    """A case's result as a worker returns it (executor.folder_as_data): a row and one file of n_bytes."""
    import numpy as np

    return {"row": {"status": "complete"}, "files": {"summary.json": b"{}", "data.npz": np.random.default_rng(0)
                                                    .bytes(n_bytes)}}


def bench_client(sizes_mb=(0.02, 1.0, 20.0), cases: int = 20) -> dict:
    """What the client of a study spends per case (issue 28 item 3: where the client becomes the limit):
    receiving a case's result from a worker (Dask's transfer and unpickling) and writing its folder
    (executor.write_case: the files, their SHA-256 in done.json, the rename), for results of the sizes of a
    network study's cases: 20 kB (case_outputs summary), 1 MB (a compact stable case: its eigenloci), 20 MB (a
    compact time-domain case until its limit cycle). One local worker makes the results; the client's two
    parts are timed apart, per case. Only with `--only client` (half a minute)."""
    import tempfile

    from cosim.studies.executor import dask_client, write_case

    out = {}
    with dask_client(workers=1) as client, tempfile.TemporaryDirectory() as tmp:
        for mb in sizes_mb:
            n = int(mb * 2 ** 20)
            futures = [client.submit(_case_of_size, n, key=f"size-{mb}-{i}", pure=False) for i in range(cases)]
            client.gather(futures[:1])                  # the worker warm, the first result made
            receive = write = 0.0
            for i, fut in enumerate(futures):
                t0 = time.perf_counter()
                result = fut.result()
                t1 = time.perf_counter()
                write_case(Path(tmp) / f"{mb}" / f"c{i}", result, "key")
                write += time.perf_counter() - t1
                receive += t1 - t0
                fut.release()
            tag = f"{mb:g}".replace(".", "p")
            out[f"client_receive_{tag}_mb_s_per_case"] = receive / cases
            out[f"client_write_{tag}_mb_s_per_case"] = write / cases
            out[f"client_{tag}_mb_cases_per_s"] = cases / (receive + write)
    return out


BENCHES = {"fastsim": bench_fastsim, "contact_patch": bench_contact_patch, "stability": bench_stability,
           "timedomain": bench_timedomain,
           "curving": bench_curving, "curving_patches": bench_curving_patches, "bogie": bench_bogie,
           "sweep": bench_sweep, "network": bench_network, "client": bench_client}
ON_REQUEST = ("curving_patches", "bogie", "sweep", "network", "client")


def run_bench(only=None) -> dict:
    out = {}
    for name, fn in BENCHES.items():
        if (only and name not in only) or (not only and name in ON_REQUEST):
            continue
        out.update(fn())
    return out


__all__ = ["bench_fastsim", "bench_contact_patch", "bench_stability", "bench_timedomain", "bench_curving",
           "bench_curving_patches",
           "bench_bogie", "bench_sweep", "bench_network", "bench_client",
           "BENCHES",
           "ON_REQUEST", "run_bench"]
