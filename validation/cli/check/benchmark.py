"""flapwing benchmark: the diagram methods and plain baselines timed in one run."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.errors import ParameterError
from flapwing.validation.cli import options, outputs

NAME = "benchmark"
HELP = "time the diagram methods and MuJoCo maps against plain baselines in the same run"
EXAMPLES = """examples:
  flapwing benchmark --out runs/benchmark            (2+1, 8+4, 12+10 at 601 x 601; ~1 h)
  flapwing benchmark --modes 2,1 8,4 --out runs/benchmark
  flapwing benchmark --quick --out runs/bench-quick  (every part on a 41 x 41 mesh, 2+1)
  flapwing benchmark --part mujoco --out runs/benchmark
  flapwing benchmark --part chain --out runs/benchmark-chain   (121 reference + 121, 601 adaptive)
  flapwing benchmark --part chain --grid 241 --reference runs/benchmark-chain/reference_121 \
      --out runs/benchmark-chain-241
Writes OUT/benchmark.json and OUT/benchmark.md (the README tables, also printed), the
diagrams in OUT/diagrams/, and the DOP853 references in OUT/references_NW_NG.json, one
point at a time: Ctrl-C keeps them and the same command resumes.
"""
MODAL_OPTIONS = (
    "grid",
    "modes",
    "random",
    "tongues",
    "ivp_sample",
    "columns",
    "reuse_references",
    "quick",
)
CHAIN_OPTIONS = ("adaptive", "reference")
CHAIN_STRIDE = 8  # --part chain's default --adaptive (docs/derivations/chain_diagrams.md, 4)


def add_arguments(parser) -> None:
    parser.add_argument(
        "--part",
        choices=("modal", "mujoco", "chain"),
        default="modal",
        help="modal: diagrams of both Floquet methods vs solve_ivp and DOP853; mujoco: the "
        "chain's monodromy and rollout costs at N = 20, 40, 80 (OUT/benchmark_mujoco.json); "
        "chain: adaptive chain diagrams at Theta = 120 deg, 121 x 121 and --grid, against "
        "the 121 x 121 diagram of every point, point by point (OUT/benchmark_chain.json, .md)",
    )
    parser.add_argument(
        "--grid",
        type=options.quantity(qty.GRID),
        metavar="N",
        help=options.described(qty.GRID, "mesh points per side (default 601)"),
    )
    parser.add_argument(
        "--modes",
        type=options.modes,
        nargs="+",
        metavar="NW,NG",
        help="the mode sets, each N_w,N_gamma (default 2,1 8,4 12,10)",
    )
    _add_sample_arguments(parser)
    parser.add_argument(
        "--quick",
        action="store_true",
        help="every part on a 41 x 41 mesh at 2,1 with tiny samples (a smoke test, ~30 s); "
        "options given explicitly still apply",
    )
    _add_chain_arguments(parser)
    options.add_out(parser, "runs/benchmark", "output folder")
    options.add_quiet(parser)


def _add_sample_arguments(parser) -> None:
    """The modal part's samples: DOP853 references, the timed loops, reused references."""
    counts = (
        ("--random", "random mesh points with a DOP853 reference per mode set (default 200)"),
        ("--tongues", "thin-tongue points with a DOP853 reference, plus their 2 s-neighbours "
         "each (default 100)"),
        ("--ivp-sample", "points of the timed solve_ivp loop (default 20)"),
        ("--columns", "Phi columns sampled to time the splitting method above 3 modes; "
         "at least the grid: the whole mesh (default 8)"),
    )  # fmt: skip
    for flag, what in counts:
        parser.add_argument(
            flag,
            type=options.quantity(qty.SAMPLE),
            metavar="K",
            help=options.described(qty.SAMPLE, what),
        )
    parser.add_argument(
        "--reuse-references",
        type=options.non_empty_path,
        metavar="DIR",
        help="a folder of earlier DOP853 references used instead of computing those points "
        "again: an earlier run's OUT/references_NW_NG.json (same wing, Theta and tolerance), "
        'or refs_NW_NG.json in the flat format {"Phi,s": {"max_mu": ...}}; it must hold '
        "one for some --modes",
    )


