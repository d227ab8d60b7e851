"""flapwing.validation: command line, figures, reports and benchmarks (matplotlib lives here)."""
