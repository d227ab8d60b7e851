"""Which tongues survive air, by family: bending, torsion or coupled.

A tongue is an 8-connected region of unstable points of the vacuum diagram. Its family is
that of the critical Floquet vector at its most unstable point of resolved growth (max|mu|
at most RESOLVED_MAX_MULTIPLIER) with s > 0, else its most unstable point: modal.classification's
mass-weighted torsion share (above 0.8 torsion, below 0.2 bending, coupled between). What a
medium leaves of a tongue is the fraction of its points that the medium's diagram still calls
unstable; instabilities a medium creates outside every vacuum tongue are counted apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from flapwing.modal.classification import instability_kind
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.wing import WingDefinition
from flapwing.modal.diagram import StabilityDiagram
from flapwing.modal.floquet import floquet
from flapwing.modal.solvers.resolution import RESOLVED_MAX_MULTIPLIER
from scipy import ndimage

FAMILIES = ("bending", "torsion", "coupled")


@dataclass(frozen=True)
class Tongue:
    """One unstable region of the vacuum diagram.

    Attributes
    ----------
    points : int
        Mesh points in it.
    flap_stroke_deg, ratio : (float, float)
        Its extent in Phi (deg) and s.
    peak : (float, float, float)
        (Phi, s, max|mu|) of the point classified.
    family : str
        One of FAMILIES.
    surviving : dict of str to float
        Per medium, the fraction of its points unstable there.
    """

    points: int
    flap_stroke_deg: tuple[float, float]
    ratio: tuple[float, float]
    peak: tuple[float, float, float]
    family: str
    surviving: dict[str, float]


@dataclass(frozen=True)
class FamilyShare:
    """The vacuum tongues of one family and what each medium leaves of them.

    Attributes
    ----------
    tongues : int
    vacuum_fraction : float
        Their points, as a fraction of the mesh.
    surviving : dict of str to float or None
        Per panel, the fraction of the family's points unstable there (None: no tongue).
    """

    tongues: int
    vacuum_fraction: float
    surviving: dict[str, float | None]


@dataclass(frozen=True)
class FamilySummary:
    """Every family, and the instabilities outside every vacuum tongue.

    Attributes
    ----------
    families : dict of str to FamilyShare
        Keyed by FAMILIES.
    outside_vacuum_tongues : dict of str to float
        Per panel, the fraction of the mesh unstable there but stable in vacuum.
    """

    families: dict[str, FamilyShare]
    outside_vacuum_tongues: dict[str, float]


def _labels(unstable: np.ndarray) -> tuple[np.ndarray, int]:
    return ndimage.label(unstable, structure=np.ones((3, 3), dtype=int))


def _peak(values: np.ndarray, where: np.ndarray, ratios: np.ndarray) -> tuple[int, int]:
    """The most unstable point of resolved growth and s > 0 in ``where`` (else any).

    s = 0 is left out where it can be: the wing has no strain stiffness there, and its
    critical vector says nothing about the tongue above it.
    """
    stiff = where & (ratios[:, None] > 0.0)
    resolved = stiff & (values <= RESOLVED_MAX_MULTIPLIER)
    chosen = next((c for c in (resolved, stiff) if c.any()), where)
    flat = np.where(chosen, values, -np.inf)
    row, column = np.unravel_index(int(np.argmax(flat)), values.shape)
    return int(row), int(column)


def vacuum_tongues(
    wing: WingDefinition, theta: float, vacuum: StabilityDiagram, media: dict
) -> list[Tongue]:
    """The tongues of ``vacuum``, classified, with what each medium leaves of them.

    Parameters
    ----------
    wing : WingDefinition
        The vacuum panel's wing (its classification is computed on it).
    theta : float
        Theta, deg.
    vacuum : StabilityDiagram
    media : dict of str to StabilityDiagram
        The other panels, same mesh.

    Returns
    -------
    list of Tongue
        Largest first.
    """
    labels, count = _labels(vacuum.unstable)
    tongues = []
    for label in range(1, count + 1):
        where = labels == label
        row, column = _peak(vacuum.max_multiplier, where, vacuum.ratios)
        phi, s = float(vacuum.flap_strokes_deg[column]), float(vacuum.ratios[row])
        result = floquet(wing, FlightCondition(phi, s, theta))
        rows, columns = np.nonzero(where)
        tongues.append(
            Tongue(
                points=int(where.sum()),
                flap_stroke_deg=(
                    float(vacuum.flap_strokes_deg[columns.min()]),
                    float(vacuum.flap_strokes_deg[columns.max()]),
                ),
                ratio=(float(vacuum.ratios[rows.min()]), float(vacuum.ratios[rows.max()])),
                peak=(phi, s, float(vacuum.max_multiplier[row, column])),
                family=instability_kind(wing, result),
                surviving={
                    name: float(diagram.unstable[where].mean()) for name, diagram in media.items()
                },
            )
        )
    return sorted(tongues, key=lambda t: -t.points)


def family_summary(tongues: list[Tongue], vacuum: StabilityDiagram, media: dict) -> FamilySummary:
    """Per family: tongues, their share of the mesh in vacuum and what each medium leaves.

    Parameters
    ----------
    tongues : list of Tongue
    vacuum : StabilityDiagram
    media : dict of str to StabilityDiagram

    Returns
    -------
    FamilySummary
    """
    size = vacuum.max_multiplier.size
    families = {}
    for family in FAMILIES:
        members = [t for t in tongues if t.family == family]
        points = sum(t.points for t in members)
        families[family] = FamilyShare(
            tongues=len(members),
            vacuum_fraction=points / size,
            surviving={
                name: (
                    sum(t.points * t.surviving[name] for t in members) / points if points else None
                )
                for name in media
            },
        )
    outside = {
        name: float((diagram.unstable & ~vacuum.unstable).mean()) for name, diagram in media.items()
    }
    return FamilySummary(families=families, outside_vacuum_tongues=outside)
