"""The rows of the study tables (cosim/studies/executor.py): each analysis' columns, their order and values,
pinned on fixed analysis summaries (the analyses themselves replaced by fakes, so this runs in seconds)."""

import ast
import importlib
import inspect
import json
from pathlib import Path

import pytest

from tests.conftest import SCENARIOS

STABILITY = {"analysis": "stability", "nyquist_unstable_count": 2,
             "unstable": [{"frequency_hz": 1200.0}, {"frequency_hz": 3100.0}],
             "max_gain": {"frequency_hz": 1234.5, "loop_gain": 3.25, "mode": "(0,3) axial"}}
RUN = {"analysis": "run", "dominant_frequency_hz": 1500.0, "dominant_mode": "(0,3) axial", "stable": False,
       "dominant_direction": "lateral", "response": "limit cycle", "limit_cycle": {"reached": True}, "spl_dba": 95.5}
RUN_QUIET = {"analysis": "run", "dominant_frequency_hz": 800.0, "stable": True, "spl_dba": 62.0}
MITIGATE = {"analysis": "mitigate", "threshold": 4.25, "stable_side": "above", "current_value": 1.0,
            "current_stable": False, "never_stable": False, "boundaries": [{"value": 4.25}, {"value": 9.0}],
            "last_unstable_mode": {"mode": "(0,2) axial", "frequency_hz": 512.0},
            "least_max_gain": {"loop_gain": 0.5, "mode": "(0,4) axial"},
            "time_domain_confirmation": {"agrees": True}, "n_evaluations": 12, "flexible_threshold": None}
MITIGATE_NEVER = {"analysis": "mitigate", "threshold": None, "stable_side": None, "current_value": 1.0,
                  "current_stable": False, "never_stable": True, "boundaries": [], "last_unstable_mode": None,
                  "least_max_gain": None, "n_evaluations": 7, "flexible_threshold": 2.0}
CURVE = {"analysis": "curve", "turning_point": {"creepage": 0.0042, "abs_mu": 0.31}}

#: analysis name -> (module, function the executor's case runs, in the module where the analysis lives)
RUNNERS = {"stability": ("cosim.analyses.stability", "run_stability"),
           "run": ("cosim.analyses.time_domain", "run_time_domain"),
           "mitigate": ("cosim.studies.mitigation", "run_mitigation"),
           "curve": ("cosim.analyses.friction_characteristic", "run_friction_characteristic")}


@pytest.fixture
def fake_analyses(monkeypatch, tmp_path):
    """The four analyses replaced by fakes that write their summary (and the run a sound.wav) and return
    the summary set in ``summaries``; ``calls`` records how the executor called each."""
    monkeypatch.setenv("COSIM_FMU_BUILD_DIR", str(tmp_path / "fmus"))
    summaries, calls = {}, {}
    for name, (module, function) in RUNNERS.items():
        def fake(sc, *args, _name=name, **kwargs):
            out = next(a for a in args if isinstance(a, Path))          # the mitigation has the lever first
            calls[_name] = (type(sc).__name__, out.name, tuple(a for a in args if a is not out), kwargs)
            Path(out).mkdir(parents=True, exist_ok=True)
            (Path(out) / "summary.json").write_text(json.dumps(summaries[_name]))
            if _name == "run":
                (Path(out) / "sound.wav").write_bytes(b"RIFF")
                (Path(out) / "sound_passby.wav").write_bytes(b"RIFF")
            return summaries[_name]

        monkeypatch.setattr(importlib.import_module(module), function, fake)
    return summaries, calls


def _case(analyses, outputs="full", options=None):
    from cosim.studies.executor import run_scenario_task, scenario_task

    task, blobs = scenario_task("c1", SCENARIOS / "case01.yaml", {"time_domain.blocks": "native"}, analyses,
                                outputs, options)
    return run_scenario_task(task, blobs)


