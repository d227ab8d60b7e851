"""Matplotlib drawing in the paper's style: diagrams (unstable shaded), boundaries, responses.

:func:`plot_diagram` is the one-call entry point of the Python API; the ``draw_*`` functions
draw onto given axes. The backend is matplotlib's own choice (the ``flapwing`` command sets
Agg, since it only writes files).
"""

from __future__ import annotations

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from flapwing.modal.definition.fliers import TABLE_1
from flapwing.modal.diagram import StabilityDiagram
from flapwing.modal.response import TimeResponse

__all__ = [
    "draw_boundaries",
    "draw_diagram",
    "draw_fliers",
    "draw_response",
    "figure_grid",
    "plot_diagram",
    "save_figure",
    "shade_unstable",
    "style_axes",
]

UNSTABLE_GRAY = "0.6"
STROKE_LABEL = r"$\Phi$, deg"
RATIO_LABEL = r"$\omega_{w1}/\omega$"


def shade_unstable(ax, flap_strokes_deg, ratios, unstable, color=UNSTABLE_GRAY):
    """Unstable points shaded, stable left white, on (Phi, s) axes.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    flap_strokes_deg : ndarray, shape (m,)
        Phi of the columns, in degrees, ascending.
    ratios : ndarray, shape (k,)
        s of the rows, ascending.
    unstable : ndarray of bool, shape (k, m)
        The verdicts.
    color : str, optional
        The shade (default gray 0.6).
    """
    image = np.where(unstable, 1.0, np.nan)
    ax.pcolormesh(
        flap_strokes_deg,
        ratios,
        image,
        shading="nearest",
        cmap=matplotlib.colors.ListedColormap([color]),
        vmin=0.0,
        vmax=1.0,
        rasterized=True,
    )
    style_axes(ax, flap_strokes_deg, ratios)


def style_axes(ax, flap_strokes_deg, ratios):
    """Limits and labels of (Phi, s) axes; ticks every 30 deg when Phi ends at 180.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    flap_strokes_deg : ndarray
        Phi, in degrees, ascending: its ends set the x limits.
    ratios : ndarray
        s, ascending: its ends set the y limits.
    """
    ax.set_xlim(flap_strokes_deg[0], flap_strokes_deg[-1])
    ax.set_ylim(ratios[0], ratios[-1])
    ax.set_xlabel(STROKE_LABEL)
    ax.set_ylabel(RATIO_LABEL)
    if flap_strokes_deg[-1] == 180.0:
        ax.set_xticks(np.arange(0, 181, 30))


def draw_diagram(ax, diagram: StabilityDiagram, title: str | None = None):
    """A stability diagram in the paper's style (unstable shaded).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    diagram : StabilityDiagram
    title : str, optional
    """
    shade_unstable(ax, diagram.flap_strokes_deg, diagram.ratios, diagram.unstable)
    if title:
        ax.set_title(title, fontsize=10)


