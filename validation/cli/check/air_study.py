"""flapwing air-study: which of the paper's instabilities survive air (validation.paper.air)."""

from __future__ import annotations

from flapwing.modal.definition import quantities as qty
from flapwing.validation.cli import options, outputs

NAME = "air-study"
HELP = (
    "the wing in air: vacuum, zeta = 0.10, air, helium and the chain in air side by side for "
    "Table 2 and Manduca, the mass ratio as an axis, Manduca's margins; resumable"
)
EXAMPLES = """examples:
  flapwing air-study --out runs/air-study
  flapwing air-study --wings table2 --theta 120 --grid 31 --segments 10,20,40 \\
      --spot-points 4,2,0 --no-mass-ratio --no-margins --out runs/air-quick
Writes OUT/report.md, OUT/report.json, OUT/<wing>_theta<T>.png and OUT/<wing>_mass_ratio.png;
every diagram is kept under OUT/<wing>/ (the chain's per-N files in OUT/<wing>/theta<T>/
chain-air/, as `flapwing diagram --model chain --medium air --out` writes them) and every
spot check in OUT/spot_checks.jsonl, so the same command resumes an interrupted run.
docs/derivations/air.md section 8 explains the study and gives the measured numbers.
"""


def add_arguments(parser) -> None:
    from flapwing.validation.paper.air.wings import WINGS

    parser.add_argument(
        "--wings",
        default=",".join(WINGS),
        metavar="W1,W2",
        help=f"the study's wings, of {', '.join(WINGS)}",
    )
    parser.add_argument(
        "--theta",
        default="0,120",
        metavar="T1,T2",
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
        "--modes", type=options.modes, default=(12, 10), metavar="NW,NG", help="modal panels"
    )
    parser.add_argument(
        "--segments", default="20,40,80", metavar="N1,N2,N3", help="the chain's N ladder"
    )
    parser.add_argument(
        "--spot-points",
        default="30,6,2",
        metavar="K1,K2,K3",
        help="spot checks per wing and Theta at each N: the whole chain in air",
    )
    parser.add_argument(
        "--no-mass-ratio",
        action="store_true",
        help="skip the mu axis (otherwise --grid points of s and of mu, the chain on every "
        "fourth of each)",
    )
    parser.add_argument(
        "--margin-points",
        default="1601,721",
        metavar="NS,NPHI",
        help="points of Manduca's margin lines over s in [0, 4] and Phi in [0, 180] deg "
        "(modal; the chain on every fourth), each in 5..20001",
    )
    parser.add_argument("--no-margins", action="store_true", help="skip Manduca's margins")
    options.add_out(parser, "runs/air-study", "output folder")
    options.add_quiet(parser)


def _settings(args):
    from flapwing.modal.definition.errors import ParameterError
    from flapwing.validation.cli.check.paper_check import spot_counts, thetas
    from flapwing.validation.paper.air.diagrams import PanelSettings
    from flapwing.validation.paper.air.margins import MarginSettings
    from flapwing.validation.paper.air.mass_ratio import MassRatioSettings
    from flapwing.validation.paper.air.study import AirStudySettings
    from flapwing.validation.paper.air.wings import WINGS
    from flapwing.validation.paper.spot_checks import SpotPlan

    wings = tuple(args.wings.split(","))
    for key in wings:
        if key not in WINGS:
            raise ParameterError("--wings", key, f"must be among {', '.join(WINGS)}")
    segments = options.segment_ladder(args.segments, minimum=3)
    margin_points = _margin_points(args.margin_points)
    counts = spot_counts(args.spot_points, segments, args.grid * (args.grid - 1))
    return AirStudySettings(
        wings=wings,
        thetas=thetas(args.theta),
        panels=PanelSettings(args.grid, tuple(args.modes), segments),
        spot=SpotPlan(counts, stepped=0, deep=0),
        mass_ratio=None
        if args.no_mass_ratio
        else MassRatioSettings(
            ratios=args.grid,
            mass_ratios=args.grid,
            chain_ratios=(args.grid - 1) // 4 + 1,
            chain_mass_ratios=(args.grid - 1) // 4 + 1,
            modes=tuple(args.modes),
            segments=segments,
        ),
        margins=None
        if args.no_margins
        else MarginSettings(
            ratio_points=margin_points[0],
            stroke_points=margin_points[1],
            chain_ratio_points=(margin_points[0] - 1) // 4 + 1,
            chain_stroke_points=(margin_points[1] - 1) // 4 + 1,
            modes=tuple(args.modes),
            segments=segments,
        ),
    )


def _margin_points(text: str) -> tuple[int, int]:
    """--margin-points NS,NPHI: two integers, each in 2..20001 (the chain needs 2 on a fourth)."""
    from flapwing.modal.definition.errors import ParameterError

    values = options.comma_separated(text, "--margin-points", int, "integers", "1601,721")
    if len(values) != 2 or any(not 5 <= v <= 20001 for v in values):
        raise ParameterError("--margin-points", text, "two integers, each in 5..20001")
    return values[0], values[1]


def run(args) -> int:
    from flapwing.modal.provenance import markdown_footer, provenance
    from flapwing.modal.results import write_json_atomic, write_text_atomic
    from flapwing.validation.paper.air import report as air_report
    from flapwing.validation.paper.air.study import run_study

    settings = _settings(args)
    outputs.check_folder(args.out)
    with outputs.output_folder(args.out) as out:

        def say(message):
            if not args.quiet:
                options.stderr_line(message)

        try:
            report, diagrams = run_study(settings, out, say=say)
        except KeyboardInterrupt:
            options.stderr_line(
                f"interrupted: finished diagrams, checkpoints and spot checks are kept in {out}; "
                "rerun the same command to resume"
            )
            return 130
        written = _figures(diagrams, out)
        write_json_atomic(out / "report.json", {**report.to_data(), "provenance": provenance()})
        write_text_atomic(
            out / "report.md", air_report.markdown(report, written) + markdown_footer()
        )
    for entry in report.entries:
        far = entry.modal_air_vs_chain_air.far.agreement
        far_text = "no points" if far is None else f"{100 * far:.2f} %"
        print(
            f"{entry.wing}, Θ = {entry.theta_deg:g}°: air "
            f"{100 * entry.unstable_fraction['air']:.1f} % unstable, chain in air "
            f"{100 * entry.unstable_fraction['chain-air']:.1f} %; modal vs chain away from "
            f"boundaries {far_text}"
        )
    print(f"{out / 'report.md'}, {out / 'report.json'}")
    return 0


def _figures(diagrams, out) -> list[str]:
    from flapwing.validation.paper.air import figures as air_figures
    from flapwing.validation.paper.air.wings import WINGS

    written = []
    for (key, theta), panels in diagrams.panels.items():
        name = f"{key}_theta{theta:g}.png"
        air_figures.panels_figure(panels, f"{WINGS[key].label}, Θ = {theta:g}°", out / name)
        written.append(name)
    for key, (modal, chain, media) in diagrams.mass_ratio.items():
        name = f"{key}_mass_ratio.png"
        title = f"{WINGS[key].label}: Φ = Θ = 120°, modal (shaded) and chain (dots) in a fluid"
        markers = air_figures.study_markers(key, media)
        air_figures.mass_ratio_figure(modal, chain, markers, title, out / name)
        written.append(name)
    return written
