"""Overrides (`--set PATH=VALUE`) and the files a scenario names: the one place where both are resolved.

- :func:`user_overrides`: overrides given by the user on the command line, their path fields
  (``wheel.definition``, ``rail.fmu``, ...: :data:`PATH_FIELDS`) made absolute, relative to the current
  folder (a bare name of a shipped definition stays one, unless that file is in the current folder).
- :func:`apply_overrides`: a document with overrides applied, whose errors in an overridden field name the
  override (``--set contact.friction.mu0=-1: contact.friction.mu0: must lie in (0, 2] (got -1.0)``), not the
  line of the file it replaced.
- :func:`read_definitions`, :func:`file_path`: a scenario's own wheel and rail definitions and FMU files,
  relative to the scenario (definitions: or a shipped file name, components/data).
"""

from __future__ import annotations

import copy
import math
import os
from pathlib import Path
from typing import NamedTuple

import yaml

from components.io.errors import InputError, short_text
from components.io.schema import set_path
from components.io.shipped import DATA_DIR
from components.io.yamlio import YamlDocument, check_regular_file, format_path
from components.structures.definitions import load_structure, resolve_definition_path
from components.structures.modal import ModalStructure
from components.structures.rail import RationalRail

#: the fields that name a wheel or rail definition: a path, or the file name of a shipped definition
DEFINITION_FIELDS = (("wheel", "definition"), ("rail", "definition"),
                     ("squeal", "wheel_definition"), ("squeal", "rail_definition"))
#: every field that names a file, in the contact scenarios, curving scenarios and bogie studies (a
#: one-key field only at the top level; list indices are left out: ``curves.0`` is ``curves``)
PATH_FIELDS = (*DEFINITION_FIELDS, ("wheel", "fmu"), ("rail", "fmu"), ("curving", "scenario"),
               ("track", "wheel_profile"), ("track", "rail_profile"), ("curves",), ("contact_table",))


def _path_field(keys: tuple) -> tuple | None:
    """The entry of PATH_FIELDS that the override path ``keys`` sets, or None."""
    names = tuple(k for k in keys if not (isinstance(k, int) or str(k).isdigit()))
    for f in PATH_FIELDS:
        if names[-len(f):] == f and (len(f) > 1 or len(names) == 1):
            return f
    return None


def user_path(field: tuple, value, cwd: Path):
    """A path the user gave for ``field``: absolute, relative to ``cwd``; a definition that is not in
    ``cwd`` but is a shipped file name stays that name (resolved as a scenario's, resolve_definition_path)."""
    if not isinstance(value, str) or not value or Path(value).is_absolute():
        return value
    if field in DEFINITION_FIELDS:
        p = resolve_definition_path(value, cwd)
        if p.is_absolute() and p.parent == DATA_DIR:
            return value
    return os.path.abspath(cwd / value)


def _user_paths(keys: tuple, value, cwd: Path):
    if isinstance(value, dict):       # e.g. --set wheel={definition: my.yaml} or squeal.set={wheel.definition: ..}
        return {k: _user_paths((*keys, *str(k).split(".")), v, cwd) for k, v in value.items()}
    field = _path_field(keys)
    if field is None:
        return value
    if isinstance(value, list):
        return [user_path(field, v, cwd) for v in value]
    return user_path(field, value, cwd)


def user_overrides(overrides: dict, cwd: str | Path | None = None) -> dict:
    """Overrides {PATH: VALUE} given by the user (``--set``), their file names relative to ``cwd``
    (default: the current folder) made absolute: a scenario's own files are relative to the scenario,
    those given on the command line to the folder the command runs in."""
    cwd = Path.cwd() if cwd is None else Path(cwd)
    return {k: _user_paths(tuple(str(k).split(".")), v, cwd) for k, v in overrides.items()}


# ---- applying overrides ------------------------------------------------------------------------

def _keys(dotted: str) -> tuple:
    return tuple(int(k) if k.isdigit() else k for k in str(dotted).split("."))


def _value_text(value) -> str:
    """An override's value as it would be typed after ``--set PATH=``."""
    if isinstance(value, str):
        return value
    if isinstance(value, float) and not math.isfinite(value):
        return {math.inf: ".inf", -math.inf: "-.inf"}.get(value, ".nan")
    try:
        text = yaml.safe_dump(value, default_flow_style=True, width=math.inf)
    except yaml.YAMLError:
        return short_text(value)
    return text.removesuffix("\n").removesuffix("\n...").strip()


class OverriddenDocument(YamlDocument):
    """A document with overrides applied: an error at a field that an override set (or inside its value)
    names the override, ``sources[path] = (where, line)``; others name the file's line as before."""

    def __init__(self, data, lines: dict, file: str, sources: dict):
        super().__init__(data, lines, file)
        self.sources = sources

    def source_of(self, path: tuple):
        """(where, line) of the override that gave the field at ``path``, or None (the file gave it)."""
        best = None
        for k, where in self.sources.items():
            inside = path[:len(k)] == k                              # the field is (in) the override's value
            made = k[:len(path)] == path and path not in self.lines  # an override made this (new) mapping
            if (inside or made) and (best is None or len(k) > len(best[0])):
                best = (k, where)
        return None if best is None else best[1]

    def error(self, path, message: str, cls=InputError) -> InputError:
        where = self.source_of(tuple(path))
        if where is None:
            return super().error(path, message, cls)
        return cls(message, file=where[0], field=format_path(tuple(path)) or None, line=where[1])


