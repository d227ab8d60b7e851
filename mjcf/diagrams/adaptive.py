"""A chain diagram on an adaptive mesh: the staged sweep only where the verdict needs it.

``flapwing diagram --model chain --adaptive STRIDE``. The levels of mjcf/diagrams/adaptive_mesh.py
each run the staged sweep of mjcf/diagrams/sweep.py at every N on the level's new points (its
stages checkpointed under the level's name), and classify them by the ladder's verdict, the
limit in N of Eq. (43) (mjcf.diagrams.ladder.ladder_diagram). The oracle is the modal model's
diagram of the same mesh and Theta for the chain's continuum limit, the section-rigid beam
like with like (modal.definition.wing.WingDefinition.chain_limit), at few modes: cheap, and with
tongues where the chain's are (docs/derivations/chain_diagrams.md, section 4).

A computed point gets exactly the staged sweep's values; a filled point gets the ladder's
verdict from its cell's corners and no value (NaN, ``computed`` False). The per-N diagrams
carry ``computed`` and the ladder's verdict ``ladder_unstable`` at every point, the chain
diagram ``computed`` and ``unstable`` (modal.diagram.StabilityDiagram.unstable).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from flapwing.modal.diagram import StabilityDiagram, compute_diagram, run_locally

from .adaptive_mesh import AdaptiveMesh, adaptive_verdicts
from .sweep import StagedSweep, StageValues

ORACLE_FILE = "modal_oracle.npz"
ORACLE_CHECKPOINT = "modal_oracle.partial.npz"


def oracle_diagram(
    wing, feather_stroke_deg, flap_strokes_deg, ratios, settings, mesh: AdaptiveMesh, out: Path,
    chain_fingerprint: str, runner=run_locally,
) -> StabilityDiagram:  # fmt: skip
    """The modal oracle (module docstring), reused from ``out`` when made for the same diagram.

    Parameters
    ----------
    wing : WingDefinition
        The chain's wing (undamped).
    feather_stroke_deg : float
    flap_strokes_deg, ratios : ndarray
        The chain diagram's mesh.
    settings : SolverSettings
    mesh : AdaptiveMesh
        Its ``oracle_modes``.
    out : Path
        The chain diagram's folder: ``modal_oracle.npz`` and, while it is computed, its
        checkpoint ``modal_oracle.partial.npz``.
    chain_fingerprint : str
        The chain diagram's (modal.diagram.fingerprint of its inputs, the adaptive mesh's
        included): an oracle file made for another diagram is recomputed.
    runner : callable

    Returns
    -------
    StabilityDiagram
    """
    path = out / ORACLE_FILE
    if path.exists():
        done = StabilityDiagram.load(path)
        if done.metadata.get("chain_fingerprint") == chain_fingerprint:
            return done
    modal = wing.with_modes(*mesh.oracle_modes).chain_limit()
    checkpoint = out / ORACLE_CHECKPOINT
    diagram = compute_diagram(
        modal, feather_stroke_deg, flap_strokes_deg, ratios, settings, checkpoint, runner=runner
    )
    diagram.metadata["chain_fingerprint"] = chain_fingerprint
    diagram.save(path)
    checkpoint.unlink(missing_ok=True)
    return diagram


class AdaptiveLadder:
    """The per-N values of an adaptive chain diagram, filled in level by level.

    Parameters
    ----------
    ladder : list of mjcf.diagrams.sweep.ChainSegment
    flap_strokes_deg, ratios : ndarray
    shortcuts : mjcf.diagrams.sweep.ChainShortcuts
        With ``adaptive`` set.
    out : Path
    runner, progress
        As for mjcf.diagrams.sweep.StagedSweep.
    to_diagrams : callable
        to_diagrams(results, refined) -> the per-N diagrams (mjcf.diagrams.ladder.staged_diagrams).
    verdict_of : callable
        verdict_of(diagrams) -> the ladder's verdict at every point.
    """

    def __init__(
        self, ladder, flap_strokes_deg, ratios, shortcuts, out, runner, progress, to_diagrams,
        verdict_of,
    ):  # fmt: skip
        self.ladder, self.shortcuts, self.out = ladder, shortcuts, out
        self.flap_strokes_deg, self.ratios = flap_strokes_deg, ratios
        self.runner, self.progress = runner, progress
        self.to_diagrams, self.verdict_of = to_diagrams, verdict_of
        shape = (ratios.size, flap_strokes_deg.size)
        self.results = {
            s.segments: StageValues(
                np.full(shape, np.nan), np.zeros(shape, np.int64), 0.0, np.full(shape, np.nan)
            )
            for s in ladder
        }
        self.refined = {s.segments: np.zeros(shape, dtype=bool) for s in ladder}
        self.checkpoints: list[Path] = []  # every level's stage checkpoints

    def classify(self, level: int, points: np.ndarray) -> np.ndarray:
        """The staged sweep at ``points`` (every N), merged in; the ladder's verdict there.

        Parameters
        ----------
        level : int
            The adaptive mesh's level (names the stages' checkpoints).
        points : ndarray of bool
            The mesh points to compute.

        Returns
        -------
        ndarray of bool
            Unstable (the limit in N, Eq. 43) at ``points``, in row-major order.
        """
        if self.progress is not None:
            self.progress(f"adaptive mesh, level {level}: {int(points.sum())} points")
        sweep = StagedSweep(
            self.ladder,
            self.flap_strokes_deg,
            self.ratios,
            self.shortcuts,
            self.out,
            self.runner,
            self.progress,
            points=points,
            label=f".level{level}",
        )
        results, refined = sweep.run()
        self.checkpoints += sweep.checkpoints
        for n, result in results.items():
            if np.isnan(result.values[points]).any():  # a bug: a wanted point not computed
                raise RuntimeError(f"level {level}, N = {n}: points without a value")
            merged = self.results[n]
            merged.values[points] = result.values[points]
            merged.steps[points] = result.steps[points]
            merged.rule_values[points] = result.rule_values[points]
            merged.seconds += result.seconds
            self.refined[n] |= refined[n] & points
        return self.verdict_of(self.to_diagrams(self.results, self.refined))[points]

    def remove_checkpoints(self) -> None:
        """Delete every level's stage checkpoints (once the per-N diagrams are written)."""
        for path in self.checkpoints:
            path.unlink(missing_ok=True)

    def run(self, oracle: np.ndarray | None) -> list[StabilityDiagram]:
        """Every level; the per-N diagrams with ``computed`` and ``ladder_unstable``.

        Parameters
        ----------
        oracle : ndarray of bool or None
            The modal oracle's verdict at every mesh point (:func:`oracle_diagram`).

        Returns
        -------
        list of StabilityDiagram
            One per N, NaN where filled.
        """
        verdict, computed = adaptive_verdicts(
            self.results[self.ladder[0].segments].values.shape,
            self.shortcuts.adaptive,
            self.classify,
            oracle,
        )
        diagrams = self.to_diagrams(self.results, self.refined)
        for diagram in diagrams:
            diagram.arrays.update(computed=computed, ladder_unstable=verdict)
            diagram.metadata["computed_fraction"] = float(computed.mean())
        return diagrams
