"""flapwing mujoco: the MuJoCo chain's multipliers at one point."""

from __future__ import annotations

import math

from flapwing.modal.definition import quantities as qty
from flapwing.validation.cli import options
from flapwing.validation.cli.compute import mjcf

NAME = "mujoco"
HELP = "Floquet multipliers of the MuJoCo chain at one point"
EXAMPLES = """examples:
  flapwing mujoco --phi 180 --ratio 0.873 --segments 20 --method continuous --json
  flapwing mujoco --phi 150 --ratio 0.85 --theta 120 --segments 10 --method rollout
  flapwing mujoco --phi 120 --ratio 1.2 --segments 20 --medium air --json
A wing file's [damping] is refused: the chain has joint damping only (--joint-damping).
In a fluid (one plate per segment carrying the modal model's flat-plate loads and the
strip-theory added mass, docs/derivations/air_chain.md) the density ratio rho R^2/m_0 comes
from the wing's physical size ([physical] in --wing; Table 2's without one); methods
continuous and linearized.
Above max|mu| = 100 a value is marked "resolved": false (growth_above_limit): it grows
with N and only its verdict holds; the JSON's "unresolved_reasons" lists every reason
(modal/solvers/resolution.py).
"""


def add_arguments(parser) -> None:
    from flapwing.mjcf.estimators import ESTIMATORS

    options.add_point(parser, qty.CHAIN_FREQUENCY_RATIO)
    options.add_wing(parser, modal=False)
    mjcf.add_chain(parser, default_segments=10)
    options.add_joint_damping(parser)
    parser.add_argument(
        "--method",
        choices=tuple(ESTIMATORS),
        default="continuous",
        help="; ".join(f"{e.name}: {e.summary}" for e in ESTIMATORS.values()),
    )
    parser.add_argument(
        "--magnus-steps",
        type=options.quantity(qty.MAGNUS_STEPS, qty.even_magnus_steps),
        metavar="K",
        help=options.described(qty.MAGNUS_STEPS, "first Magnus steps per flap period (even)")
        + "; doubled until two successive max|mu| agree to 1e-3 relative, at most 8192; "
        "method continuous only; default 128",
    )
    parser.add_argument(
        "--periods",
        type=options.quantity(qty.ROLLOUT_PERIODS),
        metavar="P",
        help=options.described(qty.ROLLOUT_PERIODS) + "; method rollout only; default 24",
    )
    options.add_medium(parser)
    options.add_json(parser)


def run(args) -> int:
    from flapwing.mjcf.chain.damping import damping_ratio_to_beta, equivalent_modal_damping
    from flapwing.mjcf.estimators import chain_floquet
    from flapwing.modal.definition.conditions import FlightCondition

    wing = options.wing_from_args(args)
    fluid, medium = options.chain_fluid_from_args(args)
    condition = FlightCondition(args.phi, args.ratio, args.theta)
    estimator_options = {
        name: value
        for name, value in (("magnus_steps", args.magnus_steps), ("periods", args.periods))
        if value is not None
    }
    result = chain_floquet(
        wing,
        condition,
        args.segments,
        args.method,
        args.hinge_order,
        args.joint_damping,
        fluid=fluid,
        **estimator_options,
    )
    record = {
        "inputs": {
            "flap_stroke_deg": args.phi,
            "cantilever_frequency_ratio": args.ratio,
            "feather_stroke_deg": args.theta,
            "joint_damping_zeta_w1": args.joint_damping,
            "hinge_order": args.hinge_order,
            "wing": wing.describe(),
            **({"medium": medium} if medium else {}),
        },
        **result.to_dict(),
        "steps_per_period": round(math.tau / result.timestep) if result.timestep else None,
    }
    if args.joint_damping:
        beta = damping_ratio_to_beta(args.joint_damping, args.ratio)
        record["equivalent_modal_damping"] = [
            list(row) for row in equivalent_modal_damping(wing, args.ratio, beta).matrix
        ]
    verdict = "stable" if result.stable else "UNSTABLE"
    return options.emit(
        record,
        args.json,
        f"MuJoCo chain N = {args.segments} ({_how(result)}): "
        f"max|mu| = {options.multiplier_text(result.max_multiplier, 6)}, {verdict}"
        + result.resolution.note(),
    )


def _how(result) -> str:
    """The method and what bounds its error, for the summary line."""
    extra = result.extra
    if result.method == "continuous":
        return (
            f"continuous, {extra['magnus_steps']} Magnus steps, relative error "
            f"{extra['magnus_relative_error']:.1e}"
        )
    if result.method == "rollout":
        return (
            f"rollout, growth {result.growth_per_period:.6g} +- "
            f"{extra['growth_uncertainty']:.1e} per period"
        )
    return result.method
