"""Study cases on Dask: tasks carry data, results come back as data (docs/cluster.md).

A worker of a real cluster is another machine: it has the Python environment with this package,
but none of the client's files. So:

* A scenario case goes out as a :class:`ScenarioTask`: the scenario's YAML data with the case's
  overrides applied, the analyses it runs (:class:`CaseAnalysis`: each analysis, or study, gives its
  own run and its own columns of the study table), and every file it names that is not shipped with
  the package (a user wheel or rail definition, a third-party FMU) by its SHA-256. The file contents
  go to the cluster once, content-addressed (``client.scatter`` under the key ``file-<sha256>``); a
  worker gets each once and keeps it in its own cache folder. A curving case carries its measured
  profiles as points (cosim/input/curving.py).
* The worker runs the analyses into a private temporary folder and returns the folder as data:
  ``{"row": ..., "files": {relative path: bytes}}``. It never raises: a failing case is a row with
  its reason, and what it wrote so far comes back too.
* The client writes each case's folder as it arrives, atomically (a temporary folder renamed into
  place, ``done.json`` inside it), so a run stopped at any moment keeps every case it received.
* Resume has one mechanism for every kind of case: ``done.json`` holds the case's status and its
  key, a hash of everything the result depends on (the scenario data after the overrides, the
  contents of its files, the analyses, the package's version and shipped data), and
  the SHA-256 of every file of the case's folder; a complete case with the same key whose files
  are all there unchanged is not run again (an edited or missing file makes it run again).
* A case whose worker dies is run again by the scheduler on another worker (Dask reschedules the
  tasks of a lost worker); a case lost three times is recorded as failed.
* Each worker process has one private folder (``tempfile.mkdtemp``: mode 0700, an unpredictable
  name), with ``files/`` (the scattered files, each reused only while its SHA-256 is its key),
  ``fmus/`` (``COSIM_FMU_BUILD_DIR``: the FMUs it builds from the package, keyed by content and
  verified on reuse, fmus/builder.py) and ``cases/`` (each case's workspace).
"""

from __future__ import annotations

import atexit
import copy
import hashlib
import json
import os
import re
import shutil
import stat
import sys
import tempfile
import time
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from components.io.errors import InputError
from components.io.shipped import DATA_DIR
from components.io.yamlio import safe_dump_text
from components.structures.definitions import resolve_definition_path
from cosim.input.scenario import Scenario
from cosim.version import __version__

#: the fields of a contact scenario that name files (relative to the scenario, or shipped)
FILE_FIELDS = (("wheel", "definition"), ("wheel", "fmu"), ("rail", "definition"), ("rail", "fmu"))
DONE = "done.json"
HEX64 = re.compile(r"[0-9a-f]{64}")


# ---- keys -----------------------------------------------------------------------------------
def content_key(*parts) -> str:
    """A hash of JSON-able parts (bytes by their SHA-256): the resume key of a case."""
    def default(o):
        if isinstance(o, bytes | bytearray):
            return hashlib.sha256(o).hexdigest()
        return str(o)

    return hashlib.sha1(json.dumps(parts, sort_keys=True, default=default).encode()).hexdigest()


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


@lru_cache(maxsize=8)
def shipped_data_key(folder: Path = DATA_DIR) -> str:
    """A hash of the shipped data (components/data: definitions, vehicle parameters, creep tables)."""
    h = hashlib.sha256()
    for p in sorted(Path(folder).glob("*.yaml")):
        h.update(p.name.encode() + b"\0" + hashlib.sha256(p.read_bytes()).digest())
    return h.hexdigest()


@lru_cache(maxsize=1)
def _code_key() -> str:
    from components.io.cache import source_key

    return source_key(("components", "cosim", "fmus"))


def package_key() -> str:
    """The package's part of every resume key: its version, its shipped data and its code (the sources of
    components/, cosim/ and fmus/, components.io.cache.source_key), so that a case computed with other
    shipped data (a shipped wheel's modes, say) or other code is not reused. The code is in it because the
    version alone was not enough: between two releases a result computed before a change of the code (a
    curving summary without a field the new squeal cases read) was reused and silently gave the old answer."""
    return f"{__version__} {shipped_data_key()} {_code_key()}"


