"""flapwing modes: the wing's still-air modes at rest (frequency, damping ratio, family)."""

from __future__ import annotations

from flapwing.mjcf.chain.model import BEND_TWIST
from flapwing.modal.definition import quantities as qty
from flapwing.validation.cli import options
from flapwing.validation.cli.compute import mjcf

NAME = "modes"
CHAIN_SEGMENTS = 20  # --model chain without --segments
HELP = "still-air modes of the wing at rest: frequency (Hz) and damping ratio per mode"
EXAMPLES = """examples:
  flapwing modes --medium air --json
  flapwing modes --wing examples/manduca_sexta.toml --medium helium --modes 4,2
  flapwing modes --model chain --segments 40 --medium air --json
The chain gives its lowest N_w + N_gamma modes (--modes); it has no modal damping (--zeta).
"""


def add_arguments(parser) -> None:
    parser.add_argument(
        "--model",
        choices=("modal", "chain"),
        default="modal",
        help="modal: the assumed-modes model with the flat plate's added mass "
        "(docs/derivations/air.md section 3.3); chain: the MuJoCo chain with MuJoCo's fluid "
        "model and the strip-theory added mass (docs/derivations/air_chain.md section 5)",
    )
    parser.add_argument(
        "--wing",
        type=options.non_empty_path,
        metavar="FILE.toml",
        help="a wing file with a [physical] table (examples/manduca_sexta.toml); default: "
        "Table 2 at its physical size (examples/table2_physical.toml)",
    )
    parser.add_argument(
        "--modes",
        type=options.modes,
        metavar="NW,NG",
        help="bending and torsion mode counts N_w,N_gamma, each in "
        f"{qty.MODE_COUNT.allowed}; default: the wing file's, else 2,1",
    )
    parser.add_argument(
        "--zeta",
        type=options.quantity(qty.MODAL_DAMPING),
        metavar="Z",
        help=options.described(qty.MODAL_DAMPING) + " (2 zeta M per unit flap time); "
        "default: the wing file's, else 0",
    )
    mjcf.add_chain(parser, default_segments=None)
    options.add_medium(parser)
    options.add_json(parser)


def physical_from_args(args):
    """The PhysicalWing of --wing (or Table 2's) with --modes and --zeta, and the medium."""
    from dataclasses import replace

    from flapwing.modal.definition.damping import ModalDamping
    from flapwing.modal.definition.errors import ParameterError

    medium, physical = options.medium_from_args(args)
    if physical is None:
        raise ParameterError(
            "--wing",
            str(args.wing),
            "needs a [physical] table (span_m, chord_m, mass_per_length_kg_m, ...): the "
            "modes are given in Hz",
        )
    if args.modes is not None:
        physical = replace(physical, bending_modes=args.modes[0], torsion_modes=args.modes[1])
    if args.zeta is not None:
        physical = replace(physical, damping=ModalDamping(args.zeta))
    return physical, medium


def run(args) -> int:
    physical, medium = physical_from_args(args)
    modes = _modes(args, physical, medium)
    # --json is exactly {"modes": [{"family", "frequency_hz", "damping_ratio"}, ...]}, in SI,
    # lowest first, for either model; the medium's groups are in the text output
    record = {"modes": [mode.to_dict() for mode in modes]}
    model = (
        f"MuJoCo chain, N = {args.segments or CHAIN_SEGMENTS}, {args.hinge_order}"
        if args.model == "chain"
        else "modal"
    )
    density_ratio = physical.density_ratio(medium)
    lines = [
        f"{model}, {medium.name}: rho-hat = {density_ratio:.6g}"
        + ("" if medium.is_vacuum else f", mass ratio {physical.mass_ratio(medium):.4g}")
    ]
    lines += [
        f"  {i + 1:2d} {mode.family:8s} {mode.frequency_hz:12.4f} Hz  zeta = {mode.damping_ratio:.4g}"
        for i, mode in enumerate(modes)
    ]
    return options.emit(record, args.json, "\n".join(lines))


def _modes(args, physical, medium):
    """The still-air modes of the chosen model, lowest first."""
    from flapwing.modal.definition.errors import ParameterError

    if args.model == "modal":
        from flapwing.modal.air.still_air import still_air_modes

        if args.segments is not None or args.hinge_order != BEND_TWIST:
            option = "--segments" if args.segments is not None else "--hinge-order"
            raise ParameterError(
                option, args.segments or args.hinge_order, "applies to --model chain only"
            )
        return still_air_modes(physical, medium)
    from flapwing.mjcf.air.still_modes import physical_still_modes
    from flapwing.mjcf.chain.damping import require_undamped

    require_undamped(
        physical.wing(),
        "the MuJoCo chain has no modal damping: --zeta and [damping] apply to --model modal",
    )
    count = physical.bending_modes + physical.torsion_modes
    segments = CHAIN_SEGMENTS if args.segments is None else args.segments
    return physical_still_modes(physical, medium, segments, args.hinge_order, count)
