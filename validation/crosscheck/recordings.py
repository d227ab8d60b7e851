"""A recording of a validation case: its chain, damping and modal variants, with its notes.

Used by ``flapwing record`` (any point) and ``flapwing validate --record`` (the case's
first point, with the validation's numbers for that point in the notes).
"""

from __future__ import annotations

import re
from pathlib import Path

from flapwing.modal.definition.conditions import FlightCondition
from flapwing.validation.crosscheck.cases import ModalVariant, ValidationCase
from flapwing.validation.crosscheck.records import PointReport, modal_wing
from flapwing.validation.recording.models import ShownModel, entity_name
from flapwing.validation.recording.record import Recording, record


def short_label(variant: ModalVariant) -> str:
    """A legend's name for a variant.

    Parameters
    ----------
    variant : ModalVariant

    Returns
    -------
    str
        The mode counts and, with torsion modes, the lag kinematics.
    """
    wing = variant.wing
    if not wing.torsion_modes:
        return f"modal, {wing.bending_modes} bending modes"
    lag = "section-rigid lag" if wing.lag_kinematics == "section" else "paper's lag (v = 0)"
    return f"modal {wing.bending_modes}+{wing.torsion_modes}, {lag}"


def shown_models(case: ValidationCase, ratio: float) -> tuple[ShownModel, ...]:
    """The case's shown variants, with the case's damping, as the recording draws them.

    Parameters
    ----------
    case : ValidationCase
    ratio : float
        s, for the exported joint damping.

    Returns
    -------
    tuple of ShownModel
    """
    return tuple(
        ShownModel(entity_name(v.key), short_label(v), modal_wing(case, v.key, ratio))
        for v in case.shown_variants
    )


def case_explanation(case: ValidationCase, point: PointReport | None = None) -> tuple[str, ...]:
    """Markdown paragraphs for the notes.

    Parameters
    ----------
    case : ValidationCase
    point : PointReport, optional
        The validation of the recorded point.

    Returns
    -------
    tuple of str
        What the chain converges to, the case's notes and, if given, its validation.
    """
    parts = [
        f"The chain converges in N to: {case.reference.label} (docs/derivations/lag_kinematics.md)."
    ]
    parts += [f"Note: {note}." for note in case.notes]
    if point is not None:
        parts.append(_validation(case, point))
    return tuple(parts)


def _validation(case: ValidationCase, point: PointReport) -> str:
    ladder = ", ".join(f"{value:.4g} (N = {n})" for n, value in point.chain.items())
    reference = point.modal_value(case.like_with_like)
    verdict = {True: "agrees", False: "DISAGREES", None: "reported, not asserted"}[point.agrees]
    tolerance = "" if case.tolerance is None else f", tolerance {100 * case.tolerance:g} %"
    if not point.resolved:  # as validation/crosscheck/markdown.py says it
        verdict = f"not resolved ({', '.join(point.unresolved_reasons)}), verdicts: {verdict}"
    return (
        f"**Validation** of this point (flapwing validate): the chain's max|μ| {ladder}, "
        f"extrapolated in N to {point.chain_extrapolated:.4g}; {case.reference.label} "
        f"{reference.max_multiplier:.4g}, difference {100 * reference.chain_difference:+.2f} %"
        f"{tolerance}: {verdict}. The recorded chain is one finite N, not the limit: the "
        "ladder shows how far it is from it."
    )


def record_case(
    path,
    case: ValidationCase,
    condition: FlightCondition | None = None,
    segments: int = 10,
    periods: int = 4,
    forced: bool = False,
    point: PointReport | None = None,
) -> Recording:
    """Record ``case`` at ``condition`` (default: its first point).

    Parameters
    ----------
    path : path
        The .rrd file.
    case : ValidationCase
    condition : FlightCondition, optional
    segments, periods : int
        N of the chain and the flap periods recorded.
    forced : bool
        The physical run from rest (no modal model).
    point : PointReport, optional
        The validation of this point, quoted in the notes.

    Returns
    -------
    Recording
    """
    if condition is None:
        condition = FlightCondition(*case.points[0], case.feather_stroke_deg)
    return record(
        path,
        case.chain_wing,
        condition,
        segments,
        periods,
        forced=forced,
        case_name=case.name,
        description=case.description,
        joint_damping=case.zeta,
        models=shown_models(case, condition.cantilever_frequency_ratio),
        explanation=case_explanation(case, point),
    )


# The validation's recordings: N = 20 is the full ladder's first rung. The feathering chain
# converges at first order in N (docs/derivations/lag_kinematics.md): at N = 10 it grows 5.84 times
# per
# period, below both modal models (7.96, 11.7); at N = 20, 8.85, between them.
VALIDATION_SEGMENTS = 20


def record_validated(out, cases, reports, segments: int = VALIDATION_SEGMENTS) -> list[Path]:
    """OUT/recordings/CASE.rrd for each case at its first point, quoting its validation.

    Parameters
    ----------
    out : path
        The validation's output folder.
    cases : list of ValidationCase
    reports : list of CaseReport
        The validation of each case, in the same order.
    segments : int
        N of the recorded chains.

    Returns
    -------
    list of Path
    """
    paths = []
    for case, report in zip(cases, reports, strict=True):
        recording = record_case(
            recording_path(out, case.name), case, segments=segments, point=report.points[0]
        )
        paths.append(recording.path)
    return paths


def recording_path(folder, case_name: str) -> Path:
    """Where ``validate --record`` writes a case's recording.

    Parameters
    ----------
    folder : path
        The validation's output folder.
    case_name : str

    Returns
    -------
    Path
        folder/recordings/CASE.rrd, with the name made safe for a file name.
    """
    return Path(folder) / "recordings" / f"{re.sub(r'[^A-Za-z0-9._-]+', '_', case_name)}.rrd"
