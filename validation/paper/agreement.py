"""Verdict agreement between two stability diagrams on the same mesh, and where they differ.

Verdicts are Eq. (43)'s (max|mu| > 1 + epsilon). A point is *near a boundary* when either
diagram changes verdict within one mesh cell of it (modal.diagram.near_boundary of each,
joined): there a one-cell shift of a tongue edge, which no mesh can resolve, flips the
verdict, so agreement is counted apart there and away from boundaries
(docs/derivations/where_the_paper_is_wrong.md, section 3). The regions where two diagrams disagree are
the 8-connected components of the disagreeing points, each described by its extent in Phi
and s and by which diagram calls it unstable.

The results are typed records: :class:`VerdictAgreement` (with a :class:`PointCounts` away
from boundaries and one near them), :class:`Regions` of :class:`Region`, and
:class:`TongueAgreement`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from flapwing.modal.diagram import near_boundary

MIN_REGION_POINTS = 10  # a component smaller than this is a sliver along a tongue edge


@dataclass(frozen=True)
class PointCounts:
    """Verdict agreement over a set of mesh points.

    Attributes
    ----------
    points : int
    agree : int
        Points where the two verdicts agree.
    agreement : float or None
        agree / points (None when there are no points).
    model_only : int
        Points the model calls unstable and the reference stable.
    reference_only : int
        The other way round.
    """

    points: int
    agree: int
    agreement: float | None
    model_only: int
    reference_only: int

    @property
    def differ(self) -> int:
        """Points where the verdicts differ."""
        return self.points - self.agree


def _counts(model: np.ndarray, reference: np.ndarray, where: np.ndarray) -> PointCounts:
    points, agree = int(where.sum()), int((model == reference)[where].sum())
    return PointCounts(
        points=points,
        agree=agree,
        agreement=agree / points if points else None,
        model_only=int((model & ~reference)[where].sum()),
        reference_only=int((~model & reference)[where].sum()),
    )


@dataclass(frozen=True)
class VerdictAgreement:
    """Agreement of two verdict maps (:func:`verdict_agreement`).

    Attributes
    ----------
    model_unstable, reference_unstable : float
        Fractions of the mesh unstable.
    agreement : float
        Fraction of the mesh where the verdicts agree.
    far, near : PointCounts
        Away from both diagrams' boundaries and near them.
    """

    model_unstable: float
    reference_unstable: float
    agreement: float
    far: PointCounts
    near: PointCounts


@dataclass(frozen=True)
class Region:
    """A connected region where two verdict maps differ.

    Attributes
    ----------
    points : int
    phi_deg, s : list of float
        [min, max] over the region.
    model_unstable : bool
        True: the model calls it unstable and the reference stable.
    far_points : int
        Of its points, those away from both diagrams' boundaries.
    """

    points: int
    phi_deg: list[float]
    s: list[float]
    model_unstable: bool
    far_points: int


@dataclass(frozen=True)
class Regions:
    """The regions where two verdict maps differ (:func:`disagreement_regions`).

    Attributes
    ----------
    regions : list of Region
        Of at least ``min_points`` points, largest first.
    small_regions, small_points : int
        The count and points of the smaller ones (slivers along tongue edges).
    """

    regions: list[Region]
    small_regions: int
    small_points: int


@dataclass(frozen=True)
class TongueWidths:
    """Widths in s of the reference tongues, in mesh cells (None without tongues).

    Attributes
    ----------
    median : float or None
    max : int or None
    """

    median: float | None
    max: int | None


@dataclass(frozen=True)
class TongueAgreement:
    """Agreement in the thin-tongue band, by tongue and by point (:func:`tongue_agreement`).

    Attributes
    ----------
    min_ratio : float
        The band is s > min_ratio.
    reference_tongues, found, overlapped : int
        The reference's tongues, those the widened model meets and those it meets unwidened.
    model_tongues, spurious : int
        The model's tongues, and those no widened reference unstable point meets.
    far, near : PointCounts
        Point agreement inside the band, away from boundaries and near them.
    width_cells : TongueWidths
    """

    min_ratio: float
    reference_tongues: int
    found: int
    overlapped: int
    model_tongues: int
    spurious: int
    far: PointCounts
    near: PointCounts
    width_cells: TongueWidths


def verdict_agreement(model: np.ndarray, reference: np.ndarray) -> VerdictAgreement:
    """Agreement of two verdict maps, overall, away from boundaries and near them.

    Parameters
    ----------
    model, reference : ndarray of bool, shape (rows, columns)
        Unstable verdicts on the same mesh (True: unstable).

    Returns
    -------
    VerdictAgreement

    Raises
    ------
    ValueError
        If the maps differ in shape.
    """
    model, reference = np.asarray(model, dtype=bool), np.asarray(reference, dtype=bool)
    if model.shape != reference.shape:
        raise ValueError(f"verdict maps of shapes {model.shape} and {reference.shape}")
    near = near_boundary(model) | near_boundary(reference)
    return VerdictAgreement(
        model_unstable=float(model.mean()),
        reference_unstable=float(reference.mean()),
        agreement=float((model == reference).mean()),
        far=_counts(model, reference, ~near),
        near=_counts(model, reference, near),
    )


def disagreement_regions(
    model: np.ndarray,
    reference: np.ndarray,
    flap_strokes_deg: np.ndarray,
    ratios: np.ndarray,
    min_points: int = MIN_REGION_POINTS,
) -> Regions:
    """The connected regions where two verdict maps differ, largest first.

    Parameters
    ----------
    model, reference : ndarray of bool, shape (rows, columns)
        Unstable verdicts; rows are ratios s, columns strokes Phi.
    flap_strokes_deg, ratios : ndarray
        The mesh columns and rows.
    min_points : int, optional
        Regions with fewer points are counted together, not listed (default 10).

    Returns
    -------
    Regions
    """
    from scipy.ndimage import find_objects, label

    model, reference = np.asarray(model, dtype=bool), np.asarray(reference, dtype=bool)
    near = near_boundary(model) | near_boundary(reference)
    regions, small, small_points = [], 0, 0
    for kind in (True, False):
        differs = (model & ~reference) if kind else (~model & reference)
        labels, _count = label(differs, structure=np.ones((3, 3), dtype=int))
        for index, box in enumerate(find_objects(labels), start=1):
            inside = labels[box] == index
            points = int(inside.sum())
            if points < min_points:
                small, small_points = small + 1, small_points + points
                continue
            rows, columns = np.nonzero(inside)
            rows, columns = rows + box[0].start, columns + box[1].start
            regions.append(
                Region(
                    points=points,
                    phi_deg=[
                        float(flap_strokes_deg[columns.min()]),
                        float(flap_strokes_deg[columns.max()]),
                    ],
                    s=[float(ratios[rows.min()]), float(ratios[rows.max()])],
                    model_unstable=kind,
                    far_points=int((~near[rows, columns]).sum()),
                )
            )
    regions.sort(key=lambda region: -region.points)
    return Regions(regions=regions, small_regions=small, small_points=small_points)


def describe_region(region: Region, model: str, reference: str) -> str:
    """One line for a region of :func:`disagreement_regions`.

    Parameters
    ----------
    region : Region
    model, reference : str
        The names of the two diagrams.

    Returns
    -------
    str
        E.g. ``"Phi 60-180 deg, s 0.70-1.10 (312 points, 280 away from boundaries):
        paper stable, chain unstable"``.
    """
    (phi_low, phi_high), (s_low, s_high) = region.phi_deg, region.s
    unstable, stable = (model, reference) if region.model_unstable else (reference, model)
    return (
        f"Φ {phi_low:g}–{phi_high:g}°, s {s_low:.2f}–{s_high:.2f} ({region.points} points, "
        f"{region.far_points} away from boundaries): {unstable} unstable, {stable} stable"
    )


def attribute_steps(ladder: list[np.ndarray], reference: np.ndarray) -> np.ndarray:
    """Per point: which step of a ladder of models first gives the reference's verdict for good.

    The ladder goes from one model to another one change at a time (e.g. the paper as
    printed, then with converged modes, then without the trapeze term, then with
    section-rigid lag kinematics). Where the first model disagrees with the reference, the
    cause is the step after the last model that still disagrees.

    Parameters
    ----------
    ladder : list of ndarray of bool
        Verdict maps, the first the model judged.
    reference : ndarray of bool

    Returns
    -------
    ndarray of int
        -1 where the first model agrees with the reference; k in 1..len(ladder) - 1 where
        step k (from ladder[k - 1] to ladder[k]) settles it; len(ladder) where even the
        last model disagrees (a residual).
    """
    reference = np.asarray(reference, dtype=bool)
    disagree = np.array([np.asarray(m, dtype=bool) != reference for m in ladder])
    steps = len(ladder)
    cause = np.full(reference.shape, -1, dtype=int)
    # index of the last disagreeing model + 1 (0 when none disagrees)
    last = np.where(disagree.any(axis=0), steps - np.argmax(disagree[::-1], axis=0), 0)
    judged = disagree[0]
    cause[judged] = last[judged]
    return cause


THIN_TONGUE_RATIO = 1.5  # s above which Figs. 14-15's claim is made and tongues are thin


def tongue_agreement(
    model: np.ndarray,
    reference: np.ndarray,
    ratios: np.ndarray,
    min_ratio: float = THIN_TONGUE_RATIO,
) -> TongueAgreement:
    """Agreement in the thin-tongue band s > ``min_ratio``, by tongue and by point.

    A tongue is an 8-connected region of unstable points inside the band (a tongue that
    crosses s = ``min_ratio`` counts with its part in the band). A reference tongue is
    *found* when the model's unstable points, widened by one mesh cell (3 x 3), meet it:
    a one-cell shift of a tongue one or two cells wide leaves no overlap, and the mesh
    cannot tell it from a tongue that is there (the near-boundary rule of
    :func:`verdict_agreement`); *overlapped* when they meet it unwidened. A model tongue
    that no reference unstable point, widened likewise, meets is *spurious*.

    Parameters
    ----------
    model, reference : ndarray of bool, shape (rows, columns)
        Unstable verdicts on the same mesh; rows are ratios s.
    ratios : ndarray
        The mesh rows.
    min_ratio : float, optional
        The band's lower edge (default THIN_TONGUE_RATIO).

    Returns
    -------
    TongueAgreement
        The point counts are :func:`verdict_agreement`'s restricted to the band; the widths
        are the median and largest width in s of the reference tongues, in mesh cells, over
        the columns they cover.
    """
    from scipy.ndimage import binary_dilation, label

    model, reference = np.asarray(model, dtype=bool), np.asarray(reference, dtype=bool)
    band = (np.asarray(ratios) > min_ratio)[:, None] & np.ones(model.shape[1], dtype=bool)
    eight = np.ones((3, 3), dtype=int)
    widened_model = binary_dilation(model, structure=eight)
    widened_reference = binary_dilation(reference, structure=eight)
    labels, count = label(reference & band, structure=eight)
    found = overlapped = 0
    widths = []
    for index in range(1, count + 1):
        tongue = labels == index
        found += bool((tongue & widened_model).any())
        overlapped += bool((tongue & model).any())
        widths.extend(int(w) for w in tongue.sum(axis=0) if w)
    model_labels, model_count = label(model & band, structure=eight)
    spurious = sum(
        not ((model_labels == index) & widened_reference).any()
        for index in range(1, model_count + 1)
    )
    near = near_boundary(model) | near_boundary(reference)
    return TongueAgreement(
        min_ratio=float(min_ratio),
        reference_tongues=int(count),
        found=int(found),
        overlapped=int(overlapped),
        model_tongues=int(model_count),
        spurious=int(spurious),
        far=_counts(model, reference, band & ~near),
        near=_counts(model, reference, band & near),
        width_cells=TongueWidths(
            median=float(np.median(widths)) if widths else None,
            max=int(max(widths)) if widths else None,
        ),
    )
