"""Stability diagrams over (Phi, omega_w1/omega): resumable sweeps and their files.

Storage is one compressed .npz per diagram holding the coordinates, max|mu| per point,
the step counts and every input as a JSON string (``metadata_json``), plus the same
metadata in a readable .json sidecar. This needs nothing beyond numpy (NetCDF through
xarray would add two dependencies for the same content) and round-trips exactly.

The mesh is cut into fixed blocks of rows (rows are values of s), the same for every
runner, so a run on a cluster and a local run compute the same points the same way. A
checkpoint file is written about every CHECKPOINT_SECONDS of work and on interruption; a
run resumed with identical inputs skips the finished rows. A checkpoint of other inputs
or one that cannot be read is never overwritten or deleted: the run is refused with a
message saying what to do.
"""

from __future__ import annotations

import hashlib
import json
import time
import zipfile
from collections.abc import Callable, Iterable, Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .air.floquet import air_solver_metadata
from .air.stiffness import AirCondition, AirStiffness
from .definition import quantities as qty
from .definition.conditions import INSTABILITY_EPSILON, SolverSettings
from .definition.errors import ParameterError
from .definition.wing import WingDefinition, require_wing
from .floquet import max_multipliers
from .provenance import provenance
from .results import to_json, write_json_atomic, write_npz_atomic
from .solvers.adiabatic import MAX_REFINED_STEPS
from .solvers.resolution import resolved_values
from .solvers.stiffness import PeriodicStiffness, TabulatedStiffness

PAPER_GRID = 601  # points per side in all the paper's diagrams
PAPER_MAX_STROKE = 180.0  # deg
PAPER_MAX_RATIO = 4.0  # omega_w1/omega
# 2: strongly unstable points refined a posteriori (modal.solvers.adiabatic); a version-1 checkpoint
# would mix two kernels and is refused
FORMAT_VERSION = 2
CHECKPOINT_SECONDS = 10.0
POINTS_PER_BLOCK = 8192  # a block is whole rows of about this many points
_CORE_ARRAYS = ("flap_strokes_deg", "ratios", "max_multiplier", "steps", "metadata_json")


@dataclass
class StabilityDiagram:
    """max|mu| over one flap period on a (ratio rows) x (stroke columns) mesh.

    Attributes
    ----------
    flap_strokes_deg, ratios : ndarray
        The mesh columns (Phi, deg) and rows (s).
    max_multiplier : ndarray, shape (rows, columns)
        max|mu| over 2 pi (Eq. 42).
    steps : ndarray
        Integration steps per point (0 where a diagram is derived, e.g. extrapolated),
        negated where the adiabatic refinement reached its cap unconverged (modal.solvers.adiabatic;
        counted in metadata ``refinement_capped_points``).
    metadata : dict
        Every input, JSON-serialisable (also the .json sidecar).
    arrays : dict of ndarray
        Further named arrays saved with the diagram, e.g. a chain diagram's
        ``max_multiplier_by_segments`` and ``observed_order``.
    """

    flap_strokes_deg: np.ndarray
    ratios: np.ndarray
    max_multiplier: np.ndarray
    steps: np.ndarray
    metadata: dict = field(default_factory=dict)
    arrays: dict = field(default_factory=dict)

    @property
    def epsilon(self) -> float:
        """epsilon of the verdict (Eq. 43): the metadata's, else INSTABILITY_EPSILON (1e-5)."""
        return float(self.metadata.get("epsilon", INSTABILITY_EPSILON))

    @property
    def unstable(self) -> np.ndarray:
        """Eq. (43): max|eig Q| > 1 + epsilon, or the array ``unstable`` where one is stored.

        An adaptive chain diagram (mjcf/diagrams/adaptive.py) stores its verdict, since its
        filled points have a verdict and no max|mu|.
        """
        if "unstable" in self.arrays:
            return np.asarray(self.arrays["unstable"], dtype=bool)
        return self.max_multiplier > 1.0 + self.epsilon

    @property
    def growth_per_period(self) -> np.ndarray:
        """sigma = ln max|mu| per flap period at every point (docs/derivations/model.md, 4)."""
        return np.log(self.max_multiplier)

    def unstable_fraction(self, max_ratio: float | None = None) -> float:
        """The fraction of mesh points that are unstable (:attr:`unstable`).

        Parameters
        ----------
        max_ratio : float, optional
            Count only the rows with s <= ``max_ratio``; default every row.

        Returns
        -------
        float
            Between 0 and 1.
        """
        rows = self.ratios <= (max_ratio if max_ratio is not None else np.inf)
        return float(self.unstable[rows].mean())

    def save(self, path) -> Path:
        """Write PATH.npz and its PATH.json sidecar atomically.

        The .npz holds the mesh, max|mu|, the steps, the metadata as a JSON string and
        every array of :attr:`arrays`; the .json sidecar holds the metadata and the
        provenance (command and versions) of the process writing it.

        Parameters
        ----------
        path : path
            The file; its suffix is replaced by .npz (and .json for the sidecar).

        Returns
        -------
        Path
            The .npz written.
        """
        path = Path(path).with_suffix(".npz")
        write_npz_atomic(
            path,
            flap_strokes_deg=self.flap_strokes_deg,
            ratios=self.ratios,
            max_multiplier=self.max_multiplier,
            steps=self.steps,
            metadata_json=np.array(to_json(self.metadata)),
            **self.arrays,
        )
        write_json_atomic(path.with_suffix(".json"), {**self.metadata, "provenance": provenance()})
        return path

    @classmethod
    def load(cls, path) -> StabilityDiagram:
        """Read a diagram written by :meth:`save`.

        Parameters
        ----------
        path : path
            The .npz (any suffix is replaced by .npz); the sidecar is not read.

        Returns
        -------
        StabilityDiagram
            Every array besides the core ones in :attr:`arrays`.
        """
        with np.load(Path(path).with_suffix(".npz")) as data:
            arrays = {k: data[k] for k in data.files if k not in _CORE_ARRAYS}
            return cls(
                data["flap_strokes_deg"],
                data["ratios"],
                data["max_multiplier"],
                data["steps"],
                json.loads(str(data["metadata_json"])),
                arrays,
            )


