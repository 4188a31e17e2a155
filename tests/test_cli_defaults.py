"""The command line keeps no defaults of its own (issue 22): an option that stands for a scenario field
has that field's default and domain, read from the schema; the curving runs on the typed curving
scenario, built from the options as from a file."""

from __future__ import annotations

import argparse

import pytest

from components.io.schema import field_at

#: (command, option, schema, field) for every option that stands for a scenario field. "override":
#: the option changes the scenario it is given, so its default is the scenario's (None on the command line).
SCHEMA_OPTIONS = [
    ("curve", "--points", "contact", "curve.points", "override"),
    ("run", "--duration", "contact", "time_domain.duration_s", "override"),
    ("geometry", "--inclination", "curving", "track.rail_inclination", "default"),
    ("geometry", "--profile-smoothing", "curving", "track.profile_smoothing_mm", "default"),
    ("curving", "--vehicle", "curving", "vehicle.parameters", "default"),
    ("curving", "--radius", "curving", "curve.radius_m", "default"),
    ("curving", "--speed", "curving", "curve.speed_m_s", "default"),
    ("curving", "--cant-deg", "curving", "curve.cant_deg", "default"),
    ("curving", "--friction", "curving", "curve.friction", "default"),
    ("curving", "--inclination", "curving", "track.rail_inclination", "default"),
    ("curving", "--settle", "curving", "integration.settle_s", "default"),
    ("curving", "--rail-inclination", "curving", "track.rail_inclination", "default"),
    *((command, option, "curving", path, "default") for command in ("bogie-squeal", "mitigate")
      for option, path in (("--vehicle", "vehicle.parameters"), ("--radius", "curve.radius_m"),
                           ("--speed", "curve.speed_m_s"), ("--cant-deg", "curve.cant_deg"),
                           ("--friction", "curve.friction"), ("--rail-inclination", "track.rail_inclination"),
                           ("--contact-model", "contact.model"))),
]
IDS = [f"{c} {o}" for c, o, *_ in SCHEMA_OPTIONS]


def _schema(name):
    from cosim.input.curving import CURVING_SCHEMA
    from cosim.input.scenario import CONTACT_SCHEMA

    return {"contact": CONTACT_SCHEMA, "curving": CURVING_SCHEMA}[name]


def _action(command: str, option: str) -> argparse.Action:
    from cosim.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return next(a for a in sub.choices[command]._actions if option in a.option_strings)


@pytest.mark.parametrize("command,option,schema,path,role", SCHEMA_OPTIONS, ids=IDS)
def test_the_option_default_is_the_schema_default(command, option, schema, path, role):
    """A required field (the curve's radius and speed) has no default: without a scenario the option
    must be given; an override's default is the scenario's own value."""
    spec = field_at(_schema(schema), path)
    default = _action(command, option).default
    if role == "override":
        assert default is None
    else:
        assert default == spec.default, f"{command} {option}: {default!r}, the schema says {spec.default!r}"


@pytest.mark.parametrize("command,option,schema,path,role", SCHEMA_OPTIONS, ids=IDS)
def test_the_option_accepts_what_the_schema_accepts(command, option, schema, path, role):
    spec = field_at(_schema(schema), path)
    action = _action(command, option)
    if spec.choices is not None:
        assert tuple(action.choices) == spec.choices
    else:
        assert getattr(action.type, "field", None) == spec


def test_the_shown_defaults_are_the_schema_defaults():
    """docs/commands.md and --help show the schema's defaults (cant 0 deg, as in a scenario file)."""
    from cosim.commands_doc import docs_markdown
    from cosim.input.curving import CURVING_SCHEMA

    text = docs_markdown()
    row = next(line for line in text.splitlines() if line.startswith("| `--cant-deg"))
    assert f"`{field_at(CURVING_SCHEMA, 'curve.cant_deg').default}`" in row


def _captured(monkeypatch, tmp_path, argv):
    """The scenario `cosim curving` hands to run_curving for ``argv``."""
    from cosim.cli import main

    got = {}

    def fake(cur, out_dir, **kwargs):
        got["scenario"] = cur
        return {"title": cur.title, "residual_max_N": 0.0, "roll_balance": True, "contacts": {},
                "thesis_tables_7_1_7_2": None, "hertz_validity": {}}

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("cosim.analyses.curving.run_curving", fake)
    assert main([*argv, "--out", str(tmp_path / "out"), "--quiet"]) == 0
    return got["scenario"]


def test_the_options_make_the_same_typed_scenario_as_a_file(monkeypatch, tmp_path):
    """`cosim curving --radius R --speed V` runs the curving scenario a file with that curve (and
    nothing else) gives: the same typed record, the same defaults."""
    from cosim.input.curving import CurvingScenario, load_curving

    (tmp_path / "c.yaml").write_text("title: t\nsource: s\nkind: curving\ncurve: {radius_m: 250, speed_m_s: 7}\n")
    from_file = load_curving(tmp_path / "c.yaml")
    from_options = _captured(monkeypatch, tmp_path, ["curving", "--radius", "250", "--speed", "7"])
    assert isinstance(from_options, CurvingScenario)
    for section in ("vehicle", "curve", "track", "integration"):
        assert getattr(from_options, section) == getattr(from_file, section)
    assert from_options.title == "Steady-state curving, class158, R 250 m, 7 m/s"


