"""flapwing attribute: term-by-term attribution of chain-modal differences."""

from __future__ import annotations

from pathlib import Path

from flapwing.mjcf.chain.model import BEND_TWIST, HINGE_ORDERS
from flapwing.mjcf.diagrams.ladder import LADDER_TEXT
from flapwing.modal.definition import quantities as qty
from flapwing.validation.cli import options, outputs

NAME = "attribute"
HELP = "term-by-term attribution: one inertial term off on both sides, projected chain matrices"
EXAMPLES = """examples:
  flapwing attribute --case coupled --case feathering --segments 20,40,80 --out runs/attribution.md
"""


def add_arguments(parser) -> None:
    parser.add_argument(
        "--case",
        action="append",
        metavar="NAME",
        help="case name (repeatable, each once); default: coupled and feathering",
    )
    parser.add_argument(
        "--segments",
        default=LADDER_TEXT,
        metavar="N1,N2,N3",
        help="N ladder, doubling, at least three values (Richardson), first N >= 10",
    )
    parser.add_argument(
        "--projection-segments",
        type=options.quantity(qty.SEGMENTS),
        default=80,
        metavar="N",
        help=options.described(qty.SEGMENTS, "N of the Ritz-projected matrix comparison"),
    )
    parser.add_argument(
        "--hinge-order",
        choices=HINGE_ORDERS,
        default=BEND_TWIST,
        help="order of the chain's hinges",
    )
    parser.add_argument(
        "--out",
        type=options.non_empty_path,
        default=Path("runs/attribution.md"),
        metavar="FILE.md",
        help="Markdown report (the JSON record beside it)",
    )
    options.add_quiet(parser)


def run(args) -> int:
    from flapwing.validation.crosscheck.attribution import run_attribution

    segments = options.segment_ladder(args.segments, minimum=3)
    options.distinct(args.case, "--case", "case")
    outputs.check_file(args.out, (".md",))
    text = run_attribution(
        args.case or ["coupled", "feathering"],
        segments,
        args.projection_segments,
        args.hinge_order,
        args.out,
        None if args.quiet else options.stderr_line,
    )
    print(text)
    return 0