def paper_axes(
    grid: int = PAPER_GRID,
    max_stroke_deg: float = PAPER_MAX_STROKE,
    max_ratio: float = PAPER_MAX_RATIO,
):
    """The paper's square mesh: 0 <= Phi <= 180 deg, 0 <= s <= 4, ``grid`` points per side.

    Parameters
    ----------
    grid : int
        Points per side, both ends included (the paper's diagrams: 601).
    max_stroke_deg : float
        The largest flap stroke Phi, deg.
    max_ratio : float
        The largest s = omega_w1/omega.

    Returns
    -------
    flap_strokes_deg, ratios : ndarray (grid,)
        Equispaced from 0 to each maximum.

    Raises
    ------
    ParameterError
        A value outside its quantity's range (modal.definition.quantities).
    """
    grid = qty.GRID(grid, "grid")
    max_stroke_deg = qty.MAX_STROKE(max_stroke_deg, "max_stroke_deg")
    max_ratio = qty.MAX_RATIO(max_ratio, "max_ratio")
    return np.linspace(0.0, max_stroke_deg, grid), np.linspace(0.0, max_ratio, grid)


def near_boundary(unstable: np.ndarray) -> np.ndarray:
    """Mesh points with a verdict change within one cell (3 x 3 neighbourhood).

    Parameters
    ----------
    unstable : ndarray of bool, shape (rows, columns)
        The verdicts, e.g. :attr:`StabilityDiagram.unstable`.

    Returns
    -------
    ndarray of bool, same shape
        True where the 3 x 3 neighbourhood (clipped at the edges) holds both verdicts.
    """
    from scipy.ndimage import maximum_filter, minimum_filter

    as_int = np.asarray(unstable).astype(np.int8)
    return maximum_filter(as_int, size=3, mode="nearest") != minimum_filter(
        as_int, size=3, mode="nearest"
    )


