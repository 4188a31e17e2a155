"""Studies on a real Dask cluster whose workers cannot see the client's files.

A scheduler and two workers are started with the dask command line on 127.0.0.1 (not LocalCluster).
Each worker runs in its own mount namespace (``unshare -m``) with a tmpfs mounted over the folder
that holds the client's files (the sweep file, a user-defined wheel, the results folder): to the
workers they do not exist, as on another machine; the Python environment stays visible. Sweeps and
a bogie study through ``--scheduler`` must give the results of a local run; a worker killed in the
middle of a sweep loses no completed case, and a rerun resumes. Everything started here is stopped
by its pid.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .conftest import REPO, SCENARIOS

DASK = Path(sys.executable).parent / "dask"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
    for p in procs:
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=10)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    client_dir = tmp_path_factory.mktemp("client_files")
    logs = tmp_path_factory.mktemp("cluster_logs")
    probe = subprocess.run(["unshare", "-m", "sh", "-c", f"mount -t tmpfs tmpfs {client_dir}"], capture_output=True,
                           text=True)
    if probe.returncode != 0:
        pytest.skip(f"private mount namespaces are not permitted here (unshare -m: {probe.stderr.strip()}), so "
                    "workers that cannot see the client's files cannot be made")
    if not DASK.exists():
        pytest.fail(f"the dask command line is not installed beside {sys.executable}")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
    procs = []
    try:
        procs.append(subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                       "--no-dashboard"], stdout=open(logs / "scheduler.log", "w"),
                                      stderr=subprocess.STDOUT, env=env, cwd=logs))
        workers = []
        for i in range(2):
            cmd = (f"mount -t tmpfs tmpfs {client_dir} && exec {DASK} worker {address} --nthreads 1 --no-nanny "
                   f"--name w{i} --no-dashboard")
            w = subprocess.Popen(["unshare", "-m", "sh", "-c", cmd], stdout=open(logs / f"worker{i}.log", "w"),
                                 stderr=subprocess.STDOUT, env=env, cwd=logs)
            procs.append(w)
            workers.append(w)
        from dask.distributed import Client

        with Client(address, timeout=60) as c:
            c.wait_for_workers(2, timeout=120)
            seen = c.run(lambda: sorted(os.listdir(client_dir)))
        yield {"address": address, "client_dir": client_dir, "workers": workers, "seen": seen, "logs": logs}
    finally:
        _stop(procs)


def _cosim(*args, timeout=900):
    return subprocess.run([sys.executable, "-m", "cosim.cli", *args], cwd=REPO, capture_output=True, text=True,
                          timeout=timeout)


def _table(path: Path) -> dict:
    with open(path, newline="") as f:
        return {r["id"]: {k: v for k, v in r.items() if k != "skipped"} for r in csv.DictReader(f)}


def _user_sweep(folder: Path, name: str, grid: str, duration: float, extra: str = "") -> Path:
    """A sweep over a scenario whose wheel is a user's definition file beside it (not shipped). Without
    the scenario's four phase-plane runs (Chapter 4's initial conditions, each as long as the run:
    four fifths of a case's time integration; tests/test_timedomain.py runs them): what goes to the
    workers and comes back is the same, the physics asserted here is the main run's."""
    shutil.copy(REPO / "components" / "data" / "single_mode_wheel.yaml", folder / "my_wheel.yaml")
    base = (SCENARIOS / "single_mode_wheel_unstable.yaml").read_text()
    assert "definition: single_mode_wheel.yaml" in base
    (folder / "my_case.yaml").write_text(base.replace("definition: single_mode_wheel.yaml",
                                                      "definition: my_wheel.yaml"))
    sweep = folder / f"{name}.yaml"
    sweep.write_text(f"title: {name}\nbase: my_case.yaml\nanalyses: [stability, run]\ngrid:\n{grid}"
                     f"set: {{time_domain.duration_s: {duration}, time_domain.initial_conditions: [], "
                     f"wheel.damping_applies_to: all}}\n{extra}")
    return sweep


def test_workers_cannot_see_the_clients_files(cluster):
    (cluster["client_dir"] / "marker.txt").write_text("the client's")
    from dask.distributed import Client

    with Client(cluster["address"], timeout=60) as c:
        seen = c.run(lambda d=str(cluster["client_dir"]): sorted(os.listdir(d)))
    assert len(seen) == 2 and all(v == [] for v in seen.values()), seen


