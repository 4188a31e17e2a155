"""The master: blocks (native and FMU), connections, integrators, observers, manipulators."""
