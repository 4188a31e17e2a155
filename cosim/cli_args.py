"""What the commands of `cosim` share: argument types checked against the scenario schemas, the options'
"given" record, the parsers' formatting, scenario files by name, results folders, --set. The commands are in
cosim/cli.py and cosim/cli_curve.py (curving, bogie-squeal, a mitigation from a curve's options)."""

from __future__ import annotations

import argparse
from pathlib import Path

from components.io.errors import InputError, short_repr
from components.io.schema import Field, check_value, field_at
from components.io.yamlio import read_yaml_value


class AnalysisError(RuntimeError):
    """The analysis could not be completed (exit status 1)."""


def number(kind: str = "float", option_field: Field | None = None, **bounds):
    """An argparse type: a number of ``kind`` within ``bounds`` (those of a schema Field), so that a
    bad option value exits with status 2 and a message naming the option, like a bad scenario field."""
    spec = option_field or Field(kind, **bounds)

    def convert(text: str):
        try:
            value = float(text) if spec.kind == "float" else int(text)
        except ValueError:
            word = "a number" if spec.kind == "float" else "a whole number"
            raise argparse.ArgumentTypeError(f"must be {word} (got {short_repr(text)})") from None
        try:
            return check_value(spec, value, "")
        except InputError as exc:
            raise argparse.ArgumentTypeError(exc.reason) from None

    convert.__name__ = spec.kind
    convert.field = spec                  # the accepted domain, for --help texts and the tests
    return convert


def curving_field(dotted: str) -> Field:
    from cosim.input.curving import CURVING_SCHEMA

    return field_at(CURVING_SCHEMA, dotted)


def scenario_field(dotted: str):
    """An argparse type checked against the contact scenario's own field (one range, one place)."""
    from cosim.input.scenario import CONTACT_SCHEMA

    return number(option_field=field_at(CONTACT_SCHEMA, dotted))


def scenario_file(arg: str) -> Path:
    """A scenario argument: a file, or the name of a shipped scenario (``case01``; `cosim scenarios`)."""
    from scenarios import shipped_scenario

    p = Path(arg)
    if p.exists():
        return p
    shipped = shipped_scenario(arg)
    if shipped is not None:
        return shipped
    raise InputError("file not found, and no shipped scenario has this name (`cosim scenarios` lists them)",
                     file=arg)


def results_folder(out, analysis: str, replace: bool = True):
    """The folder a command writes into for its results folder ``out`` (cosim.output.results.results_run):
    a fresh one that replaces ``out`` at the end (``replace``), or ``out`` itself for a study that resumes
    its cases; locked for the run either way."""
    from cosim.output.results import results_run

    return results_run(out, analysis, option="--out", replace=replace)


def parse_sets(items) -> dict:
    """{PATH: VALUE} of the --set options, the files they name relative to the current folder (user_overrides)."""
    from cosim.input.overrides import user_overrides

    out = {}
    for item in items or []:
        if "=" not in item:
            raise InputError(f"--set needs PATH=VALUE (got {short_repr(item)})", field="--set")
        k, v = item.split("=", 1)
        val = read_yaml_value(v, k.strip())      # bounded: size, aliases, nesting; errors name the path
        if isinstance(val, str):          # PyYAML reads 1e-5 as text: a number is meant
            try:
                val = float(val)
            except ValueError:
                pass
        out[k.strip()] = val
    return user_overrides(out)


QUIET_HELP = "print nothing but errors"


POSITIVE = {"minimum": 0.0, "exclusive_minimum": True}


class DefaultsShown(argparse.HelpFormatter):
    """--help says each option's default: a help text that does not name it (``%(default)``) gets
    "(default: ...)" appended, unless the default is nothing (None, an empty list, a flag's False)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "%(default)" not in text and shows_default(action):
            text += " (default: %(default)s)"
        return text


def shows_default(action: argparse.Action) -> bool:
    """Whether the option has a default worth showing (by identity: 0 and 0.0 are shown, a flag's False is not)."""
    default = action.default
    return not (default is None or default is argparse.SUPPRESS or default == []
                or (default is False and action.nargs == 0) or isinstance(action, argparse._HelpAction))


def subcommand(sub, name, help_, func, description=None, aliases=(), command=None):
    sp = sub.add_parser(name, help=help_, description=description or help_, aliases=list(aliases),
                        formatter_class=DefaultsShown)
    # SUPPRESS: a sub-command's --quiet adds to the global one instead of resetting it
    sp.add_argument("--quiet", action="store_true", default=argparse.SUPPRESS, help=QUIET_HELP)
    sp.set_defaults(func=func, command=command or name)   # command: the name, also when called by an alias
    return sp


def worker_options(sp):
    sp.add_argument("--scheduler", help="address of an existing Dask scheduler (default: a local cluster)")
    sp.add_argument("--workers", type=number("int", minimum=1, maximum=1024),
                    help="worker processes of the local cluster (default: one per core)")


class Given(argparse.Action):
    """Stores the option's value and remembers that it was given (``namespace.given``): with a scenario
    an option given overrides the scenario's field, one left at its default does not."""

    def __call__(self, parser, namespace, values, _option_string=None):
        setattr(namespace, self.dest, values)
        namespace.given = (*getattr(namespace, "given", ()), self.dest)


__all__ = ["AnalysisError", "number", "curving_field", "scenario_field", "scenario_file", "results_folder",
           "parse_sets", "QUIET_HELP", "POSITIVE", "DefaultsShown", "shows_default", "subcommand", "worker_options",
           "Given"]
