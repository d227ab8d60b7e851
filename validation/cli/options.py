"""Options shared by several subcommands, each checked by the one function of its quantity."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.errors import ParameterError

# The exit status of a run that finished and wrote its report, but in which an asserted
# agreement tolerance was missed (validate, demo): a result, not a bug (1) or bad input (2)
EXIT_TOLERANCE_MISSED = 4


def quantity(q: qty.Quantity, check=None):
    """An argparse type: parse a number and check it with the quantity (one-line error).

    Parameters
    ----------
    q : Quantity
        The quantity of modal/definition/quantities.py whose name and range the message states.
    check : callable, optional
        ``check(value, text)`` instead of ``q`` itself (a stricter rule on the same quantity).

    Returns
    -------
    callable
        ``convert(text)``, raising argparse.ArgumentTypeError with the allowed range.
    """
    check = check or q

    def convert(text: str):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not a number; {q.name} must lie in {q.allowed}"
            ) from None
        try:
            return check(value, text)
        except ParameterError as error:
            raise argparse.ArgumentTypeError(error.allowed + f" (got {text})") from None

    convert.__name__ = q.name
    return convert


def described(q: qty.Quantity, what: str | None = None) -> str:
    """Help text: what the option is, with the quantity's range.

    Parameters
    ----------
    q : Quantity
    what : str, optional
        The option's description (default: the quantity's name).

    Returns
    -------
    str
    """
    return f"{what or q.name}, in {q.allowed}"


def mode_counts(minimum: int = 0, why: str = "not both 0"):
    """An argparse type for --modes NW,NG: each count in minimum..24.

    Parameters
    ----------
    minimum : int, optional
        The fewest modes of each family (default 0: one family may be left out).
    why : str, optional
        The rule beyond the range, as the message states it.
    """
    counts_range = f"{minimum}..{qty.MODE_COUNT.high:g}"
    allowed = f"NW,NG: two counts each in {counts_range}, {why}, e.g. 2,1"

    def convert(text: str) -> tuple[int, int]:
        try:
            bending, torsion = (int(part) for part in text.split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: expected {allowed}") from None
        counts = (bending, torsion)
        if (
            bending + torsion == 0
            or min(counts) < minimum
            or not all(qty.MODE_COUNT.contains(c) for c in counts)
        ):
            raise argparse.ArgumentTypeError(f"{text!r}: expected {allowed}")
        return bending, torsion

    convert.__name__ = "modes"
    return convert


modes = mode_counts()  # --modes NW,NG of the modal model
modes.__doc__ = "The argparse type of --modes NW,NG of the modal model (mode_counts())."


def comma_separated(text: str, field: str, kind, noun: str, example: str) -> tuple:
    """Values of ``kind`` from "a,b,c"; a malformed list is one ParameterError naming the field.

    Parameters
    ----------
    text : str
    field : str
        The option, e.g. "--segments".
    kind : callable
        int or float.
    noun, example : str
        For the message: "must be comma-separated <noun>, e.g. <example>".

    Returns
    -------
    tuple
    """
    try:
        return tuple(kind(part) for part in text.split(","))
    except ValueError:
        raise ParameterError(
            field, text, f"must be comma-separated {noun}, e.g. {example}"
        ) from None


# The first N of a ladder that is extrapolated in N. Below it the chain is not yet in its
# asymptotic range: at the feathering point (Phi = 150 deg, s = 0.85, Theta = 120 deg)
# max|mu| falls from 10.2 to 5.0 over N = 2, 4, 8 before it rises to 5.85, 8.85, 10.28 at
# N = 10, 20, 40 (limit 11.7), so 2,4,8 extrapolates to 3.2 and 4,8,16 to 13.2 (on ln max|mu|,
# as chain diagrams do; 10,20,40 gives 11.2); the tip buckling coefficient is 9.2 % off from
# 2,4,8, 0.8 % from 4,8,16 and 0.10 % from 10,20,40 (Timoshenko & Gere 4.013). 10 is the quick
# validation's first N (within 1.35 % there).
LADDER_MINIMUM_SEGMENTS = 10


def distinct(values, field: str, what: str):
    """``values`` (a list from a repeatable or comma-separated option) if none is repeated.

    Parameters
    ----------
    values : sequence or None
    field : str
        The option, e.g. "--case".
    what : str
        What one value is, for the message ("case", "figure").

    Returns
    -------
    sequence or None
        ``values`` itself.

    Raises
    ------
    ParameterError
        Naming the first repeated value: running it twice would compute it twice.
    """
    seen = set()
    for value in values or ():
        if value in seen:
            raise ParameterError(field, value, f"is given twice; each {what} may be given once")
        seen.add(value)
    return values


def segment_ladder(text: str, minimum: int = 2) -> tuple[int, ...]:
    """--segments 20,40,80: N values doubling at each step (for Richardson in N).

    Parameters
    ----------
    text : str
        The option's value.
    minimum : int, optional
        The fewest values (default 2).

    Returns
    -------
    tuple of int

    Raises
    ------
    ParameterError
        A malformed list, an N out of range, values that do not double, or a first N below
        LADDER_MINIMUM_SEGMENTS (the chain is not yet in its asymptotic range there).
    """
    segments = comma_separated(text, "--segments", int, "integers", "20,40,80")
    for count in segments:
        qty.SEGMENTS(count, "--segments")
    if len(segments) < minimum or any(b != 2 * a for a, b in zip(segments, segments[1:])):
        raise ParameterError(
            "--segments",
            text,
            f"must be at least {minimum} values doubling at each step (Richardson), e.g. 20,40,80",
        )
    if segments[0] < LADDER_MINIMUM_SEGMENTS:
        raise ParameterError(
            "--segments",
            text,
            f"an extrapolated ladder must start at N >= {LADDER_MINIMUM_SEGMENTS}: below, the "
            "chain is not yet in its asymptotic range (2,4,8 puts the tip buckling "
            "coefficient 9 % off, 10,20,40 0.1 %; docs/results/reliability.md); e.g. 10,20,40",
        )
    return segments


def segments_or_ladder(text: str) -> tuple[int, ...]:
    """--segments N (that chain alone) or N1,N2,... doubling (a ladder for Richardson in N)."""
    if "," not in text:
        try:
            count = int(text)
        except ValueError:
            raise ParameterError(
                "--segments", text, "must be an integer N or a ladder such as 20,40,80"
            ) from None
        return (qty.SEGMENTS(count, "--segments"),)
    return segment_ladder(text)


def add_point(parser, ratio: qty.Quantity = qty.FREQUENCY_RATIO, theta: bool = True) -> None:
    """--phi, --ratio (and --theta); the help says why the range of s is what it is.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    ratio : Quantity, optional
        The quantity of --ratio (the chain's excludes s = 0).
    theta : bool, optional
        Whether to add --theta (default True).
    """
    parser.add_argument(
        "--phi",
        type=quantity(qty.FLAP_STROKE),
        required=True,
        metavar="DEG",
        help=described(qty.FLAP_STROKE),
    )
    parser.add_argument(
        "--ratio",
        type=quantity(ratio),
        required=True,
        metavar="S",
        help=described(ratio) + (f"; {ratio.why}" if ratio.why else ""),
    )
    if theta:
        add_theta(parser)


def add_theta(parser) -> None:
    """--theta DEG, the feathering stroke (default 0)."""
    parser.add_argument(
        "--theta",
        type=quantity(qty.FEATHER_STROKE),
        default=0.0,
        metavar="DEG",
        help=described(qty.FEATHER_STROKE),
    )


def add_wing(parser, modal: bool = True) -> None:
    """--wing, and for the modal model --modes, --zeta, --lag-kinematics.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    modal : bool, optional
        Whether to add the modal model's options (default True; the chain has none of them).
    """
    parser.add_argument(
        "--wing",
        type=non_empty_path,
        metavar="FILE.toml",
        help="wing definition ([wing], [modes], [kinematics], [damping]; see "
        "examples/hawkmoth.toml); default: the paper's Table 2 baseline",
    )
    if not modal:
        return
    parser.add_argument(
        "--modes",
        type=modes,
        metavar="NW,NG",
        help="bending and torsion mode counts N_w,N_gamma, each in "
        f"{qty.MODE_COUNT.allowed}; default: the wing file's, else 2,1",
    )
    parser.add_argument(
        "--zeta",
        type=quantity(qty.MODAL_DAMPING),
        metavar="Z",
        help=described(qty.MODAL_DAMPING) + "; default: the wing file's, else 0",
    )
    parser.add_argument(
        "--lag-kinematics",
        choices=("paper", "section"),
        help="paper: v = 0 in the feather frame (Eq. 20); section: rigid in the "
        "section's own chord plane, the MuJoCo chain's limit "
        "(docs/derivations/lag_kinematics.md); default: the wing file's, else paper",
    )


def add_joint_damping(parser) -> None:
    """--joint-damping ZETA_W1: the chain's stiffness-proportional damping.

    mjcf/chain/damping.py converts it.
    """
    parser.add_argument(
        "--joint-damping",
        type=quantity(qty.JOINT_DAMPING),
        default=0.0,
        metavar="ZETA_W1",
        help=described(qty.JOINT_DAMPING) + "; MuJoCo joint damping = beta x "
        "joint stiffness with beta = 2 zeta_w1 / s",
    )


def wing_from_args(args):
    """The wing of --wing (or Table 2) with --modes, --zeta, --lag-kinematics applied."""
    from flapwing.modal.definition.damping import ModalDamping
    from flapwing.modal.definition.wing import baseline
    from flapwing.modal.wingfile.config import load_wing

    wing = load_wing(args.wing) if args.wing else baseline()
    if getattr(args, "modes", None) is not None:
        wing = replace(wing, bending_modes=args.modes[0], torsion_modes=args.modes[1])
    if getattr(args, "zeta", None) is not None:
        wing = replace(wing, damping=ModalDamping(args.zeta))
    if getattr(args, "lag_kinematics", None):
        wing = replace(wing, lag_kinematics=args.lag_kinematics)
    return wing


def add_medium(parser) -> None:
    """--medium: the fluid around the wing (modal/definition/medium.py, docs/derivations/air.md)."""
    parser.add_argument(
        "--medium",
        metavar="M",
        help="vacuum, air, helium, water or a density in kg/m^3 (with air's viscosity), in "
        f"{qty.FLUID_DENSITY.allowed}; the quasi-steady loads of docs/derivations/air.md at rho-hat = "
        "rho R^2/m_0 of the wing's [physical] size (Table 2's: R = 52.2 mm, m' = 0.852 "
        "mg/mm); default: the wing file's [medium], else vacuum",
    )


def medium_from_args(args):
    """(Medium, PhysicalWing or None) of --medium and --wing (module function add_medium)."""
    from flapwing.modal.definition.medium import VACUUM, parse_medium
    from flapwing.modal.wingfile.config import load_wing_file
    from flapwing.modal.wingfile.physical import table2_physical

    wing_file = load_wing_file(args.wing) if args.wing else None
    if args.medium is not None:
        medium = parse_medium(args.medium)
    else:
        medium = (wing_file.medium if wing_file is not None else None) or VACUUM
    if wing_file is None:
        return medium, table2_physical()
    return medium, wing_file.physical


def air_from_args(args):
    """The AirCondition of --medium (None in vacuum: the paper's model, unchanged)."""
    from flapwing.modal.air.stiffness import AirCondition

    medium, physical = medium_from_args(args)
    if medium.is_vacuum:
        return None
    if physical is None:
        raise ParameterError(
            "--medium",
            medium.name,
            "needs the wing's physical size to set rho-hat = rho R^2/m_0: give a wing file "
            "with a [physical] table (examples/manduca_sexta.toml)",
        )
    return AirCondition(physical.density_ratio(medium), medium=medium.describe())


def chain_fluid_from_args(args):
    """(ChainFluid or None, the record of the medium) of --medium and --wing, for the chain.

    The density ratio rho_hat = rho R^2/m_0 comes from the wing's physical size (Table 2's
    without --wing); vacuum gives None and no record, so the output is the vacuum one.
    """
    from flapwing.mjcf.chain.fluid import ChainFluid

    medium, physical = medium_from_args(args)
    if medium.is_vacuum:
        return None, None
    if physical is None:
        raise ParameterError(
            "--medium",
            medium.name,
            "needs the wing's physical size to set rho-hat = rho R^2/m_0: give a wing file "
            "with a [physical] table (examples/table2_physical.toml)",
        )
    density_ratio = physical.density_ratio(medium)
    record = {
        **medium.describe(),
        "density_ratio": density_ratio,
        "mass_ratio": physical.mass_ratio(medium),
    }
    return ChainFluid(density_ratio), record


def non_empty_path(text: str) -> Path:
    """An argparse type: a non-empty path (an empty one would silently mean the working folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must be a path, not empty (use . for this folder)")
    return Path(text)


def add_out(parser, default: str, what: str) -> None:
    """--out PATH.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    default : str
        The path when --out is not given.
    what : str
        The help text: what is written there.
    """
    parser.add_argument(
        "--out", type=non_empty_path, default=Path(default), metavar="PATH", help=what
    )


def add_adaptive(parser, what: str) -> None:
    """--adaptive STRIDE: the chain diagrams on an adaptive mesh (mjcf/diagrams/adaptive_mesh.py).

    Parameters
    ----------
    parser : argparse.ArgumentParser
    what : str
        The help's opening: what the option does for this command.
    """
    parser.add_argument(
        "--adaptive",
        type=quantity(qty.COARSE_STRIDE),
        metavar="STRIDE",
        help=f"{what}; STRIDE in {qty.COARSE_STRIDE.allowed}, default: every point",
    )


def add_quiet(parser) -> None:
    """--quiet: no progress bar."""
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def add_json(parser) -> None:
    """--json: one strict-JSON object on stdout instead of the summary line."""
    parser.add_argument(
        "--json", action="store_true", help="print one JSON object instead of a one-line summary"
    )


def progress_bar(description: str, unit: str, quiet: bool, total: int | None = None):
    """A tqdm bar on stderr and the (done, total) callback that drives it.

    Parameters
    ----------
    description, unit : str
        The bar's label and the unit of its count.
    quiet : bool
        Disable the bar (--quiet).
    total : int, optional
        The count, when known before the first callback.

    Returns
    -------
    bar, progress
        The tqdm bar (to close) and ``progress(done, total)``.
    """
    from tqdm import tqdm

    bar = tqdm(total=total, unit=unit, desc=description, file=sys.stderr, disable=quiet)

    def progress(done, all_items):
        bar.total = all_items
        bar.update(done - bar.n)

    return bar, progress


def emit(record: dict, as_json: bool, summary: str) -> int:
    """One strict-JSON object (--json) or a one-line summary on stdout.

    Parameters
    ----------
    record : dict
        The result, written by modal.results.to_json (no NaN or infinity).
    as_json : bool
    summary : str
        The line printed without --json.

    Returns
    -------
    int
        0, the exit status of a result.
    """
    from flapwing.modal.results import to_json

    print(to_json(record) if as_json else summary)
    return 0


def write_and_print(text: str, out) -> int:
    """Print a Markdown report, and write it to ``out`` when given.

    Parameters
    ----------
    text : str
    out : path or None
        Written atomically, with the provenance footer (modal/provenance.py).

    Returns
    -------
    int
        0, the exit status of a result.
    """
    from flapwing.modal.provenance import markdown_footer
    from flapwing.modal.results import write_text_atomic

    if out:
        write_text_atomic(out, text + markdown_footer())
    print(text)
    return 0


def stderr_line(message: str) -> None:
    """One line on stderr (the error messages of the exit-code contract)."""
    print(message, file=sys.stderr)


def multiplier_text(value: float, decimals: int) -> str:
    """max|mu| for a summary line: fixed decimals below 1e4, else scientific.

    Parameters
    ----------
    value : float
    decimals : int
        Decimals of either form (1.250000 or 1.25000000e+30).

    Returns
    -------
    str
    """
    return f"{value:.{decimals}f}" if value < 1e4 else f"{value:.{decimals}e}"


__all__ = [
    "EXIT_TOLERANCE_MISSED",
    "quantity",
    "described",
    "mode_counts",
    "modes",
    "LADDER_MINIMUM_SEGMENTS",
    "distinct",
    "segment_ladder",
    "segments_or_ladder",
    "add_point",
    "add_theta",
    "add_wing",
    "add_joint_damping",
    "wing_from_args",
    "add_medium",
    "medium_from_args",
    "air_from_args",
    "chain_fluid_from_args",
    "add_out",
    "add_quiet",
    "add_json",
    "progress_bar",
    "emit",
    "write_and_print",
    "stderr_line",
    "multiplier_text",
]
