"""Safe YAML reading that remembers the line of every field, for error messages."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import InputError

FieldPath = tuple  # tuple of str keys and int indices


def format_path(path: FieldPath) -> str:
    """('modes', 3, 'mass_kg') -> 'modes[3].mass_kg'."""
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + str(p)
    return out


def _node_lines(node: yaml.Node, path: FieldPath, lines: dict) -> None:
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = key_node.value
            _node_lines(value_node, path + (key,), lines)
            lines[path + (key,)] = key_node.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _node_lines(item, path + (i,), lines)


class YamlDocument:
    """Parsed YAML data with the line number of each field path."""

    def __init__(self, data: Any, lines: dict, file: str):
        self.data = data
        self.lines = lines
        self.file = file

    def error(self, path: FieldPath, message: str, cls=InputError) -> InputError:
        """Build an error for the field at ``path`` (the nearest known line is used)."""
        p = tuple(path)
        while p and p not in self.lines:
            p = p[:-1]
        return cls(message, file=self.file, field=format_path(tuple(path)) or None,
                   line=self.lines.get(p))


def read_yaml_text(text: str, file: str = "<string>") -> YamlDocument:
    try:
        data = yaml.safe_load(text)
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(f"not valid YAML ({problem})", file=file, line=line) from None
    lines: dict = {}
    if node is not None:
        _node_lines(node, (), lines)
    return YamlDocument(data, lines, file)


def read_yaml(path: str | Path) -> YamlDocument:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file not found", file=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read ({exc})", file=str(path)) from None
    return read_yaml_text(text, str(path))


def dump_yaml(data: Any) -> str:
    """YAML text with floats that PyYAML reads back as floats (1.0e+05, not 1e5)."""

    class _Dumper(yaml.SafeDumper):
        pass

    def _float(dumper, value):
        if value != value or value in (float("inf"), float("-inf")):
            return dumper.represent_float(value)
        text = repr(float(value))
        if "e" in text or "E" in text:
            mant, exp = text.lower().split("e")
            if "." not in mant:
                mant += ".0"
            sign = "-" if exp.startswith("-") else "+"
            text = f"{mant}e{sign}{exp.lstrip('+-').zfill(2)}"
        return dumper.represent_scalar("tag:yaml.org,2002:float", text)

    _Dumper.add_representer(float, _float)
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, default_flow_style=None, width=110)


__all__ = ["format_path", "YamlDocument", "read_yaml_text", "read_yaml", "dump_yaml"]
