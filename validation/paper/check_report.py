"""The Markdown summary of a paper check (validation/paper/check.py's report)."""

from __future__ import annotations

from flapwing.validation.paper import agreement
from flapwing.validation.paper.agreement import Regions, TongueAgreement, VerdictAgreement
from flapwing.validation.paper.check import CHAIN, COMPARED, THIN_TONGUE_MODELS
from flapwing.validation.paper.check_records import PaperCheckReport, ThetaCheck
from flapwing.validation.paper.spot_records import SpotChecks
from flapwing.validation.text import percent

REGIONS_LISTED = 8
SHORT = {
    "single-mode": "1 mode",
    "printed": "paper 2+1",
    "printed-converged": "paper, converged",
    "paper": "paper v = 0",
    "section": "section-rigid",
    "section-printed": "section, k_A",
    CHAIN: "chain",
}


def _agreement_cell(record: VerdictAgreement) -> str:
    return f"{percent(record.far.agreement)} / {percent(record.near.agreement)}"


def summary_table(report: PaperCheckReport) -> list[str]:
    """The one-row-per-Theta table: unstable fractions and agreement with the chain.

    Parameters
    ----------
    report : PaperCheckReport

    Returns
    -------
    list of str
        Markdown lines.
    """
    keys = ("single-mode", "printed", "paper", "section", CHAIN)
    lines = [
        "| Θ | unstable: " + " / ".join(SHORT[k] for k in keys) + " | section-rigid vs chain "
        "(far / near) | paper v = 0 vs chain | paper 2+1 vs chain | seconds (diagrams) |",
        "|---|---|---|---|---|---|",
    ]
    for entry in report.thetas:
        models = entry.models
        fractions = " / ".join(f"{100 * models[k].unstable_fraction:.1f}" for k in keys)
        seconds = sum(m.seconds for m in models.values())
        lines.append(
            f"| {entry.theta_deg:g}° | {fractions} % | "
            f"{_agreement_cell(entry.agreement['section'])} | "
            f"{_agreement_cell(entry.agreement['paper'])} | "
            f"{_agreement_cell(entry.agreement['printed'])} | {seconds:.0f} |"
        )
    return lines


def _agreement_table(entry: ThetaCheck) -> list[str]:
    lines = [
        "| model | unstable | agree away from boundaries (points) | only model / only chain "
        "unstable, far | agree near boundaries (points) |",
        "|---|---|---|---|---|",
    ]
    for key in COMPARED:
        record = entry.agreement[key]
        far, near = record.far, record.near
        lines.append(
            f"| {entry.models[key].label} | {percent(record.model_unstable)} | "
            f"{percent(far.agreement)} ({far.points}) | {far.model_only} / "
            f"{far.reference_only} | {percent(near.agreement)} ({near.points}) |"
        )
    chain = entry.models[CHAIN]
    lines.append(f"| {chain.label} | {percent(chain.unstable_fraction)} | | | |")
    return lines


def _tongue_row(label: str, record: TongueAgreement) -> str:
    return (
        f"| {label} | {record.found} / {record.overlapped} of "
        f"{record.reference_tongues} | {record.model_tongues}, {record.spurious} | "
        f"{percent(record.far.agreement)} ({record.far.points}) | "
        f"{percent(record.near.agreement)} ({record.near.points}) |"
    )


def _thin_tongues(entry: ThetaCheck) -> list[str]:
    tongues = entry.thin_tongues
    if not tongues:
        return []
    chain = tongues[THIN_TONGUE_MODELS[0]]
    width = chain.width_cells
    widths = "–" if width.median is None else f"median {width.median:g}, at most {width.max}"
    lines = [
        f"Thin tongues (s > {chain.min_ratio:g}; the chain's are {widths} mesh cells wide "
        "in s): a tongue is a connected unstable region; the chain's tongue is found when "
        "the model's unstable points, widened by one cell, meet it (overlapping: unwidened); "
        "spurious: a model tongue no chain tongue meets.",
        "",
        "| model | chain tongues found / overlapping | model tongues, spurious | points agree, "
        "far | near |",
        "|---|---|---|---|---|",
    ]
    for key in THIN_TONGUE_MODELS:
        lines.append(_tongue_row(entry.models[key].label, tongues[key]))
    own = tongues["printed-vs-converged"]
    lines.append(_tongue_row("paper 2+1 against its own model at converged modes", own))
    return lines