# ---- the analyses of a scenario case -------------------------------------------------------------
@dataclass(frozen=True)
class CaseAnalysis:
    """An analysis a scenario case runs by name (a sweep's ``analyses``, the studies' cases).

    ``run(scenario, folder, outputs, options)`` writes the analysis into the case's ``<name>/`` folder
    and returns its summary (``options``: the study's settings of this analysis, {} if none);
    ``row(summary)`` gives its columns of the study table, which the executor names ``<name>.<column>``;
    ``finish(folder, row, options)``, if any, runs after every analysis of the case, with its whole row;
    ``skip(row, options)``, if any, runs before it with the row so far: a reason (text) leaves the analysis out,
    recorded as ``<name>.skipped`` (the time domain of a stable case, cosim.analyses.time_domain.skip_reason).
    A task carries these functions by reference (pickled as module and name), so a worker imports the
    module that defines them."""

    name: str
    run: Callable
    row: Callable
    finish: Callable | None = None
    skip: Callable | None = None


#: name -> CaseAnalysis: the analyses of cosim.analyses (registered on first use) and those a study
#: registers with :func:`register_case_analysis` when it is imported (cosim/studies/mitigation.py)
CASE_ANALYSES: dict[str, CaseAnalysis] = {}


def register_case_analysis(name: str, run: Callable, row: Callable, finish: Callable | None = None,
                           skip: Callable | None = None) -> CaseAnalysis:
    """Let study cases run the analysis ``name`` (see :class:`CaseAnalysis`)."""
    CASE_ANALYSES[name] = CaseAnalysis(name, run, row, finish, skip)
    return CASE_ANALYSES[name]


def keep_squealing_sounds(folder: Path, row: dict, options: dict) -> None:
    """With the study's ``sounds`` option, a run's sound files stay only in a squealing case's folder
    (cosim/analyses/verdict.py, at the study's ``squeal_threshold_dBA``)."""
    from cosim.studies.criteria import squeals

    if options.get("sounds") and not squeals({"status": "complete", **row}, options.get("squeal_threshold_dBA")):
        for p in folder.glob("sound*.wav"):
            p.unlink()


@lru_cache(maxsize=1)
def _register_the_analyses() -> None:
    """The analyses of cosim.analyses a case can run (imported on first use: they bring plotting and numba)."""
    from cosim.analyses import friction_characteristic, stability, time_domain

    for name, module, finish in (("stability", stability, None), ("run", time_domain, keep_squealing_sounds),
                                 ("curve", friction_characteristic, None)):
        register_case_analysis(name, module.run_case, module.summary_row, finish, getattr(module, "skip_reason", None))


def case_analysis(name: str) -> CaseAnalysis:
    """The analysis a case runs under ``name``; ValueError if none is registered so."""
    _register_the_analyses()
    try:
        return CASE_ANALYSES[name]
    except KeyError:
        raise ValueError(f"unknown analysis {name!r}") from None


# ---- the task of a scenario case ---------------------------------------------------------------
@dataclass(frozen=True)
class ScenarioTask:
    """One contact-scenario case as data: what a worker without the client's files needs."""

    case_id: str
    document: dict            # the scenario's YAML data, overrides applied; file fields hold "<sha256>/<name>"
    name: str                 # the base file's name (messages, the results' scenario.yaml)
    files: dict               # field path ("wheel.definition") -> (sha256, file name)
    analyses: tuple           # the CaseAnalysis of each analysis, in order
    key: str
    outputs: str = "full"     # what each case folder holds (cosim.output.results.OUTPUTS)
    options: dict = None      # settings of the analyses, e.g. {"mitigate": {"lever": "damping", "range": None}}


def scenario_task(case_id: str, base_path, overrides: dict, analyses, outputs: str = "full",
                  options: dict | None = None) -> tuple[ScenarioTask, dict]:
    """The task of a case and the contents of its files {sha256: bytes}. The scenario is checked here,
    on the client, so that a bad case names the client's file and field (InputError), and so are the
    analyses' names (ValueError)."""
    base = Path(base_path)
    # every check, with the client's files; an error in an override names the case
    sc = Scenario.load(base, overrides=copy.deepcopy(overrides), origin=f"case {case_id}, set")
    steps = tuple(case_analysis(a) for a in analyses)
    data = copy.deepcopy(sc.document)
    files, blobs = {}, {}
    for body, field in FILE_FIELDS:
        section = data.get(body) or {}
        name = section.get(field)
        if name is None:
            continue
        if field == "definition":
            path = resolve_definition_path(name, base.parent)
            if path.resolve().is_relative_to(DATA_DIR.resolve()):
                continue                                               # shipped: every worker has it
        else:
            path = Path(name) if Path(name).is_absolute() else base.parent / name
        content = path.read_bytes()
        digest = sha256(content)
        blobs[digest] = content
        files[f"{body}.{field}"] = (digest, path.name)
        section[field] = f"{digest}/{path.name}"
    key = content_key(data, sorted(files.items()), list(analyses), outputs, options or {}, package_key())
    return ScenarioTask(case_id, data, base.name, files, steps, key, outputs, dict(options or {})), blobs