def test_the_row_of_each_analysis_has_its_columns_in_order(fake_analyses):
    summaries, calls = fake_analyses
    summaries.update(stability=STABILITY, run=RUN, mitigate=MITIGATE, curve=CURVE)
    got = _case(["stability", "run", "mitigate", "curve"], outputs="compact",
                options={"run": {"sounds": True, "squeal_threshold_dBA": 80.0},
                         "mitigate": {"lever": "friction", "range": [0.1, 0.5], "confirm": False}})
    assert list(got["row"].items()) == [
        ("status", "complete"), ("reason", None),
        ("stability.nyquist_unstable_count", 2), ("stability.n_unstable_frequencies", 2),
        ("stability.max_gain_hz", 1234.5), ("stability.max_gain", 3.25), ("stability.max_gain_mode", "(0,3) axial"),
        ("run.dominant_frequency_hz", 1500.0), ("run.dominant_mode", "(0,3) axial"), ("run.stable", False),
        ("run.dominant_direction", "lateral"), ("run.response", "limit cycle"), ("run.limit_cycle", True),
        ("run.spl_dba", 95.5), ("run.undecided", False),
        ("mitigate.threshold", 4.25), ("mitigate.stable_side", "above"), ("mitigate.current_value", 1.0),
        ("mitigate.current_stable", False), ("mitigate.never_stable", False), ("mitigate.n_boundaries", 2),
        ("mitigate.last_unstable_mode", "(0,2) axial"), ("mitigate.last_unstable_hz", 512.0),
        ("mitigate.least_max_gain", 0.5), ("mitigate.least_max_gain_mode", "(0,4) axial"),
        ("mitigate.time_domain_agrees", True), ("mitigate.n_evaluations", 12),
        ("mitigate.flexible_threshold", None), ("mitigate.flexible_stable_side", None),
        ("mitigate.squeal_threshold", None), ("mitigate.quiet_side", None),
        ("mitigate.squeals_at_current", None), ("mitigate.squeals_over_range", None), ("mitigate.creepages", None),
        ("curve.turning_point", 0.0042), ("curve.abs_mu_max", 0.31)]
    # how each analysis was called: into its own folder, with the study's settings
    assert calls == {
        "stability": ("Scenario", "stability", (), {"outputs": "compact"}),
        "run": ("Scenario", "run", (), {"quiet": True, "outputs": "compact", "write_sound": True,
                                        "squeal_threshold_dba": 80.0}),      # the study's, for the run's verdict
        "mitigate": ("Scenario", "mitigate", ("friction",), {"value_range": [0.1, 0.5], "confirm": False,
                                                            "quiet": True, "squeal_threshold_dba": 80.0}),
        "curve": ("Scenario", "curve", (), {"outputs": "compact"})}
    # a squealing case keeps its sounds
    assert {"run/sound.wav", "run/sound_passby.wav", "stability/summary.json"} <= set(got["files"])


def test_missing_fields_are_empty_cells_and_quiet_cases_lose_their_sounds(fake_analyses):
    summaries, calls = fake_analyses
    summaries.update(run=RUN_QUIET, mitigate=MITIGATE_NEVER)
    got = _case(["mitigate", "run"], options={"run": {"sounds": True, "squeal_threshold_dBA": 80.0}})
    assert list(got["row"].items()) == [
        ("status", "complete"), ("reason", None),
        ("mitigate.threshold", None), ("mitigate.stable_side", None), ("mitigate.current_value", 1.0),
        ("mitigate.current_stable", False), ("mitigate.never_stable", True), ("mitigate.n_boundaries", 0),
        ("mitigate.last_unstable_mode", None), ("mitigate.last_unstable_hz", None),
        ("mitigate.least_max_gain", None), ("mitigate.least_max_gain_mode", None),
        ("mitigate.time_domain_agrees", None), ("mitigate.n_evaluations", 7), ("mitigate.flexible_threshold", 2.0),
        ("mitigate.flexible_stable_side", None),
        ("mitigate.squeal_threshold", None), ("mitigate.quiet_side", None), ("mitigate.squeals_at_current", None),
        ("mitigate.squeals_over_range", None), ("mitigate.creepages", None),
        ("run.dominant_frequency_hz", 800.0), ("run.dominant_mode", None), ("run.stable", True),
        ("run.dominant_direction", None), ("run.response", None), ("run.limit_cycle", None),
        ("run.spl_dba", 62.0), ("run.undecided", False)]
    assert calls["mitigate"] == ("Scenario", "mitigate", ("damping",), {"value_range": None, "confirm": True,
                                                                        "quiet": True, "squeal_threshold_dba": 80.0})
    assert calls["run"][3] == {"quiet": True, "outputs": "full", "write_sound": True, "squeal_threshold_dba": 80.0}
    assert "run/summary.json" in got["files"] and not any(f.endswith(".wav") for f in got["files"])


