"""Figures of the air study: the panels side by side, modal against chain in air, mu axis."""

from __future__ import annotations

import matplotlib
import numpy as np
from flapwing.modal.definition.fliers import TABLE_1
from flapwing.validation import plotting
from flapwing.validation.paper.check_figures import draw_difference

from .diagrams import CHAIN_PANEL, LABELS, PANELS


def panels_figure(diagrams: dict, title: str, path) -> None:
    """The five panels of one wing and Theta and the modal-air against chain-air map.

    Parameters
    ----------
    diagrams : dict of str to StabilityDiagram
        Keyed by diagrams.PANELS.
    title : str
    path : path
        The PNG.
    """
    fig, axes = plotting.figure_grid(2, 3, width=3.6, height=3.0)
    flat = axes.ravel()
    for ax, name in zip(flat, PANELS):
        diagram = diagrams[name]
        plotting.draw_diagram(
            ax, diagram, f"{LABELS[name]}:\n{100 * diagram.unstable.mean():.1f} % unstable"
        )
    draw_difference(flat[len(PANELS)], diagrams["air"], diagrams[CHAIN_PANEL], "modal in air")
    fig.suptitle(title, fontsize=10)
    plotting.save_figure(fig, path)


def mass_ratio_figure(modal, chain, markers: dict, title: str, path) -> None:
    """Unstable points over (s, mu), the chain's verdicts on its sub-mesh, and the markers.

    Parameters
    ----------
    modal : MassRatioDiagram
        mass_ratio.modal_mass_ratio_diagram's.
    chain : MassRatioDiagram or None
        mass_ratio.chain_mass_ratio_diagram's.
    markers : dict
        ``media`` (medium name to mu: dashed lines), ``points`` (label to (s, mu): stars)
        and ``bands`` (label to (s_low, s_high): Table 1's s ranges, drawn as bars along the
        bottom, off the mu axis: Table 1 gives no mass ratio).
    title : str
    path : path
        The PNG.
    """
    fig, axes = plotting.figure_grid(1, 1, width=6.4, height=4.8)
    ax = axes[0, 0]
    ax.pcolormesh(
        modal.ratios,
        modal.mass_ratios,
        np.where(modal.unstable, 1.0, np.nan),
        shading="nearest",
        cmap=matplotlib.colors.ListedColormap([plotting.UNSTABLE_GRAY]),
        vmin=0.0,
        vmax=1.0,
        rasterized=True,
    )
    if chain is not None:
        s, mu = np.meshgrid(chain.ratios, chain.mass_ratios)
        ax.scatter(s[chain.unstable], mu[chain.unstable], s=6, c="tab:red", label="chain unstable")
        ax.scatter(s[~chain.unstable], mu[~chain.unstable], s=3, c="tab:blue", label="chain stable")
    _draw_markers(ax, markers)
    ax.set_yscale("log")
    ax.set_xlim(modal.ratios[0], modal.ratios[-1])
    ax.set_ylim(modal.mass_ratios[0], modal.mass_ratios[-1])
    ax.set_xlabel(plotting.RATIO_LABEL)
    ax.set_ylabel(r"mass ratio $\mu = m_0/(\pi\rho b_0^2)$")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="lower right", fontsize=7, framealpha=0.9)
    plotting.save_figure(fig, path)


def _draw_markers(ax, markers: dict) -> None:
    for name, mu in markers["media"].items():
        ax.axhline(mu, color="k", linestyle="--", linewidth=0.7)
        ax.annotate(name, (0.05, mu), fontsize=7, va="bottom")
    along = ax.get_xaxis_transform()  # x in data, y in axes fraction: Table 1 has no mu
    for k, (label, (low, high)) in enumerate(markers["bands"].items()):
        height = 0.03 + 0.06 * k
        ax.plot([low, high], [height, height], transform=along, color=f"C{k + 2}", linewidth=4)
        ax.annotate(label, (low, height + 0.012), xycoords=along, fontsize=6)
    for label, (s, mu) in markers["points"].items():
        ax.plot([s], [mu], marker="*", color="gold", markeredgecolor="k", markersize=10)
        ax.annotate(label, (s, mu), fontsize=7, xytext=(4, 4), textcoords="offset points")


def study_markers(key: str, media: dict) -> dict:
    """The markers of one wing's (s, mu) figure.

    The wing itself at its operating s and its mass ratio in air (a star); the media's mass
    ratios (dashed lines); Table 1's fliers with a finite range of s as bars along the bottom
    (Table 1 gives no mass ratio), labelled with their Phi (the figure is at 120 deg).

    Parameters
    ----------
    key : str
        The wing's key in wings.WINGS.
    media : dict of str to float
        mass_ratio.media_mass_ratios of the wing.

    Returns
    -------
    dict
        As :func:`mass_ratio_figure` takes.
    """
    from .wings import WINGS

    wing = WINGS[key]
    ratio = wing.physical.cantilever_frequency_ratio()
    bands = {}
    for flier in TABLE_1:
        span = flier.cantilever_frequency_ratio
        if span is None or span[1] is None:
            continue
        low, high = flier.flap_stroke_deg
        phi = f"{low:g}" if low == high else f"{low:g}–{high:g}"
        bands[f"{flier.name} (Table 1, Φ = {phi}°)"] = (span[0], max(span[1], span[0] + 0.03))
    return {
        "media": media,
        "points": {f"{wing.label} in air, s = {ratio:.2f}": (ratio, media["air"])},
        "bands": bands,
    }