def _add_chain_arguments(parser) -> None:
    """The options of ``--part chain``."""
    parser.add_argument(
        "--adaptive",
        type=options.quantity(qty.COARSE_STRIDE),
        metavar="STRIDE",
        help=f"--part chain: the diagrams' coarse spacing (default {CHAIN_STRIDE}), in "
        f"{qty.COARSE_STRIDE.allowed}",
    )
    parser.add_argument(
        "--reference",
        type=options.non_empty_path,
        metavar="DIR",
        help="--part chain: an earlier run's OUT/reference_121 (or a `flapwing diagram --model "
        "chain --grid 121 --theta 120` folder) instead of computing the reference again",
    )


def _plan(args):
    from flapwing.validation.benchmark.modal import QUICK, BenchmarkPlan, reuse_file

    plan = replace(BenchmarkPlan(), **QUICK) if args.quick else BenchmarkPlan()
    given = {
        "grid": args.grid,
        "mode_sets": tuple(args.modes) if args.modes else None,
        "random_points": args.random,
        "tongue_points": args.tongues,
        "ivp_points": args.ivp_sample,
        "splitting_columns": args.columns,
        "reuse_references": args.reuse_references,
    }
    plan = replace(plan, quiet=args.quiet, **{k: v for k, v in given.items() if v is not None})
    if plan.splitting_columns > plan.grid:
        plan = replace(plan, splitting_columns=plan.grid)  # documented: the whole mesh
    if plan.reuse_references is not None and not plan.reuse_references.is_dir():
        raise ParameterError("--reuse-references", str(plan.reuse_references), "is not a folder")
    if plan.reuse_references is not None and not any(
        reuse_file(plan.reuse_references, modes) for modes in plan.mode_sets
    ):
        names = ", ".join(f"references_{a}_{b}.json" for a, b in plan.mode_sets)
        raise ParameterError(
            "--reuse-references",
            str(plan.reuse_references),
            f"holds none of {names} (nor refs_NW_NG.json): nothing to reuse",
        )
    if len(set(plan.mode_sets)) != len(plan.mode_sets):
        raise ParameterError(
            "--modes", " ".join(f"{a},{b}" for a, b in args.modes), "lists a mode set twice"
        )
    return plan


def _check_part_options(args) -> None:
    """Every option must change the result: refuse those of the other parts."""
    applies = {"modal": MODAL_OPTIONS, "chain": ("grid", *CHAIN_OPTIONS), "mujoco": ()}
    for name in dict.fromkeys(MODAL_OPTIONS + CHAIN_OPTIONS):
        value = getattr(args, name)
        if name in applies[args.part] or value in (None, False):
            continue
        parts = " and ".join(part for part, names in applies.items() if name in names)
        shown = str(value) if isinstance(value, Path) else value
        raise ParameterError(
            f"--{name.replace('_', '-')}", shown, f"applies to --part {parts} only"
        )


def _chain_part(args) -> int:
    from flapwing.validation.benchmark.chain_diagram import (
        REFERENCE_GRID,
        load_reference,
        run_chain_diagram_benchmark,
    )

    grid = args.grid or 601
    if (grid - 1) % (REFERENCE_GRID - 1):
        raise ParameterError(
            "--grid", grid, f"--part chain needs a mesh holding the {REFERENCE_GRID} x "
            f"{REFERENCE_GRID} one: 120 k + 1 points (241, 361, 481, 601, ...)",
        )  # fmt: skip
    if args.reference is not None:
        load_reference(args.reference)  # refused before anything is written
    grids = sorted({REFERENCE_GRID, grid})
    with outputs.output_folder(args.out) as out:
        run_chain_diagram_benchmark(
            grids,
            args.adaptive or CHAIN_STRIDE,
            out,
            args.reference,
            None if args.quiet else options.stderr_line,
        )
    print((out / "benchmark_chain.md").read_text(), end="")
    return 0


def run(args) -> int:
    from flapwing.modal.results import to_json
    from flapwing.validation.benchmark import modal as benchmark

    _check_part_options(args)
    plan = _plan(args) if args.part == "modal" else None
    outputs.check_folder(args.out)
    if args.part == "chain":
        return _chain_part(args)
    with outputs.output_folder(args.out) as out:
        if plan is None:
            report = benchmark.run_mujoco_benchmark(
                out=out / "benchmark_mujoco.json",
                progress=None if args.quiet else options.stderr_line,
            )
            print(to_json(report))
            return 0
        try:
            benchmark.run_benchmark(plan, out)
        except KeyboardInterrupt:
            options.stderr_line(
                f"interrupted: the finished DOP853 references are kept in {out}/references_*.json; "
                "rerun the same command to resume them"
            )
            return 130
    print((out / "benchmark.md").read_text(), end="")
    return 0
