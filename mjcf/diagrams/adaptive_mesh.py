"""An adaptive mesh for verdict diagrams: compute where the verdict changes, fill the rest.

A stability diagram's verdict (Eq. 43) is constant over regions bounded by the transition
curves; most of a fine mesh lies inside them. The mesh is therefore computed in levels
(docs/derivations/chain_diagrams.md, section 4):

* level 0 computes every ``coarse_stride``-th row and column (and the last ones);
* each level halves the spacing of the previous one in rows and columns. A cell of the
  previous level (the rectangle between neighbouring points of its level) is *flagged* when
  its four corners do not share one verdict, or when the oracle (a cheap diagram of the
  same mesh, e.g. the modal model's) is not uniform over the cell; the flags are dilated by
  ``margin`` cells. The new points inside or on a flagged cell are computed, every other
  new point takes the common verdict of its cell's corners (it is *filled*).

The last level is the full mesh. A filled point has a verdict and no value. A region of
either verdict that is thinner than a coarse cell and that the oracle does not see is
missed: that is what the oracle and the margin are for, and why an adaptive diagram is
checked against a full one (tests/test_adaptive_mesh.py, docs/derivations/chain_diagrams.md).
Everything here is deterministic: which points are computed depends only on the mesh, the
settings, the oracle and the computed verdicts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from flapwing.modal.definition import quantities as qty
from scipy.ndimage import binary_dilation

UNKNOWN = -1  # a point neither computed nor filled yet


@dataclass(frozen=True)
class AdaptiveMesh:
    """The adaptive mesh's settings (module docstring).

    Attributes
    ----------
    coarse_stride : int
        Spacing of level 0 in mesh points, at least 2.
    margin : int
        Cells of dilation of the flagged cells at every level.
    oracle_modes : tuple of int or None
        Bending and torsion modes of a chain diagram's modal oracle, the chain's continuum
        limit (mjcf/diagrams/adaptive.py; modal.definition.wing.WingDefinition.chain_limit); None:
        no
        oracle.
    """

    coarse_stride: int = 8
    margin: int = 2
    oracle_modes: tuple[int, int] | None = (4, 2)

    def __post_init__(self):
        qty.COARSE_STRIDE(self.coarse_stride, "adaptive.coarse_stride")
        qty.ADAPTIVE_MARGIN(self.margin, "adaptive.margin")
        for family, count in zip(("bending", "torsion"), self.oracle_modes or ()):
            qty.MODE_COUNT(count, f"adaptive.oracle_modes ({family})")

    def describe(self) -> dict:
        """The settings, JSON-serialisable (part of a diagram's fingerprint)."""
        described = {"coarse_stride": self.coarse_stride, "margin": self.margin}
        if self.oracle_modes is None:
            return {**described, "oracle_modes": None}
        # the oracle's wing: an adaptive run made with another oracle model is not reused
        return {**described, "oracle_modes": list(self.oracle_modes), "oracle": "chain_limit"}


def level_indices(size: int, coarse_stride: int) -> list[np.ndarray]:
    """The mesh indices along one axis at every level, coarse first, the last all of them.

    Parameters
    ----------
    size : int
        Mesh points along the axis.
    coarse_stride : int
        Spacing of level 0.

    Returns
    -------
    list of ndarray of int
        Each holds the previous one and the midpoints of its gaps wider than one.
    """
    levels = [np.unique(np.r_[np.arange(0, size, coarse_stride), size - 1])]
    while levels[-1].size < size:
        indices = levels[-1]
        wide = np.diff(indices) > 1
        middle = (indices[:-1][wide] + indices[1:][wide]) // 2
        levels.append(np.union1d(indices, middle))
    return levels


def mesh_levels(shape, coarse_stride: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """(row indices, column indices) at every level; the shorter axis repeats its full set.

    Parameters
    ----------
    shape : tuple of int
        (rows, columns).
    coarse_stride : int

    Returns
    -------
    list of (ndarray, ndarray)
    """
    rows, columns = (level_indices(size, coarse_stride) for size in shape)
    count = max(len(rows), len(columns))
    rows += [rows[-1]] * (count - len(rows))
    columns += [columns[-1]] * (count - len(columns))
    return list(zip(rows, columns))


def mixed_cells(verdict: np.ndarray) -> np.ndarray:
    """Cells of a level's grid of verdicts whose four corners do not all agree.

    Parameters
    ----------
    verdict : ndarray of int, shape (m, n)

    Returns
    -------
    ndarray of bool, shape (m - 1, n - 1)
    """
    corners = (verdict[:-1, :-1], verdict[1:, :-1], verdict[:-1, 1:], verdict[1:, 1:])
    return np.logical_or.reduce([corner != corners[0] for corner in corners[1:]])


def oracle_mixed_cells(oracle: np.ndarray, rows: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """Cells of a level whose closed rectangle holds both verdicts of the full-mesh oracle.

    Parameters
    ----------
    oracle : ndarray of bool, shape (mesh rows, mesh columns)
        The oracle's verdict at every mesh point.
    rows, columns : ndarray of int
        The level's indices.

    Returns
    -------
    ndarray of bool, shape (rows.size - 1, columns.size - 1)
    """
    counts = np.zeros((oracle.shape[0] + 1, oracle.shape[1] + 1), dtype=np.int64)
    counts[1:, 1:] = np.cumsum(np.cumsum(oracle, axis=0), axis=1)
    low_r, high_r = rows[:-1, None], rows[1:, None] + 1
    low_c, high_c = columns[None, :-1], columns[None, 1:] + 1
    unstable = (
        counts[high_r, high_c] - counts[low_r, high_c] - counts[high_r, low_c]
        + counts[low_r, low_c]
    )  # fmt: skip
    area = (high_r - low_r) * (high_c - low_c)
    return (unstable > 0) & (unstable < area)


def next_level(verdict, rows, columns, next_rows, next_columns, flagged):
    """The next level's new points: which to compute, and the verdict of the others.

    Parameters
    ----------
    verdict : ndarray of int, shape (mesh rows, mesh columns)
        Known (computed or filled) at every point of the current level.
    rows, columns : ndarray of int
        The current level's indices.
    next_rows, next_columns : ndarray of int
        The next level's.
    flagged : ndarray of bool, shape (rows.size - 1, columns.size - 1)
        The current level's flagged cells (dilated).

    Returns
    -------
    compute : ndarray of bool, shape (mesh rows, mesh columns)
        The new points to compute.
    filled : ndarray of int, same shape
        The verdict of the new points not computed, UNKNOWN elsewhere.
    """
    shape = verdict.shape
    # a next-level index lies inside one cell of the current level or on the line between
    # two: the cells i with rows[i] <= r <= rows[i + 1], i = low - 1 .. high - 1 below
    # (offset by one into the flags padded with unflagged cells)
    padded = np.pad(flagged, 1)
    low_r = np.searchsorted(rows, next_rows, side="left")[:, None]
    high_r = np.searchsorted(rows, next_rows, side="right")[:, None]
    low_c = np.searchsorted(columns, next_columns, side="left")[None, :]
    high_c = np.searchsorted(columns, next_columns, side="right")[None, :]
    touched = padded[low_r, low_c] | padded[low_r, high_c]
    touched |= padded[high_r, low_c] | padded[high_r, high_c]
    new = np.zeros(shape, dtype=bool)
    new[np.ix_(next_rows, next_columns)] = True
    new[np.ix_(rows, columns)] = False
    compute = np.zeros(shape, dtype=bool)
    compute[np.ix_(next_rows, next_columns)] = touched
    compute &= new
    # an unflagged cell's corners share one verdict: take the low corner of a cell it touches
    row_cell = np.clip(high_r - 1, 0, rows.size - 2)
    column_cell = np.clip(high_c - 1, 0, columns.size - 2)
    corner = verdict[rows[row_cell], columns[column_cell]]
    filled = np.full(shape, UNKNOWN, dtype=np.int8)
    filled[np.ix_(next_rows, next_columns)] = corner
    filled[~new | compute] = UNKNOWN
    return compute, filled


def adaptive_verdicts(shape, settings: AdaptiveMesh, classify, oracle=None):
    """Run the levels: compute points through ``classify``, fill the rest.

    Parameters
    ----------
    shape : tuple of int
        (rows, columns) of the mesh.
    settings : AdaptiveMesh
    classify : callable
        classify(level, points) -> ndarray of bool: the verdict (True unstable) at the
        points of the boolean mask ``points``, in row-major order.
    oracle : ndarray of bool, optional
        A verdict at every mesh point that flags cells as well (module docstring).

    Returns
    -------
    verdict : ndarray of bool, shape
        True unstable, at every point.
    computed : ndarray of bool, shape
        The points computed (the others are filled).
    """
    # a mesh of one row or column has no cells to flag: its only level is the whole mesh
    levels = mesh_levels(shape, settings.coarse_stride) if min(shape) > 1 else [
        (np.arange(shape[0]), np.arange(shape[1]))
    ]  # fmt: skip
    verdict = np.full(shape, UNKNOWN, dtype=np.int8)
    computed = np.zeros(shape, dtype=bool)
    compute = np.zeros(shape, dtype=bool)
    compute[np.ix_(*levels[0])] = True
    for level, (rows, columns) in enumerate(levels):
        if compute.any():
            verdict[compute] = np.asarray(classify(level, compute), dtype=np.int8)
            computed |= compute
        if level + 1 == len(levels):
            break
        flagged = mixed_cells(verdict[np.ix_(rows, columns)])
        if oracle is not None:
            flagged |= oracle_mixed_cells(np.asarray(oracle, dtype=bool), rows, columns)
        if settings.margin:
            flagged = binary_dilation(
                flagged, structure=np.ones((3, 3), dtype=bool), iterations=settings.margin
            )
        compute, filled = next_level(verdict, rows, columns, *levels[level + 1], flagged)
        verdict = np.where(filled != UNKNOWN, filled, verdict).astype(np.int8)
    if (verdict == UNKNOWN).any():  # a bug: the last level is the whole mesh
        raise RuntimeError("the adaptive mesh left points without a verdict")
    return verdict.astype(bool), computed
