"""The mass ratio as an axis: a diagram over (s, mu) at one (Phi, Theta).

The aeroelastic mass ratio of the root section, mu = m_0 / (pi rho b_0^2) with b_0 = c_0/2,
is mu = 4 / (pi rho-hat c-hat_0^2) (docs/derivations/air.md section 1.2); for a fixed wing it
does not depend on s, so each row of constant mu is one modal column in air
(modal.diagram.compute_diagram at that rho-hat). The rows run from MU_RANGE[1] (nearly vacuum)
to MU_RANGE[0] (denser than water) on a logarithmic scale; the vacuum row is computed as
well. The chain in air checks it on a coarser sub-mesh (mjcf.diagrams.air per mu).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from flapwing.mjcf.chain.fluid import ChainFluid
from flapwing.mjcf.diagrams.air import compute_air_chain_diagram
from flapwing.modal.air.stiffness import AirCondition
from flapwing.modal.definition.conditions import INSTABILITY_EPSILON
from flapwing.modal.definition.medium import AIR, HELIUM, WATER
from flapwing.modal.diagram import StabilityDiagram, compute_diagram
from flapwing.modal.results import write_npz_atomic

from .wings import StudyWing

MU_RANGE = (1e-3, 1e4)  # water is mu = 6.4e-3 for Table 2 at its physical size, air 5.2
MEDIA = (AIR, HELIUM, WATER)


@dataclass(frozen=True)
class MassRatioSettings:
    """The (s, mu) mesh and the point it is taken at.

    Attributes
    ----------
    flap_stroke_deg, feather_stroke_deg : float
        Phi and Theta (default 120 deg each).
    ratios : int
        Points in s over [0, 4].
    mass_ratios : int
        Points in mu over MU_RANGE, logarithmic.
    chain_ratios, chain_mass_ratios : int
        The chain's sub-mesh (every k-th point of each axis, the ends included).
    modes : (int, int)
    segments : tuple of int
    """

    flap_stroke_deg: float = 120.0
    feather_stroke_deg: float = 120.0
    ratios: int = 121
    mass_ratios: int = 121
    chain_ratios: int = 31
    chain_mass_ratios: int = 31
    modes: tuple = (12, 10)
    segments: tuple = (20, 40, 80)

    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """(s, mu) of the modal mesh."""
        return (
            np.linspace(0.0, 4.0, self.ratios),
            np.geomspace(MU_RANGE[0], MU_RANGE[1], self.mass_ratios),
        )

    def chain_axes(self) -> tuple[np.ndarray, np.ndarray]:
        """(s, mu) of the chain's sub-mesh (s > 0: a chain needs stiffness)."""
        ratios, mass_ratios = self.axes()
        return (
            _every(ratios, self.chain_ratios)[1:],
            _every(mass_ratios, self.chain_mass_ratios),
        )


@dataclass(frozen=True)
class MassRatioDiagram:
    """max|mu| over (mass ratio rows, s columns) at one (Phi, Theta).

    Attributes
    ----------
    ratios : ndarray
        s, the columns.
    mass_ratios : ndarray
        mu, the rows (ascending).
    max_multiplier : ndarray, shape (mass_ratios, ratios)
    vacuum : ndarray or None
        The vacuum row (modal), None for the chain.
    resolved : ndarray of bool or None
        The chain's resolved mask (mjcf.diagrams.ladder), None for the modal model.
    """

    ratios: np.ndarray
    mass_ratios: np.ndarray
    max_multiplier: np.ndarray
    vacuum: np.ndarray | None = None
    resolved: np.ndarray | None = None

    @property
    def unstable(self) -> np.ndarray:
        """Eq. (43)'s verdict, max|mu| > 1 + epsilon."""
        return self.max_multiplier > 1.0 + INSTABILITY_EPSILON


def _every(axis: np.ndarray, count: int) -> np.ndarray:
    step = (axis.size - 1) // (count - 1)
    return axis[::step][:count]


