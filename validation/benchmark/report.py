"""The Markdown tables of ``flapwing benchmark`` (for the README), from its report."""

from __future__ import annotations

from flapwing.validation.benchmark.records import (
    BenchmarkCase,
    ModalBenchmark,
    SplittingTiming,
    VerdictComparison,
)

CLASSES = ("random", "thin tongue", "thin-tongue neighbours")


def _seconds(value: float) -> str:
    if value >= 3600:
        return f"{value:,.0f} s ({value / 3600:.1f} h)"
    if value >= 100:
        return f"{value:,.0f} s"
    return f"{value:.1f} s" if value >= 1 else f"{value:.2f} s"


def _error(value) -> str:
    return "–" if value is None else f"{value:.1e}"


def _load(timing) -> str:
    return f"{timing.load_before[0]:.1f}→{timing.load_after[0]:.1f}"


def _modes(case: BenchmarkCase) -> str:
    return f"{case.modes[0]} + {case.modes[1]}"


def _splitting_cell(split: SplittingTiming) -> str:
    if not split.extrapolated:
        return f"{_seconds(split.seconds)} (whole mesh)"
    return (
        f"{_seconds(split.mesh_seconds)} (extrapolated: {split.columns} columns, "
        f"{split.points:,} points, {_seconds(split.seconds)})"
    )


def _timing_row(case: BenchmarkCase) -> str:
    adiabatic, split, ivp = case.adiabatic, case.splitting, case.solve_ivp
    cold, warm = adiabatic.cold, adiabatic.warm
    cells = [
        _modes(case),
        f"{_seconds(cold.seconds)} / {_seconds(warm.seconds)}",
        _seconds(warm.sweep_seconds),
        f"{cold.peak_rss_mb:.0f} / {warm.peak_rss_mb:.0f} MB",
        _splitting_cell(split),
        f"{_seconds(ivp.mesh_seconds)} (extrapolated: {ivp.points} points, 1 process)",
        f"{split.mesh_seconds / warm.sweep_seconds:,.1f}× / "
        f"{ivp.mesh_seconds / warm.seconds:,.0f}×",
        f"{_load(cold)}, {_load(warm)} / {_load(split)} / {_load(ivp)}",
    ]
    return "| " + " | ".join(cells) + " |"


def _verdict_cell(comparison: VerdictComparison) -> str:
    return f"{comparison.agree}/{comparison.points} ({comparison.unstable} unstable)"


def _verdict_row(case: BenchmarkCase) -> str:
    classes = case.dop853.classes
    cells = [_modes(case)]
    for name in CLASSES:
        both = classes[name]
        cells.append(f"{_verdict_cell(both.adiabatic)} / {both.splitting.mismatches}")
    errors = [classes[name].adiabatic.max_relative_error_unstable for name in CLASSES]
    errors = [e for e in errors if e is not None]
    excess = [classes[name].adiabatic.max_excess_stable for name in CLASSES]
    excess = [e for e in excess if e is not None]
    against = case.splitting.against_adiabatic
    cells += [
        _error(max(errors) if errors else None),
        _error(max(excess) if excess else None),
        f"{against.agree:,}/{against.points:,}, {_error(against.max_relative_error_unstable)}",
    ]
    return "| " + " | ".join(cells) + " |"


def _notes(report: ModalBenchmark) -> list[str]:
    lines = []
    for case in report.cases:
        references = case.dop853.references
        mean = references.mean_seconds_per_point
        cost = f", {mean:.2f} s per point and process" if mean is not None else ""
        lines.append(
            f"* {_modes(case)}: {case.dop853.thin_tongue_points_in_diagram:,} thin-tongue "
            f"points in the diagram; DOP853 references: {references.computed} computed in this "
            f"run ({_seconds(references.wall_seconds)} on {references.processes} "
            f"processes{cost}), {references.reused} reused; "
            f"{case.adiabatic.unstable_fraction * 100:.2f} % of the mesh unstable, "
            f"mean {case.adiabatic.mean_steps_per_period_of_K:.1f} steps per period of K."
        )
    return lines


def markdown_report(report: ModalBenchmark) -> str:
    """The README tables: timings, then verdicts, with how each number was measured.

    Parameters
    ----------
    report : ModalBenchmark
        As returned by ``validation.benchmark.modal.run_benchmark``.

    Returns
    -------
    str
        Markdown.
    """
    grid = report.grid
    lines = [
        "# Benchmark: stability diagrams",
        "",
        f"{grid} × {grid} diagrams, Θ = {report.theta_deg:g}°, {report.wing}, "
        f"{report.machine['cpus']} cores, one `flapwing benchmark` run "
        f"(load average at start {report.load_at_start[0]:.2f}).",
        "",
        "| modes | adiabatic (default): whole `flapwing diagram` process, cold / warm cache "
        "| its sweep (warm) | peak RSS cold / warm | splitting (previous kernel), mesh "
        "| plain solve_ivp loop, mesh | speed-up: sweep vs splitting / warm process vs solve_ivp "
        "| load (1 min): processes / splitting / solve_ivp |",
        "|---|---|---|---|---|---|---|---|",
        *(_timing_row(case) for case in report.cases),
        "",
        "| modes | DOP853 1e-12 verdicts, adiabatic (splitting mismatches): random "
        "| thin tongues | their s-neighbours | max rel. error of max\\|μ\\| (adiabatic, "
        "unstable) | max (max\\|μ\\| − 1) at stable points | adiabatic vs splitting on the "
        "timed points: verdicts, max rel. difference |",
        "|---|---|---|---|---|---|---|",
        *(_verdict_row(case) for case in report.cases),
        "",
        "The splitting's mesh time is measured on a seeded stratified sample of whole "
        "s-columns (one random Φ column per equal band) and scaled by the column count where "
        "marked; the solve_ivp loop (DOP853, rtol 1e-10, full 2π, no symmetry) is timed on "
        "seeded random points in one process and scaled to the mesh (on two processes it "
        "would take half). Thin tongues: points of the adiabatic diagram that are unstable "
        "with both s-neighbours stable (a seeded subset). The references integrate the "
        "period of K (π; Q₂π = Q_π²) at rtol = atol = 1e-12.",
        "",
        *_notes(report),
    ]
    return "\n".join(lines) + "\n"
