"""The command reference: every argument says what it does, and docs/commands.md is the parsers' own text."""

import argparse
import subprocess
import sys
from pathlib import Path

from cosim.cli import build_parser

REPO = Path(__file__).resolve().parents[1]


def _parsers(parser, path=("cosim",)):
    """(command path, parser) for the top-level parser and every (nested) sub-command."""
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sp in action.choices.items():
                yield from _parsers(sp, path + (name,))


def test_every_argument_of_every_command_has_help():
    missing = [f"{' '.join(path)} {'/'.join(a.option_strings) or a.dest}"
               for path, p in _parsers(build_parser()) for a in p._actions
               if not isinstance(a, argparse._SubParsersAction) and not (a.help or "").strip()]
    assert not missing, "arguments without help: " + ", ".join(missing)


def test_every_command_has_a_description():
    assert all(p.description for path, p in _parsers(build_parser()) if len(path) > 1)


def test_commands_doc_is_generated_from_the_parsers():
    r = subprocess.run([sys.executable, "-m", "cosim.commands_doc", "--check"], cwd=REPO, capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stdout + r.stderr
