"""The Markdown validation report, rendered from the typed records of validation/crosscheck/records.py."""

from __future__ import annotations

from flapwing.modal.solvers.resolution import RESOLVED_MAX_MULTIPLIER
from flapwing.validation.crosscheck.air import markdown as air_markdown
from flapwing.validation.crosscheck.air.records import RigidFlapReport, StillAirReport
from flapwing.validation.crosscheck.records import (
    BucklingReport,
    CaseReport,
    PointReport,
    ValidationReport,
)
from flapwing.validation.text import percent

AIR_INTRO = (
    "Air cases: the modal model with the quasi-steady strip loads (docs/derivations/air.md) "
    "against the chain with MuJoCo's fluid model and the supplied added mass; the still-air "
    "chain at the N ladder, the forced orbits at its first N. "
)


def verdict_word(passed: bool | None) -> str:
    """passed, FAILED, or not asserted (None: no tolerance was asserted)."""
    return {True: "passed", False: "FAILED", None: "not asserted"}[passed]


def _not_asserted(summary: ValidationReport) -> str:
    names = [r.case for r in summary.cases + summary.buckling + summary.air if r.passed is None]
    return f" ({', '.join(names)}: not asserted, reported only)" if names else ""


def _point_table(point: PointReport) -> list:
    lines = [
        "",
        f"Phi = {point.flap_stroke_deg:g} deg, s = {point.ratio:g}, "
        f"Theta = {point.feather_stroke_deg:g} deg",
        "",
        "| model | max\\|mu\\| | chain vs it |",
        "|---|---|---|",
    ]
    lines += [
        f"| {v.label} | {v.max_multiplier:.5f} | {percent(v.chain_difference, signed=True)} |"
        for v in point.modal
    ]
    lines += [f"| MuJoCo chain N = {n} | {v:.5f} | |" for n, v in point.chain.items()]
    if point.extrapolation_order is None:
        how = "converged in N to 1e-9"
    else:
        kind = "observed" if point.order_observed else "measured"
        how = f"{kind} order {point.extrapolation_order:.2f}"
    lines += [f"| MuJoCo chain, extrapolated ({how}) | {point.chain_extrapolated:.5f} | |", ""]
    return lines


def _point_notes(report: CaseReport, point: PointReport) -> list:
    lines = []
    for other in point.other_hinge_orders:
        values = ", ".join(f"N = {n}: {v:.5f}" for n, v in other.by_segments.items())
        if other.extrapolated is None:
            tail = "; not monotone in N"
        else:
            order = "converged" if other.order is None else f"order {other.order:.2f}"
            tail = f"; extrapolated ({order}) {other.extrapolated:.5f}"
        lines.append(f"- chain with {other.hinge_order} hinges: {values}{tail}")
    fit = point.rollout
    if fit.error is None:
        lines.append(
            f"- MuJoCo estimators at N = {fit.segments}, h omega_max = "
            f"{fit.h_omega_max:g}: rollouts {fit.growth_per_period:.6f} +- "
            f"{fit.uncertainty:.1e} per period ({fit.periods_run} periods) vs linearised "
            f"{fit.linearized_growth_per_period:.6f}"
        )
    else:
        lines.append(f"- rollout estimator failed: {fit.error}")
    study = point.timestep_study
    limit = (
        ""
        if study.extrapolated is None
        else (
            f", observed order {study.observed_order:.2f}, extrapolated {study.extrapolated:.7f} "
            f"({study.extrapolated_vs_continuous:+.1e} relative from the continuous map)"
        )
    )
    lines.append(
        f"- MuJoCo time-stepped map (N = {study.segments}, h omega_max "
        + " / ".join(f"{h:g}" for h in study.h_omega_max)
        + "): "
        + " / ".join(f"{v:.7f}" for v in study.max_multiplier)
        + f"{limit}; continuous-time map {study.continuous:.7f}"
    )
    lines.append(
        "- modes (like-with-like): "
        + ", ".join(f"{k}: {v:.5f}" for k, v in point.mode_convergence.items())
    )
    if point.growth_relative_error is not None:
        error = percent(point.growth_relative_error, signed=True)
        lines.append(f"- growth per period, chain vs like-with-like: {error}")
    if not point.resolved:
        lines.append(
            f"- **not resolved** ({', '.join(point.unresolved_reasons)}): max|mu| above "
            f"{RESOLVED_MAX_MULTIPLIER:g} grows with N and with the mode count, so only the "
            "verdicts are compared"
        )
    if point.agrees is None:
        lines.append("- **not asserted**: the case has no tolerance; the numbers are reported")
    elif not point.resolved:
        lines.append(f"- verdicts: {'agree' if point.agrees else 'DISAGREE'}")
    else:
        lines.append(
            f"- tolerance {100 * report.tolerance:.1f} % on max|mu| and "
            f"{100 * report.growth_tolerance:.0f} % on the growth: "
            f"{'agrees' if point.agrees else 'DISAGREES'}"
        )
    return lines


