"""Validation cases: a wing for the chain, the modal models to compare it with, the points.

Each case names one modal variant "like with like", the continuum model the chain should
converge to (docs/derivations/lag_kinematics.md); the others are reported beside it. Variants have
stable identifiers (``key``) separate from their display labels, so reports and figures
never read data back by a label. User cases come from TOML (:func:`load_cases`).

Adding a case: append a :class:`ValidationCase` to :func:`named_cases` with its chain
wing, its variants, the like-with-like key, the points and the tolerance (say where the
tolerance comes from in ``notes``).

Static cases (:class:`BucklingCase`, :func:`buckling_cases`) compare critical loads instead
of multipliers: the chain's, the modal model's and the textbook's (docs/derivations/buckling.md).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from flapwing.mjcf.chain.model import BEND_TWIST, HINGE_ORDERS
from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.conditions import REFERENCE_POINT
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.wing import WingDefinition, baseline
from flapwing.modal.wingfile.config import wing_from_mapping

# (150, 1.3): the paper's model (as printed) is stable there, the chain and the section-rigid
# beam have max|mu| = 5.0 (docs/derivations/lag_kinematics.md). (120, 0.8) is left out: both sides
# are
# still moving at N = 80 and 20 + 16 modes (chain order 0.73), so no tolerance could be honest.
FEATHERING_POINTS = ((150.0, 0.85), (150.0, 1.3))
# The coupled chains converge at first order in N (second-order kinematics of the hinges),
# so a first-order Richardson step leaves an O(N^-2) remainder. Measured with the quick
# ladder N = 10, 20, 40 (full 20, 40, 80 in docs/results/validation_full.md): coupled -0.10 % on
# max|mu|, -1.05 % on growth; feathering -1.35 %, -0.55 %. Tolerances 2 % on both.
COUPLED_TOLERANCE = FEATHERING_TOLERANCE = 0.02
SECOND_ORDER_TOLERANCE = 5e-3  # bending cases: second-order chains, 0.5 % after Richardson
SECOND_ORDER_GROWTH_TOLERANCE = 0.01


@dataclass(frozen=True)
class ModalVariant:
    """One modal model a chain value is compared with.

    Attributes
    ----------
    key : str
        Stable identifier, used in reports and files (e.g. ``"like-12+10"``).
    label : str
        What a reader is shown.
    wing : WingDefinition
        The modal wing (undamped: a case's damping is added by validation/crosscheck/records.py).
    """

    key: str  # stable identifier, used in reports and files
    label: str  # what a reader is shown
    wing: WingDefinition


@dataclass(frozen=True)
class ValidationCase:
    """A chain wing, its modal variants, points and tolerances.

    Attributes
    ----------
    name : str
        The case's name (a key of :func:`named_cases` or of a cases file).
    description : str
        One line for the report.
    chain_wing : WingDefinition
        The wing the chain is built from (no damping: see ``zeta``).
    variants : tuple of ModalVariant
    like_with_like : str
        Key of the variant the chain converges to.
    tolerance : float or None
        Relative tolerance on max|mu| (None: the difference is reported, not asserted).
    order : float
        The chain's measured convergence order in N, used when the observed one is not
        asymptotic.
    growth_tolerance : float
        Relative tolerance on the growth per period at unstable points.
    feather_stroke_deg : float
        Theta, in degrees, at every point of the case.
    zeta : float
        zeta_w1 of stiffness-proportional joint damping on both sides (mjcf.chain.damping).
    points : tuple of (float, float)
        (Phi in degrees, s) of each compared point.
    grid : tuple or None
        (strokes in degrees, ratios) of a verdict grid, compared at N = 8.
    notes : tuple of str
        Remarks printed under the case's heading (e.g. where the tolerance comes from).
    hinge_orders : tuple of str
        The first is the chain that is compared; the others are reported.
    shown : tuple of str
        Keys of the variants a recording draws beside the chain (empty: the like-with-like
        one).
    """

    name: str
    description: str
    chain_wing: WingDefinition
    variants: tuple
    like_with_like: str
    tolerance: float | None
    order: float = 2.0
    growth_tolerance: float = SECOND_ORDER_GROWTH_TOLERANCE
    feather_stroke_deg: float = 0.0
    zeta: float = 0.0
    points: tuple = (REFERENCE_POINT,)
    grid: tuple | None = None
    notes: tuple = field(default_factory=tuple)
    hinge_orders: tuple = (BEND_TWIST,)
    shown: tuple = ()

    def __post_init__(self):
        if self.grid and self.zeta:
            # the exported joint damping depends on s, and a diagram has one damping matrix
            raise ParameterError(
                f"case {self.name}.grid",
                self.grid,
                "a verdict grid needs an undamped case (zeta = 0)",
            )

    def variant(self, key: str) -> ModalVariant:
        """The modal variant with this ``key``.

        Parameters
        ----------
        key : str

        Returns
        -------
        ModalVariant

        Raises
        ------
        KeyError
            If the case has no such variant.
        """
        for variant in self.variants:
            if variant.key == key:
                return variant
        raise KeyError(f"case {self.name} has no modal variant {key!r}")

    @property
    def reference(self) -> ModalVariant:
        """The like-with-like variant."""
        return self.variant(self.like_with_like)

    @property
    def shown_variants(self) -> tuple[ModalVariant, ...]:
        """The variants a recording draws beside the chain."""
        return tuple(self.variant(key) for key in self.shown or (self.like_with_like,))

    def with_reference_modes(self, bending: int, torsion: int) -> ValidationCase:
        """The case reduced to its like-with-like variant at other mode counts (for tests).

        Parameters
        ----------
        bending, torsion : int
            N_w and N_gamma of the variant, each in 0..24.

        Returns
        -------
        ValidationCase
        """
        reference = self.reference
        variant = replace(reference, wing=reference.wing.with_modes(bending, torsion))
        return replace(self, variants=(variant,))


UNCOUPLED = dict(cg_offset=0.0, centroid_offset=0.0)
COARSE_GRID = ((60.0, 100.0, 140.0, 180.0), (0.4, 0.8, 0.9, 1.2, 2.0))


def _printed(bending=12, torsion=10) -> ModalVariant:
    return ModalVariant(
        f"printed-{bending}+{torsion}",
        f"modal as printed, {bending}+{torsion} modes",
        baseline(bending_modes=bending, torsion_modes=torsion),
    )


def _like_with_like(bending=12, torsion=10, lag="paper") -> ModalVariant:
    wing = baseline(
        area_gyration2=0.0, bending_modes=bending, torsion_modes=torsion, lag_kinematics=lag
    )
    if lag == "paper":
        return ModalVariant(
            f"like-{bending}+{torsion}",
            f"modal like-with-like (e_A = e, k_A = 0), {bending}+{torsion} modes",
            wing,
        )
    return ModalVariant(
        f"section-{bending}+{torsion}",
        "modal like-with-like, section-rigid lag "
        f"(the chain's kinematics), {bending}+{torsion} modes",
        wing,
    )


def named_cases() -> dict[str, ValidationCase]:
    """The built-in cases, by name.

    Returns
    -------
    dict of str to ValidationCase
        bending-lag, uncoupled, coupled, feathering, damped and paper-baseline.
    """
    builders = (
        _bending_lag_case,
        _uncoupled_case,
        _coupled_case,
        _feathering_case,
        _damped_case,
        _paper_baseline_case,
    )
    return {case.name: case for case in (build() for build in builders)}


def _bending_6(**changes) -> ModalVariant:
    """Six bending modes of the uncoupled baseline: the lag-like cases' modal side."""
    lag = ModalVariant(
        "bending-6",
        "modal, 6 bending modes",
        baseline(bending_modes=6, torsion_modes=0, **UNCOUPLED),
    )
    return replace(lag, **changes)


def _bending_lag_case() -> ValidationCase:
    lag = _bending_6()
    return ValidationCase(
        name="bending-lag",
        description="single bending family, Theta = 0, e = e_A = 0 (lag-like, theta = pi/2)",
        chain_wing=baseline(**UNCOUPLED),
        variants=(lag,),
        like_with_like=lag.key,
        tolerance=SECOND_ORDER_TOLERANCE,
    )


def _uncoupled_case() -> ValidationCase:
    uncoupled = ModalVariant(
        "uncoupled-6+4",
        "modal, 6 + 4 modes, k_A = 0",
        baseline(area_gyration2=0.0, bending_modes=6, torsion_modes=4, **UNCOUPLED),
    )
    return ValidationCase(
        name="uncoupled",
        description="e = e_A = 0, k_A = 0, Theta = 0: two families of Mathieu equations",
        chain_wing=baseline(**UNCOUPLED),
        variants=(uncoupled,),
        like_with_like=uncoupled.key,
        tolerance=SECOND_ORDER_TOLERANCE,
        points=(REFERENCE_POINT, (180.0, 0.5)),
        grid=COARSE_GRID,
    )


def _coupled_case() -> ValidationCase:
    tension_at_ea = ModalVariant(
        "tension-at-ea-12+10",
        "modal, tension at the EA (e_A = 0, k_A = 0), 12+10 modes",
        baseline(area_gyration2=0.0, centroid_offset=0.0, bending_modes=12, torsion_modes=10),
    )
    return ValidationCase(
        name="coupled",
        description="baseline CG offset e = -0.1c, Theta = 0",
        chain_wing=baseline(),
        variants=(_printed(), _like_with_like(), tension_at_ea, _paper_modes()),
        like_with_like=_like_with_like().key,
        tolerance=COUPLED_TOLERANCE,
        order=1.0,
        growth_tolerance=COUPLED_TOLERANCE,
        hinge_orders=HINGE_ORDERS,
        notes=(
            "the chain converges at first order here (docs/derivations/lag_kinematics.md)",
            "attribution: as printed -> k_A = 0 switches the trapeze term off "
            "(modal side); e_A = e -> 0 moves the tension line from the CG to "
            "the EA; twist-bend changes the chain's second-order kinematics; at "
            "Theta = 0 the section-rigid lag terms vanish (a_z = w_x = w_z = 0), "
            "so both lag kinematics give the same modal value",
        ),
    )


def _feathering_case() -> ValidationCase:
    section = _like_with_like(20, 16, "section")
    return ValidationCase(
        name="feathering",
        description="baseline CG offset, Theta = 120 deg",
        chain_wing=baseline(),
        variants=(_printed(), _like_with_like(), section),
        like_with_like=section.key,
        tolerance=FEATHERING_TOLERANCE,
        order=1.0,
        growth_tolerance=FEATHERING_TOLERANCE,
        feather_stroke_deg=120.0,
        points=FEATHERING_POINTS,
        hinge_orders=HINGE_ORDERS,
        # the paper's lag kinematics beside the section-rigid ones the chain converges
        # to: their max|mu| differ by half at the first point (7.96 and 11.7)
        shown=(_like_with_like().key, section.key),
        notes=(
            "the paper's v = 0 lag kinematics drop the in-plane displacement of "
            "a bent, twisted section; the chain is rigid in its own chord plane "
            "(lag_kinematics = 'section', docs/derivations/lag_kinematics.md)",
        ),
    )


def _damped_case() -> ValidationCase:
    damped_lag = _bending_6(
        key="bending-6-damped", label="modal, 6 bending modes, exported joint damping"
    )
    return ValidationCase(
        name="damped",
        description="bending-lag with stiffness-proportional damping, zeta_w1 = 0.02 on both sides",
        chain_wing=baseline(**UNCOUPLED),
        variants=(damped_lag,),
        like_with_like=damped_lag.key,
        tolerance=SECOND_ORDER_TOLERANCE,
        zeta=0.02,
    )


def _paper_modes(**changes) -> ModalVariant:
    """The paper's own 2 + 1 modes of Table 2 as printed."""
    return replace(ModalVariant("printed-2+1", "modal, paper's 2+1 modes", baseline()), **changes)


def _paper_baseline_case() -> ValidationCase:
    return ValidationCase(
        name="paper-baseline",
        description="Table 2 as printed (k_A^2 = 0.068c^2, e_A = -0.1c) against the chain",
        chain_wing=baseline(),
        variants=(_paper_modes(label="modal as printed, 2+1 modes"), _printed()),
        like_with_like=_printed().key,
        tolerance=None,
        order=1.0,
        notes=(
            "reported, not asserted: the chain has no trapeze term and its tension acts at the CG",
        ),
    )


# Lateral buckling (docs/derivations/buckling.md). Timoshenko & Gere give 4.013 and 12.85 to four
# figures (rounding up to 0.04 %); the modal Ritz values at 12 + 12 modes are within 3.2e-5
# of the exact (shooting) ones, and those within 0.03 % of the textbook's: 0.5 % is the
# tolerance asked of the modal model. The chain converges at first order in N; one
# Richardson step leaves +0.03 to +0.09 % against the textbook on N = 20/40/80 and +0.11 to
# +0.27 % on the quick 10/20/40 (the linear load: +0.05 %, +0.20 % against the modal
# value): 1 % on the chain.
BUCKLING_MODAL_TOLERANCE = 5e-3
BUCKLING_CHAIN_TOLERANCE = 1e-2
BUCKLING_MODES = (12, 12)
BUCKLING_MODE_LADDER = ((4, 4), (8, 8), (12, 12), (16, 16), (24, 24))


@dataclass(frozen=True)
class BucklingCase:
    """Lateral-torsional buckling of the cantilever: modal, chain and textbook critical loads.

    Attributes
    ----------
    name, description : str
    wing : WingDefinition
        Its EI-hat, GJ-hat are used by both models; the modal model is its section-rigid
        variant at ``modes`` (and the paper's kinematics are reported beside).
    loads : tuple of str
        Load kinds of modal.beam.buckling.
    modes : (int, int)
        N_w, N_gamma of the compared modal value.
    mode_ladder : tuple of (int, int)
        Reported mode convergence.
    modal_tolerance, chain_tolerance : float
        Relative: modal against the textbook; chain against the textbook, and against the
        modal value where there is no textbook value (the linear load).
    hinge_order : str
    notes : tuple of str
    """

    name: str
    description: str
    wing: WingDefinition
    loads: tuple = ("tip", "uniform", "linear")
    modes: tuple = BUCKLING_MODES
    mode_ladder: tuple = BUCKLING_MODE_LADDER
    modal_tolerance: float = BUCKLING_MODAL_TOLERANCE
    chain_tolerance: float = BUCKLING_CHAIN_TOLERANCE
    hinge_order: str = BEND_TWIST
    notes: tuple = field(default_factory=tuple)

    @property
    def modal_wing(self) -> WingDefinition:
        """The case's wing at its modal mode counts, section-rigid lag kinematics."""
        return replace(
            self.wing,
            bending_modes=self.modes[0],
            torsion_modes=self.modes[1],
            lag_kinematics="section",
        )


def buckling_cases() -> dict[str, BucklingCase]:
    """The built-in static cases, by name."""
    case = BucklingCase(
        "lateral-buckling",
        "cantilever under a dead chordwise load on the EA: Timoshenko & Gere's lateral "
        "buckling (tip 4.013, uniform 12.85), and f = lambda x (the feather frame's a_z)",
        baseline(),
        notes=(
            "the section-rigid lag kinematics' Y'' = -gamma w'' is what lets an in-plane "
            "load do work; with the paper's v = 0 it does none and nothing buckles",
            "the chain converges at first order in N (one-sided hinge kinematics); "
            "extrapolated once with the observed order",
        ),
    )
    return {case.name: case}


_CASE_KEYS = {
    "name",
    "description",
    "theta",
    "zeta",
    "tolerance",
    "growth_tolerance",
    "order",
    "points",
    "chain",
    "modal",
}
_USER_VARIANT = "user"


def load_cases(path) -> dict[str, ValidationCase]:
    """User cases: [[case]] tables with name, points = [[Phi, s], ...], chain = {wing TOML},
    modal = {wing TOML} (default: the chain's), theta, zeta, tolerance, growth_tolerance, order
    (docs/validation_cases.md).

    Parameters
    ----------
    path : str or Path
        A UTF-8 TOML file. ``theta`` is Theta in degrees, ``zeta`` the joint damping ratio
        zeta_w1 in [0, 1), ``points`` pairs (Phi in degrees, s > 0), ``order`` the chain's
        convergence order in N in [0.3, 4] (default 2), the tolerances relative, > 0; a case
        without ``tolerance`` is reported, not asserted. Names must be new (not a built-in
        case's) and given once.

    Returns
    -------
    dict of str to ValidationCase
        By name, each with one modal variant keyed ``"user"``.

    Raises
    ------
    ParameterError
        If the file cannot be read, has no [[case]], or an entry is refused; the message
        names the case (``case 'soft'.chain.wing.chord``).
    """
    try:
        document = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError("cases file", str(path), f"could not be read as TOML: {exc}") from None
    entries = document.get("case", [])
    if not isinstance(entries, list) or not all(isinstance(entry, dict) for entry in entries):
        raise ParameterError("cases file", str(path), "needs [[case]] tables")
    built_in = {**named_cases(), **buckling_cases()}
    cases = {}
    for index, entry in enumerate(entries):
        case = _user_case(index, entry)
        where = f"case {case.name!r}"
        if case.name in built_in:
            raise ParameterError(
                where, case.name, "is a built-in case's name; give the user case another name"
            )
        if case.name in cases:
            raise ParameterError(where, case.name, "is defined twice; each name may be given once")
        cases[case.name] = case
    if not cases:
        raise ParameterError("cases file", str(path), "defines no [[case]]")
    return cases


def _user_case(index: int, entry: dict) -> ValidationCase:
    name = entry.get("name")
    if not isinstance(name, str) or not name.strip() or "points" not in entry:
        raise ParameterError(
            f"case[{index}]", entry.get("name", "?"), "needs a 'name' string and 'points'"
        )
    where = f"case {name!r}"
    unknown = set(entry) - _CASE_KEYS
    if unknown:
        raise ParameterError(
            f"{where}.{sorted(unknown)[0]}",
            entry[sorted(unknown)[0]],
            f"unknown key; allowed: {', '.join(sorted(_CASE_KEYS))}",
        )
    points = _points(f"{where}.points", entry["points"])
    chain = _case_wing(f"{where}.chain", entry.get("chain", {}))
    modal = _case_wing(f"{where}.modal", entry.get("modal", entry.get("chain", {})))
    variant = ModalVariant(_USER_VARIANT, "modal (user)", modal)
    return ValidationCase(
        name,
        str(entry.get("description", "user case")),
        chain,
        (variant,),
        variant.key,
        _positive_or_none(f"{where}.tolerance", entry.get("tolerance")),
        qty.Quantity("convergence order in N", 0.3, 4.0)(entry.get("order", 2.0), f"{where}.order"),
        _positive_or_none(f"{where}.growth_tolerance", entry.get("growth_tolerance", 0.01)),
        qty.FEATHER_STROKE(entry.get("theta", 0.0), f"{where}.theta"),
        qty.JOINT_DAMPING(entry.get("zeta", 0.0), f"{where}.zeta"),
        points,
    )


def _case_wing(field_name: str, value) -> WingDefinition:
    """A case's chain or modal wing from its wing-TOML table; errors name the case."""
    if not isinstance(value, dict):
        raise ParameterError(
            field_name, value, "must be a table of wing TOML: {wing = {...}, modes = {...}, ...}"
        )
    try:
        return wing_from_mapping(value)
    except ParameterError as error:
        raise ParameterError(f"{field_name}.{error.field}", error.value, error.allowed) from None


def _points(field_name: str, value) -> tuple:
    if not isinstance(value, list) or not value:
        raise ParameterError(field_name, value, "must be a non-empty list of [Phi, s] pairs")
    points = []
    for pair in value:
        if not isinstance(pair, list) or len(pair) != 2:
            raise ParameterError(field_name, pair, "each point must be [Phi, s]")
        points.append(
            (qty.FLAP_STROKE(pair[0], field_name), qty.CHAIN_FREQUENCY_RATIO(pair[1], field_name))
        )
    return tuple(points)


def _positive_or_none(field_name: str, value):
    if value is not None and (
        isinstance(value, bool)
        or not isinstance(value, (int, float))
        or not math.isfinite(value)
        or value <= 0
    ):
        raise ParameterError(field_name, value, "must be a number > 0")
    return value
