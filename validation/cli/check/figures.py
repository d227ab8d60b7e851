"""flapwing figures: the paper's Figs. 8-18 and Table 1, each with data and a note."""

from __future__ import annotations

from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.errors import ParameterError
from flapwing.validation.cli import options, outputs

NAME = "figures"
HELP = "regenerate the paper's Figs. 8-18 and Table 1 with measured notes"
EXAMPLES = """examples:
  flapwing figures --out runs/figures
  flapwing figures --grid 121 --only fig08,fig12 --out runs/quick-figures
"""


def add_arguments(parser) -> None:
    options.add_out(
        parser, "runs/figures", "output folder: PNG, data and a note per figure, README.md index"
    )
    parser.add_argument(
        "--grid",
        type=options.quantity(qty.GRID),
        default=601,
        metavar="N",
        help=options.described(qty.GRID, "mesh points per side (paper: 601)"),
    )
    parser.add_argument(
        "--only",
        metavar="LIST",
        help="comma-separated subset, each figure once, e.g. fig08,fig12; default: all",
    )


def run(args) -> int:
    from flapwing.validation.paper.figures import FIGURES, regenerate

    only = None if args.only is None else [part.strip() for part in args.only.split(",")]
    if only is not None and not any(only):
        raise ParameterError(
            "--only", args.only, f"names no figure; choose from {', '.join(FIGURES)}"
        )
    for name in only or []:
        if name not in FIGURES:
            raise ParameterError(
                "--only", name, f"unknown figure; choose from {', '.join(FIGURES)}"
            )
    options.distinct(only, "--only", "figure")
    outputs.check_folder(args.out)
    with outputs.output_folder(args.out) as out:
        notes = regenerate(out, args.grid, only, progress=options.stderr_line)
    print(f"wrote {len(notes)} figures and {out / 'README.md'}")
    return 0
