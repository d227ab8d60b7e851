"""flapwing buckling: the lateral-torsional buckling load of the modal model or of the chain."""

from __future__ import annotations

from flapwing.mjcf.chain.model import BEND_TWIST, HINGE_ORDERS
from flapwing.mjcf.diagrams.ladder import LADDER_TEXT
from flapwing.modal.definition.errors import ParameterError
from flapwing.validation.cli import options

NAME = "buckling"
HELP = "lateral-torsional buckling load of the cantilever wing (modal model or MuJoCo chain)"
EXAMPLES = """examples:
  flapwing buckling --load tip --json
  flapwing buckling --load linear --modes 20,20
  flapwing buckling --load uniform --model chain --segments 20,40,80 --json
  flapwing buckling --load linear --model chain --segments 40 --hinge-order twist-bend
  flapwing buckling --load tip --lag-kinematics paper      (no finite critical load)
The coefficient is lambda_cr R^n / sqrt(EI_0 GJ_0): P R^2 (tip), q R^3 (uniform), and for
f = lambda x (linear) lambda R^4. Timoshenko & Gere: 4.013 (tip), 12.85 (uniform).
docs/derivations/buckling.md derives the load term and gives the measured values.
"""

DEFAULT_MODES = (
    12,
    12,
)  # within 3.2e-5 of the exact (shooting) values: docs/derivations/buckling.md


def add_arguments(parser) -> None:
    from flapwing.modal.beam.buckling import LOAD_KINDS

    parser.add_argument(
        "--load",
        choices=LOAD_KINDS,
        required=True,
        help="dead chordwise load on the elastic axis: a tip force, a uniform load, or "
        "f = lambda x (the feather frame's a_z on a uniform wing)",
    )
    parser.add_argument(
        "--model",
        choices=("modal", "chain"),
        default="modal",
        help="modal: the assumed-modes beam (modal/beam/buckling.py); chain: the MuJoCo chain "
        "(mjcf/linear/buckling.py)",
    )
    options.add_wing(parser, modal=False)
    parser.add_argument(
        "--modes",
        type=options.mode_counts(1, "lateral buckling needs at least one mode of each"),
        metavar="NW,NG",
        help="modal only: bending and torsion mode counts, each in 1..24 "
        f"(default {DEFAULT_MODES[0]},{DEFAULT_MODES[1]}; a wing file's [modes] are not used)",
    )
    parser.add_argument(
        "--lag-kinematics",
        choices=("paper", "section"),
        help="modal only: section (default): rigid in the section's own chord plane, the "
        "lateral-buckling coupling; paper: v = 0 in the feather frame, no coupling and no "
        "finite critical load",
    )
    parser.add_argument(
        "--segments",
        metavar="N|N1,N2,...",
        help="chain only: one N (that chain's value, no extrapolation) or a ladder doubling "
        f"at each step (every N's value, extrapolated in N with the observed order); "
        f"each N in 2..200, a ladder's first N >= 10 (default {LADDER_TEXT})",
    )
    parser.add_argument(
        "--hinge-order",
        choices=HINGE_ORDERS,
        help="chain only: order of the bending and torsion hinges at each segment root "
        "(default bend-twist)",
    )
    options.add_json(parser)


def _refuse(args, model: str, names: tuple) -> None:
    """An option of the other model is an error, not silently ignored."""
    for name in names:
        value = getattr(args, name[2:].replace("-", "_"))
        if value is not None:
            raise ParameterError(name, value, f"applies to --model {model} only")


def run(args) -> int:
    if args.model == "modal":
        _refuse(args, "chain", ("--segments", "--hinge-order"))
        return _modal(args)
    _refuse(args, "modal", ("--modes", "--lag-kinematics"))
    return _chain(args)


def _modal(args) -> int:
    from dataclasses import replace

    from flapwing.modal.beam.buckling import LOAD_NAMES, LOAD_UNITS, critical_load, textbook_value
    from flapwing.validation.crosscheck.buckling import textbook_difference

    bending, torsion = args.modes or DEFAULT_MODES
    wing = replace(
        options.wing_from_args(args),
        bending_modes=bending,
        torsion_modes=torsion,
        lag_kinematics=args.lag_kinematics or "section",
    )
    result = critical_load(wing, args.load)
    textbook = textbook_value(wing, args.load)
    record = {
        **result.to_dict(),
        "model": "modal",
        "textbook": textbook,
        "textbook_difference": textbook_difference(textbook, result.coefficient),
        "inputs": {"load": args.load, "model": "modal", "wing": wing.describe()},
    }
    kinematics = (
        f"{wing.lag_kinematics} lag kinematics, {bending}+{torsion} modes, {LOAD_NAMES[args.load]}"
    )
    if result.coefficient is None:
        summary = (
            f"modal ({kinematics}): no finite critical load (the load does no work: "
            "G = 0, every eigenvalue of the load term is 0)"
        )
    else:
        summary = f"modal ({kinematics}): {LOAD_UNITS[args.load]} = {result.coefficient:.6f}"
        summary += _textbook_note(textbook, result.coefficient)
    return options.emit(record, args.json, summary)


def _chain(args) -> int:
    from flapwing.mjcf.linear.buckling import CALIBRATION_RATIO, chain_critical_load
    from flapwing.modal.beam.buckling import LOAD_NAMES, LOAD_UNITS, textbook_value
    from flapwing.modal.solvers.extrapolation import Extrapolation
    from flapwing.validation.crosscheck.buckling import extrapolate, textbook_difference

    segments = options.segments_or_ladder(LADDER_TEXT if args.segments is None else args.segments)
    hinge_order = args.hinge_order or BEND_TWIST
    wing = options.wing_from_args(args)
    runs = [chain_critical_load(wing, args.load, n, hinge_order) for n in segments]
    values = [run.coefficient for run in runs]
    fit = extrapolate(values) if len(values) > 1 else Extrapolation(None, None, False)
    coefficient = values[-1] if fit.limit is None else fit.limit
    textbook = textbook_value(wing, args.load)
    record = {
        "coefficient": coefficient,
        "load": args.load,
        "units": LOAD_UNITS[args.load],
        "model": "chain",
        "textbook": textbook,
        "textbook_difference": textbook_difference(textbook, coefficient),
        "by_segments": {str(n): v for n, v in zip(segments, values)},
        "extrapolated": fit.limit,
        "order": fit.order,
        "order_observed": fit.observed,
        "per_segments": [run.to_dict() for run in runs],
        "inputs": {
            "load": args.load,
            "model": "chain",
            "segments": list(segments),
            "hinge_order": hinge_order,
            "calibration_ratio": CALIBRATION_RATIO,
            "wing": wing.describe(),
        },
    }
    ladder = ", ".join(f"N = {n}: {v:.6f}" for n, v in zip(segments, values))
    if fit.limit is None:
        how = f"N = {segments[0]}"
    elif fit.order is None:
        how = "converged in N"
    else:
        kind = "observed" if fit.observed else "assumed"
        how = f"extrapolated, {kind} order {fit.order:.2f}; {ladder}"
    summary = (
        f"chain ({hinge_order}, {how}), {LOAD_NAMES[args.load]}: "
        f"{LOAD_UNITS[args.load]} = {coefficient:.6f}"
    )
    return options.emit(record, args.json, summary + _textbook_note(textbook, coefficient))


def _textbook_note(textbook: float | None, value: float) -> str:
    from flapwing.validation.crosscheck.buckling import textbook_difference

    if textbook is None:
        return ""
    return f" (Timoshenko & Gere {textbook:g}: {100 * textbook_difference(textbook, value):+.3f} %)"
