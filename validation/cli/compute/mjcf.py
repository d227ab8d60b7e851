"""flapwing mjcf: write the MuJoCo chain model of a wing."""

from __future__ import annotations

from pathlib import Path

from flapwing.mjcf.chain.model import BEND_TWIST, HINGE_ORDERS
from flapwing.modal.definition import quantities as qty
from flapwing.validation.cli import options, outputs

NAME = "mjcf"
HELP = "write the MuJoCo chain model of a wing (MJCF, loadable by stock MuJoCo)"
EXAMPLES = """examples:
  flapwing mjcf --segments 20 --ratio 0.873 --out wing.xml
  flapwing mjcf --segments 40 --ratio 0.85 --wing examples/hawkmoth.toml --joint-damping 0.02 \
      --out w.xml
The model's step suits the hub at rest; `flapwing mujoco` picks the step per flight condition.
"""


def add_arguments(parser) -> None:
    add_chain(parser)
    parser.add_argument(
        "--ratio",
        type=options.quantity(qty.CHAIN_FREQUENCY_RATIO),
        default=1.0,
        metavar="S",
        help=options.described(qty.CHAIN_FREQUENCY_RATIO, "s that EI_0 is calibrated for")
        + f"; {qty.CHAIN_FREQUENCY_RATIO.why}",
    )
    options.add_wing(parser, modal=False)
    options.add_joint_damping(parser)
    parser.add_argument(
        "--out",
        type=options.non_empty_path,
        default=Path("wing.xml"),
        metavar="FILE.xml",
        help="the MJCF model; its realisation is also written beside it as .json",
    )


def add_chain(parser, default_segments: int = 20) -> None:
    """--segments N and --hinge-order, the chain's options shared by the chain commands.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    default_segments : int, optional
        N when --segments is not given (default 20).
    """
    parser.add_argument(
        "--segments",
        type=options.quantity(qty.SEGMENTS),
        default=default_segments,
        metavar="N",
        help=options.described(qty.SEGMENTS),
    )
    parser.add_argument(
        "--hinge-order",
        choices=HINGE_ORDERS,
        default=BEND_TWIST,
        help="order of the bending and torsion hinges at each segment root",
    )


def run(args) -> int:
    from flapwing.mjcf.chain.damping import damping_ratio_to_beta, require_undamped
    from flapwing.mjcf.chain.model import build_chain
    from flapwing.modal.provenance import provenance
    from flapwing.modal.results import write_json_atomic, write_text_atomic

    outputs.check_file(args.out, (".xml",))
    wing = options.wing_from_args(args)
    require_undamped(wing)
    beta = damping_ratio_to_beta(args.joint_damping, args.ratio)
    chain = build_chain(wing, args.segments, args.ratio, args.hinge_order, joint_damping_ratio=beta)
    write_text_atomic(args.out, chain.xml)
    write_json_atomic(
        Path(args.out).with_suffix(".json"),
        {
            **chain.metadata,
            "joint_damping_zeta_w1": args.joint_damping,
            "wing": wing.describe(),
            "provenance": provenance(),
        },
    )
    print(
        f"{args.out}: {args.segments} segments, nv = {chain.model.nv}, EI_0 = "
        f"{chain.bending_scale:.6g}, GJ_0 = {chain.torsion_scale:.6g}, omega_w2/omega_w1 = "
        f"{chain.metadata['bending_frequency_ratios'][1]:.5f}"
    )
    return 0
