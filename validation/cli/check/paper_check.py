"""flapwing paper-check: the paper's diagrams against the section-rigid beam and the chain."""

from __future__ import annotations

from dataclasses import asdict

from flapwing.mjcf.diagrams.ladder import LADDER_TEXT
from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.wingfile.examples import example_wing_file
from flapwing.validation.cli import options, outputs
from flapwing.validation.text import percent

NAME = "paper-check"
HELP = (
    "the paper's stability diagrams against the section-rigid beam and the MuJoCo chain, "
    "with spot checks on the whole chain, Table 1 and the hawkmoth; resumable"
)
EXAMPLES = """examples:
  flapwing paper-check --out runs/paper-check
  flapwing paper-check --theta 120 --grid 61 --spot-points 20,4,0 --out runs/quick
  flapwing paper-check --theta 0,60,120,150 --grid 121 --scheduler tcp://host:8786 --out DIR
  flapwing paper-check --grid 601 --adaptive 8 --out runs/paper-check-601
Writes OUT/report.md, OUT/report.json, OUT/theta<T>.png, OUT/spot_checks.png; every diagram is
kept in OUT/theta<T>/ and every spot check in OUT/spot_checks.jsonl, so the same command
resumes an interrupted run and recomputes only what is missing.
docs/derivations/where_the_paper_is_wrong.md explains the comparison and gives the measured numbers.
"""
DEFAULT_THETAS = "0,60,120,150"
DEFAULT_SPOT = "100,10,2"
HAWKMOTH = example_wing_file("hawkmoth.toml")


def add_arguments(parser) -> None:
    parser.add_argument(
        "--theta",
        default=DEFAULT_THETAS,
        metavar="T1,T2,...",
        help=f"feathering strokes Theta, deg, each in {qty.FEATHER_STROKE.allowed}",
    )
    parser.add_argument(
        "--grid",
        type=options.quantity(qty.GRID),
        default=121,
        metavar="N",
        help=options.described(qty.GRID, "mesh points per side"),
    )
    parser.add_argument(
        "--segments",
        default=LADDER_TEXT,
        metavar="N1,N2,N3",
        help="the chain's N ladder, doubling at each step, first N >= 10, extrapolated per point",
    )
    options.add_adaptive(
        parser,
        "the chain diagrams of the (Phi, s) mesh on an adaptive mesh, as "
        "`flapwing diagram --model chain --adaptive` (docs/derivations/chain_diagrams.md, 4); "
        "the spot checks then sample computed points only",
    )
    _add_mode_arguments(parser)
    _add_spot_arguments(parser)
    parser.add_argument(
        "--hawkmoth",
        type=options.non_empty_path,
        metavar="FILE.toml",
        help="the hawkmoth wing judged over Manduca's box (default examples/hawkmoth.toml)",
    )
    options.add_out(parser, "runs/paper-check", "output folder")
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run diagram blocks and spot checks on a Dask scheduler, e.g. tcp://host:8786 "
        "(same files, bit-identical results); default: this machine",
    )
    options.add_quiet(parser)


def _add_mode_arguments(parser) -> None:
    """The modal models' mode counts: converged, and more to check them."""
    parser.add_argument(
        "--modes",
        type=options.modes,
        default=(12, 10),
        metavar="NW,NG",
        help="mode counts of the converged modal models",
    )
    parser.add_argument(
        "--check-modes",
        type=options.modes,
        default=(16, 12),
        metavar="NW,NG",
        help="more modes, to measure the convergence of the modal verdicts",
    )


def _add_spot_arguments(parser) -> None:
    """How many points the whole chain checks, and how many MuJoCo's time-stepped map."""
    parser.add_argument(
        "--spot-points",
        default=DEFAULT_SPOT,
        metavar="K1,K2,K3",
        help="spot checks per Theta at each N of the ladder (nested random samples of the "
        "mesh, non-increasing counts): the whole chain in continuous time",
    )
    parser.add_argument(
        "--stepped-points",
        type=int,
        default=2,
        metavar="K",
        help="of those, points per Theta also run through MuJoCo's time-stepped map (three "
        "steps) and restarted rollouts at the first N",
    )


def thetas(text: str) -> tuple[float, ...]:
    """--theta T1,T2,...: distinct feathering strokes, each checked.

    Parameters
    ----------
    text : str

    Returns
    -------
    tuple of float

    Raises
    ------
    ParameterError
        Malformed, out of range or repeated.
    """
    values = options.comma_separated(text, "--theta", float, "numbers of degrees", "0,60,120,150")
    values = tuple(qty.FEATHER_STROKE(v, "--theta") for v in values)
    if len(set(values)) != len(values):
        raise ParameterError("--theta", text, "each Theta may be given once")
    return values


