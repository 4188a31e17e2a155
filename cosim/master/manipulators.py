"""Manipulators (after libcosim): disturbances that start the self-excited vibration."""

from __future__ import annotations


class Manipulator:
    def apply(self, system, t: float) -> None:
        pass

    def active_interval(self) -> tuple[float, float] | None:
        """(start, end) of a short action an adaptive integrator must not step over, or None."""
        return None


class ForcePulse(Manipulator):
    """A rectangular force pulse added to a block input, e.g. ``wheel.force_lateral``.

    ``value`` in the input's unit, on for ``start_s <= t < start_s + duration_s``; impulse = value
    x duration.
    """

    def __init__(self, target: str, value: float, start_s: float = 0.0, duration_s: float = 1e-4):
        self.target = target
        self.value = float(value)
        self.start = float(start_s)
        self.end = float(start_s) + float(duration_s)
        self._last = {}

    def active_interval(self):
        return self.start, self.end

    def apply(self, system, t):
        v = self.value if self.start <= t < self.end else 0.0
        if self._last.get(id(system)) != v:
            system.set_extra_input(self.target, v)
            self._last[id(system)] = v


__all__ = ["Manipulator", "ForcePulse"]
