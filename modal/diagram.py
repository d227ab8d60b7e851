"""Stability diagrams over (Phi, omega_w1/omega): resumable sweeps and their files.

Storage is one compressed .npz per diagram holding the coordinates, max|mu| per point,
the step counts and every input as a JSON string (``metadata_json``), plus the same
metadata in a readable .json sidecar. This needs nothing beyond numpy (NetCDF through
xarray would add two dependencies for the same content) and round-trips exactly.

A sweep writes a checkpoint after every block of rows (rows are values of s); an
interrupted run resumed with identical inputs skips the finished rows.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from .errors import ParameterError
from .floquet import INSTABILITY_EPSILON, PeriodicStiffness, SolverSettings, max_multipliers
from .results import to_json, write_json_atomic, write_npz_atomic
from .wing import WingDefinition

PAPER_GRID = 601          # points per side in all the paper's diagrams
PAPER_MAX_STROKE = 180.0  # deg
PAPER_MAX_RATIO = 4.0     # omega_w1/omega
FORMAT_VERSION = 1


@dataclass
class StabilityDiagram:
    """max|mu| over one flap period on a (ratio rows) x (stroke columns) mesh."""

    flap_strokes_deg: np.ndarray
    ratios: np.ndarray
    max_multiplier: np.ndarray
    steps: np.ndarray
    metadata: dict = field(default_factory=dict)

    @property
    def epsilon(self) -> float:
        return float(self.metadata.get("epsilon", INSTABILITY_EPSILON))

    @property
    def unstable(self) -> np.ndarray:
        """Eq. (43): max|eig Q| > 1 + epsilon."""
        return self.max_multiplier > 1.0 + self.epsilon

    @property
    def growth_per_period(self) -> np.ndarray:
        return np.log(self.max_multiplier)

    def unstable_fraction(self, max_ratio: float | None = None) -> float:
        rows = self.ratios <= (max_ratio if max_ratio is not None else np.inf)
        return float(self.unstable[rows].mean())

    def save(self, path) -> Path:
        path = Path(path).with_suffix(".npz")
        write_npz_atomic(path, flap_strokes_deg=self.flap_strokes_deg, ratios=self.ratios,
                         max_multiplier=self.max_multiplier, steps=self.steps,
                         metadata_json=np.array(to_json(self.metadata)))
        write_json_atomic(path.with_suffix(".json"), self.metadata)
        return path

    @classmethod
    def load(cls, path) -> "StabilityDiagram":
        with np.load(Path(path).with_suffix(".npz")) as data:
            return cls(data["flap_strokes_deg"], data["ratios"], data["max_multiplier"], data["steps"],
                       json.loads(str(data["metadata_json"])))


def paper_axes(grid: int = PAPER_GRID, max_stroke_deg: float = PAPER_MAX_STROKE, max_ratio: float = PAPER_MAX_RATIO):
    """The paper's square mesh: 0 <= Phi <= 180 deg, 0 <= s <= 4, ``grid`` points per side."""
    if isinstance(grid, bool) or not isinstance(grid, int) or not 2 <= grid <= 20001:
        raise ParameterError("grid", grid, "must be an integer in 2..20001")
    for name, value in (("max_stroke_deg", max_stroke_deg), ("max_ratio", max_ratio)):
        if not (math.isfinite(value) and value > 0.0):
            raise ParameterError(name, value, "must be a finite number > 0")
    if max_stroke_deg >= 360.0:
        raise ParameterError("max_stroke_deg", max_stroke_deg, "must be < 360")
    return np.linspace(0.0, max_stroke_deg, grid), np.linspace(0.0, max_ratio, grid)


def diagram_metadata(wing: WingDefinition, feather_stroke_deg: float, flap_strokes_deg, ratios,
                     settings: SolverSettings, stiffness: PeriodicStiffness) -> dict:
    return {
        "format_version": FORMAT_VERSION,
        "quantity": "max |Floquet multiplier| over one flap period (2 pi)",
        "wing": wing.describe(),
        "feather_stroke_deg": float(feather_stroke_deg),
        "flap_strokes_deg": {"min": float(flap_strokes_deg[0]), "max": float(flap_strokes_deg[-1]), "count": len(flap_strokes_deg)},
        "ratios": {"min": float(ratios[0]), "max": float(ratios[-1]), "count": len(ratios)},
        "epsilon": settings.epsilon,
        "solver": {"method": "Blanes-Moan SRKN_11^b order 6, symplectic", **asdict(settings),
                   "integrated_period": stiffness.period, "reversible_half_period": stiffness.reversible},
    }


