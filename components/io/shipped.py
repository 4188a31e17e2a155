"""The data shipped with the package: components/data (component definitions, the thesis' tables
converted by components/data/generators/convert_thesis_tables.py, Kalker's coefficients)."""

from pathlib import Path

from components.io.yamlio import read_yaml

#: the shipped data folder, inside the installed package (read only: nothing is written there)
DATA_DIR = Path(__file__).resolve().parents[1] / "data"

#: the kinds of a wheel or rail definition (components/structures/definitions.py)
DEFINITION_KINDS = ("modal", "rational")


def shipped_definitions() -> dict:
    """{name: data} of the shipped wheel and rail definitions (``kind`` modal or rational), sorted by name:
    the names a scenario's ``wheel.definition`` and ``rail.definition`` take (``class158_wheel_right.yaml``)."""
    out = {}
    for p in sorted(DATA_DIR.glob("*.yaml")):
        data = read_yaml(p).data
        if isinstance(data, dict) and data.get("kind") in DEFINITION_KINDS:
            out[p.stem] = data
    return out


def shipped_definition(name: str) -> Path | None:
    """The shipped definition called ``name`` (with or without .yaml), or None."""
    stem = name[:-5] if name.endswith(".yaml") else name
    if not stem or "/" in stem or "\\" in stem:
        return None
    p = DATA_DIR / f"{stem}.yaml"
    if not p.is_file():
        return None
    data = read_yaml(p).data
    return p if isinstance(data, dict) and data.get("kind") in DEFINITION_KINDS else None


__all__ = ["DATA_DIR", "DEFINITION_KINDS", "shipped_definitions", "shipped_definition"]