def apply_overrides(doc: YamlDocument, overrides: dict | None, origin="--set") -> YamlDocument:
    """The document with overrides {PATH: VALUE} applied (the original is not changed); the top level
    must be a mapping. ``origin``: what the errors of an overridden field name, a word (``--set``: the
    error reads ``--set PATH=VALUE: PATH: ...``), a function of the path giving (file, line) (e.g. a
    variant's line in the scenario), or None: the file and the line of the field it replaces, as the
    file's own errors (overrides a program makes)."""
    if not isinstance(doc.data, dict):
        raise InputError("a scenario must be a mapping of fields", file=doc.file)
    if not overrides:
        return doc
    data = copy.deepcopy(doc.data)
    sources = dict(getattr(doc, "sources", {}))
    for k, v in overrides.items():
        key = _keys(k)
        sources = {p: w for p, w in sources.items() if p[:len(key)] != key}    # this one replaces them
        if origin is None:
            where = (doc.file, None)
        else:
            where = origin(k) if callable(origin) else (short_text(f"{origin} {k}={_value_text(v)}", 160), None)
            sources[key] = where
        try:
            set_path(data, k, v)
        except (KeyError, IndexError, ValueError, TypeError):
            raise InputError("cannot set this path (a part of it is not a mapping, or not an index of a list)",
                             file=where[0], line=where[1], field=k) from None
    return OverriddenDocument(data, doc.lines, doc.file, sources)


def given_at(doc: YamlDocument, section: tuple):
    """An ``origin`` of :func:`apply_overrides` for overrides written in ``doc`` itself, in the mapping at
    ``section`` (e.g. a variant's ``set``): an error names the file and the override's line there."""
    def where(key):
        return doc.file, doc.lines.get((*section, key), doc.lines.get(section))
    return where


# ---- the files a scenario names ----------------------------------------------------------------

class Definition(NamedTuple):
    """A wheel or rail definition as read: its file, the file's (mtime, size) then, and the structure."""

    path: Path
    stamp: tuple
    structure: ModalStructure | RationalRail


def _stamp(path: Path) -> tuple:
    st = path.stat()
    return (st.st_mtime_ns, st.st_size)


def read_definitions(doc: YamlDocument, data: dict, base_dir: Path, known=()) -> dict:
    """{body: Definition} of the wheel and rail definitions of validated scenario ``data``; they must exist
    and be valid (their errors name their own file and field). A definition in ``known`` (those of the
    scenario an override starts from) is taken from there when it is the same file, unchanged since."""
    out = {}
    for body in ("wheel", "rail"):
        name = data[body]["definition"]
        if name is None:
            continue
        p = resolve_definition_path(name, base_dir)
        if not p.exists():
            raise doc.error((body, "definition"), f"definition file not found: {short_text(name, 200)}")
        try:
            check_regular_file(p)            # before reading: a FIFO or /dev/zero would never end
        except InputError as exc:
            raise doc.error((body, "definition"), f"{short_text(str(p), 200)}: {exc.reason}") from None
        stamp = _stamp(p)
        s = next((d.structure for d in (*known, *out.values()) if d.path == p and d.stamp == stamp), None)
        if s is None:
            s = load_structure(p)
        if body == "wheel" and not isinstance(s, ModalStructure):
            raise doc.error(("wheel", "definition"), "a wheel must be a modal definition (kind: modal)")
        out[body] = Definition(p, stamp, s)
    return out


def definition_structure(known: Definition | None, name: str | None, base_dir: Path):
    """The structure of definition ``name`` (relative to ``base_dir``): ``known``'s when it is that file (as
    read on loading), else read now (a scenario built otherwise); None for no definition."""
    if name is None:
        return None
    path = resolve_definition_path(name, base_dir)
    return known.structure if known is not None and known.path == path else load_structure(path)


def file_path(doc: YamlDocument, field: tuple, name: str, base_dir: Path, what: str = "file") -> Path:
    """The file ``name`` of field ``field`` (e.g. wheel.fmu), relative to ``base_dir`` (the scenario's folder);
    it must be a regular file (any size)."""
    path = Path(name) if Path(name).is_absolute() else base_dir / name
    if not path.exists():
        raise doc.error(field, f"{what} not found: {short_text(name, 200)}")
    try:
        check_regular_file(path, max_bytes=None)
    except InputError as exc:
        raise doc.error(field, f"{short_text(str(path), 200)}: {exc.reason}") from None
    return path


__all__ = ["DEFINITION_FIELDS", "PATH_FIELDS", "user_path", "user_overrides", "OverriddenDocument",
           "apply_overrides", "given_at", "Definition", "read_definitions", "definition_structure", "file_path"]
