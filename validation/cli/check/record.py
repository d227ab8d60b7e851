"""flapwing record: a Rerun recording of the chain deforming, for a validation case."""

from __future__ import annotations

import math
from pathlib import Path

from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.errors import ParameterError
from flapwing.validation.cli import options, outputs

NAME = "record"
HELP = "Rerun recording (.rrd) of the MuJoCo chain deforming, beside the modal models"
EXAMPLES = """examples:
  flapwing record --case bending-lag --out runs/bending-lag.rrd
  flapwing record --case feathering --segments 10 --out runs/feathering.rrd
  rerun runs/feathering.rrd
"""


def add_arguments(parser) -> None:
    parser.add_argument(
        "--case",
        default="bending-lag",
        metavar="NAME",
        help="validation case: its wing, Theta, damping and first point",
    )
    parser.add_argument(
        "--phi",
        type=options.quantity(qty.FLAP_STROKE),
        metavar="DEG",
        help=options.described(qty.FLAP_STROKE) + "; default: the case's first point",
    )
    parser.add_argument(
        "--ratio",
        type=options.quantity(qty.CHAIN_FREQUENCY_RATIO),
        metavar="S",
        help=options.described(qty.CHAIN_FREQUENCY_RATIO)
        + f"; default: the case's first point; {qty.CHAIN_FREQUENCY_RATIO.why}",
    )
    parser.add_argument(
        "--segments",
        type=options.quantity(qty.SEGMENTS),
        default=10,
        metavar="N",
        help=options.described(qty.SEGMENTS),
    )
    parser.add_argument(
        "--periods",
        type=options.quantity(qty.RECORD_PERIODS),
        default=4,
        metavar="P",
        help=options.described(qty.RECORD_PERIODS),
    )
    parser.add_argument(
        "--forced",
        action="store_true",
        help="physical run with the inertial forcing, from rest (default: the "
        "homogenised run from a tip perturbation)",
    )
    parser.add_argument(
        "--out",
        type=options.non_empty_path,
        default=Path("runs/wing.rrd"),
        metavar="FILE.rrd",
        help="the recording",
    )


def run(args) -> int:
    from flapwing.modal.definition.conditions import FlightCondition
    from flapwing.validation.crosscheck.cases import named_cases
    from flapwing.validation.crosscheck.recordings import record_case

    cases = named_cases()
    if args.case not in cases:
        raise ParameterError("--case", args.case, f"unknown case; choose from {', '.join(cases)}")
    outputs.check_file(args.out, (".rrd",))
    case = cases[args.case]
    stroke, ratio = case.points[0]
    condition = FlightCondition(
        stroke if args.phi is None else args.phi,
        ratio if args.ratio is None else args.ratio,
        case.feather_stroke_deg,
    )
    result = record_case(args.out, case, condition, args.segments, args.periods, forced=args.forced)
    growth = ""
    if result.growth_per_period is not None:
        growth = (
            f"; chain max|mu| = {options.multiplier_text(math.exp(result.growth_per_period), 4)}"
            f" (restarted rollouts){result.chain_resolution.note()}"
        )
    print(
        f"{result.path}: {result.tau.size} frames, deformation scale {result.scale:.3g}; "
        f"view with: rerun {result.path}{growth}"
    )
    return 0