def density_ratio(wing: StudyWing, mass_ratio: float) -> float:
    """rho-hat of a root mass ratio mu: 4 / (pi mu c-hat_0^2).

    Parameters
    ----------
    wing : StudyWing
    mass_ratio : float

    Returns
    -------
    float
    """
    chord = float(wing.chain_wing().chord(np.array([0.0]))[0])
    return 4.0 / (math.pi * mass_ratio * chord**2)


def modal_mass_ratio_diagram(
    wing: StudyWing, settings: MassRatioSettings, path: Path
) -> MassRatioDiagram:
    """The modal model's (s, mu) diagram and its vacuum row; kept at ``path``.

    Parameters
    ----------
    wing : StudyWing
    settings : MassRatioSettings
    path : Path
        An .npz (reused when its axes, point and modes match).

    Returns
    -------
    MassRatioDiagram
    """
    ratios, mass_ratios = settings.axes()
    stamp = np.array([settings.flap_stroke_deg, settings.feather_stroke_deg, *settings.modes])
    if path.exists():
        with np.load(path) as data:
            if (
                np.array_equal(data["stamp"], stamp)
                and np.array_equal(data["ratios"], ratios)
                and np.array_equal(data["mass_ratios"], mass_ratios)
            ):
                return MassRatioDiagram(
                    ratios=ratios,
                    mass_ratios=mass_ratios,
                    max_multiplier=data["max_multiplier"],
                    vacuum=data["vacuum"],
                )
    modal = wing.modal_wing(settings.modes)
    values = np.array(
        [
            _modal_line(modal, settings, ratios, AirCondition(density_ratio(wing, mu)))
            for mu in mass_ratios
        ]
    )
    diagram = MassRatioDiagram(
        ratios=ratios,
        mass_ratios=mass_ratios,
        max_multiplier=values,
        vacuum=_modal_line(modal, settings, ratios, None),
    )
    write_npz_atomic(
        path,
        stamp=stamp,
        ratios=ratios,
        mass_ratios=mass_ratios,
        max_multiplier=diagram.max_multiplier,
        vacuum=diagram.vacuum,
    )
    return diagram


def _modal_line(modal, settings: MassRatioSettings, ratios: np.ndarray, air) -> np.ndarray:
    """max|mu| along s at the settings' (Phi, Theta): one column of modal.diagram."""
    column = np.array([settings.flap_stroke_deg])
    diagram = compute_diagram(modal, settings.feather_stroke_deg, column, ratios, air=air)
    return diagram.max_multiplier[:, 0]


def chain_mass_ratio_diagram(
    wing: StudyWing, settings: MassRatioSettings, out: Path
) -> MassRatioDiagram:
    """The chain in a fluid at the N ladder on the sub-mesh, extrapolated in N.

    Each mu is one chain diagram of one column (Phi) over the sub-mesh's s, kept in
    out/mu<mu>/ (mjcf.diagrams.air's per-N files, reused on a rerun).

    Parameters
    ----------
    wing : StudyWing
    settings : MassRatioSettings
    out : Path

    Returns
    -------
    MassRatioDiagram
        With ``resolved``, without ``vacuum``.
    """
    ratios, mass_ratios = settings.chain_axes()
    values, resolved = [], []
    for mu in mass_ratios:
        diagram: StabilityDiagram = compute_air_chain_diagram(
            wing.chain_wing(),
            ChainFluid(density_ratio(wing, mu)),
            settings.feather_stroke_deg,
            settings.segments,
            Path(out) / f"mu{mu:.6g}",
            np.array([settings.flap_stroke_deg]),
            ratios,
        )
        values.append(diagram.max_multiplier[:, 0])
        resolved.append(diagram.arrays["resolved"][:, 0])
    return MassRatioDiagram(
        ratios=ratios,
        mass_ratios=mass_ratios,
        max_multiplier=np.array(values),
        resolved=np.array(resolved),
    )


def media_mass_ratios(wing: StudyWing) -> dict[str, float]:
    """mu of the wing at its physical size in air, helium and water.

    Parameters
    ----------
    wing : StudyWing

    Returns
    -------
    dict of str to float
    """
    return {medium.name: wing.physical.mass_ratio(medium) for medium in MEDIA}