def _fingerprint(metadata: dict, flap_strokes_deg, ratios) -> str:
    digest = hashlib.sha256(to_json(metadata).encode())
    digest.update(np.ascontiguousarray(flap_strokes_deg, dtype=float).tobytes())
    digest.update(np.ascontiguousarray(ratios, dtype=float).tobytes())
    return digest.hexdigest()


def compute_diagram(wing: WingDefinition, feather_stroke_deg: float = 0.0, flap_strokes_deg=None, ratios=None,
                    settings: SolverSettings = SolverSettings(), checkpoint: str | Path | None = None,
                    progress: Callable[[int, int], None] | None = None, points_per_block: int = 40000,
                    ) -> StabilityDiagram:
    """Floquet verdict on every mesh point; resumable through ``checkpoint``.

    progress(done_rows, total_rows) is called after every block. On KeyboardInterrupt
    the finished blocks are already in the checkpoint, and the exception propagates.
    """
    default_strokes, default_ratios = paper_axes()
    flap_strokes_deg = default_strokes if flap_strokes_deg is None else np.asarray(flap_strokes_deg, dtype=float)
    ratios = default_ratios if ratios is None else np.asarray(ratios, dtype=float)
    for name, axis, high in (("flap_strokes_deg", flap_strokes_deg, 360.0), ("ratios", ratios, 1e6)):
        if axis.ndim != 1 or axis.size == 0 or not np.all(np.isfinite(axis)) or axis.min() < 0.0 or axis.max() >= high:
            raise ParameterError(name, f"array of {axis.size}", f"must be a non-empty 1-D array of finite values in [0, {high:g})")
    stiffness = PeriodicStiffness(wing, feather_stroke_deg, float(flap_strokes_deg.max()))
    metadata = diagram_metadata(wing, feather_stroke_deg, flap_strokes_deg, ratios, settings, stiffness)
    fingerprint = _fingerprint(metadata, flap_strokes_deg, ratios)
    shape = (ratios.size, flap_strokes_deg.size)
    max_multiplier, steps, done = _resume(checkpoint, fingerprint, shape)
    rows_per_block = max(1, points_per_block // flap_strokes_deg.size)
    started = time.perf_counter()
    for first in range(0, ratios.size, rows_per_block):
        rows = np.arange(first, min(first + rows_per_block, ratios.size))
        rows = rows[~done[rows]]
        if rows.size:
            strokes, block_ratios = np.meshgrid(flap_strokes_deg, ratios[rows])
            values, counts = max_multipliers(stiffness, strokes, block_ratios, settings)
            max_multiplier[rows], steps[rows], done[rows] = values.reshape(rows.size, -1), counts.reshape(rows.size, -1), True
            if checkpoint is not None:
                write_npz_atomic(checkpoint, fingerprint=np.array(fingerprint), max_multiplier=max_multiplier,
                                 steps=steps, done=done)
        if progress is not None:
            progress(int(done.sum()), ratios.size)
    failed = int(np.isnan(max_multiplier).sum())
    metadata.update(elapsed_seconds=time.perf_counter() - started, failed_points=failed)
    if failed:
        raise RuntimeError(f"{failed} points had a failed eigenvalue computation (LAPACK); see the checkpoint")
    return StabilityDiagram(flap_strokes_deg, ratios, max_multiplier, steps, metadata)


def _resume(checkpoint, fingerprint: str, shape):
    fresh = np.full(shape, np.nan), np.zeros(shape, dtype=np.int32), np.zeros(shape[0], dtype=bool)
    if checkpoint is None or not Path(checkpoint).exists():
        return fresh
    with np.load(checkpoint) as data:
        if str(data["fingerprint"]) != fingerprint or data["max_multiplier"].shape != shape:
            return fresh  # a checkpoint of other inputs is never mixed in
        return data["max_multiplier"].copy(), data["steps"].copy(), data["done"].copy()


def checkpoint_rows(checkpoint) -> int:
    """How many finished rows a checkpoint holds (0 if none)."""
    if checkpoint is None or not Path(checkpoint).exists():
        return 0
    with np.load(checkpoint) as data:
        return int(data["done"].sum())
