"""The ``flapwing`` command: floquet, diagram, response, figures, convergence, benchmark, mjcf, mujoco."""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

from flapwing.modal.errors import ParameterError


def _modes(text: str) -> tuple[int, int]:
    try:
        bending, torsion = (int(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--modes {text!r}: expected NW,NG, e.g. 2,1") from None
    return bending, torsion


def _wing_options(parser: argparse.ArgumentParser, theta: bool = True) -> None:
    parser.add_argument("--wing", type=Path, help="wing definition TOML (default: the paper's Table 2 baseline)")
    parser.add_argument("--modes", type=_modes, help="bending,torsion mode counts N_w,N_gamma (default 2,1)")
    parser.add_argument("--zeta", type=float, help="the paper's modal damping ratio zeta (2 zeta I)")
    parser.add_argument("--lag-kinematics", choices=("paper", "section"),
                        help="paper: v = 0 in the feather frame (Eq. 20); section: rigid in the section's chord "
                             "plane, the MuJoCo chain's limit (docs/lag_kinematics.md)")
    if theta:
        parser.add_argument("--theta", type=float, default=0.0, help="feathering stroke Theta, deg (default 0)")


def load_wing_from_args(args, zeta_is_modal: bool = True):
    from flapwing.modal.config import load_wing
    from flapwing.modal.damping import ModalDamping
    from flapwing.modal.wing import baseline

    wing = load_wing(args.wing) if args.wing else baseline()
    if args.modes is not None:
        wing = replace(wing, bending_modes=args.modes[0], torsion_modes=args.modes[1])
    if args.zeta is not None and zeta_is_modal:
        wing = replace(wing, damping=ModalDamping(args.zeta))
    if getattr(args, "lag_kinematics", None):
        wing = replace(wing, lag_kinematics=args.lag_kinematics)
    return wing


def _progress_bar(description: str, unit: str, quiet: bool, total: int | None = None):
    """A tqdm bar on stderr and the (done, total) callback that drives it."""
    from tqdm import tqdm

    bar = tqdm(total=total, unit=unit, desc=description, file=sys.stderr, disable=quiet)

    def progress(done, all_items):
        bar.total = all_items
        bar.update(done - bar.n)

    return bar, progress


def command_floquet(args) -> int:
    from flapwing.modal.floquet import FlightCondition, floquet

    result = floquet(load_wing_from_args(args), FlightCondition(args.phi, args.ratio, args.theta))
    record = result.to_dict()
    return _emit(record, args.json, f"max|mu| = {record['max_multiplier']:.8f}  growth/period = "
                 f"{record['growth_per_period']:.6g}  {'stable' if record['stable'] else 'UNSTABLE'}  "
                 f"(Phi = {args.phi:g} deg, s = {args.ratio:g}, Theta = {args.theta:g} deg)")


def _emit(record: dict, as_json: bool, summary: str) -> int:
    """One JSON object (--json) or a one-line summary on stdout."""
    print(json.dumps(record, indent=2) if as_json else summary)
    return 0


def _write_and_print(text: str, out) -> int:
    from flapwing.modal.results import write_text_atomic

    if out:
        write_text_atomic(out, text)
    print(text)
    return 0


def command_diagram(args) -> int:
    from flapwing.modal.diagram import checkpoint_rows, compute_diagram, paper_axes

    from . import plotting

    wing = load_wing_from_args(args)
    strokes, ratios = paper_axes(args.grid, args.max_stroke, args.max_ratio)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    checkpoint = out / "diagram.partial.npz"
    resumed = checkpoint_rows(checkpoint)
    bar, progress = _progress_bar("Floquet", "row", args.quiet, ratios.size)

    try:
        diagram = compute_diagram(wing, args.theta, strokes, ratios, checkpoint=checkpoint, progress=progress)
    except KeyboardInterrupt:
        bar.close()
        print(f"\ninterrupted: {checkpoint_rows(checkpoint)} of {ratios.size} rows kept in {checkpoint}; "
              "rerun the same command to resume", file=sys.stderr)
        return 130
    bar.close()
    diagram.metadata["resumed_rows"] = resumed
    path = diagram.save(out / "diagram.npz")
    checkpoint.unlink(missing_ok=True)
    fig, axes = plotting.figure_grid(1, 1, width=5.0, height=4.2)
    title = f"N_w={wing.bending_modes}, N_γ={wing.torsion_modes}, Θ={args.theta:g}°"
    plotting.draw_diagram(axes[0, 0], diagram, title)
    if args.fliers:
        plotting.draw_fliers(axes[0, 0], max_ratio=args.max_ratio)
    plotting.save_figure(fig, out / "diagram.png")
    print(f"{path} ({diagram.unstable.mean() * 100:.2f} % unstable, {diagram.metadata['elapsed_seconds']:.1f} s); "
          f"figure {out / 'diagram.png'}")
    return 0


def command_response(args) -> int:
    from flapwing.modal.floquet import FlightCondition
    from flapwing.modal.response import tip_response

    from . import plotting

    wing = load_wing_from_args(args)
    condition = FlightCondition(args.phi, args.ratio, args.theta)
    response = tip_response(wing, condition, args.perturb, args.amplitude, args.periods)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = response.save(out / "response.npz")
    fig, axes = plotting.figure_grid(1, 1, width=6.0, height=3.0)
    plotting.draw_response(axes[0, 0], response, title=f"Φ={args.phi:g}°, s={args.ratio:g}, Θ={args.theta:g}°")
    axes[0, 0].legend(fontsize=8)
    plotting.save_figure(fig, out / "response.png")
    print(f"{path}; figure {out / 'response.png'}")
    return 0


def command_figures(args) -> int:
    from .paper_figures import FIGURES, regenerate

    only = args.only.split(",") if args.only else None
    for name in only or []:
        if name not in FIGURES:
            raise ParameterError("--only", name, f"unknown figure; choose from {', '.join(FIGURES)}")
    notes = regenerate(args.out, args.grid, only, progress=lambda message: print(message, file=sys.stderr))
    print(f"wrote {len(notes)} figures and {Path(args.out) / 'README.md'}")
    return 0


def command_benchmark(args) -> int:
    from .benchmark import run_benchmark

    if args.part == "mujoco":
        from .benchmark import run_mujoco_benchmark

        report = run_mujoco_benchmark(out=args.out)
    else:
        report = run_benchmark(args.grid, args.sample, args.out)
    print(json.dumps(report, indent=2))
    return 0


def command_convergence(args) -> int:
    from .convergence import markdown, mode_convergence, step_convergence

    return _write_and_print(markdown(mode_convergence(), step_convergence()), args.out)


def command_mjcf(args) -> int:
    from flapwing.mjcf.calibration import build_chain
    from flapwing.modal.results import write_json_atomic, write_text_atomic

    wing = load_wing_from_args(args)
    chain = build_chain(wing, args.segments, args.ratio, args.hinge_order)
    write_text_atomic(args.out, chain.xml)
    write_json_atomic(Path(args.out).with_suffix(".json"), {**chain.metadata, "wing": wing.describe(),
                                                           "flap_stroke_deg": args.phi, "feather_stroke_deg": args.theta})
    print(f"{args.out}: {args.segments} segments, nv = {chain.model.nv}, EI_0 = {chain.bending_scale:.6g}, "
          f"GJ_0 = {chain.torsion_scale:.6g}, omega_w2/omega_w1 = {chain.metadata['bending_frequency_ratios'][1]:.5f}")
    return 0


def command_mujoco(args) -> int:
    from flapwing.mjcf.calibration import build_chain
    from flapwing.mjcf.continuous import continuous_monodromy
    from flapwing.mjcf.damping import damping_ratio_to_beta, equivalent_modal_damping
    from flapwing.mjcf.growth import linearized_monodromy, rollout_growth
    from flapwing.mjcf.motion import PrescribedMotion
    from flapwing.modal.floquet import INSTABILITY_EPSILON, FlightCondition

    wing = load_wing_from_args(args, zeta_is_modal=False)
    condition = FlightCondition(args.phi, args.ratio, args.theta)
    beta = damping_ratio_to_beta(args.zeta, args.ratio) if args.zeta else 0.0
    chain = build_chain(wing, args.segments, args.ratio, args.hinge_order, joint_damping_ratio=beta)
    motion = PrescribedMotion(chain, condition, wing.kinematics)
    if args.method == "continuous":
        result = continuous_monodromy(chain, condition, wing.kinematics, args.magnus_steps)
    elif args.method == "linearized":
        result = linearized_monodromy(motion)
    else:
        result = rollout_growth(motion, periods=args.periods)
    record = {
        "inputs": {"flap_stroke_deg": args.phi, "cantilever_frequency_ratio": args.ratio, "feather_stroke_deg": args.theta,
                   "zeta": args.zeta, "hinge_order": args.hinge_order, "wing": wing.describe()},
        **result.to_dict(),
        "steps_per_period": None if args.method == "continuous" else motion.steps_per_period,
        "stable": result.max_multiplier <= 1.0 + INSTABILITY_EPSILON,
        "model": dict(chain.metadata),
    }
    if beta:
        record["equivalent_modal_damping"] = [list(row) for row in equivalent_modal_damping(wing, args.ratio, beta).matrix]
    return _emit(record, args.json, f"MuJoCo chain N = {args.segments} ({result.method}): max|mu| = "
                 f"{result.max_multiplier:.6f}, {'stable' if record['stable'] else 'UNSTABLE'}")


def command_chain_study(args) -> int:
    from .chain_study import study

    return _write_and_print(study(_segment_ladder(args.segments)), args.out)


def command_attribute(args) -> int:
    from .attribution import run_attribution

    segments = _segment_ladder(args.segments, minimum=3)
    text = run_attribution(args.case or ["coupled", "feathering"], segments, args.projection_segments, args.hinge_order,
                           args.out, None if args.quiet else lambda message: print(message, file=sys.stderr))
    print(text)
    return 0


def _segment_ladder(text: str, minimum: int = 2) -> tuple[int, ...]:
    try:
        segments = tuple(int(n) for n in text.split(","))
    except ValueError:
        raise ParameterError("--segments", text, "must be comma-separated integers, e.g. 20,40,80") from None
    if len(segments) < minimum or any(b != 2 * a for a, b in zip(segments, segments[1:])):
        raise ParameterError("--segments", text, f"must be at least {minimum} values doubling at each step "
                             "(Richardson), e.g. 20,40,80")
    return segments


def command_demo(args) -> int:
    from .validate import run_demo

    report = run_demo(args.out, quick=args.quick)
    print(f"{Path(args.out) / 'report.md'}: {'passed' if report['passed'] else 'FAILED'} in {report['elapsed_seconds']:.0f} s; "
          f"figure {Path(args.out) / 'overlay_uncoupled.png'}, recording {Path(args.out) / 'recording.rrd'}")
    return 0 if report["passed"] else 1


def command_validate(args) -> int:
    from .cases import load_cases, named_cases
    from .validate import run_validation

    extra = load_cases(args.cases_file) if args.cases_file else {}
    known = {**named_cases(), **extra}
    for name in args.case or []:
        if name not in known:
            raise ParameterError("--case", name, f"unknown case; choose from {', '.join(known)}")
    bar, progress = _progress_bar("MuJoCo", "point", args.quiet)

    report = run_validation(args.out, args.case, args.quick, args.scheduler, extra, progress)
    bar.close()
    print(f"{Path(args.out) / 'report.md'}: {'passed' if report['passed'] else 'FAILED'} "
          f"({sum(r['passed'] for r in report['cases'])} of {len(report['cases'])} cases)")
    return 0 if report["passed"] else 1


def command_record(args) -> int:
    from flapwing.modal.floquet import FlightCondition

    from .cases import named_cases
    from .recording import record
    from .validate import _modal_wing

    cases = named_cases()
    if args.case not in cases:
        raise ParameterError("--case", args.case, f"unknown case; choose from {', '.join(cases)}")
    case = cases[args.case]
    stroke, ratio = case.points[0]
    condition = FlightCondition(args.phi if args.phi is not None else stroke, args.ratio if args.ratio is not None else ratio,
                                case.feather_stroke_deg)
    # the modal prediction on the timeline: the like-with-like model, with the case's exported damping
    modal = _modal_wing(case, case.like_with_like, condition.cantilever_frequency_ratio)
    result = record(args.out, case.chain_wing, condition, args.segments, args.periods, forced=args.forced, modal_wing=modal)
    print(f"{result.path}: {result.tau.size} frames, deformation scale {result.scale:.3g}; view with: rerun {result.path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="flapwing", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)

    p = commands.add_parser("floquet", help="Floquet multipliers at one point (Eqs. 41-43)")
    p.add_argument("--phi", type=float, required=True, help="flapping stroke Phi, deg")
    p.add_argument("--ratio", type=float, required=True, help="normalised cantilever frequency omega_w1/omega")
    _wing_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(handler=command_floquet)

    p = commands.add_parser("diagram", help="stability diagram over Phi and omega_w1/omega")
    p.add_argument("--grid", type=int, default=601, help="points per side (paper: 601)")
    p.add_argument("--max-stroke", type=float, default=180.0, help="largest Phi, deg (default 180)")
    p.add_argument("--max-ratio", type=float, default=4.0, help="largest omega_w1/omega (default 4)")
    _wing_options(p)
    p.add_argument("--fliers", action="store_true", help="overlay Table 1's fliers and mechanisms")
    p.add_argument("--out", type=Path, default=Path("runs/diagram"), help="output folder")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(handler=command_diagram)

    p = commands.add_parser("response", help="tip-perturbation time response (Figs. 9, 10, 13)")
    p.add_argument("--phi", type=float, required=True)
    p.add_argument("--ratio", type=float, required=True)
    _wing_options(p)
    p.add_argument("--perturb", choices=("bending", "torsion"), default="bending")
    p.add_argument("--amplitude", type=float, default=0.01, help="initial tip w-hat or gamma-hat (default 0.01)")
    p.add_argument("--periods", type=float, default=10.0, help="flap periods to propagate")
    p.add_argument("--out", type=Path, default=Path("runs/response"))
    p.set_defaults(handler=command_response)

    p = commands.add_parser("figures", help="regenerate the paper's Figs. 8-18 and Table 1")
    p.add_argument("--out", type=Path, default=Path("runs/figures"))
    p.add_argument("--grid", type=int, default=601)
    p.add_argument("--only", help="comma-separated subset, e.g. fig08,fig12")
    p.set_defaults(handler=command_figures)

    p = commands.add_parser("benchmark", help="time diagrams against a solve_ivp-per-point baseline")
    p.add_argument("--grid", type=int, default=601)
    p.add_argument("--sample", type=int, default=100, help="points for the solve_ivp loop and the reference")
    p.add_argument("--part", choices=("modal", "mujoco"), default="modal",
                   help="modal: diagrams vs solve_ivp; mujoco: monodromy and rollout costs at N = 20, 40")
    p.add_argument("--out", type=Path, default=Path("runs/benchmark.json"))
    p.set_defaults(handler=command_benchmark)

    p = commands.add_parser("mjcf", help="write the MuJoCo chain model of a wing (SPEC 2.1)")
    p.add_argument("--segments", type=int, default=20)
    p.add_argument("--ratio", type=float, default=1.0, help="omega_w1/omega the stiffness is calibrated for")
    p.add_argument("--phi", type=float, default=0.0, help="flap stroke recorded in the metadata, deg")
    _wing_options(p)
    p.add_argument("--hinge-order", choices=("bend-twist", "twist-bend"), default="bend-twist")
    p.add_argument("--out", type=Path, default=Path("wing.xml"))
    p.set_defaults(handler=command_mjcf)

    p = commands.add_parser("mujoco", help="Floquet multipliers of the MuJoCo chain (SPEC 2.3)")
    p.add_argument("--phi", type=float, required=True)
    p.add_argument("--ratio", type=float, required=True)
    _wing_options(p)
    p.add_argument("--segments", type=int, default=10)
    p.add_argument("--method", choices=("linearized", "rollout", "continuous"), default="linearized",
                   help="linearized: finite-difference monodromy of MuJoCo's time-stepped map; rollout: fitted "
                        "growth of perturbed rollouts; continuous: h -> 0 limit, mj_inverse derivatives + Magnus")
    p.add_argument("--magnus-steps", type=int, default=128, help="Magnus steps per period (method continuous)")
    p.add_argument("--periods", type=int, default=24, help="most flap periods of the rollout estimator")
    p.add_argument("--hinge-order", choices=("bend-twist", "twist-bend"), default="bend-twist")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=command_mujoco)

    p = commands.add_parser("chain-study", help="MuJoCo chain convergence in N and hinge order vs the modal model")
    p.add_argument("--segments", default="10,20,40,80", help="comma-separated N ladder, doubling")
    p.add_argument("--out", type=Path, help="also write the Markdown tables here")
    p.set_defaults(handler=command_chain_study)

    p = commands.add_parser("demo", help="baseline cross-check: report, overlay figure and Rerun recording")
    p.add_argument("--out", type=Path, default=Path("runs/demo"))
    p.add_argument("--quick", action="store_true", help="smaller N and fewer points (for tests)")
    p.set_defaults(handler=command_demo)

    p = commands.add_parser("validate", help="modal vs MuJoCo agreement on the named cases; resumable sweep")
    p.add_argument("--case", action="append", help="case name (repeatable; default: all)")
    p.add_argument("--cases-file", type=Path, help="TOML file of extra [[case]] entries")
    p.add_argument("--quick", action="store_true", help="N = 10, 20, 40 instead of 20, 40, 80")
    p.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://host:8786 (default: local processes)")
    p.add_argument("--out", type=Path, default=Path("runs/validate"))
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(handler=command_validate)

    p = commands.add_parser("attribute", help="term-by-term attribution of chain-modal differences (SPEC 2.4)")
    p.add_argument("--case", action="append", help="case name (repeatable; default: coupled, feathering)")
    p.add_argument("--segments", default="20,40,80", help="comma-separated N ladder, doubling")
    p.add_argument("--projection-segments", type=int, default=80, help="N of the Ritz-projected matrix comparison")
    p.add_argument("--hinge-order", choices=("bend-twist", "twist-bend"), default="bend-twist")
    p.add_argument("--out", type=Path, default=Path("runs/attribution.md"), help="Markdown report (JSON beside it)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(handler=command_attribute)

    p = commands.add_parser("record", help="Rerun recording (.rrd) of the MuJoCo chain deforming")
    p.add_argument("--case", default="bending-lag", help="validation case (wing, Theta, default point)")
    p.add_argument("--phi", type=float, help="flap stroke, deg (default: the case's first point)")
    p.add_argument("--ratio", type=float, help="omega_w1/omega (default: the case's first point)")
    p.add_argument("--segments", type=int, default=10)
    p.add_argument("--periods", type=int, default=4)
    p.add_argument("--forced", action="store_true", help="physical run with the inertial forcing, from rest")
    p.add_argument("--out", type=Path, default=Path("runs/wing.rrd"))
    p.set_defaults(handler=command_record)

    p = commands.add_parser("convergence", help="max|mu| against mode count, and the observed order in the time step")
    p.add_argument("--out", type=Path, help="also write the Markdown tables here")
    p.set_defaults(handler=command_convergence)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except ParameterError as error:
        print(f"flapwing: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
