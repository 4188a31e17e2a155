"""The time-domain blocks a scenario asks for (``time_domain.blocks``): FMUs or the native blocks, per role."""

from __future__ import annotations

from components.io.errors import short_repr

BLOCK_ROLES = ("wheel", "rail", "contact")
BLOCK_KINDS = ("fmu", "native")


def block_kinds(choice) -> dict:
    """{role: "fmu" | "native"} from ``time_domain.blocks`` (one word for all blocks, or a mapping
    per role; roles left out of a mapping are native)."""
    if isinstance(choice, str) and choice in BLOCK_KINDS:
        return dict.fromkeys(BLOCK_ROLES, choice)
    if isinstance(choice, dict):
        unknown = set(choice) - set(BLOCK_ROLES)
        if unknown:
            first = sorted(map(str, unknown))[0]
            raise ValueError(f"unknown block {short_repr(first)}; blocks are {', '.join(BLOCK_ROLES)}")
        bad = {k: v for k, v in choice.items() if v not in BLOCK_KINDS}
        if bad:
            k, v = next(iter(bad.items()))
            raise ValueError(f"{k}: must be fmu or native (got {short_repr(v)})")
        return {r: choice.get(r, "native") for r in BLOCK_ROLES}
    raise ValueError(f"must be fmu, native or a mapping of {', '.join(BLOCK_ROLES)} to them (got {short_repr(choice)})")


def describe_blocks(kinds: dict) -> str:
    """"fmu" or "native" when all blocks are of one kind, else "wheel fmu, rail native, contact native"."""
    values = set(kinds.values())
    if len(values) == 1:
        return values.pop()
    return ", ".join(f"{r} {k}" for r, k in kinds.items())


__all__ = ["BLOCK_ROLES", "BLOCK_KINDS", "block_kinds", "describe_blocks"]
