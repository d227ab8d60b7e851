"""``flapwing demo``: the baseline cross-check a newcomer runs first.

Four cases (bending-lag, uncoupled, coupled, feathering) with the quick N ladder, their
report and figures, and a Rerun recording of the chain deforming beside the modal model.
"""

from __future__ import annotations

from pathlib import Path

from flapwing.modal.definition.conditions import FlightCondition
from flapwing.validation.crosscheck.cases import REFERENCE_POINT, named_cases
from flapwing.validation.crosscheck.records import ValidationReport
from flapwing.validation.crosscheck.validate import run_validation, write_report

DEMO_CASES = ("bending-lag", "uncoupled", "coupled", "feathering")


def run_demo(out, quick: bool = False) -> ValidationReport:
    """Run the demo into the folder ``out``; ``quick`` records a smaller chain (tests).

    Parameters
    ----------
    out : str or Path
        The folder for the report, figures and ``recording.rrd``.
    quick : bool, optional
        Record a chain of N = 8 instead of 10 (the validation always uses the quick N
        ladder).

    Returns
    -------
    ValidationReport
        With ``recording`` filled in (also written to report.json).
    """
    from flapwing.validation.crosscheck.recordings import record_case

    summary = run_validation(out, list(DEMO_CASES), quick=True)
    lag = named_cases()["bending-lag"]
    point = next(c for c in summary.cases if c.case == lag.name).points[0]
    recording = record_case(
        Path(out) / "recording.rrd",
        lag,
        FlightCondition(*REFERENCE_POINT),
        segments=8 if quick else 10,
        point=point,
    )
    summary.recording = {
        "path": recording.path.name,
        "frames": int(recording.tau.size),
        "deformation_scale": recording.scale,
        "entities": list(recording.entities),
        "fitted_growth_per_period": recording.growth_per_period,
    }
    write_report(Path(out), summary)
    return summary
