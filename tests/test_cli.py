"""The command line end to end: files written, exit codes, messages without tracebacks."""

import json
import subprocess
import sys

import pytest

from .conftest import REPO, SCENARIOS


def cosim(*args, cwd=REPO):
    return subprocess.run([sys.executable, "-m", "cosim.cli", *map(str, args)], cwd=cwd, capture_output=True,
                          text=True, timeout=600)


def test_friction_command_writes_its_results(tmp_path):
    out = tmp_path / "friction"
    r = cosim("friction", SCENARIOS / "case01.yaml", "--out", out, "--points", 121)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is True and s["analysis"] == "friction"
    for f in ("friction_curve.png", "friction_curve.csv", "scenario.yaml"):
        assert (out / f).stat().st_size > 0
    tp = s["turning_point"]
    # physics: the turning point lies in the creepage range where the contact saturates and
    # |mu| there is below mu0 because of the falling law
    assert 0.001 < tp["creepage"] < 0.02
    assert tp["abs_mu"] < 0.3
    assert s["steepest_falling_slope"]["d_abs_mu_d_creepage"] < 0
    assert s["steepest_falling_slope"]["creepage"] > tp["creepage"]


def test_the_old_command_name_curve_still_runs_the_friction_characteristic(tmp_path):
    """`cosim curve` (the name before `cosim friction`) is kept as an alias: same results, same folder
    name by default (results/<scenario>-friction)."""
    new = cosim("friction", "case01", "--points", 31, "--quiet", cwd=tmp_path)
    old = cosim("curve", "case01", "--out", tmp_path / "old", "--points", 31, "--quiet", cwd=tmp_path)
    assert new.returncode == old.returncode == 0, new.stderr + old.stderr
    a = json.loads((tmp_path / "results" / "case01-friction" / "summary.json").read_text())
    b = json.loads((tmp_path / "old" / "summary.json").read_text())
    assert b["analysis"] == "friction"
    assert a["turning_point"] == b["turning_point"] and a["steady_state"] == b["steady_state"]
    from cosim.commands_doc import docs_markdown

    doc = docs_markdown()                        # the alias is said once, in the command's help; no section
    assert doc.count("## `cosim friction`") == 1 and "## `cosim curve`" not in doc
    r = cosim("report", tmp_path / "old", "--quiet")
    assert r.returncode == 0, r.stderr
    assert "turning point" in (tmp_path / "old" / "report.html").read_text()


def test_the_python_facade_names_the_friction_characteristic(tmp_path):
    import cosim as api

    sc = api.shipped("case01")
    s = api.friction_characteristic(sc, tmp_path / "new", points=31)
    with pytest.warns(DeprecationWarning, match="friction_characteristic"):
        old = api.friction_curve(sc, tmp_path / "old", points=31)
    assert s["analysis"] == "friction" and old["turning_point"] == s["turning_point"]


def test_set_override_changes_the_analysis(tmp_path):
    a = cosim("curve", SCENARIOS / "case01.yaml", "--out", tmp_path / "a", "--points", 61, "--quiet")
    b = cosim("curve", SCENARIOS / "case01.yaml", "--out", tmp_path / "b", "--points", 61, "--quiet",
              "--set", "contact.friction.mu0=0.4")
    assert a.returncode == b.returncode == 0
    ma = json.loads((tmp_path / "a" / "summary.json").read_text())["turning_point"]["abs_mu"]
    mb = json.loads((tmp_path / "b" / "summary.json").read_text())["turning_point"]["abs_mu"]
    assert mb == pytest.approx(ma * 0.4 / 0.3, rel=0.1)


