"""Kernel tables streamed in pieces: the same numbers, bounded memory (modal.solvers.stiffness).

The tables hold n x n matrices per kick; at 24 + 24 modes and s = 4 a single point's
schedule is 11 GB, so large schedules go through ``table_pieces``. Streaming changes only
the order of round-off (the merged first-and-last kick of two steps applied as its two
halves), so the tolerances here are round-off over a few thousand kicks.
"""

import importlib

import numpy as np
import pytest
from flapwing.modal.definition.conditions import FlightCondition, SolverSettings
from flapwing.modal.definition.damping import MatrixDamping
from flapwing.modal.definition.wing import baseline
from flapwing.modal.floquet import floquet, max_multipliers
from flapwing.modal.solvers.stiffness import PeriodicStiffness

# the modules, not the functions modal/__init__ exports under the same names
floquet_module = importlib.import_module("flapwing.modal.floquet")
stiffness_module = importlib.import_module("flapwing.modal.solvers.stiffness")
SPLITTING = SolverSettings(method="splitting")
DAMPING = MatrixDamping(((0.01, 0, 0), (0, 0.02, 0.005), (0, 0.005, 0.03)))


@pytest.fixture
def tiny_pieces(monkeypatch):
    """Pieces of 3 (damped) to 6 steps at 2 + 1 modes, so the schedules here are streamed."""
    piece = 4 * 11 * 5 * 8 * 9
    monkeypatch.setattr(stiffness_module, "TABLE_PIECE_BYTES", piece)
    monkeypatch.setattr(floquet_module, "TABLE_PIECE_BYTES", piece)
    return piece


def test_pieces_cover_the_schedule_within_the_budget(tiny_pieces):
    stiffness = PeriodicStiffness(baseline(), 120.0)
    pieces = list(stiffness.table_pieces(1000))
    per_piece = tiny_pieces // stiffness.table_bytes(1)
    assert len(pieces) == -(-1000 // per_piece) > 100
    assert sum(p.drifts.size + 1 for p in pieces) == 11 * 1000 + len(pieces)
    for piece in pieces:  # each piece's tables (c0, c1, c2) within the budget
        assert 3 * piece.c0.nbytes <= tiny_pieces
    whole = stiffness.interval_tables(0.0, stiffness.period, 1000)
    assert np.sum([p.kick_weights.sum() for p in pieces]) == pytest.approx(
        whole.kick_weights.sum(), rel=1e-14
    )


@pytest.mark.parametrize("theta", [0.0, 120.0])
def test_streamed_single_point_equals_the_whole_schedule(theta, monkeypatch):
    condition = FlightCondition(
        flap_stroke_deg=150.0, cantilever_frequency_ratio=0.85, feather_stroke_deg=theta
    )
    whole = floquet(baseline(), condition)
    monkeypatch.setattr(stiffness_module, "TABLE_PIECE_BYTES", 2000 * 9 * 8)
    streamed = floquet(baseline(), condition)
    assert streamed.steps == whole.steps
    # round-off of ~1e4 kicks on a monodromy of norm ~10
    assert np.abs(streamed.monodromy - whole.monodromy).max() < 1e-11


@pytest.mark.parametrize("damping", [None, DAMPING])
@pytest.mark.parametrize("theta", [0.0, 120.0])
def test_streamed_sweep_equals_the_whole_schedules(theta, damping, tiny_pieces, monkeypatch):
    wing = baseline() if damping is None else baseline(damping=damping)
    strokes, ratios = np.meshgrid(np.linspace(20, 180, 9), np.linspace(0.2, 3.0, 9))
    stiffness = PeriodicStiffness(wing, theta)
    streamed, steps = max_multipliers(stiffness, strokes, ratios, SPLITTING)
    streamed_points = [stiffness.table_bytes(n) > tiny_pieces for n in steps]
    assert np.mean(streamed_points) > 0.5  # most points really were streamed
    for module in (stiffness_module, floquet_module):
        monkeypatch.setattr(module, "TABLE_PIECE_BYTES", 64 * 2**20)
    whole, _ = max_multipliers(PeriodicStiffness(wing, theta), strokes, ratios, SPLITTING)
    np.testing.assert_allclose(streamed, whole, rtol=1e-11)


def test_kept_tables_stay_within_the_cache(monkeypatch):
    # a sweep over many step counts keeps at most TABLE_CACHE_BYTES of tables for reuse
    monkeypatch.setattr(stiffness_module, "TABLE_CACHE_BYTES", 2 * 2**20)
    monkeypatch.setattr(floquet_module, "TABLE_CACHE_BYTES", 2 * 2**20)
    stiffness = PeriodicStiffness(baseline(bending_modes=4, torsion_modes=2), 120.0)
    strokes, ratios = np.meshgrid(np.linspace(0, 180, 7), np.linspace(0.0, 4.0, 31))
    _, steps = max_multipliers(stiffness, strokes, ratios, SPLITTING)
    assert np.unique(steps).size > 10
    kept = sum(stiffness.table_bytes(steps) for steps, _ in stiffness._tables)
    assert 0 < kept <= 2 * 2**20
