"""Figures of a validation report: the modal diagram with MuJoCo verdicts, scatter, convergence."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from flapwing.modal.solvers.multipliers import is_unstable
from flapwing.validation import plotting
from flapwing.validation.crosscheck.records import CaseReport


def overlay(out: Path, report: CaseReport) -> str:
    """The like-with-like modal diagram with the chain's verdicts on the grid points.

    Parameters
    ----------
    out : Path
        The report folder.
    report : CaseReport
        A case with a grid.

    Returns
    -------
    str
        The PNG's file name, ``overlay_<case>.png``.
    """
    grid = report.grid
    fig, axes = plotting.figure_grid(1, 1, width=5.5, height=4.5)
    ax = axes[0, 0]
    plotting.draw_diagram(
        ax, grid.diagram, f"{report.case}: modal diagram, MuJoCo verdicts (N = {grid.segments})"
    )
    for point in grid.points:
        unstable = is_unstable(point.chain)
        ax.plot(
            point.flap_stroke_deg,
            point.ratio,
            "x" if unstable else "o",
            color="tab:red" if unstable else "tab:blue",
            markersize=8,
            markerfacecolor="none",
        )
    ax.plot([], [], "x", color="tab:red", label="MuJoCo unstable")
    ax.plot([], [], "o", color="tab:blue", markerfacecolor="none", label="MuJoCo stable")
    ax.legend(fontsize=7, loc="upper right")
    name = f"overlay_{report.case}.png"
    plotting.save_figure(fig, out / name)
    return name


def scatter_and_convergence(out: Path, reports: list) -> str:
    """ln max|mu| chain against modal, and |chain/modal - 1| against N with order guides.

    Parameters
    ----------
    out : Path
        The report folder.
    reports : list of CaseReport

    Returns
    -------
    str
        The PNG's file name, ``scatter_convergence.png``.
    """
    fig, axes = plotting.figure_grid(1, 2, width=4.6, height=4.2)
    scatter, convergence = axes[0, 0], axes[0, 1]
    for report in reports:
        for point in report.points:
            modal = point.modal_value(report.like_with_like).max_multiplier
            label = f"{report.case} Φ={point.flap_stroke_deg:g}, s={point.ratio:g}"
            scatter.plot(
                math.log(modal), math.log(max(point.chain_extrapolated, 1e-300)), "o", label=label
            )
            counts = [int(n) for n in point.chain]
            errors = [abs(v / modal - 1.0) for v in point.chain.values()]
            convergence.loglog(counts, np.maximum(errors, 1e-8), "o-", label=label)
        for row in report.grid.points if report.grid else ():
            scatter.plot(math.log(row.modal), math.log(row.chain), ".", color="0.5")
    top = max(scatter.get_xlim()[1], scatter.get_ylim()[1])
    scatter.plot([0, top], [0, top], "k--", linewidth=0.8)
    scatter.set(
        xlabel="modal ln max|μ| (like with like)",
        ylabel="MuJoCo ln max|μ| (extrapolated; grid: N = 8)",
    )
    counts = sorted({int(n) for report in reports for point in report.points for n in point.chain})
    if len(counts) > 1:  # guides: first and second order in N, from the top left
        top_error = convergence.get_ylim()[1] / 2
        for order, style in ((1, ":"), (2, "--")):
            convergence.loglog(
                counts,
                [top_error * (counts[0] / n) ** order for n in counts],
                style,
                color="0.4",
                linewidth=0.8,
                label=f"order {order}",
            )
    convergence.set(xlabel="segments N", ylabel="|max|μ|_chain / modal - 1|")
    scatter.legend(fontsize=6)
    convergence.legend(fontsize=6)
    name = "scatter_convergence.png"
    plotting.save_figure(fig, out / name)
    return name


def all_figures(out: Path, reports: list) -> list:
    """Every figure of a report: an overlay per case with a grid, then the scatter.

    Parameters
    ----------
    out : Path
        The report folder.
    reports : list of CaseReport

    Returns
    -------
    list of str
        The PNG file names written.
    """
    return [overlay(out, report) for report in reports if report.grid] + [
        scatter_and_convergence(out, reports)
    ]