@pytest.mark.parametrize("edit,field", [
    (("contact:", "contact:\n  speling: 1"), "contact.speling"),
    (("mu0: 0.3", "mu0: -0.3"), "contact.friction.mu0"),
    (("lateral: 0.02", "lateral: .nan"), "contact.creepages.lateral"),
    (("contact_angle_deg: 0.0", "contact_angle_deg: 95.0"), "contact.contact_angle_deg"),
    (("range_hz: [0.0, 5000.0]", "range_hz: [5000.0, 0.0]"), "frequency.range_hz"),
    (("definition: class158_wheel_right.yaml", "definition: nowhere.yaml"), "wheel.definition"),
])
def test_bad_scenario_exits_2_and_names_the_field(tmp_path, edit, field):
    text = (SCENARIOS / "case01.yaml").read_text()
    assert edit[0] in text
    p = tmp_path / "bad.yaml"
    p.write_text(text.replace(edit[0], edit[1], 1))
    r = cosim("curve", p, "--out", tmp_path / "o")
    assert r.returncode == 2
    assert field in r.stderr and "bad.yaml:" in r.stderr
    assert "Traceback" not in r.stderr


def test_bad_definition_referenced_by_a_scenario_exits_2(tmp_path):
    wheel = (REPO / "components" / "data" / "single_mode_wheel.yaml").read_text()
    (tmp_path / "w.yaml").write_text(wheel.replace("modal_mass_kg: 298.3", "modal_mass_kg: 0.0"))
    sc = (SCENARIOS / "single_mode_wheel_stable.yaml").read_text().replace("single_mode_wheel.yaml", "w.yaml")
    (tmp_path / "s.yaml").write_text(sc)
    r = cosim("curve", tmp_path / "s.yaml", "--out", tmp_path / "o")
    assert r.returncode == 2
    assert "w.yaml" in r.stderr and "modal_mass_kg" in r.stderr and "Traceback" not in r.stderr


def test_bench_prints_json():
    r = cosim("bench", "--only", "fastsim")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["fastsim_us"] > 0


def test_stability_command_writes_summary_and_plots(tmp_path):
    out = tmp_path / "st"
    r = cosim("stability", SCENARIOS / "single_mode_wheel_unstable.yaml", "--out", out)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    for key in ("unstable", "max_gain", "nyquist_unstable_count", "roots"):
        assert key in s
    assert s["nyquist_unstable_count"] == 2
    assert s["unstable"][0]["mode"] == "axle"
    assert s["roots"]["full"][0]["real_per_s"] > 0
    for f in ("eigenloci_modulus.png", "nyquist.png", "roots.png", "mobilities.png", "eigenloci.npz",
              "eigenloci.csv", "eigenloci.mat"):
        assert (out / f).stat().st_size > 0


@pytest.mark.parametrize("setting,field", [
    ("frequency.range_hz=[100, 100]", "frequency.range_hz"),
    ("frequency.range_hz=[-10, 100]", "frequency.range_hz"),
    ("contact.contact_angle_deg=-90", "contact.contact_angle_deg"),
    ("contact.creepages.spin_per_m=.nan", "contact.creepages.spin_per_m"),
])
def test_stability_bad_input_exits_2(tmp_path, setting, field):
    r = cosim("stability", SCENARIOS / "case01.yaml", "--out", tmp_path / "o", "--set", setting)
    assert r.returncode == 2
    assert field in r.stderr and "Traceback" not in r.stderr


# ---- command-line options are input too ----------------------------------------------------------

