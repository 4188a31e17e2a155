"""Safe YAML reading that remembers the line of every field, for error messages."""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Any

import yaml

from components.io.errors import InputError, short_repr, short_text

FieldPath = tuple  # tuple of str keys and int indices


def format_path(path: FieldPath) -> str:
    """('modes', 3, 'mass_kg') -> 'modes[3].mass_kg'."""
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + short_text(str(p), 60)
    return out


#: the largest YAML file read (scenarios, definitions, studies, tables): the largest shipped one is 9 kB
MAX_FILE_BYTES = 2 * 2**20
#: the longest YAML text given as a string (Scenario.from_text), as for a file
MAX_TEXT_CHARS = MAX_FILE_BYTES
#: the longest value of one `--set PATH=VALUE`
MAX_SET_VALUE_CHARS = 10_000
#: nodes (scalars, lists, mappings) of a document, also after its aliases are expanded: PyYAML composes
#: some 10 000 a second on a busy machine, so a load stays within seconds; a wheel of 1000 modes has 12 000
MAX_NODES = 50_000
#: nodes reached through aliases (each alias counts the nodes it stands for): a few shared settings use
#: hundreds, a "billion laughs" of 9 nested aliases a billion
MAX_ALIAS_NODES = 10_000
#: levels of nested lists and mappings (after expanding aliases): a scenario uses 4
MAX_DEPTH = 64
#: characters of an integer: a 64-bit integer has 20; longer ones cannot be a count or an index
MAX_INT_CHARS = 100

_INT_TAG = "tag:yaml.org,2002:int"
_MERGE_TAG = "tag:yaml.org,2002:merge"


class _Refused(Exception):
    """A limit of this module, found while composing (carries the YAML mark)."""

    def __init__(self, message, mark=None):
        super().__init__(message)
        self.message, self.mark = message, mark


def _line(mark):
    return mark.line + 1 if mark is not None else None


