"""The air study's report: Markdown tables of the numbers of validation.air.study."""

from __future__ import annotations

from flapwing.validation.text import percent

from .diagrams import LABELS, PANELS
from .families import FAMILIES
from .wings import MODAL_MODEL


def _number(value, digits: int = 3) -> str:
    return "–" if value is None else f"{value:.{digits}g}"


def fraction_table(entries: list) -> list[str]:
    """Per wing and Theta, the fraction of the mesh each panel finds unstable."""
    lines = [
        "| wing | Θ | " + " | ".join(LABELS[p] for p in PANELS) + " |",
        "|---|---|" + "---|" * len(PANELS),
    ]
    for e in entries:
        cells = " | ".join(percent(e.unstable_fraction[p]) for p in PANELS)
        lines.append(f"| {e.wing} | {e.theta_deg:g}° | {cells} |")
    return lines


def family_table(entries: list) -> list[str]:
    """Per wing, Theta and family: the vacuum tongues and the share each medium leaves."""
    media = [p for p in PANELS if p != "vacuum"]
    lines = [
        "| wing | Θ | family | tongues | mesh in vacuum | "
        + " | ".join(f"left by {LABELS[m]}" for m in media)
        + " |",
        "|---|---|---|---|---|" + "---|" * len(media),
    ]
    for e in entries:
        for family in FAMILIES:
            row = e.families.families[family]
            cells = " | ".join(percent(row.surviving[m]) for m in media)
            lines.append(
                f"| {e.wing} | {e.theta_deg:g}° | {family} | {row.tongues} | "
                f"{percent(row.vacuum_fraction)} | {cells} |"
            )
        outside = e.families.outside_vacuum_tongues
        cells = " | ".join(percent(outside[m]) for m in media)
        lines.append(f"| {e.wing} | {e.theta_deg:g}° | outside every vacuum tongue | | | {cells} |")
    return lines


def agreement_table(entries: list) -> list[str]:
    """Modal in air against the chain in air: overall, away from boundaries and near them."""
    lines = [
        "| wing | Θ | agreement | away from boundaries (points) | modal only / chain only "
        "(away) | near boundaries (points) |",
        "|---|---|---|---|---|---|",
    ]
    for e in entries:
        a = e.modal_air_vs_chain_air
        far, near = a.far, a.near
        lines.append(
            f"| {e.wing} | {e.theta_deg:g}° | {percent(a.agreement)} | "
            f"{percent(far.agreement)} ({far.points}) | {far.model_only} / "
            f"{far.reference_only} | {percent(near.agreement)} ({near.points}) |"
        )
    return lines


def spot_table(entries: list) -> list[str]:
    """The chain's reduced diagrams against the whole chain in air, per N."""
    lines = [
        "| wing | Θ | N | points | verdicts agree | resolved points | max / median relative "
        "error (resolved) | max truncation error (resolved) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for e in entries:
        for n, s in e.spot_checks.by_segments.items():
            if not s.points:
                continue
            r = s.resolved
            errors = (
                f"{_number(r.max_relative_error)} / {_number(r.median_relative_error)}"
                if r.points
                else "–"
            )
            lines.append(
                f"| {e.wing} | {e.theta_deg:g}° | {n} | {s.points} | "
                f"{s.verdicts_agree} | {r.points} | {errors} | "
                f"{_number(r.max_truncation_error)} |"
            )
    return lines


def mass_ratio_lines(summaries: dict) -> list[str]:
    """The mu axis: the media's mass ratios and the unstable share of s there."""
    lines = [
        "| wing | μ in air | μ in helium | μ in water | s unstable in vacuum | chain sub-mesh "
        "agreement (away from boundaries) |",
        "|---|---|---|---|---|---|",
    ]
    for key, s in summaries.items():
        media = s.media_mass_ratios
        agreement = s.chain_agreement
        lines.append(
            f"| {key} | {_number(media['air'])} | {_number(media['helium'])} | "
            f"{_number(media['water'])} | {percent(s.vacuum_unstable_fraction)} | "
            f"{percent(agreement.agreement)} ({percent(agreement.far.agreement)}) |"
        )
    return lines


def margin_lines(record) -> list[str]:
    """Manduca's margins and the stroke-averaged aerodynamic damping of its first modes."""
    point = record.operating_point
    lines = [
        f"Operating point: Φ = {point.flap_stroke_deg:g}°, Θ = "
        f"{point.feather_stroke_deg:g}°, s = {point.ratio:.4f}.",
        "",
        "| model | medium | unstable at the point | Δs below / above | ΔΦ below / above, deg |",
        "|---|---|---|---|---|",
    ]
    for model, lines_of in (("modal", record.modal), ("chain", record.chain)):
        for medium, m in lines_of.items():
            r, p = m.ratio, m.stroke
            lines.append(
                f"| {model} | {medium} | {r.unstable_at} | {_number(r.below)} / "
                f"{_number(r.above)} | {_number(p.below)} / {_number(p.above)} |"
            )
    lines += [
        "",
        "| mode | family | f in air, Hz | ζ modal | "
        + " | ".join(f"ζ chain N = {n}" for n in record.damping_chain)
        + " |",
        "|---|---|---|---|" + "---|" * len(record.damping_chain),
    ]
    for k, row in enumerate(record.damping_modal):
        chain = " | ".join(
            f"{rows[k].damping_ratio:.4f} ({rows[k].family}, {rows[k].frequency_hz:.2f} Hz)"
            for rows in record.damping_chain.values()
        )
        lines.append(
            f"| {k + 1} | {row.family} | {row.frequency_hz:.2f} | "
            f"{row.damping_ratio:.4f} | {chain} |"
        )
    return lines


def markdown(report, figures: list[str]) -> str:
    """The whole report.

    Parameters
    ----------
    report : AirStudyReport
        validation.air.study.run_study's.
    figures : list of str
        The figure files written beside it.

    Returns
    -------
    str
    """
    settings = report.settings
    parts = [
        "# The wing in air: which instabilities survive",
        "",
        f"Modal panels: {MODAL_MODEL}, {settings.panels.modes[0]} + {settings.panels.modes[1]}"
        f" modes on {settings.panels.grid} × {settings.panels.grid}; the chain: N = "
        + "/".join(map(str, settings.panels.segments))
        + " extrapolated per point (docs/derivations/air.md).",
        "",
        "## Fraction of the mesh unstable",
        "",
        *fraction_table(report.entries),
        "",
        "## The vacuum tongues by family, and what each medium leaves of them",
        "",
        *family_table(report.entries),
        "",
        "## Modal in air against the chain in air",
        "",
        *agreement_table(report.entries),
        "",
        "## Spot checks: the chain's reduced diagrams against the whole chain in air",
        "",
        *spot_table(report.entries),
    ]
    if report.mass_ratio:
        parts += ["", "## The mass ratio as an axis", "", *mass_ratio_lines(report.mass_ratio)]
    if report.margins is not None:
        parts += ["", "## Manduca's margins", "", *margin_lines(report.margins)]
    parts += ["", "## Figures", "", *[f"* `{name}`" for name in figures], ""]
    return "\n".join(parts)