_WORKER_ROOT: dict = {}          # pid -> this worker process's private folder


def _worker_root() -> Path:
    """This process's private folder, made fresh (``tempfile.mkdtemp``: mode 0700, an unpredictable
    name) once per process and removed at its exit; checked on every use (components/io/cache.py)."""
    from components.io.cache import check_private

    pid = os.getpid()
    root = _WORKER_ROOT.get(pid)
    if root is None or not os.path.isdir(root):
        root = Path(tempfile.mkdtemp(prefix=f"cosim-worker-{pid}-"))
        _WORKER_ROOT[pid] = root
        atexit.register(shutil.rmtree, root, True)
    check_private(root)
    return root


def _worker_folder(kind: str) -> Path:
    """This worker process's own private folder for ``kind`` (files, fmus, cases)."""
    from components.io.cache import private_folder

    return private_folder(_worker_root() / kind)


def _cached_file_ok(path: Path, digest: str) -> bool:
    try:
        if not stat.S_ISREG(os.lstat(path).st_mode):
            return False
        return sha256(path.read_bytes()) == digest
    except OSError:
        return False


def _materialise(files: dict, blobs: dict) -> dict:
    """The task's files in this worker's cache {field path: local path}. A cached file is reused only
    if its SHA-256 is its key; otherwise (missing, changed, not a regular file) it is written anew
    from the task's data, itself checked against the key."""
    from components.io.cache import private_folder

    out = {}
    for field, (digest, name) in files.items():
        if not HEX64.fullmatch(str(digest)) or Path(name).name != name or name in ("", ".", ".."):
            raise RuntimeError(f"{field}: bad file key {digest!r}/{name!r}")
        path = _worker_folder("files") / digest / name
        if not _cached_file_ok(path, digest):
            content = blobs[digest]
            if sha256(content) != digest:
                raise RuntimeError(f"{field}: the file {name} arrived damaged (its SHA-256 differs)")
            folder = private_folder(path.parent)
            if os.path.isdir(path) and not os.path.islink(path):
                shutil.rmtree(path)                 # a rename replaces a file or a link, not a folder
            fd, part = tempfile.mkstemp(prefix=f".{name[:40]}.", suffix=".part", dir=folder)
            with os.fdopen(fd, "wb") as fh:
                fh.write(content)
            os.replace(part, path)
        out[field] = path
    return out


def _use_worker_fmu_folder() -> None:
    """FMUs in this worker's private folder (fmus/builder.py keys and verifies them there too)."""
    os.environ.setdefault("COSIM_FMU_BUILD_DIR", str(_worker_folder("fmus")))


def folder_as_data(folder: Path) -> dict:
    """A results folder as {relative path: bytes}: what a worker returns for the client to write."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@contextmanager
def case_workspace(name: str):
    """A private temporary folder for one case in this worker's own folder, removed afterwards."""
    work = Path(tempfile.mkdtemp(prefix=f"{name[:40]}-", dir=_worker_folder("cases")))
    try:
        yield work
    finally:
        shutil.rmtree(work, ignore_errors=True)


def run_analyses(sc: Scenario, out: Path, analyses, outputs: str = "full", options: dict | None = None) -> dict:
    """The analyses (:class:`CaseAnalysis`) of one case into ``out``, each into its own folder (``outputs``:
    full or compact, cosim.outputs.OUTPUTS); the row of the study table (prefixed by analysis)."""
    settings = {a.name: (options or {}).get(a.name, {}) for a in analyses}
    row = {}
    for a in analyses:
        reason = a.skip(row, settings[a.name]) if a.skip is not None else None
        if reason:
            row[f"{a.name}.skipped"] = reason
            continue
        row.update({f"{a.name}.{k}": v for k, v in a.row(a.run(sc, out / a.name, outputs, settings[a.name])).items()})
    for a in analyses:
        if a.finish is not None and (out / a.name).exists():
            a.finish(out / a.name, row, settings[a.name])
    return row


def run_scenario_task(task: ScenarioTask, blobs: dict) -> dict:
    """One scenario case (in a worker): {"row", "files"}; never raises."""
    _use_worker_fmu_folder()
    with case_workspace(task.case_id) as work:
        try:
            local = _materialise(task.files, blobs)
            data = copy.deepcopy(task.document)
            for field, path in local.items():
                body, name = field.split(".")
                data[body][name] = str(path)
            sc = Scenario.from_text(safe_dump_text(data, sort_keys=False), task.name, base_dir=work)
            row = {"status": "complete", "reason": None,
                   **run_analyses(sc, work, task.analyses, task.outputs, task.options)}
        except Exception as exc:  # noqa: BLE001 - a failing case is a row with its reason, the study goes on
            row = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}"}
        return {"row": row, "files": folder_as_data(work)}