def _case(report: CaseReport) -> list:
    asserted = "" if report.passed is not None else " (not asserted)"
    lines = [f"## {report.case}: {report.description}{asserted}", ""]
    lines += [f"_{note}_" for note in report.notes]
    for point in report.points:
        lines += _point_table(point) + _point_notes(report, point)
    if report.grid:
        grid = report.grid
        lines += [
            "",
            f"Verdicts (chain N = {grid.segments}): agreement away from boundaries "
            f"{100 * grid.far_agreement:.0f} %; confusion {grid.confusion}",
            "",
            f"![overlay](overlay_{report.case}.png)",
        ]
    return lines + [""]


def _value(value: float | None, digits: int = 5) -> str:
    return "none" if value is None else f"{value:.{digits}f}"


def _buckling(report: BucklingReport) -> list:
    """A lateral-buckling case: one table per load kind, then the verdict."""
    lines = [f"## {report.case}: {report.description}", ""]
    lines += [f"_{note}_" for note in report.notes]
    for load in report.loads:
        if load.extrapolation_order is None:
            how = "converged in N to 1e-9"
        else:
            kind = "observed" if load.order_observed else "measured"
            how = f"{kind} order {load.extrapolation_order:.2f}"
        textbook = "" if load.textbook is None else f"{load.textbook:g}"
        lines += [
            "",
            f"{load.load} load, {load.units}",
            "",
            "| model | coefficient | vs textbook | chain vs it |",
            "|---|---|---|---|",
            f"| Timoshenko & Gere | {textbook or 'no textbook value'} | | "
            f"{percent(load.chain_vs_textbook, signed=True) if textbook else ''} |",
            f"| exact (shooting, ODE) | {load.shooting:.6f} | "
            f"{percent(load.shooting / load.textbook - 1.0, signed=True) if textbook else ''} | "
            f"{percent(load.chain_extrapolated / load.shooting - 1.0, signed=True)} |",
            f"| modal, section-rigid lag, {load.modal_modes} modes | {load.modal:.6f} | "
            f"{percent(load.modal_vs_textbook, signed=True) if textbook else ''} | "
            f"{percent(load.chain_vs_modal, signed=True)} |",
            "| modal, the paper's v = 0 | "
            + (
                "no finite critical load"
                if load.paper_kinematics is None
                else f"{load.paper_kinematics:.6f}"
            )
            + " | | |",
        ]
        lines += [f"| MuJoCo chain N = {n} | {v:.6f} | | |" for n, v in load.chain.items()]
        lines += [
            f"| MuJoCo chain, extrapolated ({how}) | {load.chain_extrapolated:.6f} | "
            f"{percent(load.chain_vs_textbook, signed=True) if textbook else ''} | |",
            "",
            "- modes (section-rigid): "
            + ", ".join(f"{k}: {_value(v, 6)}" for k, v in load.mode_convergence.items()),
            f"- {'agrees' if load.agrees else 'DISAGREES'}: "
            + (
                f"modal within {100 * report.modal_tolerance:.1f} % and chain within "
                f"{100 * report.chain_tolerance:.0f} % of the textbook"
                if textbook
                else f"chain within {100 * report.chain_tolerance:.0f} % of the modal value"
            ),
        ]
    return lines + [""]


def air_section(report) -> list:
    """The Markdown lines of one air case's report (validation/crosscheck/air/markdown.py)."""
    if isinstance(report, StillAirReport):
        return air_markdown.still_air(report)
    if isinstance(report, RigidFlapReport):
        return air_markdown.rigid_flap(report)
    return air_markdown.air_helium(report)


def markdown(summary: ValidationReport) -> str:
    """The report.md text of a validation run.

    Parameters
    ----------
    summary : ValidationReport

    Returns
    -------
    str
        Markdown: a table and notes per point, the grid verdicts, the buckling loads, figure
        links.
    """
    floquet = (
        f"Chain: continuous-time linearised monodromy (mjcf.linear.continuous), N = "
        f"{summary.segments}, extrapolated with the observed order (the case's measured order "
        "where the values are not yet asymptotic); MuJoCo's time-stepped map at the first N "
        "for three time steps. "
    )
    static = (
        f"Lateral buckling: the chain (drives locked) at N = {summary.segments}, its load "
        "stiffness by central differences of the dead load's generalised force "
        "(mjcf/linear/buckling.py), extrapolated once with the observed order. "
    )
    lines = [
        "# flapwing validation: modal Floquet vs MuJoCo chain",
        "",
        (floquet if summary.cases else "")
        + (static if summary.buckling else "")
        + (AIR_INTRO if summary.air else "")
        + f"Overall: **{verdict_word(summary.passed)}** in {summary.elapsed_seconds:.0f} s"
        + f"{_not_asserted(summary)}.",
        "",
    ]
    for report in summary.cases:
        lines += _case(report)
    for report in summary.buckling:
        lines += _buckling(report)
    for report in summary.air:
        lines += air_section(report) + [""]
    if "scatter_convergence.png" in summary.figures:
        lines += ["![scatter and convergence](scatter_convergence.png)", ""]
    if summary.recording:
        rec = summary.recording
        lines.append(
            f"Recording: `{rec['path']}` ({rec['frames']} frames, deformation scale "
            f"{rec['deformation_scale']:.3g}); open with `rerun {rec['path']}`."
        )
    return "\n".join(lines) + "\n"
