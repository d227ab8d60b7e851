"""Typed records of the air cases, computed from the chain values and the modal model.

The modal values are cheap and computed here; the chain values come from the sweep
(validation/crosscheck/air/chain_points.py). The records serialise with
dataclasses.asdict (report.json) and are rendered by validation/crosscheck/air/markdown.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from flapwing.mjcf.chain.fluid import DRAG_AT_NORMAL_INCIDENCE
from flapwing.modal.air.aero_coefficients import lift_drag
from flapwing.modal.air.aero_matrices import aerodynamic_matrices, rigid_wing_forces
from flapwing.modal.air.blade_element import NORBERG_LEADING_EDGE, QuasiSteadyModel, rigid_motion
from flapwing.modal.air.forced_response import periodic_response
from flapwing.modal.air.stiffness import AirCondition
from flapwing.modal.air.still_air import still_air_modes
from flapwing.modal.air.still_air_damping import equivalent_damping, still_mode_shapes
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.medium import NAMED_MEDIA
from flapwing.modal.solvers.extrapolation import richardson
from flapwing.validation.crosscheck.air import chain_points as points
from flapwing.validation.crosscheck.air.cases import LINEAR_TIP_DEFLECTION
from flapwing.validation.runs.sweep import stored_value

CHAIN_ORDER = 2.0  # still-air frequencies converge at second order in N (mjcf.chain.model)
GRAVITY = 9.80665  # m/s^2, standard gravity (ISO 80000-3)


@dataclass
class StillAirMode:
    """One family's first mode of one wing in one medium, both models.

    Attributes
    ----------
    wing, medium, family : str
    modal_hz : float
    chain_hz : dict of str to float
        str(N) -> Hz.
    chain_extrapolated_hz : float
    modal_vs_chain : float
        modal / chain extrapolated - 1.
    modal_drop, chain_drop : float
        Frequency over the vacuum one.
    strip_closed_form, strip_rayleigh : float
        The strip-theory estimates of the drop (module air_cases; docs/derivations/air.md 7.1).
    drop_vs_rayleigh : float
        modal_drop / strip_rayleigh - 1.
    modal_damping, chain_damping : float
        The linear damping ratios (zero at rest without structural damping).
    modal_equivalent, chain_equivalent : float
        Harmonic-balance damping at ``amplitude``.
    amplitude : float
    agrees : bool
    """

    wing: str
    medium: str
    family: str
    modal_hz: float
    chain_hz: dict
    chain_extrapolated_hz: float
    modal_vs_chain: float
    modal_drop: float
    chain_drop: float
    strip_closed_form: float
    strip_rayleigh: float
    drop_vs_rayleigh: float
    modal_damping: float
    chain_damping: float
    modal_equivalent: float
    chain_equivalent: float
    amplitude: float
    agrees: bool


@dataclass
class StillAirReport:
    """The still-air case: every mode and the verdict.

    Attributes
    ----------
    case, description : str
    tolerance, strip_tolerance : float
        Relative: modal against the chain; the drop against the Rayleigh strip estimate.
    modes : list of StillAirMode
    notes : list of str
    passed : bool
    """

    case: str
    description: str
    tolerance: float
    strip_tolerance: float
    modes: list
    notes: list
    passed: bool


def _first(modes, family):
    return next(mode for mode in modes if mode.family == family)


def strip_estimates(physical, medium: str, family: str) -> tuple[float, float]:
    """(closed form, Rayleigh) strip-theory estimates of the frequency drop at rest.

    Closed form, for the root section: bending 1/sqrt(1 + rho pi c^2/(4 m)); torsion
    1/sqrt(1 + rho pi b^4 (1/8 + a^2)/(m k_m^2)), a the EA aft of the mid-chord in half
    chords (Theodorsen's added inertia about the axis). Rayleigh: the vacuum mode's kinetic
    energy with and without the strip-theory added mass, sqrt(phi^T M phi / phi^T (M + M_a)
    phi), which keeps the coupling the vacuum mode has.

    Parameters
    ----------
    physical : PhysicalWing
    medium : str
    family : {"bending", "torsion"}

    Returns
    -------
    tuple of float
    """
    wing = physical.wing()
    rho = physical.density_ratio(NAMED_MEDIA[medium])
    chord = float(wing.chord(np.zeros(1))[0])
    mass = float(wing.mass(np.zeros(1))[0])
    if family == "bending":
        closed = 1.0 / math.sqrt(1.0 + rho * math.pi * chord**2 / (4.0 * mass))
    else:
        half = 0.5 * chord
        a = -(NORBERG_LEADING_EDGE - 0.5) * chord / half
        inertia = mass * float(wing.mass_gyration2(np.zeros(1))[0]) * chord**2
        added = rho * math.pi * half**4 * (0.125 + a**2)
        closed = 1.0 / math.sqrt(1.0 + added / inertia)
    _, shapes, structural, families = still_mode_shapes(physical, NAMED_MEDIA["vacuum"])
    shape = shapes[:, families.index(family)]
    added_mass = aerodynamic_matrices(wing, QuasiSteadyModel(), rho).added_mass if rho else 0.0
    rayleigh = math.sqrt(
        float(shape @ structural @ shape) / float(shape @ (structural + added_mass) @ shape)
    )
    return closed, rayleigh


def still_air_report(case, results: dict, segments) -> StillAirReport:
    """Every mode of the still-air case (:class:`StillAirMode`) and the verdict.

    Parameters
    ----------
    case : StillAirCase
    results : dict
        The sweep's records by key.
    segments : tuple of int
        The N ladder.

    Returns
    -------
    StillAirReport
    """
    rows = []
    for label, physical in case.wings:
        vacuum = still_air_modes(physical, NAMED_MEDIA[case.media[0]])
        chain_vacuum = None
        for medium in case.media:
            modal = still_air_modes(physical, NAMED_MEDIA[medium])
            chain = [
                stored_value(results, points.still_key(case, label, physical, medium, n))
                for n in segments
            ]
            chain_vacuum = chain_vacuum or chain
            for family in ("bending", "torsion"):
                rows.append(
                    _still_row(
                        case,
                        label,
                        physical,
                        medium,
                        family,
                        modal,
                        vacuum,
                        chain,
                        chain_vacuum,
                        segments,
                    )
                )
    passed = all(row.agrees for row in rows)
    return StillAirReport(
        case.name,
        case.description,
        case.tolerance,
        case.strip_tolerance,
        rows,
        list(case.notes),
        passed,
    )


def _still_row(case, label, physical, medium, family, modal, vacuum, chain, chain_vacuum, segments):
    values = [record[family]["frequency_hz"] for record in chain]
    limit = richardson(values, CHAIN_ORDER)[0]
    vacuum_limit = richardson([r[family]["frequency_hz"] for r in chain_vacuum], CHAIN_ORDER)[0]
    modal_hz = _first(modal, family).frequency_hz
    drop = modal_hz / _first(vacuum, family).frequency_hz
    closed, rayleigh = strip_estimates(physical, medium, family)
    amplitude = case.amplitudes[family]
    modal_damping = _first(modal, family).damping_ratio
    chain_damping = chain[-1][family]["damping_ratio"]
    agrees = (
        abs(modal_hz / limit - 1.0) <= case.tolerance
        and abs(drop / rayleigh - 1.0) <= case.strip_tolerance
        and modal_damping == chain_damping == 0.0
    )
    return StillAirMode(
        wing=label,
        medium=medium,
        family=family,
        modal_hz=modal_hz,
        chain_hz=dict(zip(map(str, segments), values)),
        chain_extrapolated_hz=limit,
        modal_vs_chain=modal_hz / limit - 1.0,
        modal_drop=drop,
        chain_drop=limit / vacuum_limit,
        strip_closed_form=closed,
        strip_rayleigh=rayleigh,
        drop_vs_rayleigh=drop / rayleigh - 1.0,
        modal_damping=modal_damping,
        chain_damping=chain_damping,
        modal_equivalent=equivalent_damping(physical, NAMED_MEDIA[medium], family, amplitude),
        chain_equivalent=chain[-1][family]["equivalent_damping"],
        amplitude=amplitude,
        agrees=bool(agrees),
    )


@dataclass
class ForceTerm:
    """Mean lift and drag per wing (N) of one load term on each side.

    Attributes
    ----------
    label : str
    modal_lift, modal_drag, chain_lift, chain_drag : float or None
        None: the model has no such term.
    """

    label: str
    modal_lift: float | None
    modal_drag: float | None
    chain_lift: float | None
    chain_drag: float | None


@dataclass
class RigidFlapReport:
    """The rigid-flap-forces case: histories, means per term, lift against weight.

    Attributes
    ----------
    tau : list of float
    modal_lift, modal_drag, chain_lift, chain_drag : list of float
        Per wing, N, over the stroke.
    terms : list of ForceTerm
    weight_n : float or None
    modal_lift_to_weight, chain_lift_to_weight : float or None
        Two wings' mean lift over the weight.
    mean_lift_difference : float
        chain / modal - 1.
    drag_ratio, predicted_drag_ratio : float
        The chain's blunt drag over the modal translational drag, measured and predicted
        from the stroke's incidences (C_D = (pi/2) C_blunt against Dickinson's C_D(alpha)).
    added_mass_difference : float
        Largest |chain - modal| of the added mass's lift and drag over their peak.
    lift_rms_difference : float
        RMS of chain - modal lift over the modal peak.
    passed : bool
    """

    case: str
    description: str
    tau: list
    modal_lift: list
    modal_drag: list
    chain_lift: list
    chain_drag: list
    terms: list
    weight_n: float | None
    modal_lift_to_weight: float | None
    chain_lift_to_weight: float | None
    mean_lift_difference: float
    drag_ratio: float
    predicted_drag_ratio: float
    added_mass_difference: float
    lift_rms_difference: float
    mean_lift_tolerance: float
    drag_ratio_tolerance: float
    notes: list
    passed: bool


# Each term alone (every other switch off). The rotational damping of the plates (air.md
# section 2.5) is compared with nothing on the chain (MuJoCo's angular drag is its closest
# counterpart, not separated here), so the term decomposition and "all" leave it out: the
# case compares the loads both models have, as docs/results/air_validation.md measured them
_ONLY = dict(translational=False, rotational=False, rotational_damping=False, added_mass=False)
MODAL_TERMS = {
    "all": QuasiSteadyModel(rotational_damping=False),
    "translational": QuasiSteadyModel(**{**_ONLY, "translational": True}),
    "rotational": QuasiSteadyModel(**{**_ONLY, "rotational": True}),
    "added_mass": QuasiSteadyModel(**{**_ONLY, "added_mass": True}),
}


def predicted_drag_ratio(motion) -> float:
    """(pi/2) C_blunt <phi*^2> / <C_D(alpha) phi*^2>: MuJoCo's constant thin-plate drag over
    the fits' drag on the same strips (both at U = |phi*| x, the rigid strip's incidence)."""
    alpha = np.arctan2(np.abs(np.sin(motion.feather)), np.abs(np.cos(motion.feather)))
    drag = lift_drag(alpha)[1]
    weight = motion.flap_rate**2
    return DRAG_AT_NORMAL_INCIDENCE * float(weight.mean()) / float((drag * weight).mean())


def rigid_flap_report(case, results: dict) -> RigidFlapReport:
    """The rigid-flap-forces case (:class:`RigidFlapReport`).

    Parameters
    ----------
    case : RigidFlapCase
    results : dict

    Returns
    -------
    RigidFlapReport
    """
    physical = case.wing
    wing, rho = physical.wing(), physical.density_ratio(NAMED_MEDIA[case.medium])
    chain = {
        t: stored_value(results, points.forces_key(case, case.medium, t))
        for t in points.FORCE_TERMS
    }
    tau = np.array(chain["all"]["tau"])
    motion = rigid_motion(
        wing.kinematics,
        math.radians(physical.flap_stroke_deg),
        math.radians(physical.feather_stroke_deg),
        tau,
    )
    modal = {k: rigid_wing_forces(wing, m, rho, motion) for k, m in MODAL_TERMS.items()}
    si = physical.force_n
    terms = [
        ForceTerm(
            "all terms",
            si(modal["all"].mean_lift),
            si(modal["all"].mean_drag),
            chain["all"]["mean_lift_n"],
            chain["all"]["mean_drag_n"],
        ),
        ForceTerm(
            "translational (fits) / MuJoCo's Kutta lift",
            si(modal["translational"].mean_lift),
            None,
            chain["kutta_lift"]["mean_lift_n"],
            chain["kutta_lift"]["mean_drag_n"],
        ),
        ForceTerm(
            "translational (fits) / MuJoCo's blunt drag",
            None,
            si(modal["translational"].mean_drag),
            chain["blunt_drag"]["mean_lift_n"],
            chain["blunt_drag"]["mean_drag_n"],
        ),
        ForceTerm(
            "rotational (Sane & Dickinson) / none",
            si(modal["rotational"].mean_lift),
            si(modal["rotational"].mean_drag),
            None,
            None,
        ),
        ForceTerm(
            "added mass",
            si(modal["added_mass"].mean_lift),
            si(modal["added_mass"].mean_drag),
            chain["added_mass"]["mean_lift_n"],
            chain["added_mass"]["mean_drag_n"],
        ),
    ]
    return _rigid_report(case, physical, tau, modal, chain, terms, motion)


def _rigid_report(case, physical, tau, modal, chain, terms, motion) -> RigidFlapReport:
    si = physical.force_n
    modal_lift, modal_drag = si(modal["all"].lift), si(modal["all"].drag)
    chain_lift, chain_drag = np.array(chain["all"]["lift_n"]), np.array(chain["all"]["drag_n"])
    added = si(np.concatenate([modal["added_mass"].lift, modal["added_mass"].drag]))
    chain_added = np.concatenate([chain["added_mass"]["lift_n"], chain["added_mass"]["drag_n"]])
    weight = None if physical.body_mass_kg is None else physical.body_mass_kg * GRAVITY
    mean_difference = float(chain_lift.mean() / modal_lift.mean() - 1.0)
    drag_ratio = chain["blunt_drag"]["mean_drag_n"] / float(si(modal["translational"].mean_drag))
    predicted = predicted_drag_ratio(motion)
    passed = (
        abs(mean_difference) <= case.mean_lift_tolerance
        and abs(drag_ratio / predicted - 1.0) <= case.drag_ratio_tolerance
        and float(np.abs(chain_added - added).max()) <= 1e-9 * float(np.abs(added).max())
    )
    return RigidFlapReport(
        case=case.name,
        description=case.description,
        tau=tau.tolist(),
        modal_lift=modal_lift.tolist(),
        modal_drag=modal_drag.tolist(),
        chain_lift=chain_lift.tolist(),
        chain_drag=chain_drag.tolist(),
        terms=terms,
        weight_n=weight,
        modal_lift_to_weight=None if weight is None else 2.0 * float(modal_lift.mean()) / weight,
        chain_lift_to_weight=None if weight is None else 2.0 * float(chain_lift.mean()) / weight,
        mean_lift_difference=mean_difference,
        drag_ratio=float(drag_ratio),
        predicted_drag_ratio=predicted,
        added_mass_difference=float(np.abs(chain_added - added).max() / np.abs(added).max()),
        lift_rms_difference=float(
            np.sqrt(np.mean((chain_lift - modal_lift) ** 2)) / np.abs(modal_lift).max()
        ),
        mean_lift_tolerance=case.mean_lift_tolerance,
        drag_ratio_tolerance=case.drag_ratio_tolerance,
        notes=list(case.notes),
        passed=bool(passed),
    )


@dataclass
class ForcedRow:
    """One wing in one medium: both models' forced responses.

    Attributes
    ----------
    wing, medium : str
    modal_peak_mm, chain_peak_mm : float or None
        Peak |w| at the tip (None: no orbit).
    modal_twist_rad, chain_twist_rad : float or None
        Peak |gamma| at the tip.
    modal_multiplier, chain_multiplier : float or None
        max|mu| of each model's linearised map (the orbit attracts below 1).
    modal_tip_mm, chain_tip_mm : list of float
        The tip deflection over the stroke (16 phases, tau = 2 pi k / 16).
    chain_error : str or None
        Why the chain has no orbit.
    span_mm : float
        The wing's span R, mm.
    """

    wing: str
    medium: str
    modal_peak_mm: float | None
    chain_peak_mm: float | None
    modal_twist_rad: float | None
    chain_twist_rad: float | None
    modal_multiplier: float | None
    chain_multiplier: float | None
    modal_tip_mm: list
    chain_tip_mm: list
    chain_error: str | None
    span_mm: float


@dataclass
class AirHeliumReport:
    """The air-vs-helium case: each wing in each medium.

    Attributes
    ----------
    case, description : str
    rows : list of ForcedRow
    tolerance : float or None
        On the peak tip deflection, modal against chain (None: reported).
    notes : list of str
    passed : bool or None
        None when no tolerance is asserted.
    """

    case: str
    description: str
    rows: list
    tolerance: float | None
    notes: list
    passed: bool | None


HISTORY_PHASES = 16


def _phases(tau, values) -> list:
    grid = 2.0 * math.pi * np.arange(HISTORY_PHASES) / HISTORY_PHASES
    return np.interp(grid, tau, values, period=2.0 * math.pi).tolist()


def air_helium_report(case, results: dict, segments) -> AirHeliumReport:
    """The air-vs-helium case (:class:`AirHeliumReport`).

    Parameters
    ----------
    case : AirHeliumCase
    results : dict
    segments : tuple of int
        The forced orbits are at its first N.

    Returns
    -------
    AirHeliumReport
    """
    rows = []
    for label, physical in case.wings:
        wing = replace(
            physical.wing().with_modes(*case.modes), area_gyration2=0.0, lag_kinematics="section"
        )
        condition = FlightCondition(
            physical.flap_stroke_deg,
            physical.cantilever_frequency_ratio(),
            physical.feather_stroke_deg,
        )
        for medium in case.media:
            rho = physical.density_ratio(NAMED_MEDIA[medium])
            modal = periodic_response(
                wing, condition, AirCondition(rho) if rho else None, tolerance=1e-8
            )
            record = results[points.forced_key(case, label, physical, medium, segments[0])]
            rows.append(_forced_row(label, medium, physical, modal, record))
    compared = [row for row in rows if _compared(row)]
    passed = None  # a case without a tolerance is reported, not asserted
    if case.tolerance is not None:
        passed = all(
            abs(row.chain_peak_mm / row.modal_peak_mm - 1.0) <= case.tolerance for row in compared
        )
    return AirHeliumReport(
        case.name, case.description, rows, case.tolerance, list(case.notes), passed
    )


def _compared(row: ForcedRow) -> bool:
    """Both models have an orbit, both attract (every multiplier inside 1), and the modal one
    lies within the linear range (LINEAR_TIP_DEFLECTION)."""
    return (
        row.chain_peak_mm is not None
        and row.chain_multiplier < 1.0
        and row.modal_multiplier < 1.0
        and row.modal_peak_mm <= LINEAR_TIP_DEFLECTION * row.span_mm
    )


def _forced_row(label, medium, physical, modal, record) -> ForcedRow:
    modal_tip = physical.length_mm(modal.tip_bending)
    chain = record.get("value")
    return ForcedRow(
        wing=label,
        medium=medium,
        modal_peak_mm=float(np.abs(modal_tip).max()),
        chain_peak_mm=None if chain is None else float(np.abs(chain["tip_bending_mm"]).max()),
        modal_twist_rad=float(np.abs(modal.tip_torsion).max()),
        chain_twist_rad=None if chain is None else float(np.abs(chain["tip_torsion_rad"]).max()),
        modal_multiplier=modal.max_multiplier,
        chain_multiplier=None if chain is None else chain["max_multiplier"],
        modal_tip_mm=_phases(modal.tau, modal_tip),
        chain_tip_mm=[]
        if chain is None
        else _phases(np.array(chain["tau"]), chain["tip_bending_mm"]),
        chain_error=record.get("error"),
        span_mm=float(physical.length_mm(1.0)),
    )
