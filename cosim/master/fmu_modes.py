"""The modes of a third-party wheel FMU: their labels, and how each label was found.

A label "(n,m)" names a mode's nodal diameters and circles. A frequency alone cannot tell it: a wheel
whose modes lie 5 % higher than the definition's has its (4,0) at 2075 Hz, nearer the definition's
(1,c) (2136 Hz) than its (4,0) (1976 Hz). So each mode of the FMU's linearisation
(cosim/master/fmu_linear.py) is labelled by the first of these that applies:

1. ``declared``: the FMU declares its modes (frequency and label), in the resource file
   ``resources/wheel_modes.yaml`` or, failing that, in the annotation ``curve_squeal.wheel_modes`` of its
   modelDescription.xml (format: docs/fmu-interface.md). A declared mode is the linearised mode nearest to
   its frequency, within DECLARED_TOLERANCE.
2. ``modeshape``: matched to a mode of the scenario's wheel definition by the mode's shape at the contact:
   the velocities in directions 1, 2, 3, 6 of its eigenvector (the direction of its rank-one residue, the
   modal constant), compared by the modal assurance criterion MAC = |u^H phi|^2 / (|u|^2 |phi|^2) (SI
   units, as the mobilities). Several modes share a pattern at the contact (the (n,0) family: MAC > 0.99
   between (3,0), (4,0) and (5,0)), so the frequency breaks ties: the cost of a pair is (1 - MAC) +
   FREQUENCY_WEIGHT |ln(f / (s f_def))|, the pairs are chosen one to one (each definition mode labels one
   FMU mode at most) at the least total cost, and ``s`` is the median frequency ratio of a first such
   matching (a model whose modes are all shifted, a tuned FE model or another material, keeps its order
   within a family). A pair is kept if its MAC is at least MIN_MAC.
3. ``nearest frequency``: the definition's mode of nearest frequency: an approximation, said so in the
   summaries (:func:`label_note`).
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from components.io.errors import InputError, short_text
from components.io.yamlio import read_yaml_text

#: the resource file in which an FMU declares its modes
RESOURCE = "resources/wheel_modes.yaml"
#: the FMI 2.0 VendorAnnotations Tool name / FMI 3.0 Annotation type in which it may declare them instead
ANNOTATION = "curve_squeal.wheel_modes"
#: a declared frequency names the linearised mode within this relative difference
DECLARED_TOLERANCE = 0.02
#: the least MAC of a modeshape match
MIN_MAC = 0.8
#: weight of the frequency (log ratio) against 1 - MAC in the cost of a pair
FREQUENCY_WEIGHT = 0.1
#: the largest declaration read (a wheel of 1000 modes takes some 60 kB)
MAX_DECLARATION_BYTES = 2 * 2**20
#: the largest modelDescription.xml searched for the annotation (an FE model's with many variables is large)
MAX_MODEL_DESCRIPTION_BYTES = 256 * 2**20

KINDS = ("rigid", "axle", "flexible")
NEAREST = "nearest frequency"
APPROXIMATE = "approximate: nearest frequency in wheel.definition"


@dataclass(frozen=True)
class DeclaredMode:
    frequency_hz: float
    label: str
    kind: str = "flexible"


@dataclass(frozen=True)
class ModeLabels:
    """Per mode of the FMU (in the order of its frequencies): label, definition mode id (None if none), kind, and
    how the label was found ("declared", "modeshape", "nearest frequency", or "frequency" without any source);
    ``source``: where declared labels came from, ``mac``: each mode's MAC with the definition mode whose label it
    took (nan if none)."""

    labels: tuple
    mode_ids: tuple
    kinds: tuple
    found_by: tuple
    mac: tuple
    source: str | None = None


def _declared_from_yaml(text: str, where: str) -> list[DeclaredMode]:
    doc = read_yaml_text(text, where)
    data = doc.data
    if not isinstance(data, dict) or not isinstance(data.get("modes"), list) or not data["modes"]:
        raise doc.error((), "a mapping with a non-empty list `modes` of {frequency_hz, label, kind} is expected")
    extra = set(data) - {"modes"}
    if extra:
        raise doc.error((sorted(map(str, extra))[0],), "unknown field (only `modes`)")
    out = []
    for i, m in enumerate(data["modes"]):
        if not isinstance(m, dict):
            raise doc.error(("modes", i), "a mapping {frequency_hz, label, kind} is expected")
        try:
            out.append(_declared_mode(m))
        except ValueError as exc:
            field, message = exc.args
            raise doc.error(("modes", i, field), message) from None
    return out


def _declared_mode(m: dict) -> DeclaredMode:
    for key in m:
        if key not in ("frequency_hz", "label", "kind"):
            raise ValueError(key, "unknown field (frequency_hz, label, kind)")
    try:
        f = float(m.get("frequency_hz"))
    except (TypeError, ValueError):
        raise ValueError("frequency_hz", "a frequency in Hz is expected") from None
    if not (np.isfinite(f) and f > 0):
        raise ValueError("frequency_hz", f"a positive finite frequency in Hz is expected (got {f!r})")
    label = m.get("label")
    if not isinstance(label, str) or not label.strip():
        raise ValueError("label", "a non-empty text is expected, e.g. \"(4,0)\"")
    kind = m.get("kind", "flexible")
    if kind not in KINDS:
        raise ValueError("kind", f"one of {', '.join(KINDS)} is expected (got {short_text(str(kind), 40)})")
    return DeclaredMode(f, short_text(label.strip(), 40), kind)


def _declared_from_xml(xml: bytes, where: str) -> list[DeclaredMode] | None:
    if ANNOTATION.encode() not in xml:          # most FMUs: no need to parse a large model description again
        return None
    if b"<!ENTITY" in xml:
        raise InputError("modelDescription.xml declares XML entities: its annotation is not read", file=where,
                         field=ANNOTATION)
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as exc:
        raise InputError(f"modelDescription.xml is not valid XML ({exc})", file=where) from None
    blocks = [e for e in root.iter() if (e.tag == "Tool" and e.get("name") == ANNOTATION)
              or (e.tag == "Annotation" and e.get("type") == ANNOTATION)]
    if not blocks:
        return None
    out = []
    for i, e in enumerate(x for b in blocks for x in b.iter("Mode")):
        try:
            out.append(_declared_mode(dict(e.attrib)))
        except ValueError as exc:
            field, message = exc.args
            raise InputError(message, file=where, field=f"{ANNOTATION}: Mode[{i}].{field}") from None
    if not out:
        raise InputError("the annotation declares no <Mode frequency_hz=... label=.../>", file=where,
                         field=ANNOTATION)
    return out


def _read_member(path: Path, member: str, limit: int) -> bytes | None:
    if path.is_dir():
        p = path / member
        if not p.is_file():
            return None
        size = p.stat().st_size
        raw = p.read_bytes() if size <= limit else None
    else:
        with zipfile.ZipFile(path) as z:
            try:
                info = z.getinfo(member)
            except KeyError:
                return None
            size = info.file_size
            raw = z.read(info) if size <= limit else None
    if raw is None:
        raise InputError(f"{member} is larger than {limit // 2**20} MiB ({size / 2**20:.1f} MiB)", file=str(path))
    return raw


def declared_modes(fmu_path) -> tuple[list[DeclaredMode] | None, str | None]:
    """(the modes an FMU declares, where) or (None, None): docs/fmu-interface.md, Mode labels."""
    path = Path(fmu_path)
    raw = _read_member(path, RESOURCE, MAX_DECLARATION_BYTES)
    if raw is not None:
        where = f"{path}!{RESOURCE}"
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            raise InputError("not UTF-8 text", file=where) from None
        return _declared_from_yaml(text, where), RESOURCE
    xml = _read_member(path, "modelDescription.xml", MAX_MODEL_DESCRIPTION_BYTES)
    modes = _declared_from_xml(xml, f"{path}!modelDescription.xml") if xml is not None else None
    return (modes, f"modelDescription.xml annotation {ANNOTATION}") if modes else (None, None)


def mac_matrix(fmu_shapes: np.ndarray, definition_shapes: np.ndarray) -> np.ndarray:
    """MAC[k, j] between the FMU's contact modeshapes (4, n, complex) and the definition's (4, m, real)."""
    u, p = np.asarray(fmu_shapes), np.asarray(definition_shapes, dtype=float)
    num = np.abs(u.conj().T @ p) ** 2
    den = np.outer(np.sum(np.abs(u) ** 2, axis=0), np.sum(p ** 2, axis=0))
    return np.divide(num, den, out=np.zeros_like(num), where=den > 0)


def match_by_modeshape(fmu_hz, fmu_shapes, def_hz, def_shapes) -> tuple[np.ndarray, np.ndarray]:
    """(definition index of each FMU mode, -1 if none; MAC of the pair): module docstring, step 2."""
    from scipy.optimize import linear_sum_assignment

    mac = mac_matrix(fmu_shapes, def_shapes)
    log_ratio = np.log(np.asarray(fmu_hz, dtype=float))[:, None] - np.log(np.asarray(def_hz, dtype=float))[None, :]
    scale = 0.0
    for _ in range(2):               # a first matching, then again with its median frequency ratio removed
        cost = (1.0 - mac) + FREQUENCY_WEIGHT * np.abs(log_ratio - scale)
        rows, cols = linear_sum_assignment(cost)
        good = mac[rows, cols] >= MIN_MAC
        if not good.any():
            break
        scale = float(np.median(log_ratio[rows[good], cols[good]]))
    match = np.full(len(fmu_hz), -1)
    keep = mac[rows, cols] >= MIN_MAC
    match[rows[keep]] = cols[keep]
    pair_mac = np.array([mac[k, j] if j >= 0 else np.nan for k, j in enumerate(match)])
    return match, pair_mac


def _declared_index(fmu_hz, declared: list[DeclaredMode]) -> dict:
    """{FMU mode index: declared mode} for declared frequencies within DECLARED_TOLERANCE, one to one."""
    from scipy.optimize import linear_sum_assignment

    f = np.asarray(fmu_hz, dtype=float)
    d = np.array([m.frequency_hz for m in declared])
    rel = np.abs(f[:, None] - d[None, :]) / d[None, :]
    rows, cols = linear_sum_assignment(np.log1p(rel))
    return {int(k): declared[j] for k, j in zip(rows, cols, strict=True) if rel[k, j] <= DECLARED_TOLERANCE}


def label_modes(fmu_hz, fmu_shapes, definition=None, declared: list[DeclaredMode] | None = None,
                source: str | None = None) -> ModeLabels:
    """The labels of the FMU's modes (frequencies ``fmu_hz``, contact modeshapes ``fmu_shapes`` (4, n)) from the
    FMU's declaration, else the ``definition`` (a ModalStructure at the contact): module docstring."""
    n = len(fmu_hz)
    labels, ids, kinds, found = [f"{f:.0f} Hz" for f in fmu_hz], [None] * n, ["flexible"] * n, ["frequency"] * n
    mac = [np.nan] * n
    by_declaration = _declared_index(fmu_hz, declared) if declared else {}
    for k, m in by_declaration.items():
        labels[k], kinds[k], found[k], ids[k] = m.label, m.kind, "declared", k + 1
    rest = [k for k in range(n) if k not in by_declaration]
    if definition is not None and rest:
        def_hz = np.asarray(definition.frequency_hz, dtype=float)
        shapes = np.asarray(fmu_shapes)[:, rest]
        match, _ = match_by_modeshape(np.asarray(fmu_hz)[rest], shapes, def_hz, definition.contact_modeshape)
        macs = mac_matrix(shapes, definition.contact_modeshape)
        for i, (k, j) in enumerate(zip(rest, match, strict=True)):
            how = "modeshape" if j >= 0 else NEAREST
            if j < 0:
                j = int(np.argmin(np.abs(def_hz - fmu_hz[k])))
            labels[k], ids[k], kinds[k] = definition.labels[j], definition.mode_ids[j], definition.kinds[j]
            found[k], mac[k] = how, float(macs[i, j])
    return ModeLabels(tuple(labels), tuple(ids), tuple(kinds), tuple(found), tuple(mac), source)