def test_without_the_sounds_option_a_run_writes_none_and_keeps_what_it_wrote(fake_analyses):
    from cosim.analyses.verdict import DEFAULT_SQUEAL_THRESHOLD_DBA

    summaries, calls = fake_analyses
    summaries.update(run=RUN_QUIET)
    got = _case(["run"])
    assert calls["run"][3] == {"quiet": True, "outputs": "full", "write_sound": False,
                               "squeal_threshold_dba": DEFAULT_SQUEAL_THRESHOLD_DBA}
    assert "run/sound.wav" in got["files"]        # the option is off: the executor deletes nothing


def test_a_failing_analysis_is_a_failed_row_with_its_reason(fake_analyses, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("no convergence")

    monkeypatch.setattr(importlib.import_module("cosim.analyses.stability"), "run_stability", broken)
    assert _case(["stability"])["row"] == {"status": "failed", "reason": "RuntimeError: no convergence"}


def test_the_executor_knows_no_analysis_by_name():
    """Each analysis (or study) supplies its row: the executor has no if/elif on analysis names and does
    not import the mitigation study."""
    from cosim.studies import executor

    tree = ast.parse(inspect.getsource(executor))
    names = set(RUNNERS)
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            assert node.module != "cosim.studies.mitigation"
            assert not (node.module == "cosim.studies" and any(a.name == "mitigation" for a in node.names))
        if isinstance(node, ast.Compare):
            consts = {c.value for c in [node.left, *node.comparators] if isinstance(c, ast.Constant)}
            assert not consts & names, f"line {node.lineno}: a comparison with an analysis name"


def test_a_task_brings_the_module_of_a_study_analysis_to_a_fresh_worker(tmp_path):
    """A worker is a fresh process that imported nothing: the task carries each analysis by reference, so
    unpickling it imports the study that registered it (here the mitigation)."""
    import pickle
    import subprocess
    import sys

    import cosim.studies.mitigation  # noqa: F401 - registers "mitigate", as the bogie mitigation study does
    from cosim.studies.executor import scenario_task

    task, _ = scenario_task("c1", SCENARIOS / "case01.yaml", {}, ["mitigate", "stability"])
    (tmp_path / "task.pkl").write_bytes(pickle.dumps(task))
    code = ("import pickle, sys; t = pickle.load(open(sys.argv[1], 'rb')); "
            "from cosim.studies.executor import case_analysis; "
            "print([a.name for a in t.analyses], case_analysis('mitigate').row.__module__)")
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path / "task.pkl")], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["['mitigate',", "'stability']", "cosim.studies.mitigation"]


def test_an_unknown_analysis_is_a_failed_case_with_the_reason(tmp_path):
    from cosim.studies.executor import scenario_jobs

    jobs, failed = scenario_jobs([{"id": "c1", "set": {}}], SCENARIOS / "case01.yaml", tmp_path, ["stability", "x"])
    assert jobs == [] and failed["c1"]["status"] == "failed"
    assert failed["c1"]["reason"] == "ValueError: unknown analysis 'x'"
