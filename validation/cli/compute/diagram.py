"""flapwing diagram: a stability diagram over (Phi, s), of the modal model or of the chain."""

from __future__ import annotations

from flapwing.mjcf.chain.model import BEND_TWIST, HINGE_ORDERS
from flapwing.mjcf.diagrams.ladder import LADDER_TEXT
from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.errors import ParameterError
from flapwing.validation.cli import options, outputs

NAME = "diagram"
HELP = "stability diagram over (Phi, omega_w1/omega), modal or MuJoCo chain; resumable"
EXAMPLES = """examples:
  flapwing diagram --grid 601 --theta 120 --fliers --out runs/baseline
  flapwing diagram --grid 121 --theta 120 --modes 8,4 --lag-kinematics section --out runs/section
  flapwing diagram --model chain --segments 20,40,80 --grid 121 --theta 120 --out runs/chain
  flapwing diagram --model chain --grid 601 --theta 120 --adaptive 8 --out runs/chain601
  flapwing diagram --model chain --grid 601 --scheduler tcp://host:8786 --out runs/chain601
  flapwing diagram --model chain --medium air --wing examples/table2_physical.toml --grid 121 \
      --theta 120 --out runs/chain-air
In a fluid the chain's plates carry the modal model's flat-plate loads and the strip-theory
added mass (docs/derivations/air_chain.md); its verdicts, not the decay of stable points, are
extrapolated in N.
Ctrl-C keeps the finished blocks in OUT/*.partial.npz; the same command resumes them.
A partial file of other settings is never overwritten or deleted: the run is refused.
"""
MODAL_ONLY = ("modes", "zeta", "lag_kinematics")


def add_arguments(parser) -> None:
    parser.add_argument(
        "--model",
        choices=("modal", "chain"),
        default="modal",
        help="modal: Eq. (36) with the wing's assumed modes; chain: the MuJoCo "
        "chain reduced onto its own modes, extrapolated in N (docs/derivations/model.md, 5)",
    )
    _add_mesh_arguments(parser)
    options.add_theta(parser)
    options.add_wing(parser)
    options.add_medium(parser)
    _add_chain_arguments(parser)
    parser.add_argument(
        "--fliers",
        action="store_true",
        help="overlay Table 1's fliers and mechanisms on the figure",
    )
    options.add_out(parser, "runs/diagram", "output folder: diagram.npz, diagram.json, diagram.png")
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the mesh's blocks on a Dask scheduler, e.g. tcp://host:8786 "
        "(same checkpoint, bit-identical result); default: this machine",
    )
    options.add_quiet(parser)


def _add_mesh_arguments(parser) -> None:
    """The mesh: points per side and the extent in Phi and s."""
    parser.add_argument(
        "--grid",
        type=options.quantity(qty.GRID),
        default=601,
        metavar="N",
        help=options.described(qty.GRID, "mesh points per side (paper: 601)"),
    )
    parser.add_argument(
        "--max-stroke",
        type=options.quantity(qty.MAX_STROKE),
        default=180.0,
        metavar="DEG",
        help=options.described(qty.MAX_STROKE),
    )
    parser.add_argument(
        "--max-ratio",
        type=options.quantity(qty.MAX_RATIO),
        default=4.0,
        metavar="S",
        help=options.described(qty.MAX_RATIO),
    )


def _add_chain_arguments(parser) -> None:
    """The options only ``--model chain`` takes."""
    parser.add_argument(
        "--segments",
        metavar="N1,N2,N3",
        help="chain only: N ladder doubling at each step, first N >= 10, extrapolated per "
        "point (default 20,40,80)",
    )
    parser.add_argument(
        "--hinge-order",
        choices=HINGE_ORDERS,
        help="chain only: order of the hinges at each segment root (default bend-twist)",
    )
    parser.add_argument(
        "--full",
        action="store_true",
        help="chain only: compute every point and refine every strongly unstable one, one N "
        "after another (the uniform sweep the default staged sweep is checked against; "
        "docs/derivations/chain_diagrams.md)",
    )
    options.add_adaptive(
        parser,
        "chain only: an adaptive mesh, every STRIDE-th point first, halving the spacing "
        "only within 2 cells of where the verdict or the modal oracle (4 + 2 modes) changes; "
        "the other points get their cell's verdict and no value "
        "(docs/derivations/chain_diagrams.md, 4)",
    )


