"""Figures of a paper check: per Theta the paper's, the section-rigid and the chain's diagrams,
their difference maps and why the paper's verdicts differ; the spot checks' errors."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np
from flapwing.validation import plotting
from flapwing.validation.paper import agreement
from flapwing.validation.paper.check import CAUSES, CHAIN, LADDER

DIFFERENCE_COLOURS = ("white", "0.8", "tab:red", "tab:blue")  # stable, both, model, chain
CAUSE_COLOURS = ("white", "tab:orange", "tab:purple", "tab:green", "black")


def _categorical(ax, diagram, codes, colours, labels):
    cmap = matplotlib.colors.ListedColormap(colours)
    ax.pcolormesh(
        diagram.flap_strokes_deg,
        diagram.ratios,
        codes,
        shading="nearest",
        cmap=cmap,
        vmin=-0.5,
        vmax=len(colours) - 0.5,
        rasterized=True,
    )
    plotting.style_axes(ax, diagram.flap_strokes_deg, diagram.ratios)
    handles = [
        matplotlib.patches.Patch(facecolor=c, edgecolor="0.3", label=label)
        for c, label in zip(colours[1:], labels)
    ]
    ax.legend(handles=handles, loc="upper right", fontsize=6, framealpha=0.9)


def draw_difference(ax, model, chain, name: str) -> None:
    """A model's verdicts against the chain's: where each alone is unstable.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    model, chain : StabilityDiagram
    name : str
        The model's short name for the key.
    """
    a, b = model.unstable, chain.unstable
    codes = np.where(a & b, 1, np.where(a, 2, np.where(b, 3, 0)))
    far = agreement.verdict_agreement(a, b).far.agreement
    _categorical(
        ax,
        chain,
        codes,
        DIFFERENCE_COLOURS,
        ("both unstable", f"{name} only", "chain only"),
    )
    ax.set_title(f"{name} vs chain: {100 * far:.2f} % agree away from boundaries", fontsize=8)


def draw_causes(ax, diagrams) -> None:
    """Where the paper's verdict (2 + 1 as printed) differs from the chain's, by cause.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    diagrams : dict of str to StabilityDiagram
    """
    cause = agreement.attribute_steps(
        [diagrams[k].unstable for k in LADDER], diagrams[CHAIN].unstable
    )
    codes = np.where(cause < 0, 0, cause)
    _categorical(ax, diagrams[CHAIN], codes, CAUSE_COLOURS, [CAUSES[k] for k in sorted(CAUSES)])
    ax.set_title("why the paper's verdict differs from the chain's", fontsize=8)


def theta_figure(theta: float, diagrams: dict, labels: dict, path: Path) -> None:
    """The figure of one Theta: four diagrams above, three differences and the causes below.

    Parameters
    ----------
    theta : float
    diagrams : dict of str to StabilityDiagram
    labels : dict of str to str
        Titles by model key.
    path : Path
        The PNG.
    """
    fig, axes = plotting.figure_grid(2, 4, width=3.6, height=3.2)
    for ax, key in zip(axes[0], ("printed", "paper", "section", CHAIN)):
        diagram = diagrams[key]
        plotting.draw_diagram(ax, diagram)
        ax.set_title(f"{labels[key]}\n{100 * diagram.unstable.mean():.1f} % unstable", fontsize=8)
    for ax, key, name in zip(
        axes[1], ("printed", "paper", "section"), ("paper 2+1", "paper v = 0", "section-rigid")
    ):
        draw_difference(ax, diagrams[key], diagrams[CHAIN], name)
    draw_causes(axes[1, 3], diagrams)
    fig.suptitle(f"Θ = {theta:g}°, Table 2 wing", fontsize=11)
    plotting.save_figure(fig, path)


def spot_figure(report, path: Path) -> None:
    """Relative error of the reduced diagrams' max|mu| against the whole chain, every Theta.

    Parameters
    ----------
    report : PaperCheckReport
        The paper check's report.
    path : Path
        The PNG.
    """
    fig, axes = plotting.figure_grid(1, 1, width=6.0, height=4.0)
    ax = axes[0, 0]
    markers = {20: "o", 40: "s", 80: "^"}
    for entry in report.thetas:
        points = entry.spot_checks.points
        for n in sorted({p.segments for p in points}):
            rows = [p for p in points if p.segments == n]
            ax.scatter(
                [p.whole_chain for p in rows],
                [max(p.relative_error, 1e-16) for p in rows],
                s=12,
                marker=markers.get(n, "x"),
                label=f"Θ = {entry.theta_deg:g}°, N = {n}",
                alpha=0.7,
            )
    ax.axhline(1e-3, color="k", linewidth=0.8, linestyle="--")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("max|μ| of the whole chain (continuous time)")
    ax.set_ylabel("relative error of the reduced diagram")
    ax.legend(fontsize=6, ncol=2)
    plotting.save_figure(fig, path)