def _regions(record: Regions, model: str, reference: str) -> list[str]:
    regions = record.regions
    lines = [
        f"- {agreement.describe_region(r, model, reference)}" for r in regions[:REGIONS_LISTED]
    ]
    rest = regions[REGIONS_LISTED:]
    if rest:
        lines.append(f"- {len(rest)} further regions of {sum(r.points for r in rest)} points")
    if record.small_regions:
        lines.append(
            f"- {record.small_regions} slivers of fewer than {agreement.MIN_REGION_POINTS} "
            f"points ({record.small_points} points in all), along tongue edges"
        )
    return lines or ["- none"]


def _scientific(value: float | None) -> str:
    return "–" if value is None else f"{value:.1e}"


def _spot_table(spot: SpotChecks) -> list[str]:
    lines = [
        "| N | points | max rel. error of max\\|μ\\| (all / resolved) | median | "
        "truncation alone, max | over 1e-3 (all / resolved) | verdicts agree (near boundary) | "
        "Magnus not converged |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for n, record in spot.by_segments.items():
        if not record.points:
            continue
        every, resolved = record.errors, record.resolved
        lines.append(
            f"| {n} | {record.points} | {every.max_relative_error:.1e} / "
            f"{_scientific(resolved.max_relative_error)} | "
            f"{every.median_relative_error:.1e} | {every.max_truncation_error:.1e} | "
            f"{every.over_tolerance} / {resolved.over_tolerance} | "
            f"{record.verdicts_agree} of {record.points} "
            f"({record.near_boundary_agree} of {record.near_boundary}) | "
            f"{record.unconverged_magnus} |"
        )
    if spot.stepped:
        lines += [
            "",
            "| Φ, s | MuJoCo time-stepped map at h ω_max = 1.5 / 0.75 / 0.375 | limit in h | "
            "continuous | difference | rollouts: growth per period | time-stepped: ln max\\|μ\\| |",
            "|---|---|---|---|---|---|---|",
        ]
        for p in spot.stepped:
            values = " / ".join(f"{v:.6f}" for v in p.stepped)
            lines.append(
                f"| {p.phi_deg:g}°, {p.s:.3f} | {values} | {p.stepped_limit:.6f} | "
                f"{p.continuous:.6f} | {p.stepped_limit_error:.1e} | "
                f"{p.rollout_growth:.6f} ± {p.rollout_uncertainty:.1e} | "
                f"{p.stepped_growth:.6f} |"
            )
    return lines


def _fliers(entry: ThetaCheck) -> list[str]:
    keys = (*COMPARED, CHAIN)
    lines = [
        "| flier | Φ, deg | s | points | unstable: " + " / ".join(SHORT[k] for k in keys) + " |",
        "|---|---|---|---|---|",
    ]
    for flier in entry.fliers:
        if not flier.points:
            continue
        phi, s = flier.phi_deg, flier.s
        cells = " / ".join(f"{100 * flier.unstable[k]:.0f}" for k in keys)
        lines.append(
            f"| {flier.name} | {phi[0]:g}–{phi[1]:g} | {s[0]:g}–{s[1]:g} | "
            f"{flier.points} | {cells} % |"
        )
    skipped = [f.name for f in entry.fliers if not f.points]
    if skipped:
        lines.append("")
        lines.append(f"Not judged (no s in the plotted range): {', '.join(skipped)}.")
    return lines


def _hawkmoth(entry: ThetaCheck) -> list[str]:
    hawkmoth = entry.hawkmoth
    if not hawkmoth:
        return []
    lines = ["| model | unstable in Manduca's box | max\\|μ\\| (min – max) |", "|---|---|---|"]
    for key, label in hawkmoth.models.items():
        verdict = hawkmoth.verdicts[key]
        low, high = verdict.max_multiplier
        lines.append(f"| {label} | {percent(verdict.unstable)} | {low:.4g} – {high:.4g} |")
    return lines


def _adaptive_note(report: PaperCheckReport) -> list[str]:
    """A paragraph on the chain's adaptive mesh, or nothing when every point was computed."""
    adaptive = report.settings.get("adaptive")
    if adaptive is None:
        return []
    computed = ", ".join(
        f"{percent(e.models[CHAIN].computed_fraction)} at Θ = {e.theta_deg:g}°"
        for e in report.thetas
    )
    return [
        "The chain diagrams are on an adaptive mesh (a coarse mesh of every "
        f"{adaptive['coarse_stride']} points first, refined within {adaptive['margin']} cells "
        "of a verdict change of the chain or of the modal oracle; "
        "docs/derivations/chain_diagrams.md, section 4): points computed "
        f"{computed}; the others carry their cell's verdict, and the spot checks sample "
        "computed points only.",
        "",
    ]


def _theta_section(entry: ThetaCheck) -> list[str]:
    """The report's section of one Theta."""
    theta = entry.theta_deg
    lines = [
        f"## Θ = {theta:g}°",
        "",
        f"![Θ = {theta:g}°](theta{theta:g}.png)",
        "",
        *_agreement_table(entry),
        "",
        "Mode convergence (verdicts at the converged modes against the check modes): "
        + "; ".join(
            f"{key} {percent(record.agreement)} of the mesh agree "
            f"({record.far.differ} far and {record.near.differ} near points differ)"
            for key, record in entry.mode_convergence.items()
        )
        + ".",
        "",
        *_thin_tongues(entry),
        "",
        "**Where the paper's verdict (2+1 modes as printed) is wrong**, against the chain:",
        "",
        *_regions(entry.paper_wrong, "paper", "chain"),
        "",
        "Why (the first change of model after which the verdict is the chain's for good; "
        "points far / near a boundary):",
        "",
        "| cause | far | near |",
        "|---|---|---|",
        *[f"| {cause} | {c.far} | {c.near} |" for cause, c in entry.paper_wrong_causes.items()],
        "",
        "The paper's v = 0 lag kinematics against the chain, like with like:",
        "",
        *_regions(entry.lag_kinematics, "paper v = 0", "chain"),
        "",
        "The section-rigid beam against the chain:",
        "",
        *_regions(entry.section_residual, "section-rigid", "chain"),
        "",
        "### Spot checks of the reduced chain diagrams against the whole chain",
        "",
        *_spot_table(entry.spot_checks),
        "",
        "### Table 1's fliers",
        "",
        *_fliers(entry),
        "",
    ]
    hawkmoth = _hawkmoth(entry)
    if hawkmoth:
        lines += ["### The hawkmoth example over Manduca's box", "", *hawkmoth, ""]
    return lines


def markdown(report: PaperCheckReport) -> str:
    """The whole summary.

    Parameters
    ----------
    report : PaperCheckReport
        validation.paper.check.run_paper_check's report.

    Returns
    -------
    str
    """
    settings = report.settings
    lines = [
        "# Paper check: the paper's diagrams against the section-rigid beam and the chain",
        "",
        f"Mesh {settings['grid']} × {settings['grid']} (0 ≤ Φ ≤ 180°, 0 ≤ s ≤ 4), Table 2 "
        f"wing; modal models converged at {settings['modes'][0]}+{settings['modes'][1]} "
        f"(checked at {settings['check_modes'][0]}+{settings['check_modes'][1]}); chain N = "
        f"{'/'.join(str(n) for n in settings['segments'])} extrapolated per point. Near a "
        "boundary: within one mesh cell of a verdict change in either diagram. The "
        "derivations and the discussion are in docs/derivations/where_the_paper_is_wrong.md.",
        "",
        *_adaptive_note(report),
        *summary_table(report),
        "",
    ]
    for entry in report.thetas:
        lines += _theta_section(entry)
    return "\n".join(lines)