def test_the_options_reach_the_scenario(monkeypatch, tmp_path):
    cur = _captured(monkeypatch, tmp_path, ["curving", "--radius", "300", "--speed", "12", "--cant-deg", "2.8",
                                            "--friction", "0.4", "--inclination", "40", "--settle", "1.5",
                                            "--vehicle", "class158"])
    assert (cur.curve.radius_m, cur.curve.speed_m_s, cur.curve.cant_deg, cur.curve.friction) == (300, 12, 2.8, 0.4)
    assert (cur.track.rail_inclination, cur.integration.settle_s) == (40, 1.5)


def test_a_scenario_file_is_run_as_loaded(monkeypatch, tmp_path):
    from cosim.input.curving import load_curving
    from scenarios import shipped_scenario

    cur = _captured(monkeypatch, tmp_path, ["curving", "curving_R150_V6", "--set", "curve.friction=0.4"])
    assert cur == load_curving(shipped_scenario("curving_R150_V6"), {"curve.friction": 0.4})


@pytest.mark.parametrize("argv,missing", [([], "--radius"), (["--radius", "150"], "--speed")])
def test_without_a_scenario_the_curve_must_be_given(tmp_path, monkeypatch, capsys, argv, missing):
    from cosim.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["curving", *argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert missing in err and "curving_R150_V6" in err
    assert not (tmp_path / "out").exists()


def test_the_thesis_rows_are_shown_for_the_thesis_curve_only():
    """The thesis' rows of Tables 7-1/7-2 stand beside ours only for its own curve: R 150 m, 6 m/s at
    its cant of 1.4 deg, not on the same radius and speed without cant (the default)."""
    from cosim.analyses.curving import thesis_row

    assert thesis_row(150.0, 6.0, 0.3, 1.4)["leading_outer"]["N0_kN"] == 64.0
    assert thesis_row(300.0, 12.0, 0.4, 2.8) is not None
    assert thesis_row(150.0, 6.0, 0.3, 0.0) is None
    assert thesis_row(150.0, 6.0, 0.3) is not None          # without a cant: by radius, speed and friction


def test_curving_options_given_with_a_scenario_override_its_fields(tmp_path, monkeypatch):
    """`cosim curving curving_R150_V6 --cant-deg 2.0` runs the scenario at 2 deg of cant: an option the
    user gives is not silently dropped because a scenario is named; options left out keep the
    scenario's values (its 1.4 deg, not the schema's 0), and --set still wins."""
    from cosim.cli import main
    from cosim.input.curving import load_curving
    from scenarios import shipped_scenario

    seen = []

    def fake_run_curving(curving, out_dir, progress=None):
        seen.append(curving)
        return {"title": "t", "residual_max_N": 0.0, "roll_balance": True, "contacts": {}, "material": {},
                "thesis_tables_7_1_7_2": None, "hertz_validity": None}

    monkeypatch.setattr("cosim.analyses.curving.run_curving", fake_run_curving)
    monkeypatch.setattr("cosim.analyses.curving.summary_text", lambda s, out: "")
    base = load_curving(shipped_scenario("curving_R150_V6"))
    main(["curving", "curving_R150_V6", "--cant-deg", "2.0", "--out", str(tmp_path / "a"), "--quiet"])
    main(["curving", "curving_R150_V6", "--out", str(tmp_path / "b"), "--quiet"])
    main(["curving", "curving_R150_V6", "--friction", "0.2", "--set", "curve.friction=0.25",
          "--out", str(tmp_path / "c"), "--quiet"])
    assert base.curve.cant_deg != 2.0
    assert seen[0].curve.cant_deg == 2.0 and seen[0].curve.radius_m == base.curve.radius_m
    assert seen[1].curve.cant_deg == base.curve.cant_deg           # not the schema's default
    assert seen[2].curve.friction == 0.25


def test_the_profile_options_make_the_scenario_of_a_file_with_those_profiles(monkeypatch, tmp_path):
    """`cosim curving --radius 150 --speed 6 --cant-deg 1.4 --settle 1 --wheel-profile W --rail-profile R` (the files
    relative to the current folder) runs what the shipped worn-profile scenario runs: the same profile points."""
    import shutil

    import numpy as np

    from cosim.input.curving import load_curving
    from scenarios import shipped_scenario

    shutil.copytree(shipped_scenario("curving_R150_V6_worn").parent / "profiles", tmp_path / "p")
    cur = _captured(monkeypatch, tmp_path, ["curving", "--radius", "150", "--speed", "6", "--cant-deg", "1.4",
                                            "--settle", "1", "--wheel-profile", "p/s1002_hollow_worn.csv",
                                            "--rail-profile", "p/uic60_worn.csv"])
    worn = load_curving(shipped_scenario("curving_R150_V6_worn"))
    for mine, theirs in ((cur.wheel_profile_points, worn.wheel_profile_points),
                         (cur.rail_profile_points, worn.rail_profile_points)):
        assert mine.kind == theirs.kind
        np.testing.assert_array_equal(mine.lateral_mm, theirs.lateral_mm)
        np.testing.assert_array_equal(mine.vertical_mm, theirs.vertical_mm)
    assert cur.curve == worn.curve and cur.integration == worn.integration
    assert cur.track.wheel_profile == str((tmp_path / "p" / "s1002_hollow_worn.csv").resolve())   # absolute: any folder
