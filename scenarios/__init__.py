"""The shipped scenarios: the thesis' cases as package data, so that an installed ``cosim`` finds
them by name (``cosim run case01``) without a checkout.

    shipped_scenario("case01")   -> the path of scenarios/case01.yaml in the installed package
    shipped_scenario_names()     -> ["bogie_squeal_class158", "case01", ...]
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["SCENARIO_DIR", "shipped_scenario", "shipped_scenario_names"]

SCENARIO_DIR = Path(__file__).resolve().parent


def shipped_scenario_names() -> list[str]:
    """Names of the shipped scenario files (without .yaml), sorted."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def shipped_scenario(name: str) -> Path | None:
    """The shipped scenario called ``name`` (with or without .yaml), or None."""
    stem = name[:-5] if name.endswith(".yaml") else name
    if "/" in stem or "\\" in stem or not stem:
        return None
    p = SCENARIO_DIR / f"{stem}.yaml"
    return p if p.is_file() else None