def label_note(modes: ModeLabels, frequency_hz) -> str:
    """One line for a summary: where the labels come from; starts with ``approximate:`` when some are."""
    n = len(modes.labels)
    count = {how: modes.found_by.count(how) for how in ("declared", "modeshape", NEAREST, "frequency")}
    parts = []
    if count["declared"]:
        parts.append(f"{count['declared']} of {n} declared by the FMU ({modes.source})")
    if count["modeshape"]:
        parts.append(f"{count['modeshape']} of {n} matched to wheel.definition by their modeshape at the contact "
                     f"(MAC >= {MIN_MAC:g}, frequency breaking ties)")
    if count["frequency"]:
        parts.append(f"{count['frequency']} of {n} unlabelled (named by their frequency)")
    if not count[NEAREST]:
        return "from the FMU's modes: " + "; ".join(parts)
    which = ", ".join(f"{f:.0f} Hz" for f, how in zip(frequency_hz, modes.found_by, strict=True) if how == NEAREST)
    if len(which) > 200:
        which = which[:197] + "..."
    why = ("the FMU declares no labels for them, and matching the modeshapes at the contact one to one left them "
           f"without a mode of the definition (MAC < {MIN_MAC:g} with every mode not taken by a closer pair); a label "
           "(n,m) names nodal diameters and circles, which a frequency alone cannot tell")
    head = f"{APPROXIMATE} for {count[NEAREST]} of {n} modes ({which}): {why}"
    return head + ("; the others " + "; ".join(parts) if parts else "")


def radiation_note(label_text: str) -> str:
    """For a run's summary: the radiation ratio of a band follows its mode's label (axial or radial, nodal
    diameters: components/acoustics/radiation.py), so it is as approximate as the labels (``label_text``)."""
    if label_text.startswith("approximate"):
        return ("approximate: a band's radiation ratio follows the kind and nodal diameters of its mode's label, "
                "and some labels of the FMU's modes are approximate (mode_labels)")
    return "the FMU's modes (their frequencies from its linearisation, their labels " + re.sub(
        r"^from the FMU's modes: ", "", label_text) + ")"


__all__ = ["RESOURCE", "ANNOTATION", "DECLARED_TOLERANCE", "MIN_MAC", "FREQUENCY_WEIGHT", "APPROXIMATE", "NEAREST",
           "DeclaredMode", "ModeLabels", "declared_modes", "mac_matrix", "match_by_modeshape", "label_modes",
           "label_note", "radiation_note"]
