"""Load and validate component definition files (YAML in ``components/data/`` or the user's own).

Every problem raises :class:`components.errors.DefinitionError` naming the file, the line and the
field, e.g. ``my_wheel.yaml:31: modes[3].modal_mass_kg: must be positive (got -1.0)``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import DATA_DIR
from .errors import DefinitionError
from .modal import ModalStructure
from .rail import DIRECTION_KEYS, RationalRail, rational_rail_from_coefficients
from .yamlio import YamlDocument, read_yaml

KINDS = ("modal", "rational")


def resolve_definition_path(path: str | Path, base_dir: str | Path | None = None) -> Path:
    """A definition path as written in a scenario: relative to the scenario, or a bare file name
    of the shipped data folder (``class158_wheel_right.yaml``)."""
    p = Path(path)
    if p.is_absolute():
        return p
    if base_dir is not None and (Path(base_dir) / p).exists():
        return Path(base_dir) / p
    if (DATA_DIR / p).exists():
        return DATA_DIR / p
    return (Path(base_dir) / p) if base_dir is not None else p


class _Checker:
    def __init__(self, doc: YamlDocument):
        self.doc = doc

    def fail(self, path, message):
        return self.doc.error(path, message, cls=DefinitionError)

    def get(self, mapping, path, key, required=True, default=None):
        if not isinstance(mapping, dict):
            raise self.fail(path, "must be a mapping")
        if key not in mapping:
            if required:
                raise self.fail(tuple(path) + (key,), "missing field")
            return default
        return mapping[key]

    def number(self, value, path, *, positive=False, nonnegative=False, open01=False):
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(path, f"must be a number (got {value!r})")
        v = float(value)
        if not math.isfinite(v):
            raise self.fail(path, f"must be finite (got {value!r})")
        if positive and not v > 0:
            raise self.fail(path, f"must be positive (got {v!r})")
        if nonnegative and v < 0:
            raise self.fail(path, f"must not be negative (got {v!r})")
        if open01 and not (0.0 < v < 1.0):
            raise self.fail(path, f"must lie in (0, 1) (got {v!r})")
        return v

    def vector(self, value, path, length=None):
        if not isinstance(value, list):
            raise self.fail(path, "must be a list of numbers")
        if length is not None and len(value) != length:
            raise self.fail(path, f"must have {length} entries (got {len(value)})")
        return np.array([self.number(v, tuple(path) + (i,)) for i, v in enumerate(value)], dtype=float)


def _modal(doc: YamlDocument, ck: _Checker) -> ModalStructure:
    d = doc.data
    modes = ck.get(d, (), "modes")
    if not isinstance(modes, list) or not modes:
        raise ck.fail(("modes",), "must be a non-empty list of modes")
    f, z, m, phi, labels, ids, kinds = [], [], [], [], [], [], []
    for i, mode in enumerate(modes):
        p = ("modes", i)
        if not isinstance(mode, dict):
            raise ck.fail(p, "must be a mapping")
        f.append(ck.number(ck.get(mode, p, "frequency_hz"), p + ("frequency_hz",), positive=True))
        m.append(ck.number(ck.get(mode, p, "modal_mass_kg"), p + ("modal_mass_kg",), positive=True))
        z.append(ck.number(ck.get(mode, p, "damping_ratio"), p + ("damping_ratio",), open01=True))
        phi.append(ck.vector(ck.get(mode, p, "modeshape"), p + ("modeshape",), length=6))
        label = str(mode.get("label", f"mode {i + 1}"))
        kind = mode.get("kind", "rigid" if label == "rigid" else "axle" if label == "axle" else "flexible")
        if kind not in ("rigid", "axle", "flexible"):
            raise ck.fail(p + ("kind",), f"must be rigid, axle or flexible (got {kind!r})")
        labels.append(label)
        kinds.append(kind)
        ids.append(mode.get("id"))
    side = d.get("side", "right")
    if side not in ("right", "left"):
        raise ck.fail(("side",), f"must be right or left (got {side!r})")
    return ModalStructure(np.array(f), np.array(z), np.array(m), np.array(phi).T, tuple(labels),
                          tuple(ids), tuple(kinds), name=str(d.get("name", Path(doc.file).stem)),
                          side=side, source=str(d.get("source", "")),
                          meta={"title": d.get("title", ""), "file": doc.file})


def _rational(doc: YamlDocument, ck: _Checker) -> RationalRail:
    d = doc.data
    dirs = ck.get(d, (), "directions")
    coeffs = {}
    for key in DIRECTION_KEYS:
        p = ("directions", key)
        e = ck.get(dirs, ("directions",), key)
        den = ck.vector(ck.get(e, p, "denominator"), p + ("denominator",))
        num = ck.vector(ck.get(e, p, "numerator"), p + ("numerator",))
        if len(den) == 0 or len(num) != len(den):
            raise ck.fail(p + ("numerator",), "needs as many coefficients as the denominator "
                          f"(strictly proper, got {len(num)} and {len(den)})")
        coeffs[key] = {"denominator": den, "numerator": num}
    rail = rational_rail_from_coefficients(coeffs, name=str(d.get("name", Path(doc.file).stem)),
                                           source=str(d.get("source", "")),
                                           meta={"title": d.get("title", ""), "file": doc.file})
    for key in DIRECTION_KEYS:
        poles = rail.functions[key].poles_residues()[0]
        if np.any(poles.real >= 0):
            raise ck.fail(("directions", key, "denominator"),
                          "has poles in the right half-plane: the equivalent system is unstable")
    return rail


def load_structure(path: str | Path) -> ModalStructure | RationalRail:
    """Load a wheel or rail definition (``kind: modal`` or ``kind: rational``)."""
    doc = read_yaml(path)
    ck = _Checker(doc)
    if not isinstance(doc.data, dict):
        raise ck.fail((), "must be a mapping with a 'kind' field")
    kind = ck.get(doc.data, (), "kind")
    if kind == "modal":
        return _modal(doc, ck)
    if kind == "rational":
        return _rational(doc, ck)
    raise ck.fail(("kind",), f"must be one of {', '.join(KINDS)} (got {kind!r})")


def load_shipped(name: str):
    """A shipped definition by file name, e.g. ``load_shipped('class158_wheel_right.yaml')``."""
    return load_structure(DATA_DIR / name)


def read_shipped(name: str) -> dict:
    """The data of a shipped data file (components/data) as plain YAML, e.g. the thesis' curving
    results; for structures use :func:`load_shipped`."""
    return read_yaml(DATA_DIR / name).data
