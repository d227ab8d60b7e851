"""The chain diagram's sweep in stages, so that no refinement goes to numbers not reported.

A chain diagram (mjcf/diagrams/ladder.py) reports max|mu| only where it is resolved: at most
RESOLVED_MAX_MULTIPLIER at every N, and s above every N's basis reach. Elsewhere it reports
the verdict alone. The uniform sweep (mjcf.diagrams.ladder.segment_diagram) nevertheless refines
every strongly unstable point a posteriori (modal.solvers.adiabatic.refine_deep), and the 8 % of
points with max|mu| > 1e10 at Theta = 120 deg took most of its time. Here the ladder of N is
swept in two stages, every N of a stage together (one runner call: local, or every block on a
Dask cluster):

1. the rule: the adiabatic method's a-priori step rule with its refused eliminations and weak
   re-checks (modal.floquet.rule_multipliers), at every point and every N;
2. the refinement (modal.floquet.refined_multipliers), at every N, of every point at or above
   the stiffness's ``refine_above`` except the points mjcf.linear.resolved.skipped_points settles
   from the rule alone: certainly not resolved, and certainly unstable at every N and in the
   limit in N (docs/derivations/chain_diagrams.md).

Every other point gets the uniform sweep's refinement, so its value is the uniform sweep's.
Each stage is checkpointed per N (chain_N<N>.<stage>.partial.npz, values over the integrated
period T) and resumes to the bit.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from flapwing.modal.diagram import (
    POINTS_PER_BLOCK,
    Block,
    RowCheckpoint,
    blocks_of,
    fingerprint,
    run_locally,
)
from flapwing.modal.floquet import refined_multipliers, rule_multipliers
from flapwing.modal.solvers.frame_stiffness import FrameRateStiffness

from ..linear.resolved import skipped_points
from .adaptive_mesh import AdaptiveMesh


@dataclass(frozen=True)
class ChainShortcuts:
    """Which shortcuts of the staged sweep are used (module docstring).

    Attributes
    ----------
    skip_unreported : bool
        No refinement at the points mjcf.linear.resolved.skipped_points settles from the rule.
    predict_refusals : bool
        Start each point at the step count its refused eliminations would reach
        (modal.solvers.adiabatic.AdiabaticMethod.unrefused_steps) instead of climbing to it one
        evaluation at a time: the same steps, values within round-off.
    adaptive : AdaptiveMesh or None
        Compute only where the verdict needs it, fill the rest from the corners
        (mjcf/diagrams/adaptive.py); None: every mesh point.
    """

    skip_unreported: bool = True
    predict_refusals: bool = True
    adaptive: AdaptiveMesh | None = None

    @classmethod
    def none(cls) -> ChainShortcuts:
        """Every strongly unstable point refined, N after N (the uniform sweep)."""
        return cls(False, False)

    @property
    def used(self) -> bool:
        """Whether any shortcut is on (else mjcf.diagrams.ladder runs the uniform sweep)."""
        return self.skip_unreported or self.predict_refusals or self.adaptive is not None

    def describe(self) -> dict:
        """The settings, JSON-serialisable (part of a diagram's fingerprint)."""
        described = {
            "skip_unreported": self.skip_unreported,
            "predict_refusals": self.predict_refusals,
        }
        if self.adaptive is not None:  # absent otherwise: the full mesh's inputs are unchanged
            described["adaptive"] = self.adaptive.describe()
        return described


@dataclass(frozen=True)
class ChainSegment:
    """One N of the ladder: its reduced chain's stiffness and what decides its values.

    Attributes
    ----------
    segments : int
        N.
    stiffness : FrameRateStiffness
        The reduced chain at the diagram's Theta.
    metadata : dict
        Every input of its per-N diagram (mjcf.diagrams.ladder.chain_metadata).
    basis_minimum_ratio : float
        s below which its basis is not trusted (mjcf.diagrams.ladder.BASIS_REACH).
    """

    segments: int
    stiffness: FrameRateStiffness
    metadata: dict
    basis_minimum_ratio: float


@dataclass(frozen=True, eq=False)
class ChainBlock(Block):
    """Rows first..stop-1 of one N's mesh, and the points of them a stage computes.

    Attributes
    ----------
    segments : int
        N.
    points : ndarray of bool, shape (stop - first, columns)
        The points computed.
    values, steps : ndarray or None
        The rule's values (over T) and steps at those points (the refinement's input).
    """

    segments: int = 0
    points: np.ndarray = field(default=None)
    values: np.ndarray | None = None
    steps: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class StageTask:
    """The task of one stage: a ChainBlock's points through the rule or the refinement.

    Attributes
    ----------
    stiffnesses : dict of int to FrameRateStiffness
        By N.
    flap_strokes_deg, ratios : ndarray
        The mesh.
    refine : bool
        The refinement (else the rule).
    predict_refusals : bool
        The rule's start (ChainShortcuts).
    """

    stiffnesses: dict
    flap_strokes_deg: np.ndarray
    ratios: np.ndarray
    refine: bool
    predict_refusals: bool

    def __call__(self, block: ChainBlock):
        """(values over T, steps, seconds) at the block's points, in row-major order."""
        started = time.perf_counter()
        strokes, block_ratios = np.meshgrid(
            self.flap_strokes_deg, self.ratios[block.first : block.stop]
        )
        phi, s = strokes[block.points], block_ratios[block.points]
        stiffness = self.stiffnesses[block.segments]
        if self.refine:
            values, steps = refined_multipliers(
                stiffness, phi, s, block.values, block.steps, np.ones(phi.size, dtype=bool)
            )
        else:
            values, steps = rule_multipliers(stiffness, phi, s, self.predict_refusals)
        return values, steps, time.perf_counter() - started


@dataclass
class StageValues:
    """One N's values over T and steps on the mesh, as the stages fill them in.

    Attributes
    ----------
    values : ndarray
        max|mu| over T (NaN where not yet computed).
    steps : ndarray of int
    seconds : float
        Summed over the blocks computed in this run.
    rule_values : ndarray or None
        The rule's values over T before refinement (set by :meth:`StagedSweep.run`).
    """

    values: np.ndarray
    steps: np.ndarray
    seconds: float = 0.0
    rule_values: np.ndarray | None = None


class StagedSweep:
    """The stages of one chain diagram's ladder (module docstring).

    Parameters
    ----------
    ladder : list of ChainSegment
        N ascending.
    flap_strokes_deg, ratios : ndarray
        The mesh.
    shortcuts : ChainShortcuts
    out : Path
        Where the stages' checkpoints are kept.
    runner : callable
        The block runner (modal.diagram.run_locally or validation.runs.cluster.dask_runner).
    progress : callable, optional
        progress(message) before each stage, and its ``rows(done, total)`` if it has one.
    points_per_block : int
    points : ndarray of bool, optional
        The mesh points computed (default all; an adaptive mesh's level,
        mjcf/diagrams/adaptive_mesh.py). The others stay NaN.
    label : str
        Appended to the stages' names and checkpoints (an adaptive mesh's level).
    """

    def __init__(
        self,
        ladder,
        flap_strokes_deg,
        ratios,
        shortcuts: ChainShortcuts,
        out: Path,
        runner=run_locally,
        progress=None,
        points_per_block: int = POINTS_PER_BLOCK,
        points: np.ndarray | None = None,
        label: str = "",
    ):
        self.ladder, self.shortcuts, self.out = ladder, shortcuts, Path(out)
        self.label = label
        self.flap_strokes_deg, self.ratios = flap_strokes_deg, ratios
        self.shape = (ratios.size, flap_strokes_deg.size)
        self.runner, self.progress = runner, progress
        self.blocks = blocks_of(*self.shape, points_per_block)
        self.stiffnesses = {segment.segments: segment.stiffness for segment in ladder}
        self.points = np.ones(self.shape, dtype=bool) if points is None else points
        self.checkpoints: list[Path] = []  # every stage checkpoint opened, for cleaning up

    # --- the stages ---------------------------------------------------------------------
    def run(self) -> tuple[dict, dict]:
        """Both stages; the per-N values and the points refined at each N.

        Returns
        -------
        results : dict of int to StageValues
            Over T, refined where refined.
        refined : dict of int to ndarray of bool
            The points sent to the refinement at each N.
        """
        rule = self._stage("rule", {s.segments: self.points for s in self.ladder}, refine=False)
        over = {
            s.segments: s.stiffness.to_flap_period(rule[s.segments].values) for s in self.ladder
        }
        skipped = np.zeros(self.shape, dtype=bool)
        if self.shortcuts.skip_unreported:
            skipped = skipped_points(
                np.array([over[s.segments] for s in self.ladder]),
                self.ratios,
                [s.basis_minimum_ratio for s in self.ladder],
                min(s.stiffness.refine_above for s in self.ladder),
            )
        refine = {
            s.segments: (over[s.segments] >= s.stiffness.refine_above) & ~skipped
            for s in self.ladder
        }
        refined = self._stage("refine", refine, refine=True, inputs=rule)
        results = {}
        for n, wanted in refine.items():
            results[n] = StageValues(
                np.where(wanted, refined[n].values, rule[n].values),
                np.where(wanted, refined[n].steps, rule[n].steps),
                rule[n].seconds + refined[n].seconds,
                rule[n].values,
            )
        return results, refine

    def remove_checkpoints(self) -> None:
        """Delete the checkpoints this sweep's stages used (once the per-N diagrams are
        written); another run's checkpoints in the same folder are left alone."""
        for path in self.checkpoints:
            path.unlink(missing_ok=True)

    # --- one stage, every N ---------------------------------------------------------------
    def _stage(self, name: str, wanted: dict, refine: bool, inputs: dict | None = None):
        """Compute the ``wanted`` points of every N (checkpointed per N), return them."""
        name = f"{name}{self.label}"
        if self.progress is not None:
            count = sum(int(w.sum()) for w in wanted.values())
            self.progress(f"chain N = {'/'.join(map(str, wanted))}: {name}, {count} points")
        stores, state, jobs = {}, {}, []
        for segment in self.ladder:
            n = segment.segments
            # the points are part of the inputs: an adaptive level's depend on the levels
            # before it and on the oracle, so a checkpoint of other points is refused
            metadata = {**segment.metadata, "stage": name, "points": _digest(wanted[n])}
            path = self.out / f"chain_N{n}.{name}.partial.npz"
            self.checkpoints.append(path)
            stores[n] = RowCheckpoint(
                path,
                fingerprint(metadata, self.flap_strokes_deg, self.ratios),
                metadata,
                self.shape,
            )
            values, steps, done = stores[n].load()
            state[n] = [values, steps.astype(np.int64), done]
            for block in self.blocks:
                rows = slice(block.first, block.stop)
                points = wanted[n][rows]
                if not points.any():
                    done[rows] = True
                elif not done[rows].all():
                    jobs.append(self._job(len(jobs), block, n, points, inputs, refine))
        seconds = {n: 0.0 for n in state}
        self._run(
            jobs,
            state,
            stores,
            seconds,
            StageTask(
                self.stiffnesses,
                self.flap_strokes_deg,
                self.ratios,
                refine,
                self.shortcuts.predict_refusals,
            ),
        )
        return {n: StageValues(state[n][0], state[n][1], seconds[n]) for n in state}

    def _job(self, index, block, n, points, inputs, refine) -> ChainBlock:
        rows = slice(block.first, block.stop)
        values = steps = None
        if refine:
            values = inputs[n].values[rows][points]
            steps = inputs[n].steps[rows][points]
        return ChainBlock(index, block.first, block.stop, n, points, values, steps)

    def _run(self, jobs, state, stores, seconds, task) -> None:
        """Run the jobs, write each result once into its N's values and checkpoint."""
        total = sum(job.stop - job.first for job in jobs)
        finished, rows_done = set(), 0
        rows_progress = getattr(self.progress, "rows", None)
        try:
            for job, (values, steps, spent) in self.runner(jobs, task):
                if job.index in finished:
                    raise RuntimeError(f"block {job.index} was returned twice")
                finished.add(job.index)
                block_values, block_steps, done = state[job.segments]
                rows = slice(job.first, job.stop)
                block_values[rows][job.points] = values
                block_steps[rows][job.points] = steps
                done[rows] = True
                seconds[job.segments] += spent
                stores[job.segments].write(block_values, block_steps, done)
                rows_done += job.stop - job.first
                if rows_progress is not None:
                    rows_progress(rows_done, total)
        except BaseException:
            for n, store in stores.items():
                store.write(*state[n], force=True)
            raise
        for n, store in stores.items():
            store.write(*state[n], force=True)
        if len(finished) != len(jobs):
            raise RuntimeError(f"{len(jobs) - len(finished)} blocks were not returned")
        failed = sum(
            int(np.isnan(state[job.segments][0][job.first : job.stop][job.points]).sum())
            for job in jobs
        )
        if failed:
            raise RuntimeError(f"{failed} points had a failed eigenvalue computation (LAPACK)")


def _digest(points: np.ndarray) -> str:
    """Sixteen hex digits of a boolean mask of mesh points (part of a stage's fingerprint)."""
    return hashlib.sha1(np.packbits(points).tobytes()).hexdigest()[:16]
