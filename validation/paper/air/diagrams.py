"""The panels of one wing and Theta: vacuum, zeta = 0.10, air, helium and the chain in air.

Every diagram is a file under OUT/<wing>/theta<T>/ (modal: ``<panel>.npz``, reused when its
inputs match, resumed from its checkpoint otherwise: validation.paper.check.modal_diagram;
the chain: the per-N files of ``chain-air/``, mjcf.diagrams.air), so a rerun computes only
what is missing. The chain folder is the one ``flapwing diagram --model chain --medium air
--wing FILE --out OUT/<wing>/theta<T>/chain-air`` writes, and its files are shared with it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from flapwing.mjcf.diagrams.air import compute_air_chain_diagram
from flapwing.modal.diagram import StabilityDiagram, paper_axes, run_locally
from flapwing.validation.paper.check import modal_diagram

from .wings import MEDIA, PAPER_ZETA, StudyWing

MODAL_PANELS = ("vacuum", "zeta", "air", "helium")
CHAIN_PANEL = "chain-air"
PANELS = (*MODAL_PANELS, CHAIN_PANEL)
LABELS = {
    "vacuum": "vacuum",
    "zeta": f"vacuum, ζ = {PAPER_ZETA:g} (Fig. 16)",
    "air": "air",
    "helium": "helium",
    CHAIN_PANEL: "chain in air, N extrapolated",
}


@dataclass(frozen=True)
class PanelSettings:
    """What the panels of one wing and Theta are computed on.

    Attributes
    ----------
    grid : int
        Mesh points per side (the paper's axes, modal.diagram.paper_axes).
    modes : (int, int)
        N_w, N_gamma of the modal panels.
    segments : tuple of int
        The chain's N ladder.
    """

    grid: int = 121
    modes: tuple = (12, 10)
    segments: tuple = (20, 40, 80)


def panel_folder(out: Path, wing: StudyWing, theta: float) -> Path:
    """OUT/<wing>/theta<T>.

    Parameters
    ----------
    out : Path
    wing : StudyWing
    theta : float
    """
    return Path(out) / wing.key / f"theta{theta:g}"


def modal_panel(
    name: str,
    wing: StudyWing,
    theta: float,
    settings: PanelSettings,
    out: Path,
    runner=run_locally,
    rows=None,
) -> StabilityDiagram:
    """One modal panel (MODAL_PANELS), reused or computed.

    Parameters
    ----------
    name : {"vacuum", "zeta", "air", "helium"}
    wing : StudyWing
    theta : float
        Theta, deg.
    settings : PanelSettings
    out : Path
        The study's folder.
    runner : callable
    rows : callable, optional
        ``rows(done, total)``.

    Returns
    -------
    StabilityDiagram
    """
    strokes, ratios = paper_axes(settings.grid)
    zeta = PAPER_ZETA if name == "zeta" else 0.0
    air = wing.air(MEDIA[name]) if name in MEDIA else None
    path = panel_folder(out, wing, theta) / f"{name}.npz"
    path.parent.mkdir(parents=True, exist_ok=True)
    return modal_diagram(
        path, wing.modal_wing(settings.modes, zeta), theta, strokes, ratios, runner, rows, air
    )


def chain_panel(
    wing: StudyWing,
    theta: float,
    settings: PanelSettings,
    out: Path,
    runner=run_locally,
    progress=None,
) -> StabilityDiagram:
    """The chain in air at the N ladder, extrapolated (mjcf.diagrams.air).

    Parameters
    ----------
    wing : StudyWing
    theta : float
    settings : PanelSettings
    out : Path
    runner : callable
    progress : callable, optional
        As for mjcf.diagrams.air.compute_air_chain_diagram.

    Returns
    -------
    StabilityDiagram
    """
    strokes, ratios = paper_axes(settings.grid)
    folder = panel_folder(out, wing, theta) / CHAIN_PANEL
    folder.mkdir(parents=True, exist_ok=True)
    return compute_air_chain_diagram(
        wing.chain_wing(),
        wing.fluid(),
        theta,
        settings.segments,
        folder,
        strokes,
        ratios,
        progress=progress,
        runner=runner,
    )


def panels(
    wing: StudyWing,
    theta: float,
    settings: PanelSettings,
    out: Path,
    runner=run_locally,
    say=None,
) -> dict[str, StabilityDiagram]:
    """Every panel of one wing and Theta, keyed by PANELS.

    Parameters
    ----------
    wing : StudyWing
    theta : float
    settings : PanelSettings
    out : Path
    runner : callable
    say : callable, optional
        ``say(message)`` before each panel.

    Returns
    -------
    dict of str to StabilityDiagram
    """
    result = {}
    for name in MODAL_PANELS:
        if say:
            say(f"{wing.key}, Theta = {theta:g} deg: modal {LABELS[name]}")
        result[name] = modal_panel(name, wing, theta, settings, out, runner)
    result[CHAIN_PANEL] = chain_panel(wing, theta, settings, out, runner, say)
    return result
