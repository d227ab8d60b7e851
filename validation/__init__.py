"""flapwing.validation: the command line, the cross-checks, the paper, benchmarks, recordings.

Subpackages, each importing only those below it:

cli
    the ``flapwing`` command: parser, exit codes, one module per subcommand.
benchmark
    ``flapwing benchmark``: timings against a plain solve_ivp baseline.
paper
    the paper's figures and the paper judged against both models (``flapwing paper-check``).
crosscheck
    the modal model against the MuJoCo chain: validation cases, reports, attribution.
recording
    Rerun recordings of the chain deforming beside the modal models.
runs
    resumable sweeps, locally or on Dask.

plotting (the module) holds the figures' matplotlib style, text the reports' spelling of
numbers. matplotlib and rerun are imported by this package only, never by
``flapwing.modal`` or ``flapwing.mjcf``.
"""