def plot_diagram(
    diagram: StabilityDiagram, ax=None, title: str | None = None, fliers: bool = False
):
    """Draw a stability diagram in the paper's style: unstable shaded on (Phi, s) axes.

    Parameters
    ----------
    diagram : StabilityDiagram
        From ``flapwing.modal.compute_diagram`` or ``flapwing.mjcf.compute_chain_diagram``.
    ax : matplotlib.axes.Axes, optional
        Where to draw; default a new figure of one panel.
    title : str, optional
    fliers : bool, optional
        Overlay Table 1's fliers and mechanisms (default False).

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(4.5, 4.0), constrained_layout=True)
    draw_diagram(ax, diagram, title)
    if fliers:
        draw_fliers(ax, max_ratio=float(diagram.ratios[-1]))
    return ax


def draw_boundaries(ax, flap_strokes_deg, curves: dict[str, np.ndarray], color="k", linewidth=0.8):
    """Boundary curves s(Phi), e.g. ``MathieuReduction.boundaries`` (NaN gaps not drawn).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    flap_strokes_deg : ndarray
        Phi, in degrees.
    curves : dict of str to ndarray
        s on each boundary at each stroke.
    color : str, optional
        Line colour (default black).
    linewidth : float, optional
        Default 0.8.
    """
    for curve in curves.values():
        ax.plot(flap_strokes_deg, curve, color=color, linewidth=linewidth)


def draw_fliers(ax, fliers=TABLE_1, max_ratio: float = 4.0):
    """Table 1 on the (Phi, s) plane: boxes where both are known, bands where only Phi is.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    fliers : sequence of Flier, optional
        Default ``TABLE_1``.
    max_ratio : float, optional
        The top of the s axis: open ranges (">> 1") are drawn up to it (default 4).
    """
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for index, flier in enumerate(fliers):
        color = colors[index % len(colors)]
        low, high = flier.flap_stroke_deg
        high = min(high, 180.0)
        if flier.cantilever_frequency_ratio is None:
            ax.plot(
                [low, high],
                [0.03 + 0.05 * index] * 2,
                color=color,
                linewidth=3,
                solid_capstyle="butt",
                label=f"{flier.name} (Φ only)",
            )
            continue
        s_low, s_high = flier.cantilever_frequency_ratio
        s_high = max_ratio if s_high is None else min(s_high, max_ratio)
        s_low = min(s_low, max_ratio - 0.08)
        if low == high and s_low == s_high:
            ax.plot(low, s_low, "o", color=color, label=flier.name)
        else:
            width = max(high - low, 1.5)
            ax.add_patch(
                matplotlib.patches.Rectangle(
                    (low - (width - (high - low)) / 2, s_low),
                    width,
                    max(s_high - s_low, 0.08),
                    fill=False,
                    edgecolor=color,
                    linewidth=1.5,
                    label=flier.name,
                )
            )
    ax.legend(fontsize=6, loc="upper left", framealpha=0.85)


def draw_response(ax, response: TimeResponse, show_torsion: bool = True, title: str | None = None):
    """Tip w-hat (black) and gamma-hat (gray) against flap periods; upstrokes shaded.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    response : TimeResponse
    show_torsion : bool, optional
        Draw gamma-hat too, when the response has more than one mode and any torsion
        (default True).
    title : str, optional
    """
    periods = response.tau / (2.0 * np.pi)
    for start, end, kind in response.stroke_bands():
        if kind == "up":
            ax.axvspan(start / (2 * np.pi), end / (2 * np.pi), color="0.88", linewidth=0)
    ax.plot(periods, response.tip_bending, color="k", linewidth=0.9, label=r"$\hat w$ tip")
    if show_torsion and np.any(response.tip_torsion):
        ax.plot(
            periods, response.tip_torsion, color="0.5", linewidth=0.9, label=r"$\hat\gamma$ tip"
        )
    ax.set_xlim(periods[0], periods[-1])
    ax.set_xlabel("flap periods")
    if title:
        ax.set_title(title, fontsize=9)


def figure_grid(rows: int, columns: int, width: float = 3.3, height: float = 3.0):
    """A figure with a rows x columns grid of axes, constrained layout.

    Parameters
    ----------
    rows, columns : int
    width, height : float, optional
        Size of one panel, in inches (default 3.3 x 3.0).

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : ndarray of Axes, shape (rows, columns)
        Always two-dimensional.
    """
    fig, axes = plt.subplots(
        rows,
        columns,
        figsize=(width * columns, height * rows),
        squeeze=False,
        constrained_layout=True,
    )
    return fig, axes


def save_figure(fig, path) -> None:
    """Write the figure as a PNG atomically (modal.results.write_atomic) and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Closed afterwards, even if writing fails.
    path : str or Path
        The PNG file (130 dpi).
    """
    from flapwing.modal.results import write_atomic

    try:
        write_atomic(path, lambda stream: fig.savefig(stream, format="png", dpi=130))
    finally:
        plt.close(fig)


def plot_amplitude_map(
    path, flap_strokes_deg, ratios, growth, saturation_percent, hatched, titles
) -> None:
    """A finite-amplitude map beside its linear diagram (docs/derivations/finite_amplitude.md,
    4): left the growth ln max|mu| per period where the chain is linearly unstable, right the
    saturation amplitude, with the points that break the wing hatched.

    Parameters
    ----------
    path : str or Path
        The PNG file.
    flap_strokes_deg, ratios : ndarray
        Phi (deg, columns) and s (rows).
    growth : ndarray, shape (rows, columns)
        ln max|mu| where linearly unstable, NaN elsewhere.
    saturation_percent : ndarray, shape (rows, columns)
        The saturation tip deflection in % of span where the point saturates, NaN elsewhere.
    hatched : dict of str to ndarray of bool
        A matplotlib hatch pattern ("////") and the points it marks.
    titles : tuple of str
        The two panels' titles.
    """
    import matplotlib.colors as colors

    fig, axes = figure_grid(1, 2, width=4.2, height=3.6)
    top = np.nanmax(growth) if np.isfinite(growth).any() else 10.0
    panels = (
        (np.maximum(growth, 1e-4), colors.LogNorm(1e-4, max(10.0, top)), "Greys",
         "ln max|μ| per flap period"),
        (np.clip(saturation_percent, 0.1, 100.0), colors.LogNorm(0.1, 100.0), "viridis",
         "saturation: tip deflection, % of span"),
    )  # fmt: skip
    for ax, (values, norm, cmap, label), title in zip(axes[0], panels, titles):
        image = ax.pcolormesh(
            flap_strokes_deg, ratios, values, shading="nearest", norm=norm, cmap=cmap,
            rasterized=True,
        )  # fmt: skip
        fig.colorbar(image, ax=ax, label=label)
        style_axes(ax, flap_strokes_deg, ratios)
        ax.set_title(title, fontsize=9)
    for style, mask in hatched.items():
        if mask.any():
            axes[0, 1].contourf(
                flap_strokes_deg, ratios, mask.astype(float), levels=[0.5, 1.5],
                colors="none", hatches=[style],
            )  # fmt: skip
    save_figure(fig, path)