def diagram_metadata(
    wing: WingDefinition,
    feather_stroke_deg: float,
    flap_strokes_deg,
    ratios,
    settings: SolverSettings,
    stiffness: PeriodicStiffness,
) -> dict:
    """Every input of a diagram, JSON-serialisable (its fingerprint is taken from this).

    Parameters
    ----------
    wing : WingDefinition
        Recorded as ``wing.describe()``.
    feather_stroke_deg : float
        Theta, deg.
    flap_strokes_deg, ratios : ndarray
        The mesh columns (Phi, deg) and rows (s); their ends and counts are recorded.
    settings : SolverSettings
        Recorded field by field, with epsilon (Eq. 43).
    stiffness : PeriodicStiffness
        Its integrated period (pi or 2 pi), whether it is reversible (Theta = 0) and its
        adiabatic refinement settings (:func:`refinement_metadata`).

    Returns
    -------
    dict
        With ``format_version``; two diagrams are the same computation only if these agree.
    """
    return {
        "format_version": FORMAT_VERSION,
        "quantity": "max |Floquet multiplier| over one flap period (2 pi)",
        "wing": wing.describe(),
        "feather_stroke_deg": float(feather_stroke_deg),
        "flap_strokes_deg": {
            "min": float(flap_strokes_deg[0]),
            "max": float(flap_strokes_deg[-1]),
            "count": len(flap_strokes_deg),
        },
        "ratios": {"min": float(ratios[0]), "max": float(ratios[-1]), "count": len(ratios)},
        "epsilon": settings.epsilon,
        "solver": {
            "method": "Blanes-Moan SRKN_11^b order 6, symplectic",
            **asdict(settings),
            "integrated_period": stiffness.period,
            "reversible_half_period": stiffness.reversible,
            **refinement_metadata(stiffness),
        },
    }


def refinement_metadata(stiffness) -> dict:
    """The adiabatic method's a posteriori refinement settings (part of a fingerprint).

    Parameters
    ----------
    stiffness : TabulatedStiffness
        Its ``refine_above``, ``refine_below`` and ``refine_tolerance`` (modal.solvers.adiabatic).

    Returns
    -------
    dict
        ``{"adiabatic_refinement": {"above", "tolerance", "max_steps"[, "below"]}}``.
    """
    refinement = {
        "above": stiffness.refine_above,
        "tolerance": stiffness.refine_tolerance,
        "max_steps": MAX_REFINED_STEPS,
    }
    if np.isfinite(stiffness.refine_below):  # none for the chain: its files stay as they were
        refinement["below"] = stiffness.refine_below
    return {"adiabatic_refinement": refinement}


def fingerprint(metadata: dict, flap_strokes_deg, ratios) -> str:
    """The SHA-256 of a computation's inputs and mesh: a checkpoint belongs to it if equal.

    Parameters
    ----------
    metadata : dict
        Every input (JSON-serialisable).
    flap_strokes_deg, ratios : ndarray
        The mesh.

    Returns
    -------
    str
        Hex digest.
    """
    digest = hashlib.sha256(to_json(metadata).encode())
    digest.update(np.ascontiguousarray(flap_strokes_deg, dtype=float).tobytes())
    digest.update(np.ascontiguousarray(ratios, dtype=float).tobytes())
    return digest.hexdigest()


def _summary(metadata: dict) -> str:
    """The settings of a checkpoint in a few words, for a refusal message."""
    wing = metadata.get("wing", {})
    strokes, ratios = metadata.get("flap_strokes_deg", {}), metadata.get("ratios", {})
    model = (
        f"chain N = {metadata.get('segments')}"
        if metadata.get("model") == "chain"
        else f"modes {wing.get('bending_modes')}+{wing.get('torsion_modes')}, "
        f"lag kinematics {wing.get('lag_kinematics')}"
    )
    return (
        f"Theta = {metadata.get('feather_stroke_deg')} deg, {ratios.get('count')} x "
        f"{strokes.get('count')} points up to Phi = {strokes.get('max')}, s = {ratios.get('max')}, "
        + model
    )


# --- blocks and runners ---------------------------------------------------------------
@dataclass(frozen=True)
class Block:
    """Rows first..stop-1 of the mesh: the unit of work and of checkpointing.

    Attributes
    ----------
    index : int
        Its place in the fixed partition (:func:`blocks_of`).
    first, stop : int
        The first row and one past the last.
    """

    index: int
    first: int
    stop: int


