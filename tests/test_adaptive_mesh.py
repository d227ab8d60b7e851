"""The adaptive mesh (mjcf/diagrams/adaptive_mesh.py) on verdicts known in closed form.

The classifiers are analytic regions of the mesh, so the full mesh's verdict is known at
every point and the adaptive result is compared with it exactly: a region wider than a
coarse cell is reproduced at every point; a band thinner than one, which the corners cannot
see, is reproduced once an oracle shows it, even an oracle off by one mesh point (the
margin's job); and no point is ever computed twice.
"""

import numpy as np
import pytest
from flapwing.mjcf.diagrams.adaptive_mesh import (
    AdaptiveMesh,
    adaptive_verdicts,
    level_indices,
    mesh_levels,
)

SHAPE = (121, 121)


def disk(shape=SHAPE, centre=(60.3, 47.7), radius=17.2):
    """True inside a disk of ``radius`` mesh points: 34 points across, 4 coarse cells."""
    r, c = np.indices(shape)
    return (r - centre[0]) ** 2 + (c - centre[1]) ** 2 < radius**2


def thin_band(shape=SHAPE, offset=0.0):
    """True on a slanted band about 1.5 points wide: thinner than any coarse cell."""
    r, c = np.indices(shape)
    return np.abs(r - 0.37 * c - 30.2 - offset) < 0.75


class Recorder:
    """A classifier of a known verdict that records every point it is asked for."""

    def __init__(self, truth):
        self.truth, self.asked = truth, np.zeros(truth.shape, dtype=int)
        self.levels = []

    def __call__(self, level, points):
        self.levels.append(level)
        self.asked += points
        return self.truth[points]


def test_levels_halve_the_spacing_down_to_the_whole_axis():
    # 601 = 8 * 75 + 1: 76, 151, 301, 601 points, each level holding the previous one
    levels = level_indices(601, 8)
    assert [level.size for level in levels] == [76, 151, 301, 601]
    assert all(np.isin(a, b).all() for a, b in zip(levels, levels[1:]))
    np.testing.assert_array_equal(levels[-1], np.arange(601))
    # an axis not a multiple of the stride keeps its last point at every level
    assert [list(level) for level in level_indices(10, 4)[:2]] == [[0, 4, 8, 9], [0, 2, 4, 6, 8, 9]]
    # the shorter axis of a rectangular mesh repeats its full set
    rows, columns = zip(*mesh_levels((9, 33), 8))
    assert len(rows) == len(columns) == 4 and rows[-1].size == 9 and columns[-1].size == 33


@pytest.mark.parametrize("stride", [4, 8])
def test_a_region_wider_than_a_coarse_cell_is_reproduced_at_every_point(stride):
    truth = disk() | (np.indices(SHAPE)[1] > 100)  # a disk and a half-plane
    recorder = Recorder(truth)
    verdict, computed = adaptive_verdicts(SHAPE, AdaptiveMesh(stride, 1), recorder)
    np.testing.assert_array_equal(verdict, truth)
    assert recorder.asked.max() == 1  # no point computed twice
    assert recorder.levels == sorted(set(recorder.levels))  # each level once, in order
    np.testing.assert_array_equal(recorder.asked.astype(bool), computed)
    # the saving: the boundaries (a circle of 108 points' length and a line of 121) with
    # the one-cell margin at each level, instead of the 14,641 points
    assert computed.sum() < 0.35 * truth.size


def test_a_uniform_mesh_computes_only_the_coarse_level():
    recorder = Recorder(np.zeros(SHAPE, dtype=bool))
    verdict, computed = adaptive_verdicts(SHAPE, AdaptiveMesh(8, 1), recorder)
    assert not verdict.any()
    assert computed.sum() == 16 * 16  # 121 = 8 * 15 + 1
    assert recorder.levels == [0]  # nothing flagged: no later level computes a point


def test_a_band_thinner_than_a_cell_needs_the_oracle():
    truth = thin_band()
    blind, _ = adaptive_verdicts(SHAPE, AdaptiveMesh(8, 1), Recorder(truth))
    assert blind.sum() < truth.sum()  # the corners alone miss most of it: the limitation
    for oracle in (truth, thin_band(offset=1.0)):  # exact, and off by one mesh point
        recorder = Recorder(truth)
        verdict, computed = adaptive_verdicts(SHAPE, AdaptiveMesh(8, 1), recorder, oracle)
        np.testing.assert_array_equal(verdict, truth)
        assert recorder.asked.max() == 1


def test_which_points_are_computed_is_deterministic():
    truth = disk() ^ thin_band()
    first, second = Recorder(truth), Recorder(truth)
    adaptive_verdicts(SHAPE, AdaptiveMesh(8, 1), first, thin_band())
    adaptive_verdicts(SHAPE, AdaptiveMesh(8, 1), second, thin_band())
    np.testing.assert_array_equal(first.asked, second.asked)


def test_a_mesh_of_one_row_or_column_is_computed_whole():
    # such a mesh has no cells whose corners could disagree: nothing may be filled
    for shape in ((1, 20), (20, 1)):
        truth = np.arange(20).reshape(shape) % 3 == 0
        recorder = Recorder(truth)
        verdict, computed = adaptive_verdicts(shape, AdaptiveMesh(4, 1, None), recorder)
        np.testing.assert_array_equal(verdict, truth)
        assert computed.all() and recorder.levels == [0]
