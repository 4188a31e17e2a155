"""The command line is consistent (issue 24 item 7): a version, each sub-command's own options and
their defaults in --help, a required --role, no traceback into a closed pipe, distinct scenario
titles, and `cosim curving` says the values it uses."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys

import pytest

from cosim.cli import build_parser, main

from .conftest import REPO


def _parsers(parser, path=("cosim",)):
    """(command path, parser) for the top-level parser and every (nested) sub-command, aliases once."""
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sp in action.choices.items():
                if sp.prog.endswith(f" {name}"):
                    yield from _parsers(sp, (*path, name))


def _has_default(action: argparse.Action) -> bool:
    default = action.default
    return not (default is None or default is argparse.SUPPRESS or default == []
                or (default is False and action.nargs == 0))


def _default_texts(default) -> set[str]:
    """The ways a default may be written in a help text: as Python prints it, or %g for a number."""
    texts = {str(default)}
    if isinstance(default, (int, float)) and not isinstance(default, bool):
        texts.add(f"{default:g}")
    return texts


def test_version_is_the_installed_package_version():
    from importlib.metadata import version

    r = subprocess.run([sys.executable, "-m", "cosim.cli", "--version"], cwd=REPO, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["cosim", version("curve-squeal-cosim")]


def test_every_option_with_a_default_shows_it_in_its_help():
    """(That every argument has a help text at all: tests/test_commands_doc.py.)"""
    parsers = list(_parsers(build_parser()))
    assert len(parsers) > 15                                # the walk reaches the nested `fmus build|check`
    missing, checked = [], 0
    for path, parser in parsers:
        formatter = parser._get_formatter()
        for action in parser._actions:
            if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
                continue
            if not _has_default(action):
                continue
            checked += 1
            text = formatter._expand_help(action)
            if not any(t in text for t in _default_texts(action.default)):
                missing.append(f"{' '.join(path)} {'/'.join(action.option_strings)} (default {action.default!r}): "
                               f"{text!r}")
    assert checked >= 15
    assert not missing, "defaults not shown in --help:\n" + "\n".join(missing)


def test_fmus_check_has_its_own_options_and_needs_a_role(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["fmus", "check", "wheel.fmu", "--no-dynamic"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--role" in err and "required" in err
    with pytest.raises(SystemExit):
        main(["fmus", "check", "--help"])
    text = capsys.readouterr().out
    assert "--role" in text and "--map" in text
    assert "--wheel" not in text and "--scenario" not in text      # the options of `fmus build`
    with pytest.raises(SystemExit):
        main(["fmus", "build", "--help"])
    assert "--role" not in capsys.readouterr().out


def test_a_closed_pipe_ends_the_listing_without_a_traceback():
    """`cosim scenarios --paths | head -1`, with the reader gone before the first line: the pipe's read
    end is closed here before the command has started, so its first write meets a closed pipe."""
    read_end, write_end = os.pipe()
    proc = subprocess.Popen([sys.executable, "-m", "cosim.cli", "scenarios", "--paths"], cwd=REPO, stdout=write_end,
                            stderr=subprocess.PIPE, text=True)
    os.close(write_end)
    os.close(read_end)
    _, err = proc.communicate(timeout=120)
    assert "Traceback" not in err and "BrokenPipe" not in err, err
    assert proc.returncode == 128 + 13                     # 128 + SIGPIPE, as the shell's own commands


def test_every_shipped_scenario_has_its_own_title():
    from components.io.yamlio import read_yaml
    from scenarios import shipped_scenario, shipped_scenario_names

    titles = {}
    for name in shipped_scenario_names():
        title = (read_yaml(shipped_scenario(name)).data or {}).get("title", "").strip()
        assert title, f"{name}: no title"
        titles.setdefault(title, []).append(name)
    shared = {t: names for t, names in titles.items() if len(names) > 1}
    assert not shared, f"titles shared by several scenarios: {shared}"


def test_curving_says_every_value_it_uses(monkeypatch, tmp_path, capsys):
    """`cosim curving --radius 150 --speed 6` prints, before it runs, every option's value in the
    scenario it runs, the ones left out marked as defaults (a scenario file says its own values)."""
    from cosim.cli import CURVING_OPTIONS
    from cosim.cli_curve import NOMINAL_PROFILES

    ran = []

    def fake(cur, out_dir, **kwargs):
        ran.append(cur)
        return {"title": cur.title, "residual_max_N": 0.0, "roll_balance": True, "contacts": {},
                "thesis_tables_7_1_7_2": None, "hertz_validity": {}}

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("cosim.analyses.curving.run_curving", fake)
    given = {"--radius": "150", "--speed": "6", "--cant-deg": "1.4"}
    assert main(["curving", *(w for item in given.items() for w in item), "--out", str(tmp_path / "out")]) == 0
    line = next(ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("curving with "))
    said = dict(part.split(" ", 1) for part in line[len("curving with "):].split(", "))
    assert set(said) == set(CURVING_OPTIONS)
    for option, (path, _) in CURVING_OPTIONS.items():
        value = ran[-1]
        for key in path.split("."):
            value = getattr(value, key)
        shown = said[option].removesuffix(" (default)")
        mark = ["(default)"] if said[option] != shown else []
        if value is None:                       # a measured profile not given: the nominal one, said
            value = NOMINAL_PROFILES[path]
        assert (float(shown) == value) if isinstance(value, float) else (shown == str(value)), option
        assert mark == ([] if option in given else ["(default)"]), option