def test_sweep_on_the_cluster_equals_the_local_run(cluster):
    folder = cluster["client_dir"]
    sweep = _user_sweep(folder, "sweep_equal", "  contact.creepages.lateral: [0.0015, 0.005]\n"
                                               "  wheel.damping_factor: [1.0, 15.0]\n", 0.1,
                        "case_sounds: true\nsqueal_threshold_dBA: 0.0\n")
    r = _cosim("sweep", str(sweep), "--out", str(folder / "out_cluster"), "--scheduler", cluster["address"])
    assert r.returncode == 0, r.stdout + r.stderr
    assert "dashboard" in r.stdout and "remaining" in r.stdout          # the progress line
    loc = _cosim("sweep", str(sweep), "--out", str(folder / "out_local"), "--workers", "2", "--quiet")
    assert loc.returncode == 0, loc.stderr
    on_cluster, local = _table(folder / "out_cluster" / "table.csv"), _table(folder / "out_local" / "table.csv")
    assert on_cluster == local and len(local) == 4
    assert {r["status"] for r in local.values()} == {"complete"}
    # the physics came through: unstable beyond the turning point without treatment, stable with it
    assert on_cluster["002_lateral=0.005_damping_factor=1.0"]["stability.nyquist_unstable_count"] == "2"
    assert on_cluster["003_lateral=0.005_damping_factor=15.0"]["stability.nyquist_unstable_count"] == "0"
    # the client wrote every case's plots and arrays (the workers could not)
    case = folder / "out_cluster" / "cases" / "002_lateral=0.005_damping_factor=1.0"
    assert (case / "run" / "summary.json").exists() and list((case / "stability").glob("*.png"))
    assert list((case / "run").glob("*.npz"))
    # case_sounds: the squealing case's sound.wav came back from its worker, the decaying one has none
    assert on_cluster["002_lateral=0.005_damping_factor=1.0"]["squeal"] == "True"
    assert (case / "run" / "sound.wav").stat().st_size > 1000
    quiet = folder / "out_cluster" / "cases" / "003_lateral=0.005_damping_factor=15.0"
    assert on_cluster["003_lateral=0.005_damping_factor=15.0"]["squeal"] == "False"
    assert not (quiet / "run" / "sound.wav").exists()


def test_bogie_study_on_the_cluster_equals_the_local_run(cluster):
    folder = cluster["client_dir"]
    study = folder / "bogie.yaml"
    study.write_text(f"""title: one curve on the cluster
source: test
kind: bogie_squeal
curves: [{SCENARIOS / 'curving_R150_V10.yaml'}]
frictions: [0.3]
contacts: [leading_inner, trailing_outer]
contact_model: hertz
squeal: {{set: {{time_domain.duration_s: 0.1}}}}
""")                  # hertz: the cluster is under test here, and its curving is the quicker (the patches' is the
                      # default path of test_bogie_squeal.py's pipeline and of the installed package's curving)
    r = _cosim("bogie-squeal", str(study), "--out", str(folder / "bogie_cluster"), "--scheduler", cluster["address"])
    assert r.returncode == 0, r.stdout + r.stderr
    loc = _cosim("bogie-squeal", str(study), "--out", str(folder / "bogie_local"), "--workers", "2", "--quiet")
    assert loc.returncode == 0, loc.stderr

    def cases(out):
        s = json.loads((folder / out / "summary.json").read_text())
        return {c["id"]: c for c in s["cases"]}

    a, b = cases("bogie_cluster"), cases("bogie_local")
    assert a == b and len(a) == 2 and all(c["status"] == "complete" for c in a.values())
    cur = json.loads((folder / "bogie_cluster" / "curving" / "curving_R150_V10_mu0.3" / "summary.json").read_text())
    assert cur["complete"] and set(cur["contacts"]) >= {"leading_inner", "trailing_outer"}


def test_a_killed_worker_loses_no_case_and_a_rerun_resumes(cluster):
    folder = cluster["client_dir"]
    sweep = _user_sweep(folder, "sweep_kill", "  contact.creepages.lateral: [0.002, 0.003, 0.004, 0.005]\n"
                                              "  wheel.damping_factor: [1.0, 2.0]\n", 0.6)
    out = folder / "out_kill"
    log = open(cluster["logs"] / "kill_run.log", "w")
    run = subprocess.Popen([sys.executable, "-m", "cosim.cli", "sweep", str(sweep), "--out", str(out), "--scheduler",
                            cluster["address"]], cwd=REPO, stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.time() + 600
        while not list(out.glob("cases/*/done.json")) and time.time() < deadline and run.poll() is None:
            time.sleep(0.2)
        first = {p.parent.name: p.stat().st_mtime_ns for p in out.glob("cases/*/done.json")}
        assert first and run.poll() is None, "the sweep ended before a worker could be killed"
        victim = cluster["workers"][0]
        os.kill(victim.pid, signal.SIGKILL)                     # a worker process dies in the middle
        victim.wait(timeout=30)
        assert run.wait(timeout=900) == 0, (cluster["logs"] / "kill_run.log").read_text()
    finally:
        if run.poll() is None:
            run.kill()
        log.close()
    s = json.loads((out / "summary.json").read_text())
    assert s["n_cases"] == 8 and s["n_complete"] == 8 and s["n_failed"] == 0
    for case, stamp in first.items():                          # the cases done before the kill are kept
        assert (out / "cases" / case / "done.json").stat().st_mtime_ns == stamp
    again = _cosim("sweep", str(sweep), "--out", str(out), "--scheduler", cluster["address"], "--quiet")
    assert again.returncode == 0, again.stderr
    assert json.loads((out / "summary.json").read_text())["n_skipped"] == 8