class _BoundedLoader(yaml.SafeLoader):
    """SafeLoader that refuses deep nesting (the composer recurses per level) and too many values
    while it composes, before the document is built."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0
        self._nodes = 0

    def compose_node(self, parent, index):
        self._depth += 1
        self._nodes += 1
        try:
            if self._nodes > MAX_NODES:
                raise _Refused(f"more than {MAX_NODES} values (the limit of a YAML document)",
                               self.peek_event().start_mark)
            if self._depth > MAX_DEPTH:
                raise _Refused(f"lists and mappings nested deeper than {MAX_DEPTH} levels (the limit of a YAML "
                               "document)", self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def _children(node):
    if isinstance(node, yaml.SequenceNode):
        return node.value
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return ()


def _check_graph(root: yaml.Node) -> None:
    """Refuse a recursive alias, and a node graph that expands (aliases followed) to more than
    MAX_NODES nodes, more than MAX_ALIAS_NODES nodes through aliases, or deeper than MAX_DEPTH. The
    walk visits each distinct node once (sizes are memoised), so a bomb costs its own size only."""
    size, depth, on_path = {}, {}, set()
    through_aliases = 0
    stack = [(root, None, False)]
    while stack:
        node, parent, done = stack.pop()
        key = id(node)
        if done:
            kids = _children(node)
            size[key] = 1 + sum(size[id(c)] for c in kids)
            depth[key] = 1 + max((depth[id(c)] for c in kids), default=0)
            on_path.discard(key)
            if depth[key] > MAX_DEPTH:
                raise _Refused(f"lists and mappings nested deeper than {MAX_DEPTH} levels once aliases are "
                               "expanded (the limit of a YAML document)", node.start_mark)
            if size[key] > MAX_NODES:
                raise _Refused(f"more than {MAX_NODES} values once aliases are expanded (the limit of a YAML "
                               "document)", node.start_mark)
            continue
        if key in size:                       # reached again: through an alias
            through_aliases += size[key]
            if through_aliases > MAX_ALIAS_NODES:
                raise _Refused(f"aliases expand to more than {MAX_ALIAS_NODES} values (the limit of values "
                               "reached through aliases in a YAML document)",
                               (parent or node).start_mark)
            continue
        if key in on_path:
            raise _Refused(f"recursive alias: the value anchored at line {_line(node.start_mark)} contains "
                           "itself", (parent or node).start_mark)
        on_path.add(key)
        stack.append((node, parent, True))
        for child in reversed(_children(node)):
            if id(child) in on_path:
                raise _Refused(f"recursive alias: the value anchored at line {_line(child.start_mark)} "
                               "contains itself", node.start_mark)
            stack.append((child, node, False))


def _node_lines(node: yaml.Node, path: FieldPath, lines: dict, file: str) -> None:
    """The line of every field path; refuses duplicate keys and over-long integers, naming the field."""
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        seen = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise InputError("a key must be a plain value (text or a number), not a list or a mapping",
                                 file=file, field=format_path(path) or None, line=_line(key_node.start_mark))
            key = key_node.value
            line = key_node.start_mark.line + 1
            if key_node.tag != _MERGE_TAG:           # a merge key's fields may be overridden
                if (key_node.tag, key) in seen:
                    raise InputError(f"duplicate key {short_repr(key)} (first on line {seen[key_node.tag, key]}, "
                                     f"again on line {line}); a key may appear once in a mapping",
                                     file=file, field=format_path(path + (key,)), line=line)
                seen[key_node.tag, key] = line
            _node_lines(value_node, path + (key,), lines, file)
            lines[path + (key,)] = key_node.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _node_lines(item, path + (i,), lines, file)
    elif node.tag == _INT_TAG and len(node.value) > MAX_INT_CHARS:
        raise InputError(f"an integer of {len(node.value)} characters is too large (at most {MAX_INT_CHARS})",
                         file=file, field=format_path(path) or None, line=_line(node.start_mark))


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


def _load(text: str, file: str | None, field: str | None = None) -> tuple[Any, dict]:
    """(data, lines) of one YAML document within the limits above; every problem is an InputError."""
    loader = None
    try:
        loader = _BoundedLoader(text)           # the reader refuses control characters here
        node = loader.get_single_node()
        lines: dict = {}
        if node is not None:
            _check_graph(node)
            _node_lines(node, (field,) if field else (), lines, file)
        try:
            data = loader.construct_document(node) if node is not None else None
        except (ValueError, OverflowError, TypeError, RecursionError) as exc:   # e.g. a timestamp 2020-13-45
            raise InputError(f"a value YAML cannot read ({short_text(str(exc), 200)})", file=file,
                             field=field) from None
        return data, lines
    except _Refused as exc:
        raise InputError(exc.message, file=file, field=field, line=_line(exc.mark)) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(f"not valid YAML ({short_text(problem, 200)})", file=file, field=field,
                         line=_line(mark)) from None
    finally:
        if loader is not None:
            loader.dispose()


def read_yaml_text(text: str, file: str = "<string>") -> YamlDocument:
    if len(text) > MAX_TEXT_CHARS:
        raise InputError(f"longer than {MAX_TEXT_CHARS // 2**20} MiB (the limit of a YAML document)", file=file)
    data, lines = _load(text, file)
    return YamlDocument(data, lines, file)


def read_yaml_value(text: str, name: str):
    """One value given as YAML text on the command line (``--set PATH=VALUE``), within the limits of a
    document and MAX_SET_VALUE_CHARS; errors name ``name``."""
    if len(text) > MAX_SET_VALUE_CHARS:
        raise InputError(f"--set value longer than {MAX_SET_VALUE_CHARS} characters (got {len(text)})", field=name)
    data, lines = _load(text, None, field=name)
    return data


def check_regular_file(path: str | Path, max_bytes: int | None = MAX_FILE_BYTES) -> None:
    """Raise InputError unless ``path`` is a regular file (not a folder, FIFO, device or socket) of at
    most ``max_bytes`` (None: any size); nothing is read (a FIFO is not opened)."""
    path = Path(path)
    try:
        st = path.stat()
    except FileNotFoundError:
        raise InputError("file not found", file=str(path)) from None
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read ({getattr(exc, 'strerror', None) or exc})", file=str(path)) from None
    _check_stat(st, path, max_bytes)


def _file_kind(mode: int) -> str:
    for test, word in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return word
    return "not a file"


def _check_stat(st, path: Path, limit: int | None = MAX_FILE_BYTES) -> None:
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"not a regular file ({_file_kind(st.st_mode)}); refused", file=str(path))
    if limit is not None and st.st_size > limit:
        raise InputError(f"larger than {limit / 2**20:g} MiB (the limit of this kind of file; got "
                         f"{st.st_size / 2**20:.1f} MiB)", file=str(path))


def read_yaml(path: str | Path) -> YamlDocument:
    """The YAML document of the file ``path`` (read_text_file's bounds), its errors naming file and line."""
    return read_yaml_text(read_text_file(path), str(path))


def read_text_file(path: str | Path) -> str:
    """The UTF-8 text of the regular file ``path`` of at most MAX_FILE_BYTES (InputError naming the file
    otherwise: missing, a FIFO or device, too large, not UTF-8)."""
    path = Path(path)
    try:
        # O_NONBLOCK: opening a FIFO does not wait for a writer; it is refused below by fstat
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except FileNotFoundError:
        raise InputError("file not found", file=str(path)) from None
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read ({getattr(exc, 'strerror', None) or exc})", file=str(path)) from None
    try:
        with os.fdopen(fd, "rb") as f:
            fd = None
            _check_stat(os.fstat(f.fileno()), path)
            raw = f.read(MAX_FILE_BYTES + 1)
        if len(raw) > MAX_FILE_BYTES:             # it grew since fstat
            raise InputError(f"larger than {MAX_FILE_BYTES / 2**20:g} MiB (the limit of a YAML file)", file=str(path))
        text = raw.decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read ({short_text(str(exc), 200)})", file=str(path)) from None
    finally:
        if fd is not None:
            os.close(fd)
    return text


#: PyYAML's safe dumper with libyaml's emitter where PyYAML has it (the same text, five times faster)
_FAST_SAFE_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def safe_dump_text(data: Any, **options) -> str:
    """``yaml.safe_dump(data, **options)``, through libyaml's emitter where available: the same text."""
    return yaml.dump(data, Dumper=_FAST_SAFE_DUMPER, **options)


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


__all__ = ["MAX_FILE_BYTES", "MAX_TEXT_CHARS", "MAX_SET_VALUE_CHARS", "MAX_NODES", "MAX_ALIAS_NODES", "MAX_DEPTH",
           "MAX_INT_CHARS", "format_path", "YamlDocument", "read_yaml_text", "read_yaml_value", "check_regular_file",
           "read_yaml", "safe_dump_text", "dump_yaml"]
