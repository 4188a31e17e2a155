"""FMU conformance checks and benchmarks."""
