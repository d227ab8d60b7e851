"""flapwing response: a tip-perturbation time response of the modal model."""

from __future__ import annotations

from flapwing.modal.definition import quantities as qty
from flapwing.validation.cli import options, outputs

NAME = "response"
HELP = "tip-perturbation time response of the modal model (Figs. 9, 10, 13)"
EXAMPLES = """examples:
  flapwing response --phi 170 --ratio 0.85 --out runs/response
  flapwing response --phi 150 --ratio 0.44 --modes 1,1 --perturb torsion --periods 20 --out runs/r
"""


def add_arguments(parser) -> None:
    options.add_point(parser)
    options.add_wing(parser)
    options.add_medium(parser)
    parser.add_argument(
        "--perturb",
        choices=("bending", "torsion"),
        default="bending",
        help="which first mode carries the initial tip perturbation",
    )
    parser.add_argument(
        "--amplitude",
        type=options.quantity(qty.TIP_AMPLITUDE, qty.tip_amplitude),
        default=0.01,
        metavar="A",
        help=options.described(qty.TIP_AMPLITUDE) + ", non-zero",
    )
    parser.add_argument(
        "--periods",
        type=options.quantity(qty.RESPONSE_PERIODS),
        default=10.0,
        metavar="P",
        help=options.described(qty.RESPONSE_PERIODS),
    )
    options.add_out(parser, "runs/response", "output folder: response.npz, .json, .png")


def run(args) -> int:
    from flapwing.modal.definition.conditions import FlightCondition
    from flapwing.modal.response import tip_response
    from flapwing.validation import plotting

    wing = options.wing_from_args(args)
    condition = FlightCondition(args.phi, args.ratio, args.theta)
    outputs.check_folder(args.out)
    air = options.air_from_args(args)
    response = tip_response(wing, condition, args.perturb, args.amplitude, args.periods, air=air)
    with outputs.output_folder(args.out) as out:
        path = response.save(out / "response.npz")
        fig, axes = plotting.figure_grid(1, 1, width=6.0, height=3.0)
        plotting.draw_response(
            axes[0, 0], response, title=f"Φ={args.phi:g}°, s={args.ratio:g}, Θ={args.theta:g}°"
        )
        axes[0, 0].legend(fontsize=8)
        plotting.save_figure(fig, out / "response.png")
    print(f"{path}; figure {out / 'response.png'}")
    return 0