def blocks_of(rows: int, columns: int, points_per_block: int = POINTS_PER_BLOCK) -> list[Block]:
    """The fixed partition of the mesh into blocks of whole rows.

    It depends only on the mesh and ``points_per_block``, never on the runner, so that a
    resumed or distributed run computes every row in the same block as the first run.

    Parameters
    ----------
    rows, columns : int
        The mesh's size (rows are values of s).
    points_per_block : int
        Points per block, rounded down to whole rows (at least one row).

    Returns
    -------
    list of Block
        Consecutive; the last may be shorter.
    """
    per_block = max(1, points_per_block // columns)
    return [
        Block(i, first, min(first + per_block, rows))
        for i, first in enumerate(range(0, rows, per_block))
    ]


def block_values(
    stiffness: TabulatedStiffness,
    flap_strokes_deg: np.ndarray,
    ratios: np.ndarray,
    settings: SolverSettings,
):
    """max|mu| and steps of the rows ``ratios`` (a block): the task a runner executes.

    Parameters
    ----------
    stiffness : TabulatedStiffness
        K(tau) of the wing (Eq. 36) or of a reduced chain.
    flap_strokes_deg : ndarray
        All the mesh columns (Phi, deg).
    ratios : ndarray
        The block's rows (s).
    settings : SolverSettings

    Returns
    -------
    max_multiplier, steps : ndarray, shape (rows, columns)
        max|mu| over 2 pi (Eq. 42) and the steps of each point, as
        :func:`flapwing.modal.floquet.max_multipliers` returns them.
    """
    strokes, block_ratios = np.meshgrid(flap_strokes_deg, ratios)
    values, counts = max_multipliers(stiffness, strokes, block_ratios, settings)
    return values.reshape(ratios.size, -1), counts.reshape(ratios.size, -1)


BlockRunner = Callable[[Iterable[Block], Callable], Iterator[tuple[Block, tuple]]]


def run_locally(blocks: Iterable[Block], task: Callable) -> Iterator[tuple[Block, tuple]]:
    """The default runner: blocks one after another in this process (threads inside).

    Parameters
    ----------
    blocks : iterable of Block
    task : callable
        task(block) computes one block.

    Yields
    ------
    block, result : Block, tuple
        Each block with ``task(block)``, in the order given.
    """
    for block in blocks:
        yield block, task(block)


class RowCheckpoint:
    """The partial-diagram file: refuse foreign or unreadable ones, write finished rows.

    Parameters
    ----------
    path : path or None
        The .npz file (None: no checkpoint, nothing is written).
    fingerprint : str
        :func:`fingerprint` of the computation; a file of another is refused.
    metadata : dict
        Stored with the values, for the refusal message of a later run.
    shape : tuple of int
        (rows, columns) of the mesh.
    """

    def __init__(self, path, fingerprint: str, metadata: dict, shape):
        self.path = None if path is None else Path(path)
        self.fingerprint, self.metadata, self.shape = fingerprint, metadata, shape
        self.last_write = time.perf_counter()

    def load(self):
        """The stored values, steps and finished rows (NaN, 0, False where none).

        Returns
        -------
        max_multiplier, steps, done : ndarray
            Shapes ``shape``, ``shape`` and (rows,).

        Raises
        ------
        ParameterError
            If the file cannot be read or belongs to other settings (it is left as it is).
        """
        max_multiplier = np.full(self.shape, np.nan)
        steps = np.zeros(self.shape, dtype=np.int32)
        done = np.zeros(self.shape[0], dtype=bool)
        if self.path is None or not self.path.exists():
            return max_multiplier, steps, done
        try:
            with np.load(self.path) as data:
                stored = (
                    str(data["fingerprint"]),
                    data["max_multiplier"],
                    data["steps"],
                    data["done"],
                )
                metadata = json.loads(str(data["metadata_json"])) if "metadata_json" in data else {}
        except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as exc:
            raise ParameterError(
                str(self.path),
                "unreadable checkpoint",
                f"cannot be read ({type(exc).__name__}); it was left as it is: "
                "move or delete it to start the diagram afresh",
            ) from None
        if stored[0] != self.fingerprint or stored[1].shape != self.shape:
            raise ParameterError(
                str(self.path),
                "a partial diagram of other settings",
                f"it holds {int(stored[3].sum())} finished rows of "
                f"{_summary(metadata)}; it is never overwritten: rerun with those "
                "settings to finish it (not possible if another flapwing version's solver "
                "wrote it), or move it away (or choose another --out)",
            )
        return stored[1].copy(), stored[2].copy(), stored[3].copy()

    def write(self, max_multiplier, steps, done, force: bool = False) -> None:
        """Write the file atomically, at most every CHECKPOINT_SECONDS unless ``force``.

        Parameters
        ----------
        max_multiplier, steps, done : ndarray
            As :meth:`load` returns them.
        force : bool
            Write now (on interruption or at the end of a stage).
        """
        if self.path is None:
            return
        now = time.perf_counter()
        if force or now - self.last_write >= CHECKPOINT_SECONDS:
            write_npz_atomic(
                self.path,
                fingerprint=np.array(self.fingerprint),
                max_multiplier=max_multiplier,
                steps=steps,
                done=done,
                metadata_json=np.array(to_json(self.metadata)),
            )
            self.last_write = now


def _checked_axis(name: str, axis, quantity: qty.Quantity) -> np.ndarray:
    axis = np.asarray(axis, dtype=float)
    if (
        axis.ndim != 1
        or axis.size == 0
        or not np.all(np.isfinite(axis))
        or not all(quantity.contains(float(v)) for v in (axis.min(), axis.max()))
    ):
        raise ParameterError(
            name,
            f"array of {axis.size}",
            f"must be a non-empty 1-D array of values in {quantity.allowed} ({quantity.name})",
        )
    return axis


def compute_diagram(
    wing: WingDefinition,
    feather_stroke_deg: float = 0.0,
    flap_strokes_deg=None,
    ratios=None,
    settings: SolverSettings = SolverSettings(),
    checkpoint: str | Path | None = None,
    progress: Callable[[int, int], None] | None = None,
    points_per_block: int = POINTS_PER_BLOCK,
    runner: BlockRunner = run_locally,
    air: AirCondition | None = None,
) -> StabilityDiagram:
    """Floquet verdict on every mesh point; resumable through ``checkpoint``.

    Parameters
    ----------
    wing : WingDefinition
    feather_stroke_deg : float
        Theta, deg.
    flap_strokes_deg, ratios : array_like, optional
        The mesh columns (Phi, deg) and rows (s); default the paper's 601 x 601.
    settings : SolverSettings
    checkpoint : path, optional
        The partial-diagram file (module docstring).
    progress : callable, optional
        progress(done_rows, total_rows) after every block.
    points_per_block : int
        Size of the fixed blocks of rows.
    runner : callable
        runner(blocks, task) yields (block, task(block)) as blocks finish; the default runs
        them here, validation.runs.cluster runs them on Dask.
    air : AirCondition, optional
        The air around the wing (docs/derivations/air.md); default None: vacuum, the paper's
        model (a density ratio of 0 is the same diagram, to the bit).

    Returns
    -------
    StabilityDiagram
        Its metadata also has ``elapsed_seconds``, ``resumed_rows`` and ``resolved_fraction``;
        the array ``resolved`` is False where max|mu| is not a resolved number (above
        RESOLVED_MAX_MULTIPLIER, or the refinement stopped unconverged: modal.solvers.resolution,
        the meaning of a chain diagram's ``resolved``).

    Raises
    ------
    ParameterError
        Bad axes, or a checkpoint of other settings or one that cannot be read.
    KeyboardInterrupt
        After writing every finished block into the checkpoint.
    """
    wing = require_wing(wing)
    flap_strokes_deg, ratios = mesh_axes(flap_strokes_deg, ratios)
    feather_stroke_deg = qty.FEATHER_STROKE(feather_stroke_deg, "feather_stroke_deg")
    if air is not None and not air.is_vacuum:
        stiffness = AirStiffness(
            wing, feather_stroke_deg, air.density_ratio, air.model, float(flap_strokes_deg.max())
        )
    else:
        stiffness = PeriodicStiffness(wing, feather_stroke_deg, float(flap_strokes_deg.max()))
        stiffness.require_affordable(
            ratios.max() ** 2, np.radians(flap_strokes_deg.max()), settings
        )
    metadata = diagram_metadata(
        wing, feather_stroke_deg, flap_strokes_deg, ratios, settings, stiffness
    )
    if isinstance(stiffness, AirStiffness):
        metadata["air"] = air.describe()
        metadata["solver"] = air_solver_metadata()
    diagram = sweep_diagram(
        stiffness,
        metadata,
        flap_strokes_deg,
        ratios,
        settings,
        checkpoint,
        progress,
        points_per_block,
        runner,
    )
    resolved = resolved_values(diagram.max_multiplier, diagram.steps)
    diagram.arrays["resolved"] = resolved
    diagram.metadata["resolved_fraction"] = float(resolved.mean())
    return diagram


def mesh_axes(flap_strokes_deg=None, ratios=None) -> tuple[np.ndarray, np.ndarray]:
    """Checked mesh columns (Phi, deg) and rows (s); default the paper's 601 x 601.

    Parameters
    ----------
    flap_strokes_deg, ratios : array_like, optional
        Non-empty 1-D arrays of finite values within the flap-stroke and frequency-ratio
        ranges (modal.definition.quantities); default :func:`paper_axes`.

    Returns
    -------
    flap_strokes_deg, ratios : ndarray of float

    Raises
    ------
    ParameterError
        An axis that is empty, not 1-D, not finite or out of range.
    """
    default_strokes, default_ratios = paper_axes()
    flap_strokes_deg = _checked_axis(
        "flap_strokes_deg",
        default_strokes if flap_strokes_deg is None else flap_strokes_deg,
        qty.FLAP_STROKE,
    )
    ratios = _checked_axis(
        "ratios", default_ratios if ratios is None else ratios, qty.FREQUENCY_RATIO
    )
    return flap_strokes_deg, ratios


def sweep_diagram(
    stiffness: TabulatedStiffness,
    metadata: dict,
    flap_strokes_deg: np.ndarray,
    ratios: np.ndarray,
    settings: SolverSettings = SolverSettings(),
    checkpoint: str | Path | None = None,
    progress: Callable[[int, int], None] | None = None,
    points_per_block: int = POINTS_PER_BLOCK,
    runner: BlockRunner = run_locally,
    block_task: Callable[[np.ndarray, np.ndarray], tuple] | None = None,
) -> StabilityDiagram:
    """The resumable sweep behind :func:`compute_diagram`, for any tabulated stiffness.

    Parameters
    ----------
    stiffness : TabulatedStiffness or None
        The modal model's (Eq. 36) or a reduced chain's (modal.solvers.frame_stiffness); None with
        ``block_task``.
    metadata : dict
        Every input; the checkpoint's fingerprint is taken from it.
    flap_strokes_deg, ratios : ndarray
        Checked mesh axes (:func:`mesh_axes`).
    settings, checkpoint, progress, points_per_block, runner
        As for :func:`compute_diagram`.
    block_task : callable, optional
        ``block_task(flap_strokes_deg, block_ratios) -> (max_multiplier, steps)``, each of
        shape (rows, columns): the rows of a block computed by another method than the
        Floquet kernels of ``stiffness`` (the chain in a fluid, mjcf.diagrams.air).

    Returns
    -------
    StabilityDiagram
        Its metadata is ``metadata`` with ``elapsed_seconds``, ``resumed_rows`` and
        ``refinement_capped_points`` added.

    Raises
    ------
    ParameterError
        A checkpoint of other settings or one that cannot be read.
    RuntimeError
        When LAPACK failed at some points (after writing the checkpoint).
    KeyboardInterrupt
        After writing every finished block into the checkpoint.
    """
    shape = (ratios.size, flap_strokes_deg.size)
    store = RowCheckpoint(
        checkpoint, fingerprint(metadata, flap_strokes_deg, ratios), metadata, shape
    )
    max_multiplier, steps, done = store.load()
    resumed = int(done.sum())
    todo = [b for b in blocks_of(*shape, points_per_block) if not done[b.first : b.stop].all()]

    def task(block: Block):
        rows = ratios[block.first : block.stop]
        if block_task is not None:
            return block_task(flap_strokes_deg, rows)
        return block_values(stiffness, flap_strokes_deg, rows, settings)

    started = time.perf_counter()
    if progress is not None:
        progress(resumed, ratios.size)
    try:
        for block, (values, counts) in runner(todo, task):
            rows = slice(block.first, block.stop)
            max_multiplier[rows], steps[rows], done[rows] = values, counts, True
            store.write(max_multiplier, steps, done)
            if progress is not None:
                progress(int(done.sum()), ratios.size)
    except BaseException:
        store.write(max_multiplier, steps, done, force=True)
        raise
    failed = int(np.isnan(max_multiplier).sum())
    if failed:
        store.write(max_multiplier, steps, done, force=True)
        raise RuntimeError(f"{failed} points had a failed eigenvalue computation (LAPACK)")
    metadata = {
        **metadata,
        "elapsed_seconds": time.perf_counter() - started,
        "resumed_rows": resumed,
        "refinement_capped_points": int((steps < 0).sum()),
    }
    return StabilityDiagram(flap_strokes_deg, ratios, max_multiplier, steps, metadata)


def checkpoint_rows(checkpoint) -> int:
    """How many finished rows a checkpoint holds (0 if none).

    Parameters
    ----------
    checkpoint : path or None
        The partial-diagram file of :func:`compute_diagram`.

    Returns
    -------
    int
    """
    if checkpoint is None or not Path(checkpoint).exists():
        return 0
    with np.load(checkpoint) as data:
        return int(data["done"].sum())
