"""Stability diagrams of the chain in a fluid: ``flapwing diagram --model chain --medium M``.

Per N of the ladder the work splits as mjcf.air.reduced says: the chain in its fluid
identified once at s = 1 and reduced (:class:`AirChainColumns`), the drag and lift
tabulated once per Phi column at the Magnus nodes, and per point one matrix exponential per
Magnus step (Omega_k + s^2 Omega'_k). The fifteen-matrix frame-rate form of the vacuum chain
holds for the structure and the added mass only; the drag and lift enter as those tables
(docs/derivations/air_chain.md section 4), and the fourth-order Magnus method replaces the
symplectic kernels of vacuum diagrams. COLUMN_STEPS Magnus steps per flap period; a point
within RECHECK_BAND of |mu| = 1, where the verdict is decided, is recomputed with twice the
steps and the finer value kept, as the modal method in air does (modal.air.floquet).

The sweep is modal.diagram's (fixed blocks of rows, checkpoint, resume, Dask): one file per
N, ``chain_N{N}.npz``. A block tabulates its columns a few at a time and runs their points,
both on a thread pool (one probe, with its own MjData, per thread). The chain diagram is then
mjcf.diagrams.ladder's extrapolation in N and resolved mask, with two changes that air makes:

* a stable point's max|mu| < 1 is not extrapolated (sigma is bounded below by 0 as for a
  Hamiltonian map, so its limit is 1) and it is never resolved: its least damped multiplier
  is a mode of the segments' scale, which the plates barely damp (blade-element strips feel
  no load from the spanwise slope rate), whose decay falls towards nothing as N grows
  (0.959, 0.983, 0.996 at N = 5, 10, 20; Phi = 60 deg, s = 0.64, Theta = 120 deg, Table 2
  in air) and which a reduced basis leaves out altogether (docs/derivations/air_chain.md
  section 6). Extrapolated, those values climb past 1 and invent instabilities. The
  verdict of a stable point holds (spot checks, validation/paper/spot_checks.py); its decay
  is the per-N array's, not a converged number.
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache
from pathlib import Path

import numpy as np
from flapwing.modal.air.floquet import RECHECK_BAND
from flapwing.modal.definition.conditions import SolverSettings
from flapwing.modal.definition.wing import WingDefinition
from flapwing.modal.diagram import (
    FORMAT_VERSION,
    StabilityDiagram,
    mesh_axes,
    run_locally,
    sweep_diagram,
)
from threadpoolctl import threadpool_limits

from ..air.continuous import CirculatoryProbe
from ..air.reduced import AirChainBasis, AirColumn, air_chain_basis, air_column
from ..chain.fluid import ChainFluid
from ..linear.reduced import RETAINED_MODES, RITZ_TOLERANCE, WHOLE_CHAIN_FRACTION
from .ladder import BASIS_REACH, MODAL_ONLY_FIELDS, ladder_diagram

# Magnus steps per flap period. Against 256 steps (docs/derivations/air_chain.md section 6):
# 1e-8 .. 2e-4 of max|mu| at stable points, a few per cent at max|mu| ~ 20; the verdicts near
# |mu| = 1 are recomputed with twice the steps (RECHECK_BAND).
COLUMN_STEPS = 64
COLUMNS_AT_ONCE = 8  # columns tabulated before their points run on the threads


class AirChainColumns:
    """One N of a chain diagram in a fluid: the basis, the columns, the points of a block.

    Called as a block task of modal.diagram.sweep_diagram. Picklable without its basis and
    tables (a Dask worker builds its own), so only the inputs travel.

    Parameters
    ----------
    wing : WingDefinition
        Undamped.
    fluid : ChainFluid
        Of density > 0.
    feather_stroke_deg : float
        Theta, deg.
    segments : int
        N.
    hinge_order : {"bend-twist", "twist-bend"}
    steps : int, optional
        Magnus steps per flap period (default COLUMN_STEPS).
    """

    def __init__(
        self,
        wing: WingDefinition,
        fluid: ChainFluid,
        feather_stroke_deg: float,
        segments: int,
        hinge_order: str = "bend-twist",
        steps: int = COLUMN_STEPS,
    ):
        self.wing, self.fluid = wing, fluid
        self.feather_stroke_deg, self.segments = float(feather_stroke_deg), segments
        self.hinge_order, self.steps = hinge_order, steps
        self._basis: AirChainBasis | None = None
        self._local = threading.local()

    def __getstate__(self) -> dict:
        return {**self.__dict__, "_basis": None, "_local": None}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state, _local=threading.local())

    @property
    def basis(self) -> AirChainBasis:
        """The chain in its fluid at s = 1 and its reduced polynomial part (built once)."""
        if self._basis is None:
            self._basis = air_chain_basis(self.wing, self.segments, self.fluid, self.hinge_order)
        return self._basis

    @property
    def minimum_ratio(self) -> float:
        """s below which the basis is not trusted (0: the whole chain).

        mjcf.diagrams.ladder.BASIS_REACH over the lowest frequency left out.
        """
        return BASIS_REACH / self.basis.lowest_truncated_frequency

    def column(self, flap_stroke_deg: float, steps: int) -> AirColumn:
        """The column Phi at ``steps`` Magnus steps per flap period.

        Parameters
        ----------
        flap_stroke_deg : float
        steps : int

        Returns
        -------
        AirColumn
        """
        basis = self.basis
        probe = getattr(self._local, "probe", None)
        if probe is None:  # one per thread: a probe holds its own MjData
            probe = self._local.probe = CirculatoryProbe(basis.chain)
        return air_column(
            basis,
            probe,
            float(flap_stroke_deg),
            self.feather_stroke_deg,
            self.wing.kinematics,
            steps,
        )

    def __call__(self, flap_strokes_deg: np.ndarray, ratios: np.ndarray):
        """max|mu| over one flap period and the Magnus steps of the rows ``ratios``.

        Parameters
        ----------
        flap_strokes_deg : ndarray
            Every column of the mesh (Phi, deg).
        ratios : ndarray
            The block's rows (s).

        Returns
        -------
        max_multiplier : ndarray, shape (rows, columns)
            inf where it exceeds float64 (deep in a tongue at low s).
        steps : ndarray of int32, same shape
        """
        shape = (ratios.size, flap_strokes_deg.size)
        growth = np.empty(shape)
        steps = np.full(shape, self.steps, dtype=np.int32)
        with threadpool_limits(limits=1, user_api="blas"):
            self._sweep(flap_strokes_deg, ratios, np.arange(flap_strokes_deg.size), growth)
            near = np.abs(np.expm1(np.minimum(growth, 1.0))) < RECHECK_BAND
            columns = np.flatnonzero(near.any(axis=0))
            finer = np.empty(shape)
            self._sweep(flap_strokes_deg, ratios, columns, finer, near, 2 * self.steps)
            growth[near], steps[near] = finer[near], 2 * self.steps
        with np.errstate(over="ignore"):
            return np.exp(growth), steps

    def _sweep(self, strokes, ratios, columns, growth, where=None, steps=None) -> None:
        """sigma at the points of ``columns`` (those in ``where`` if given), into ``growth``."""
        steps = steps or self.steps
        _ = self.basis  # built here, not in the threads
        for start in range(0, columns.size, COLUMNS_AT_ONCE):
            chosen = columns[start : start + COLUMNS_AT_ONCE]
            built = list(_pool().map(lambda j: (j, self.column(strokes[j], steps)), chosen))
            jobs = [
                (j, column, i)
                for j, column in built
                for i in range(ratios.size)
                if where is None or where[i, j]
            ]

            def run(job):
                j, column, i = job
                growth[i, j] = column.growth(float(ratios[i]))

            list(_pool().map(run, jobs))


@lru_cache(maxsize=1)
def _pool() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=os.cpu_count() or 1, thread_name_prefix="flapwing-air")


def air_chain_metadata(
    columns: AirChainColumns, flap_strokes_deg, ratios, settings: SolverSettings
) -> dict:
    """Every input of one chain diagram in a fluid at one N (its checkpoint fingerprint).

    Parameters
    ----------
    columns : AirChainColumns
    flap_strokes_deg, ratios : ndarray
        The mesh.
    settings : SolverSettings
        Its epsilon (Eq. 43).

    Returns
    -------
    dict
    """
    wing = columns.wing
    return {
        "format_version": FORMAT_VERSION,
        "quantity": "max |Floquet multiplier| over one flap period (2 pi) of the MuJoCo chain",
        "model": "chain",
        "wing": {k: v for k, v in wing.describe().items() if k not in MODAL_ONLY_FIELDS},
        "feather_stroke_deg": columns.feather_stroke_deg,
        "segments": columns.segments,
        "hinge_order": columns.hinge_order,
        "fluid": columns.fluid.describe(),
        "reduction": {
            "retained_modes": RETAINED_MODES,
            "ritz_tolerance": RITZ_TOLERANCE,
            "whole_chain_fraction": WHOLE_CHAIN_FRACTION,
        },
        "solver": {
            "method": "fourth-order Magnus, drag and lift tabulated per Phi column "
            "(mjcf.diagrams.air)",
            "steps_per_period": columns.steps,
            "recheck_band": RECHECK_BAND,
        },
        "flap_strokes_deg": {
            "min": float(flap_strokes_deg[0]),
            "max": float(flap_strokes_deg[-1]),
            "count": len(flap_strokes_deg),
        },
        "ratios": {"min": float(ratios[0]), "max": float(ratios[-1]), "count": len(ratios)},
        "epsilon": settings.epsilon,
    }


def air_segment_diagram(
    columns: AirChainColumns,
    out: Path,
    flap_strokes_deg,
    ratios,
    settings: SolverSettings = SolverSettings(),
    progress=None,
    runner=run_locally,
) -> StabilityDiagram:
    """The reduced chain's diagram in its fluid at one N, kept as out/chain_N{N}.npz.

    A finished file of the same inputs is reused; otherwise the sweep resumes from
    out/chain_N{N}.partial.npz (modal.diagram's checkpoint contract).

    Parameters
    ----------
    columns : AirChainColumns
    out : Path
    flap_strokes_deg, ratios : ndarray
    settings : SolverSettings
    progress : callable, optional
        The sweep's progress(done_rows, total_rows).
    runner : callable
        The block runner.

    Returns
    -------
    StabilityDiagram
        Metadata also ``basis_minimum_ratio``, ``basis_size`` and ``stable_values_resolved``
        (False: module docstring).
    """
    metadata = air_chain_metadata(columns, flap_strokes_deg, ratios, settings)
    final = out / f"chain_N{columns.segments}.npz"
    if final.exists():
        done = StabilityDiagram.load(final)
        if {k: done.metadata.get(k) for k in metadata} == metadata:
            return done
    partial = out / f"chain_N{columns.segments}.partial.npz"
    diagram = sweep_diagram(
        None,
        metadata,
        flap_strokes_deg,
        ratios,
        settings,
        partial,
        progress,
        runner=runner,
        block_task=columns,
    )
    basis = columns.basis
    diagram.metadata["basis_minimum_ratio"] = columns.minimum_ratio
    diagram.metadata["basis_size"] = int(basis.basis.shape[1])
    diagram.metadata["stable_values_resolved"] = False  # module docstring
    diagram.save(final)
    partial.unlink(missing_ok=True)
    return diagram


def compute_air_chain_diagram(
    wing: WingDefinition,
    fluid: ChainFluid,
    feather_stroke_deg: float,
    segments,
    out,
    flap_strokes_deg=None,
    ratios=None,
    settings: SolverSettings = SolverSettings(),
    hinge_order: str = "bend-twist",
    progress=None,
    runner=run_locally,
    steps: int = COLUMN_STEPS,
) -> StabilityDiagram:
    """The chain's stability diagram in a fluid, extrapolated in N (module docstring).

    Parameters
    ----------
    wing : WingDefinition
        Undamped (the chain has joint damping only).
    fluid : ChainFluid
        Of density > 0.
    feather_stroke_deg : float
        Theta, deg.
    segments : tuple of int
        N doubling, e.g. (20, 40, 80).
    out : path
        Folder for the per-N diagrams and their checkpoints.
    flap_strokes_deg, ratios : array_like, optional
        The mesh (default the paper's 601 x 601).
    settings : SolverSettings
        Its epsilon.
    hinge_order : {"bend-twist", "twist-bend"}
    progress : callable, optional
        progress(message) before each N, and the sweep's progress(done, total) through
        ``progress.rows`` if it has one.
    runner : callable
        The block runner (local or validation.runs.cluster.dask_runner).
    steps : int, optional
        Magnus steps per flap period (default COLUMN_STEPS).

    Returns
    -------
    StabilityDiagram
        As mjcf.diagrams.ladder.compute_chain_diagram's (module docstring: stable points).
    """
    flap_strokes_deg, ratios = mesh_axes(flap_strokes_deg, ratios)
    out = Path(out)
    diagrams = []
    for count in segments:
        if progress:
            progress(f"chain N = {count} in {_medium(fluid)}: identify, reduce, sweep")
        columns = AirChainColumns(wing, fluid, feather_stroke_deg, count, hinge_order, steps)
        diagrams.append(
            air_segment_diagram(
                columns,
                out,
                flap_strokes_deg,
                ratios,
                settings,
                getattr(progress, "rows", None),
                runner,
            )
        )
    return ladder_diagram(diagrams, segments)


def _medium(fluid: ChainFluid) -> str:
    return f"a fluid of rho-hat = {fluid.density_ratio:.6g}"


__all__ = [
    "COLUMN_STEPS",
    "AirChainColumns",
    "air_chain_metadata",
    "air_segment_diagram",
    "compute_air_chain_diagram",
]