def _check_model_options(args) -> None:
    """Every option must change the result: refuse those of the other model."""
    if args.model == "chain":
        for name in MODAL_ONLY:
            if getattr(args, name) is not None:
                raise ParameterError(
                    f"--{name.replace('_', '-')}",
                    getattr(args, name),
                    "applies to --model modal only (the chain has its own modes and kinematics)",
                )
    else:
        for name in ("segments", "hinge_order", "full", "adaptive"):
            if getattr(args, name) not in (None, False):
                raise ParameterError(
                    f"--{name.replace('_', '-')}",
                    getattr(args, name),
                    "applies to --model chain only",
                )


def run(args) -> int:
    from flapwing.modal.diagram import paper_axes
    from flapwing.validation import plotting

    _check_model_options(args)
    wing = options.wing_from_args(args)
    air = options.air_from_args(args) if args.model == "modal" else None
    fluid, medium = options.chain_fluid_from_args(args) if args.model == "chain" else (None, None)
    _check_sweep_options(args, fluid)  # before the output folder: one line, nothing written
    strokes, ratios = paper_axes(args.grid, args.max_stroke, args.max_ratio)
    segments = (
        options.segment_ladder(LADDER_TEXT if args.segments is None else args.segments, minimum=3)
        if args.model == "chain"
        else None
    )
    if segments:
        from flapwing.mjcf.chain.damping import UNDAMPED_ONLY, require_undamped

        require_undamped(wing, UNDAMPED_ONLY)
    runner = _runner(args)
    outputs.check_folder(args.out)
    with outputs.output_folder(args.out) as out:
        bar, progress = options.progress_bar("Floquet", "row", args.quiet, ratios.size)
        try:
            if segments:
                diagram = _chain_diagram(wing, fluid, args, segments, out, strokes, ratios)(
                    progress=_stage_messages(args, bar, progress), runner=runner
                )
                if medium:
                    diagram.metadata["medium"] = medium
            else:
                diagram = _modal_diagram(wing, air, args, out, strokes, ratios, progress, runner)
        except KeyboardInterrupt:
            bar.close()
            options.stderr_line(
                f"interrupted: the finished rows are kept in {out}/*.partial.npz; "
                "rerun the same command to resume"
            )
            return 130
        bar.close()
        path = diagram.save(out / "diagram.npz")
        (out / "diagram.partial.npz").unlink(missing_ok=True)  # its rows are in diagram.npz
        _figure(plotting, diagram, wing, args, out)
    _summary(diagram, path, args, out)
    return 0


def _check_sweep_options(args, fluid) -> None:
    """--full and --adaptive: the chain in vacuum only, and not both."""
    for name in ("full", "adaptive"):
        if args.model == "chain" and getattr(args, name) and fluid is not None:
            raise ParameterError(
                f"--{name}", getattr(args, name), "applies to the chain in vacuum only"
            )
    if args.full and args.adaptive:
        raise ParameterError("--adaptive", args.adaptive, "the full sweep computes every point")


def _runner(args):
    """This machine, or the Dask scheduler of --scheduler (checked to answer)."""
    from flapwing.modal.diagram import run_locally

    if args.scheduler is None:
        return run_locally
    from flapwing.validation.runs.cluster import dask_runner
    from flapwing.validation.runs.sweep import check_scheduler

    return dask_runner(check_scheduler(args.scheduler))