# ---- the client's side: results folders ---------------------------------------------------------
FILES_KEY = "files_sha256"


def completed(folder: Path, key: str) -> dict | None:
    """The row of a case already complete in ``folder`` with this key and every file it wrote there
    unchanged (their SHA-256 in done.json), or None."""
    folder = Path(folder)
    done = folder / DONE
    if not done.exists():
        return None
    try:
        prev = json.loads(done.read_text())
        if not isinstance(prev, dict) or prev.get("status") != "complete" or prev.get("case_key") != key:
            return None
        hashes = prev.pop(FILES_KEY, None)
        if not isinstance(hashes, dict):
            return None                          # no record of its files: not trusted, run again
        for rel, digest in hashes.items():
            p = folder / rel
            if not p.is_file() or p.is_symlink() or sha256(p.read_bytes()) != digest:
                return None
    except (OSError, ValueError, TypeError):
        return None
    return prev


def write_case(folder: Path, result: dict, key: str) -> dict:
    """Write a case's returned folder atomically (a temporary folder, then renamed into place, replacing
    an older one); ``done.json`` holds the row, the key and the SHA-256 of each file. Returns the row."""
    folder = Path(folder)
    folder.parent.mkdir(parents=True, exist_ok=True)
    part = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", suffix=".part", dir=folder.parent))
    hashes = {}
    for rel, content in result.get("files", {}).items():
        p = part / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(content)
        hashes[rel] = sha256(content)
    row = {**result["row"], "case_key": key}
    (part / DONE).write_text(json.dumps({**row, FILES_KEY: hashes}, default=str) + "\n")
    old = None
    if folder.exists():
        old = folder.with_name(f".{folder.name}.{os.getpid()}.old")
        os.replace(folder, old)
    os.replace(part, folder)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
    return row


@dataclass
class Job:
    """A case for :func:`run_jobs`: the worker function and its arguments, where its folder goes, its key."""

    case_id: str
    folder: Path
    key: str
    function: object
    args: tuple
    blobs: dict | None = None          # {sha256: bytes} of the files it needs (scattered once)


#: a local cluster shares the machine's cores with its client: no statistical profiler in the workers (a stack
#: sample every 10 ms), no GIL sampling every 1 ms, the system monitor every 2 s rather than 0.5 s (the dashboard's
#: graphs are coarser). A cluster of the user's (``--scheduler``) keeps its own settings.
LOCAL_CLUSTER_CONFIG = {"distributed.worker.profile.enabled": False, "distributed.admin.system-monitor.gil.enabled":
                        False, "distributed.admin.system-monitor.interval": "2s"}


@contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None, n_tasks: int | None = None,
                quiet: bool = True):
    """A Dask client: on ``scheduler``, or on a local cluster of single-threaded worker processes (one per
    core, no more than ``n_tasks``, with LOCAL_CLUSTER_CONFIG) that is stopped afterwards. Prints the dashboard's
    address."""
    import dask
    from dask.distributed import Client, LocalCluster

    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        n = workers or max(1, min(os.cpu_count() or 1, n_tasks or os.cpu_count() or 1))
        with dask.config.set(LOCAL_CLUSTER_CONFIG):        # the workers take a copy of it
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0")
            client = Client(cluster)
    if not quiet:
        n_workers = len(client.scheduler_info().get("workers", {}))
        print(f"Dask: {client.scheduler.address} with {n_workers} worker(s); dashboard {client.dashboard_link}",
              flush=True)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


class StudyProgress:
    """One line per arriving case: cases done, failed and remaining, and the estimated time left."""

    def __init__(self, label: str, total: int, quiet: bool = False, stream=None):
        self.label, self.total, self.quiet = label, total, quiet
        self.stream = stream or sys.stdout
        self.done = self.failed = 0
        self.t0 = time.perf_counter()

    def eta_s(self) -> float | None:
        n = self.done + self.failed
        if n == 0:
            return None
        return (time.perf_counter() - self.t0) / n * (self.total - n)

    def update(self, case_id: str, row: dict) -> None:
        if row.get("status") == "complete":
            self.done += 1
        else:
            self.failed += 1
        if self.quiet:
            return
        n = self.done + self.failed
        eta = self.eta_s()
        left = f", about {_duration(eta)} left" if eta is not None and n < self.total else ""
        state = row.get("status") if row.get("status") == "complete" else f"failed ({row.get('reason')})"
        print(f"  {self.label} [{n}/{self.total}] {case_id}: {state} | done {self.done}, failed {self.failed}, "
              f"remaining {self.total - n}{left}", file=self.stream, flush=True)