@pytest.mark.parametrize("args,option", [
    (["run", "case01", "--duration", "-1"], "--duration"),
    (["stability", "case01", "--density", "-3"], "--density"),
    (["curve", "case01", "--points", "many"], "--points"),
    (["run", "case01", "--out", "/proc/no/such/folder"], "--out"),
    (["sweep", "x.yaml", "--workers", "0"], "--workers"),
    (["bench", "--only", "everything"], "--only"),
])
def test_bad_option_exits_2_and_names_the_option(tmp_path, args, option):
    r = cosim(*args, cwd=tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    assert option in r.stderr and "Traceback" not in r.stderr


def test_global_quiet_is_not_reset_by_the_sub_command(tmp_path):
    loud = cosim("curve", "case01", "--out", tmp_path / "a", "--points", 21, cwd=tmp_path)
    quiet = cosim("--quiet", "curve", "case01", "--out", tmp_path / "b", "--points", 21, cwd=tmp_path)
    assert loud.returncode == quiet.returncode == 0, loud.stderr + quiet.stderr
    assert "turning point" in loud.stdout and quiet.stdout == ""


def _options():
    """(sub-command path, its positional arguments and required options, option action) for every option of
    every (nested) sub-command that takes a value, read from the parser itself (a new option is covered
    without editing this)."""
    import argparse

    from cosim.cli import build_parser

    positionals = {"scenario": "case01", "sweep": "sweep.yaml", "fmu": "wheel.fmu", "track": None,
                   "csv": "measured.csv", "folder": "results-folder", "definition": "class158_wheel_right"}

    def commands(parser, path=()):
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sp in action.choices.items():
                    if sp.prog.endswith(f" {name}"):            # not an old name kept as an alias (`curve`)
                        yield from commands(sp, (*path, name))
        if path:
            yield path, parser

    out = []
    for path, sp in commands(build_parser()):
        pos = [positionals[a.dest] for a in sp._actions if not a.option_strings and positionals.get(a.dest)]
        needed = {a.option_strings[-1]: a.choices[0] if a.choices else "x" for a in sp._actions
                  if a.required and a.option_strings}
        for a in sp._actions:
            if a.option_strings and a.nargs != 0 and a.dest != "help":
                others = [f"{o}={v}" for o, v in needed.items() if o != a.option_strings[-1]]
                out.append((" ".join(path), pos + others, a))
    return out


OPTIONS = _options()


def test_every_sub_command_with_options_is_covered():
    assert {c for c, _, _ in OPTIONS} >= {"run", "stability", "friction", "curving", "geometry", "track", "fit",
                                         "sweep", "bogie-squeal", "report", "bench", "fmus build", "fmus check",
                                         "wheels export", "export"}


def _value_text():
    from hypothesis import strategies as st

    numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10 ** 12, 10 ** 12))
    return st.one_of(numbers.map(repr), numbers.map(str), st.text(max_size=12),
                     st.sampled_from(["0", "-0", "1e309", "nan", "inf", "-inf", "0x10", "1_000", "", " 3", "1e-300"]))


@pytest.mark.parametrize("command,positional,action", OPTIONS,
                         ids=[f"{c} {a.option_strings[0]}" for c, _, a in OPTIONS])
def test_random_option_values_are_accepted_in_their_domain_or_exit_2_naming_the_option(
        tmp_path, monkeypatch, capsys, command, positional, action):
    """Property: whatever text an option gets, the command line either accepts it (and then a
    numeric value lies in the option's declared domain, a choice is one of its choices) or stops
    with exit status 2 and a message that names the option: never another exception."""
    from hypothesis import HealthCheck, given, settings

    from components.io.errors import InputError
    from cosim.cli import parse_args

    monkeypatch.chdir(tmp_path)                  # --out folders are made here
    option = action.option_strings[-1]

    @settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(_value_text())
    def check(text):
        argv = [*command.split(), *positional, f"{option}={text}"]
        try:
            args = parse_args(argv)
        except SystemExit as exc:
            assert exc.code == 2
            err = capsys.readouterr().err
            assert option in err, err
            return
        except InputError as exc:
            assert option in str(exc), str(exc)
            return
        value = getattr(args, action.dest)
        value = value[-1] if isinstance(value, list) else value
        spec = getattr(action.type, "field", None)
        if spec is not None:
            import math

            assert math.isfinite(value)
            if spec.minimum is not None:
                assert value > spec.minimum if spec.exclusive_minimum else value >= spec.minimum
            if spec.maximum is not None:
                assert value < spec.maximum if spec.exclusive_maximum else value <= spec.maximum
        if action.choices is not None:
            assert value in action.choices

    check()
