"""flapwing validate: every agreement check between the modal model and the chain."""

from __future__ import annotations

from flapwing.modal.definition.errors import ParameterError
from flapwing.validation.cli import options, outputs

NAME = "validate"
HELP = "modal vs MuJoCo agreement on the named cases; resumable sweep, local or on Dask"
EXAMPLES = """examples:
  flapwing validate --quick --out runs/validate
  flapwing validate --case feathering --scheduler tcp://127.0.0.1:8786 --out runs/feathering
  flapwing validate --case lateral-buckling --quick --out runs/buckling
  flapwing validate --case still-air --case rigid-flap-forces --case air-vs-helium --out runs/air
  flapwing validate --quick --record --out runs/validate
  rerun runs/validate/recordings/feathering.rrd
Finished chain values are kept in OUT/points.jsonl: an interrupted run resumes there.
Exit status 4 if an asserted agreement tolerance is missed (the report says which); a case
without a tolerance is reported as "not asserted", never as passed. --cases-file format:
docs/validation_cases.md.
"""


def add_arguments(parser) -> None:
    parser.add_argument(
        "--case",
        action="append",
        metavar="NAME",
        help="case name (repeatable, each once); default: all named cases",
    )
    parser.add_argument(
        "--cases-file",
        type=options.non_empty_path,
        metavar="FILE.toml",
        help="TOML file of extra [[case]] entries (format: docs/validation_cases.md); a "
        "name must be new and given once",
    )
    parser.add_argument("--quick", action="store_true", help="N = 10, 20, 40 instead of 20, 40, 80")
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler, e.g. tcp://host:8786; default: local processes",
    )
    parser.add_argument(
        "--record",
        action="store_true",
        help="also write OUT/recordings/CASE.rrd: each case's chain (N = 20) and modal "
        "models at its first point, for the Rerun viewer",
    )
    options.add_out(
        parser, "runs/validate", "output folder: points.jsonl, report.md/.json, figures"
    )
    options.add_quiet(parser)


def run(args) -> int:
    from flapwing.validation.crosscheck.air.cases import air_cases
    from flapwing.validation.crosscheck.cases import buckling_cases, load_cases, named_cases
    from flapwing.validation.crosscheck.validate import run_validation
    from flapwing.validation.runs.sweep import check_scheduler

    extra = load_cases(args.cases_file) if args.cases_file else {}
    known = {**named_cases(), **buckling_cases(), **air_cases(), **extra}
    for name in args.case or []:
        if name not in known:
            raise ParameterError("--case", name, f"unknown case; choose from {', '.join(known)}")
    options.distinct(args.case, "--case", "case")
    if args.scheduler is not None:
        check_scheduler(args.scheduler)
    outputs.check_folder(args.out)
    with outputs.output_folder(args.out) as out:
        bar, progress = options.progress_bar("MuJoCo", "point", args.quiet)
        try:
            report = run_validation(out, args.case, args.quick, args.scheduler, extra, progress)
        finally:
            bar.close()
        recorded = _record(out, known, report) if args.record else ""
    print(f"{out / 'report.md'}: {case_counts(report)}{recorded}")
    return options.EXIT_TOLERANCE_MISSED if report.passed is False else 0


def case_counts(report) -> str:
    """ "passed (6 of 6 asserted cases; paper-baseline not asserted)", or FAILED, or not
    asserted: the summary line's verdict."""
    from flapwing.validation.crosscheck.markdown import verdict_word

    every = report.cases + report.buckling + report.air
    asserted = [r for r in every if r.passed is not None]
    skipped = [r.case for r in every if r.passed is None]
    tail = f"; {', '.join(skipped)} not asserted" if skipped else ""
    return (
        f"{verdict_word(report.passed)} ({sum(bool(r.passed) for r in asserted)} of "
        f"{len(asserted)} asserted cases{tail})"
    )


def _record(out, known: dict, report) -> str:
    from flapwing.validation.crosscheck.recordings import record_validated

    paths = record_validated(out, [known[r.case] for r in report.cases], report.cases)
    return f"; {len(paths)} recordings in {out / 'recordings'}"
