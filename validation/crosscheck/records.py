"""Validation reports as typed records, computed from the chain values and the modal model.

A :class:`PointReport` holds every number of one point (modal variants, the chain at each
N and its extrapolation, the time-step study, the rollout check, the mode ladder); a
:class:`CaseReport` its points and verdict grid; a :class:`BucklingReport` a static
lateral-buckling case (critical loads per load kind); a :class:`ValidationReport` the whole
run. They serialise with :func:`dataclasses.asdict` (report.json) and are rendered by
validation/crosscheck/markdown.py and validation/crosscheck/figures.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from flapwing.mjcf.chain.damping import damping_ratio_to_beta, equivalent_modal_damping
from flapwing.modal.beam.buckling import (
    LOAD_UNITS,
    coefficient_by_modes,
    critical_load,
    shooting_critical_load,
    textbook_value,
)
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.diagram import StabilityDiagram, compute_diagram, near_boundary
from flapwing.modal.floquet import floquet
from flapwing.modal.solvers.extrapolation import observed_order, richardson
from flapwing.modal.solvers.multipliers import is_unstable
from flapwing.modal.solvers.resolution import point_resolution
from flapwing.validation.crosscheck import chain_points
from flapwing.validation.crosscheck.buckling import extrapolate, textbook_difference
from flapwing.validation.crosscheck.cases import BucklingCase, ValidationCase
from flapwing.validation.crosscheck.chain_points import ROLLOUT, STEP_LADDER, ChainRun

CASE_MODE_LADDER = ((2, 1), (4, 2), (8, 4), (12, 6), (12, 10), (16, 12), (20, 16))
GRID_MESH = (91, 101)  # 2 deg x 0.04 cells for the overlay and the one-cell boundary band


@dataclass
class TimestepStudy:
    """MuJoCo's time-stepped map at the first N for three steps, against the continuous map.

    Attributes
    ----------
    segments : int
        The first N of the ladder.
    h_omega_max : list of float
        The steps, as h omega_max (``STEP_LADDER``: 1.5, 0.75, 0.375).
    max_multiplier : list of float
        max|mu| of the time-stepped map at each step.
    observed_order : float or None
        The observed order in h (None: not monotone).
    extrapolated : float or None
        Richardson limit h -> 0 (None when no order above 0.3 is observed).
    continuous : float
        max|mu| of the continuous-time map at the same N.
    extrapolated_vs_continuous : float or None
        extrapolated / continuous - 1.
    error_orders : list of float or None
        log2 of the ratio of successive errors against the continuous map.
    """

    segments: int
    h_omega_max: list
    max_multiplier: list
    observed_order: float | None
    extrapolated: float | None
    continuous: float
    extrapolated_vs_continuous: float | None
    error_orders: list


@dataclass
class RolloutCheck:
    """The restarted-rollout estimator against MuJoCo's linearised map at the same N and h.

    Attributes
    ----------
    segments : int
        The first N of the ladder.
    h_omega_max : float
        The step of both, as h omega_max (the first of ``STEP_LADDER``).
    linearized_growth_per_period : float
        ln max|mu| per flap period of the finite-difference map.
    growth_per_period, uncertainty : float or None
        The rollout estimator's fitted growth and its uncertainty (None if it failed).
    periods_run : int or None
        Flap periods the rollouts ran.
    error : str or None
        The recorded error of a failed rollout item.
    """

    segments: int
    h_omega_max: float
    linearized_growth_per_period: float
    growth_per_period: float | None = None
    uncertainty: float | None = None
    periods_run: int | None = None
    error: str | None = None


@dataclass
class ModalValue:
    """max|mu| of one modal variant at a point.

    Attributes
    ----------
    key, label : str
        The variant's identifier and display label.
    max_multiplier : float
        max|mu| over one flap period.
    chain_difference : float
        chain extrapolated / this - 1.
    """

    key: str
    label: str
    max_multiplier: float
    chain_difference: float  # chain extrapolated / this - 1


@dataclass
class HingeOrderValues:
    """The chain at each N with a hinge order other than the compared one.

    Attributes
    ----------
    hinge_order : str
    by_segments : dict of str to float
        str(N) -> max|mu|.
    extrapolated : float or None
        Richardson limit, None when the order is not observed (not monotone in N).
    order : float or None
        The order used (None: converged in N).
    """

    hinge_order: str
    by_segments: dict  # str(N) -> max|mu|
    extrapolated: float | None  # None: not monotone in N
    order: float | None


@dataclass
class PointReport:
    """Every number of one point of a case (module docstring).

    Attributes
    ----------
    flap_stroke_deg, ratio, feather_stroke_deg : float
        Phi (deg), s and Theta (deg).
    modal : list of ModalValue
        Every modal variant, the like-with-like one included.
    chain : dict of str to float
        str(N) -> max|mu| of the continuous-time chain map, first hinge order.
    chain_extrapolated : float
        Its Richardson limit in N.
    extrapolation_order : float or None
        The order used (None: converged in N to 1e-9).
    order_observed : bool
        Whether that order was observed (else the case's measured order).
    observed_order : float or None
        The observed order of the last three N (None: not monotone).
    growth_relative_error : float or None
        ln(chain limit) / ln(like-with-like max|mu|) - 1 where both are unstable.
    other_hinge_orders : list of HingeOrderValues
    timestep_study : TimestepStudy
    rollout : RolloutCheck
    mode_convergence : dict of str to float
        ``"N_w+N_gamma"`` -> max|mu| of the like-with-like variant.
    agrees : bool or None
        Within the case's tolerances, or where the point is not resolved the verdicts agree
        (None: the case has no tolerance: reported, not asserted).
    resolved : bool
        Every chain value and the like-with-like modal value are resolved numbers
        (modal.solvers.resolution); if not, only the verdicts are compared.
    unresolved_reasons : list of str
        Why not (modal.solvers.resolution), empty when resolved.
    """

    flap_stroke_deg: float
    ratio: float
    feather_stroke_deg: float
    modal: list  # of ModalValue, the like-with-like one included
    chain: dict  # str(N) -> max|mu|, first hinge order
    chain_extrapolated: float
    extrapolation_order: float | None
    order_observed: bool
    observed_order: float | None
    growth_relative_error: float | None
    other_hinge_orders: list  # of HingeOrderValues
    timestep_study: TimestepStudy
    rollout: RolloutCheck
    mode_convergence: dict  # "NW+NG" -> max|mu| of the like-with-like variant
    agrees: bool | None  # None: reported, not asserted
    resolved: bool = True
    unresolved_reasons: list = field(default_factory=list)

    def modal_value(self, key: str) -> ModalValue:
        """The modal variant ``key``'s value at this point (StopIteration if absent)."""
        return next(value for value in self.modal if value.key == key)


@dataclass
class GridPoint:
    """One point of a verdict grid.

    Attributes
    ----------
    flap_stroke_deg, ratio : float
        Phi (deg) and s.
    modal : float
        max|mu| of the like-with-like variant.
    chain : float
        max|mu| of the chain at ``GRID_SEGMENTS``.
    near_boundary : bool
        Within one mesh cell of a stability boundary of the modal diagram.
    """

    flap_stroke_deg: float
    ratio: float
    modal: float
    chain: float
    near_boundary: bool


@dataclass
class GridReport:
    """A case's verdict grid: modal against chain.

    Attributes
    ----------
    segments : int
        N of the chain (``GRID_SEGMENTS``).
    points : list of GridPoint
    confusion : dict
        ``{"far" | "near": {"modal X / MuJoCo Y": count}}``.
    far_agreement : float
        Fraction of the points away from boundaries where the verdicts agree.
    diagram : StabilityDiagram or None
        The like-with-like modal diagram, for the figure only (not serialised).
    """

    segments: int
    points: list  # of GridPoint
    confusion: dict  # {"far"|"near": {"modal X / MuJoCo Y": count}}
    far_agreement: float
    diagram: StabilityDiagram | None = field(default=None, repr=False)  # for the figure only


@dataclass
class CaseReport:
    """One case's points, grid and verdict.

    Attributes
    ----------
    case, description : str
    tolerance : float or None
        Relative tolerance on max|mu| (None: reported, not asserted).
    growth_tolerance : float
        Relative tolerance on the growth per period.
    zeta : float
        zeta_w1 of the joint damping.
    like_with_like : str
        Key of the compared modal variant.
    points : list of PointReport
    notes : list of str
    grid : GridReport or None
    passed : bool or None
        No point disagrees and the grid, if any, agrees everywhere away from boundaries;
        None where nothing is asserted (no tolerance and no grid: reported only).
    """

    case: str
    description: str
    tolerance: float | None
    growth_tolerance: float
    zeta: float
    like_with_like: str
    points: list  # of PointReport
    notes: list
    grid: GridReport | None
    passed: bool | None  # None: nothing asserted


@dataclass
class BucklingLoadReport:
    """One load kind of a lateral-buckling case: every coefficient and its differences.

    Attributes
    ----------
    load, units : str
        The load kind and the coefficient's definition (e.g. P_cr R^2 / sqrt(EI GJ)).
    textbook, shooting, modal, paper_kinematics : float or None
        Timoshenko & Gere, the exact ODE value, the section-rigid modal model, the paper's
        v = 0 model (None: no finite critical load).
    chain, chain_extrapolated : dict, float
        The chain per N and extrapolated with ``extrapolation_order``.
    agrees : bool
        Within the case's tolerances (docs/derivations/buckling.md).
    """

    load: str
    units: str
    textbook: float | None  # Timoshenko & Gere (none for the linear load)
    shooting: float  # the exact ODE value (modal.beam.buckling.shooting_critical_load)
    modal: float  # section-rigid, at the case's modes
    modal_modes: str
    paper_kinematics: float | None  # the paper's v = 0: None, no finite critical load
    mode_convergence: dict  # "NW+NG" -> coefficient
    chain: dict  # str(N) -> coefficient
    chain_extrapolated: float
    extrapolation_order: float | None
    order_observed: bool
    modal_vs_textbook: float | None
    chain_vs_textbook: float | None
    chain_vs_modal: float
    agrees: bool


@dataclass
class BucklingReport:
    """A lateral-buckling case: its loads and the verdict.

    Attributes
    ----------
    case, description : str
    modal_tolerance, chain_tolerance : float
        Relative tolerances against the textbook (modal 0.5 %, chain 1 %).
    hinge_order : str
    loads : list of BucklingLoadReport
    notes : list of str
    passed : bool
    """

    case: str
    description: str
    modal_tolerance: float
    chain_tolerance: float
    hinge_order: str
    loads: list  # of BucklingLoadReport
    notes: list
    passed: bool


@dataclass
class ValidationReport:
    """A whole validation run (report.json).

    Attributes
    ----------
    cases : list of CaseReport
    segments : list of int
        The N ladder.
    quick : bool
        Whether the quick ladder was used.
    scheduler : str or None
        The Dask scheduler address (None: local processes).
    figures : list of str
        File names of the figures written.
    elapsed_seconds : float
    passed : bool or None
        Every asserted case passed (:func:`overall`); None where no case asserts anything.
    recording : dict or None
        The demo's Rerun recording (path, frames, ...), if any.
    """

    cases: list  # of CaseReport
    segments: list
    quick: bool
    scheduler: str | None
    figures: list
    elapsed_seconds: float
    passed: bool | None
    recording: dict | None = None
    buckling: list = field(default_factory=list)  # of BucklingReport
    air: list = field(default_factory=list)  # of the air case reports (crosscheck.air.records)

    def to_dict(self) -> dict:
        """The JSON record: :func:`dataclasses.asdict` without the grids' diagrams."""
        from dataclasses import asdict

        record = asdict(self)
        for case in record["cases"]:
            if case["grid"]:
                case["grid"].pop("diagram", None)
        return record


# --- computation ----------------------------------------------------------------------
def with_case_damping(wing, case: ValidationCase, ratio: float):
    """The modal wing with the case's joint damping, exported for its own mode count.

    Parameters
    ----------
    wing : WingDefinition
        An undamped modal wing.
    case : ValidationCase
        Supplies zeta_w1.
    ratio : float
        s = omega_w1/omega of the point (beta = 2 zeta_w1 / s).

    Returns
    -------
    WingDefinition
        ``wing`` itself when the case is undamped, else with the ``MatrixDamping``
        equivalent of the joint damping (mjcf.chain.damping.equivalent_modal_damping).
    """
    if not case.zeta:
        return wing
    beta = damping_ratio_to_beta(case.zeta, ratio)
    return replace(wing, damping=equivalent_modal_damping(wing, ratio, beta))


def modal_wing(case: ValidationCase, key: str, ratio: float):
    """A case's modal variant with the case's damping (validation and recordings).

    Parameters
    ----------
    case : ValidationCase
    key : str
        The variant's key.
    ratio : float
        s = omega_w1/omega of the point.

    Returns
    -------
    WingDefinition
    """
    return with_case_damping(case.variant(key).wing, case, ratio)


def multiplier_by_modes(case: ValidationCase, condition: FlightCondition) -> dict:
    """max|mu| of the like-with-like variant against N_w + N_gamma, up to max(own, 12 + 10).

    Parameters
    ----------
    case : ValidationCase
    condition : FlightCondition

    Returns
    -------
    dict of str to float
        ``"N_w+N_gamma"`` -> max|mu|, over the rungs of ``CASE_MODE_LADDER`` with at most
        max(N_w, 12) bending and max(N_gamma, 10) torsion modes of the variant (torsion
        0 for a bending-only variant).
    """
    undamped = case.reference.wing
    ladder = dict.fromkeys(
        (b, t if undamped.torsion_modes else 0)
        for b, t in CASE_MODE_LADDER
        if b <= max(undamped.bending_modes, 12) and t <= max(undamped.torsion_modes, 10)
    )
    ratio = condition.cantilever_frequency_ratio
    return {
        f"{b}+{t}": floquet(
            with_case_damping(undamped.with_modes(b, t), case, ratio), condition
        ).max_multiplier
        for b, t in ladder
    }


def timestep_study(
    case: ValidationCase, results: dict, stroke: float, ratio: float, segments, continuous: float
) -> TimestepStudy:
    """The time-step study of one point at the first N (see :class:`TimestepStudy`).

    Parameters
    ----------
    case : ValidationCase
    results : dict
        The sweep's records by key.
    stroke : float
        Phi, in degrees.
    ratio : float
        s.
    segments : sequence of int
        The N ladder; its first N is used.
    continuous : float
        max|mu| of the continuous-time map at that N.

    Returns
    -------
    TimestepStudy
    """
    first = case.hinge_orders[0]
    stepped = [
        chain_points.value(results, case, ChainRun(stroke, ratio, segments[0], first, step))
        for step in STEP_LADDER
    ]
    order = observed_order(stepped)
    limit = richardson(stepped, 1.0)[0] if order is not None and order > 0.3 else None
    errors = [v - continuous for v in stepped]
    return TimestepStudy(
        segments[0],
        list(STEP_LADDER),
        stepped,
        order,
        limit,
        continuous,
        None if limit is None else limit / continuous - 1.0,
        [math.log2(abs(a / b)) if b != 0.0 else None for a, b in zip(errors, errors[1:])],
    )


def rollout_check(case, results, stroke, ratio, segments, stepped_first: float) -> RolloutCheck:
    """The rollout estimator against the time-stepped map (see :class:`RolloutCheck`).

    Parameters
    ----------
    case : ValidationCase
    results : dict
        The sweep's records by key.
    stroke : float
        Phi, in degrees.
    ratio : float
        s.
    segments : sequence of int
        The N ladder; its first N is used.
    stepped_first : float
        max|mu| of the time-stepped map at the first N and the first step.

    Returns
    -------
    RolloutCheck
        With ``error`` set instead of the fit when the rollout item failed.
    """
    record = results[chain_points.key(case, ChainRun(stroke, ratio, segments[0]), ROLLOUT)]
    check = RolloutCheck(segments[0], STEP_LADDER[0], math.log(stepped_first))
    if "error" in record:
        return replace(check, error=record["error"])
    fit = record["value"]
    return replace(
        check,
        growth_per_period=fit["growth_per_period"],
        uncertainty=fit["uncertainty"],
        periods_run=fit["periods_run"],
    )


def _other_orders(case, results, stroke, ratio, segments) -> list:
    reports = []
    for order_name in case.hinge_orders[1:]:
        values = [
            chain_points.value(results, case, ChainRun(stroke, ratio, n, order_name))
            for n in segments
        ]
        limit, used, observed = richardson(values, 1.0)
        reports.append(
            HingeOrderValues(
                order_name, dict(zip(map(str, segments), values)), limit if observed else None, used
            )
        )
    return reports


def point_report(
    case: ValidationCase, results: dict, segments, stroke: float, ratio: float
) -> PointReport:
    """Every number of one point: modal variants, chain ladder and the checks.

    Parameters
    ----------
    case : ValidationCase
    results : dict
        The sweep's records by key.
    segments : sequence of int
        The N ladder.
    stroke : float
        Phi, in degrees.
    ratio : float
        s.

    Returns
    -------
    PointReport

    Raises
    ------
    SimulationDiverged, ParameterError or RuntimeError
        If a chain value the point needs failed (validation.crosscheck.chain_points.value).
    """
    condition = FlightCondition(stroke, ratio, case.feather_stroke_deg)
    chain = [
        chain_points.value(results, case, ChainRun(stroke, ratio, n, case.hinge_orders[0]))
        for n in segments
    ]
    extrapolated, order, observed = richardson(chain, case.order)
    modal, like = [], None
    for variant in case.variants:
        result = floquet(modal_wing(case, variant.key, ratio), condition)
        value = result.max_multiplier
        modal.append(ModalValue(variant.key, variant.label, value, extrapolated / value - 1.0))
        like = result if variant.key == case.like_with_like else like
    reference = like.max_multiplier
    growth_error = None
    if is_unstable(reference) and extrapolated > 1.0:
        growth_error = math.log(extrapolated) / math.log(reference) - 1.0
    study = timestep_study(case, results, stroke, ratio, segments, chain[0])
    # as a diagram would mark it: any N's value or the modal one beyond the resolved range
    resolution = point_resolution(max(*chain, reference), *like.unresolved_reasons)
    agrees = None
    if case.tolerance is not None and not resolution.resolved:
        agrees = bool(is_unstable(extrapolated) == is_unstable(reference))  # verdict only
    elif case.tolerance is not None:
        agrees = bool(
            abs(extrapolated / reference - 1.0) <= case.tolerance
            and (growth_error is None or abs(growth_error) <= case.growth_tolerance)
        )
    return PointReport(
        stroke,
        ratio,
        case.feather_stroke_deg,
        modal,
        dict(zip(map(str, segments), chain)),
        extrapolated,
        order,
        observed,
        observed_order(chain),
        growth_error,
        _other_orders(case, results, stroke, ratio, segments),
        study,
        rollout_check(case, results, stroke, ratio, segments, study.max_multiplier[0]),
        multiplier_by_modes(case, condition),
        agrees,
        resolution.resolved,
        list(resolution.reasons),
    )


def grid_report(case: ValidationCase, results: dict) -> GridReport:
    """The case's verdict grid against the like-with-like modal diagram.

    Parameters
    ----------
    case : ValidationCase
        With a ``grid``.
    results : dict
        The sweep's records by key.

    Returns
    -------
    GridReport
        The modal side is the like-with-like variant without the case's damping.
    """
    wing = case.reference.wing
    diagram = compute_diagram(
        wing,
        case.feather_stroke_deg,
        np.linspace(0, 180, GRID_MESH[0]),
        np.linspace(0, 4, GRID_MESH[1]),
    )
    near = near_boundary(diagram.unstable)
    rows, confusion = [], {"far": {}, "near": {}}
    for stroke in case.grid[0]:
        for ratio in case.grid[1]:
            condition = FlightCondition(stroke, ratio, case.feather_stroke_deg)
            modal_value = floquet(wing, condition).max_multiplier
            chain_value = chain_points.value(
                results,
                case,
                ChainRun(stroke, ratio, chain_points.GRID_SEGMENTS, case.hinge_orders[0]),
            )
            i = int(np.argmin(np.abs(diagram.ratios - ratio)))
            j = int(np.argmin(np.abs(diagram.flap_strokes_deg - stroke)))
            label = (
                f"modal {'unstable' if is_unstable(modal_value) else 'stable'} / MuJoCo "
                f"{'unstable' if is_unstable(chain_value) else 'stable'}"
            )
            bucket = confusion["near" if near[i, j] else "far"]
            bucket[label] = bucket.get(label, 0) + 1
            rows.append(GridPoint(stroke, ratio, modal_value, chain_value, bool(near[i, j])))
    far = [r for r in rows if not r.near_boundary]
    agree = sum(is_unstable(r.modal) == is_unstable(r.chain) for r in far)
    return GridReport(
        chain_points.GRID_SEGMENTS, rows, confusion, agree / max(len(far), 1), diagram
    )


def case_report(case: ValidationCase, results: dict, segments) -> CaseReport:
    """A case's points and grid, and whether it passed.

    Parameters
    ----------
    case : ValidationCase
    results : dict
        The sweep's records by key.
    segments : sequence of int
        The N ladder.

    Returns
    -------
    CaseReport
    """
    points = [point_report(case, results, segments, stroke, ratio) for stroke, ratio in case.points]
    grid = grid_report(case, results) if case.grid else None
    passed = None  # nothing asserted: no tolerance, no grid
    if case.tolerance is not None or grid is not None:
        passed = all(p.agrees is not False for p in points) and (
            grid is None or grid.far_agreement == 1.0
        )
    return CaseReport(
        case.name,
        case.description,
        case.tolerance,
        case.growth_tolerance,
        case.zeta,
        case.like_with_like,
        points,
        list(case.notes),
        grid,
        passed,
    )


def overall(reports) -> bool | None:
    """A run's verdict: every asserted case passed; None when no case asserts anything.

    Parameters
    ----------
    reports : iterable of CaseReport or BucklingReport

    Returns
    -------
    bool or None
    """
    asserted = [report.passed for report in reports if report.passed is not None]
    return all(asserted) if asserted else None


def buckling_load_report(
    case: BucklingCase, results: dict, segments, load: str
) -> BucklingLoadReport:
    """Modal (section and paper kinematics), shooting, chain per N and extrapolated, checks.

    Parameters
    ----------
    case : BucklingCase
    results : dict
        The sweep's records by key.
    segments : tuple of int
        The N ladder.
    load : str
        The load kind.

    The modal value must lie within ``case.modal_tolerance`` of the textbook, the chain's
    extrapolated one within ``case.chain_tolerance`` of the textbook, or of the modal value
    where there is no textbook value.
    """
    chain = [chain_points.buckling_value(results, case, load, n) for n in segments]
    fit = extrapolate(chain)
    wing = case.modal_wing
    modal = critical_load(wing, load).coefficient
    textbook = textbook_value(case.wing, load)
    modal_vs_textbook = textbook_difference(textbook, modal)
    chain_vs_textbook = textbook_difference(textbook, fit.limit)
    chain_vs_modal = fit.limit / modal - 1.0
    if textbook is None:
        agrees = abs(chain_vs_modal) <= case.chain_tolerance
    else:
        agrees = (
            abs(modal_vs_textbook) <= case.modal_tolerance
            and abs(chain_vs_textbook) <= case.chain_tolerance
        )
    return BucklingLoadReport(
        load,
        LOAD_UNITS[load],
        textbook,
        shooting_critical_load(wing, load),
        modal,
        f"{wing.bending_modes}+{wing.torsion_modes}",
        critical_load(replace(wing, lag_kinematics="paper"), load).coefficient,
        coefficient_by_modes(wing, load, case.mode_ladder),
        dict(zip(map(str, segments), chain)),
        fit.limit,
        fit.order,
        fit.observed,
        modal_vs_textbook,
        chain_vs_textbook,
        chain_vs_modal,
        bool(agrees),
    )


def buckling_report(case: BucklingCase, results: dict, segments) -> BucklingReport:
    """Every load kind of a lateral-buckling case (:func:`buckling_load_report`).

    Parameters
    ----------
    case : BucklingCase
    results : dict
        The sweep's records by key.
    segments : tuple of int
        The N ladder.
    """
    loads = [buckling_load_report(case, results, segments, load) for load in case.loads]
    return BucklingReport(
        case.name,
        case.description,
        case.modal_tolerance,
        case.chain_tolerance,
        case.hinge_order,
        loads,
        list(case.notes),
        all(report.agrees for report in loads),
    )