def _stage_messages(args, bar, progress):
    """The chain's progress: a line per stage, the bar restarted for its rows."""

    def stage(message):
        if not args.quiet:
            bar.write(message)
        bar.reset()

    stage.rows = progress
    return stage


def _modal_diagram(wing, air, args, out, strokes, ratios, progress, runner):
    from flapwing.modal.diagram import compute_diagram

    return compute_diagram(
        wing,
        args.theta,
        strokes,
        ratios,
        checkpoint=out / "diagram.partial.npz",
        progress=progress,
        runner=runner,
        air=air,
    )


def _summary(diagram, path, args, out) -> None:
    """The result line on stdout, after a warning for points the refinement capped."""
    resumed = diagram.metadata.get("resumed_rows", 0)
    capped = diagram.metadata.get("refinement_capped_points", 0)
    if capped:
        options.stderr_line(
            f"warning: {capped} strongly unstable points did not converge within the "
            "refinement's step cap; their values are the finest computed and their steps are "
            f"negated in {'chain_N*.npz' if args.model == 'chain' else 'the .npz'} "
            "(docs/derivations/floquet_method.md, section 5)"
        )
    resolved = diagram.metadata.get("resolved_fraction")
    growth = "" if resolved is None else f", growth resolved at {resolved * 100:.1f} %"
    computed = diagram.metadata.get("computed_fraction")
    if computed is not None:  # an adaptive mesh: the other points are filled
        growth += f", {computed * 100:.1f} % of the points computed"
    print(
        f"{path} ({diagram.unstable.mean() * 100:.2f} % unstable{growth}, "
        f"{diagram.metadata['elapsed_seconds']:.1f} s, {resumed} rows resumed); figure "
        f"{out / 'diagram.png'}"
    )


def _chain_diagram(wing, fluid, args, segments, out, strokes, ratios):
    """The chain diagram of the command, vacuum or in a fluid, waiting for progress and runner."""
    from functools import partial

    hinge_order = args.hinge_order or BEND_TWIST
    if fluid is None:
        from flapwing.mjcf.diagrams.ladder import compute_chain_diagram

        return partial(
            compute_chain_diagram,
            wing,
            args.theta,
            segments,
            out,
            strokes,
            ratios,
            hinge_order=hinge_order,
            shortcuts=_shortcuts(args),
        )
    from flapwing.mjcf.diagrams.air import compute_air_chain_diagram

    return partial(
        compute_air_chain_diagram,
        wing,
        fluid,
        args.theta,
        segments,
        out,
        strokes,
        ratios,
        hinge_order=hinge_order,
    )


def _shortcuts(args):
    """The staged sweep's shortcuts of --full and --adaptive (mjcf/diagrams/sweep.py)."""
    from flapwing.mjcf.diagrams.adaptive_mesh import AdaptiveMesh
    from flapwing.mjcf.diagrams.sweep import ChainShortcuts

    if args.full:
        return ChainShortcuts.none()
    adaptive = None if args.adaptive is None else AdaptiveMesh(args.adaptive)
    return ChainShortcuts(adaptive=adaptive)


def _figure(plotting, diagram, wing, args, out) -> None:
    fig, axes = plotting.figure_grid(1, 1, width=5.0, height=4.2)
    if args.model == "chain":
        ladder = [int(n) for n in diagram.arrays["segments"]]
        medium = diagram.metadata.get("medium", {}).get("name")
        where = f" in {medium}" if medium else ""
        title = f"MuJoCo chain{where}, N = {ladder} extrapolated, Θ={args.theta:g}°"
    else:
        title = f"N_w={wing.bending_modes}, N_γ={wing.torsion_modes}, Θ={args.theta:g}°"
    plotting.draw_diagram(axes[0, 0], diagram, title)
    if args.fliers:
        plotting.draw_fliers(axes[0, 0], max_ratio=args.max_ratio)
    plotting.save_figure(fig, out / "diagram.png")