def _duration(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


def split_completed(jobs: list[Job]) -> tuple[dict, list[Job]]:
    """({case_id: row} of the jobs already complete with their key, marked ``skipped``; the others)."""
    rows, todo = {}, []
    for j in jobs:
        prev = completed(j.folder, j.key)
        if prev is not None:
            rows[j.case_id] = {**prev, "skipped": True}
        else:
            todo.append(j)
    return rows, todo


def run_jobs(client, jobs: list[Job], label: str = "case", quiet: bool = False) -> dict:
    """Run jobs on the cluster, skipping those complete with the same key; write each folder as its
    result arrives. Returns {case_id: row} (rows of skipped cases carry ``skipped: True``)."""
    rows, todo = split_completed(jobs)
    return {**rows, **_run_pending(client, todo, label, quiet)} if todo else rows


def _run_pending(client, todo: list[Job], label: str, quiet: bool) -> dict:
    from dask.distributed import as_completed

    rows = {}
    blobs = {}
    for j in todo:
        blobs.update(j.blobs or {})
    # broadcast: every worker keeps a copy, so a file is not lost with a worker
    scattered = client.scatter({f"file-{k}": v for k, v in blobs.items()}, broadcast=True) if blobs else {}
    futures = {}
    for j in todo:
        extra = ({k: scattered[f"file-{k}"] for k in j.blobs},) if j.blobs is not None else ()
        fut = client.submit(j.function, *j.args, *extra, key=f"{label}-{j.case_id}-{j.key[:10]}", pure=False)
        futures[fut] = j
    progress = StudyProgress(label, len(todo), quiet)
    for fut in as_completed(list(futures)):
        j = futures.pop(fut)
        try:
            result = fut.result()
        except Exception as exc:  # noqa: BLE001 - a case lost with its workers is a failed case
            result = {"row": {"status": "failed", "reason": f"{type(exc).__name__}: {exc}"}, "files": {}}
        fut.release()
        rows[j.case_id] = write_case(j.folder, result, j.key)
        progress.update(j.case_id, rows[j.case_id])
    return rows


def scenario_jobs(cases: list, base_path, out_dir, analyses, outputs: str = "full",
                  options: dict | None = None) -> tuple[list[Job], dict]:
    """Jobs of scenario cases {id, set[, base, analyses]}, and the rows of cases that fail already on the
    client (a bad override, a missing file)."""
    jobs, failed = [], {}
    for c in cases:
        folder = Path(out_dir) / "cases" / c["id"]
        try:
            task, blobs = scenario_task(c["id"], c.get("base", base_path), c["set"], c.get("analyses", analyses),
                                        outputs, options)
        except (InputError, OSError, ValueError) as exc:
            row = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}"}
            failed[c["id"]] = write_case(folder, {"row": row, "files": {}}, content_key(c["id"], str(exc)))
            continue
        jobs.append(Job(c["id"], folder, task.key, run_scenario_task, (task,), blobs))
    return jobs, failed


def execute(cases: list, base_path, out_dir, analyses, scheduler: str | None = None, workers: int | None = None,
            quiet: bool = False, client=None, outputs: str = "full", options: dict | None = None) -> dict:
    """Run scenario cases {id, set[, base, analyses]} on Dask (``client``, or a local cluster, or
    ``scheduler``); every case's folder is ``out_dir/cases/<id>/`` with its ``done.json``. Returns {id: row}."""
    jobs, rows = scenario_jobs(cases, base_path, out_dir, analyses, outputs, options)
    done, todo = split_completed(jobs)
    rows.update(done)
    if not todo:
        return rows
    if client is None:
        with dask_client(scheduler, workers, len(todo), quiet=quiet) as own:
            return {**rows, **_run_pending(own, todo, "case", quiet)}
    return {**rows, **_run_pending(client, todo, "case", quiet)}


__all__ = ["FILE_FIELDS", "DONE", "content_key", "sha256", "shipped_data_key", "package_key", "CaseAnalysis",
           "CASE_ANALYSES", "register_case_analysis", "keep_squealing_sounds", "case_analysis", "ScenarioTask",
           "scenario_task", "run_analyses", "run_scenario_task", "folder_as_data", "case_workspace", "completed",
           "write_case", "Job", "LOCAL_CLUSTER_CONFIG", "dask_client", "StudyProgress", "split_completed", "run_jobs",
           "scenario_jobs",
           "execute"]