def spot_counts(text: str, segments: tuple, points: int) -> tuple[int, ...]:
    """--spot-points K1,K2,...: one count per N, non-increasing, at most the mesh's points.

    Parameters
    ----------
    text : str
    segments : tuple of int
        The ladder.
    points : int
        Mesh points with s > 0.

    Returns
    -------
    tuple of int

    Raises
    ------
    ParameterError
    """
    counts = options.comma_separated(text, "--spot-points", int, "integers", "100,10,2")
    if len(counts) != len(segments):
        raise ParameterError(
            "--spot-points", text, f"needs one count per N of --segments ({len(segments)})"
        )
    if any(c < 0 for c in counts) or any(b > a for a, b in zip(counts, counts[1:])):
        raise ParameterError(
            "--spot-points", text, "counts must be >= 0 and non-increasing (nested samples)"
        )
    if counts[0] > points:
        raise ParameterError(
            "--spot-points", text, f"at most {points} points (the mesh's points with s > 0)"
        )
    return counts


def _settings(args):
    from flapwing.mjcf.diagrams.adaptive_mesh import AdaptiveMesh
    from flapwing.modal.wingfile.config import load_wing
    from flapwing.validation.paper.check import PaperCheckSettings
    from flapwing.validation.paper.spot_checks import SpotPlan

    theta_values = thetas(args.theta)
    segments = options.segment_ladder(args.segments, minimum=3)
    if sum(args.check_modes) <= sum(args.modes) or any(
        c < m for c, m in zip(args.check_modes, args.modes)
    ):
        raise ParameterError(
            "--check-modes",
            ",".join(map(str, args.check_modes)),
            f"must have more modes than --modes {args.modes[0]},{args.modes[1]} "
            "(no fewer of either kind)",
        )
    counts = spot_counts(args.spot_points, segments, args.grid * (args.grid - 1))
    if not 0 <= args.stepped_points <= counts[0]:
        raise ParameterError(
            "--stepped-points",
            args.stepped_points,
            f"must lie in 0..{counts[0]} (the spot checks at the first N)",
        )
    hawkmoth = args.hawkmoth
    if hawkmoth is None and HAWKMOTH.exists():
        hawkmoth = HAWKMOTH
    if hawkmoth is not None:
        load_wing(hawkmoth)  # bad input is refused before anything is computed
    return PaperCheckSettings(
        theta_values,
        args.grid,
        segments,
        tuple(args.modes),
        tuple(args.check_modes),
        SpotPlan(counts, args.stepped_points),
        hawkmoth,
        None if args.adaptive is None else AdaptiveMesh(args.adaptive),
    )


def run(args) -> int:
    from flapwing.modal.diagram import run_locally
    from flapwing.modal.provenance import markdown_footer, provenance
    from flapwing.modal.results import write_json_atomic, write_text_atomic
    from flapwing.validation.paper import check as paper_check
    from flapwing.validation.paper import check_figures as paper_check_figures
    from flapwing.validation.paper import check_report as paper_check_report

    settings = _settings(args)
    runner = run_locally
    if args.scheduler is not None:
        from flapwing.validation.runs.cluster import dask_runner
        from flapwing.validation.runs.sweep import check_scheduler

        runner = dask_runner(check_scheduler(args.scheduler))
    outputs.check_folder(args.out)
    with outputs.output_folder(args.out) as out:
        bar, rows = options.progress_bar("paper-check", "item", args.quiet)

        def stage(message):
            if not args.quiet:
                bar.write(message)
            bar.reset()

        progress = paper_check.Progress(stage, rows, rows)
        try:
            report, diagrams = paper_check.run_paper_check(
                settings, out, runner, args.scheduler, progress
            )
        except KeyboardInterrupt:
            bar.close()
            options.stderr_line(
                f"interrupted: finished diagrams, checkpoints and spot checks are kept in {out}; "
                "rerun the same command to resume"
            )
            return 130
        bar.close()
        labels = {k: v.label for k, v in report.thetas[0].models.items()}
        for theta in settings.thetas:
            paper_check_figures.theta_figure(
                theta, diagrams[theta], labels, out / f"theta{theta:g}.png"
            )
        paper_check_figures.spot_figure(report, out / "spot_checks.png")
        write_json_atomic(out / "report.json", {**asdict(report), "provenance": provenance()})
        write_text_atomic(
            out / "report.md", paper_check_report.markdown(report) + markdown_footer()
        )
    for entry in report.thetas:
        section, paper = entry.agreement["section"], entry.agreement["paper"]
        chain = entry.models["chain"].unstable_fraction
        print(
            f"Θ = {entry.theta_deg:g}°: chain {100 * chain:.1f} % unstable; away from "
            f"boundaries section-rigid vs chain {percent(section.far.agreement)}, "
            f"paper v = 0 vs chain {percent(paper.far.agreement)}"
        )
    print(f"{out / 'report.md'}, {out / 'report.json'}")
    return 0
