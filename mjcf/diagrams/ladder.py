"""Stability diagrams of the MuJoCo chain itself: ``flapwing diagram --model chain``.

For each N of a doubling ladder the chain is identified once from ``mj_inverse`` at s = 1
(mjcf.linear.reduced.chain_modes: the frame-rate matrices do not depend on Phi or Theta, and on s
only through the springs), reduced onto its lowest nonrotating modes plus their static
corrections, and swept over the mesh by the modal model's Floquet kernels
(modal.solvers.frame_stiffness, modal.diagram.sweep_diagram): one resumable diagram per N,
``chain_N{N}.npz``. By default every N is swept together in two stages, the step rule
everywhere and then the refinement only where a value is reported or the verdict is not yet
certain (mjcf/diagrams/sweep.py, docs/derivations/chain_diagrams.md); ``ChainShortcuts.none()``
sweeps one N after another and refines every strongly unstable point (the uniform sweep).
The chain diagram is then the per-point Richardson extrapolation in N
with the observed order (modal/solvers/extrapolation.py), falling back to first order, the
chain's measured order under feathering (docs/derivations/lag_kinematics.md), where the three values
are not monotone.

The output is a modal-style diagram (``diagram.npz`` / ``.json``) with the extra arrays
``max_multiplier_by_segments`` (len(segments), ratios, strokes), ``segments``,
``observed_order`` (NaN where not observed) and ``resolved``, with the meaning of every
diagram's (modal.solvers.resolution): False where max|mu| exceeds RESOLVED_MAX_MULTIPLIER or the
refinement stopped unconverged at some N, or s lies below some N's ``basis_minimum_ratio``
(the truncated modes within mjcf.linear.reduced.BASIS_REACH flap frequencies). There the verdict
holds but the number converges neither in N nor, at N >= 40, in the basis
(docs/derivations/where_the_paper_is_wrong.md, section 2).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from flapwing.modal.definition.conditions import SolverSettings
from flapwing.modal.definition.wing import WingDefinition
from flapwing.modal.diagram import (
    FORMAT_VERSION,
    StabilityDiagram,
    fingerprint,
    mesh_axes,
    refinement_metadata,
    run_locally,
    sweep_diagram,
)
from flapwing.modal.solvers.extrapolation import ORDER_RANGE, richardson
from flapwing.modal.solvers.frame_stiffness import FrameRateStiffness
from flapwing.modal.solvers.resolution import resolved_values

from ..chain.model import BEND_TWIST
from ..linear.reduced import (
    BASIS_REACH,
    RETAINED_MODES,
    RITZ_TOLERANCE,
    WHOLE_CHAIN_FRACTION,
    chain_modes,
)
from .adaptive import AdaptiveLadder, oracle_diagram
from .sweep import ChainSegment, ChainShortcuts, StagedSweep

# The N of a chain diagram's ladder: doubling for Richardson in N, from N = 20 where the
# reduced basis is the whole chain (docs/derivations/where_the_paper_is_wrong.md, section 2)
SEGMENT_LADDER = (20, 40, 80)
LADDER_TEXT = ",".join(map(str, SEGMENT_LADDER))  # as --segments takes it
FALLBACK_ORDER = 1.0  # the chain's measured order in N with feathering or coupling
# The wing's entries that only the modal model reads: the chain has its own modes and lag
# kinematics and refuses damping (mjcf.chain.damping.require_undamped), so they are not recorded
MODAL_ONLY_FIELDS = ("bending_modes", "torsion_modes", "lag_kinematics", "damping")


def chain_metadata(
    wing: WingDefinition,
    feather_stroke_deg: float,
    segments: int,
    modes,
    flap_strokes_deg,
    ratios,
    settings: SolverSettings,
) -> dict:
    """Every input of one chain diagram at N segments (its checkpoint fingerprint).

    Parameters
    ----------
    wing : WingDefinition
    feather_stroke_deg : float
    segments : int
    modes : ChainModes
    flap_strokes_deg, ratios : ndarray
        The mesh.
    settings : SolverSettings
    """
    return {
        "format_version": FORMAT_VERSION,
        "quantity": "max |Floquet multiplier| over one flap period (2 pi) of the MuJoCo chain",
        "model": "chain",
        "wing": {k: v for k, v in wing.describe().items() if k not in MODAL_ONLY_FIELDS},
        "feather_stroke_deg": float(feather_stroke_deg),
        "segments": segments,
        "hinge_order": modes.hinge_order,
        "reduction": {
            "retained_modes": RETAINED_MODES,
            "ritz_tolerance": RITZ_TOLERANCE,
            "whole_chain_fraction": WHOLE_CHAIN_FRACTION,
            "size": None,
        },
        "solver": {"method": settings.method, **refinement_metadata(FrameRateStiffness)},
        "flap_strokes_deg": {
            "min": float(flap_strokes_deg[0]),
            "max": float(flap_strokes_deg[-1]),
            "count": len(flap_strokes_deg),
        },
        "ratios": {"min": float(ratios[0]), "max": float(ratios[-1]), "count": len(ratios)},
        "epsilon": settings.epsilon,
    }


def chain_segment(
    wing: WingDefinition,
    feather_stroke_deg: float,
    segments: int,
    flap_strokes_deg,
    ratios,
    settings: SolverSettings = SolverSettings(),
    hinge_order: str = "bend-twist",
) -> ChainSegment:
    """The reduced chain of one N, its stiffness at Theta and its diagram's inputs.

    Parameters
    ----------
    wing, feather_stroke_deg, segments, flap_strokes_deg, ratios, settings, hinge_order
        As for :func:`segment_diagram`.

    Returns
    -------
    ChainSegment
        Its metadata is :func:`chain_metadata` with the reduced size; its basis minimum
        ratio BASIS_REACH over the lowest truncated frequency (derived from the inputs, so
        not part of the fingerprint).
    """
    modes = chain_modes(wing, segments, hinge_order)
    reduced = modes.reduced(RETAINED_MODES, RITZ_TOLERANCE)
    metadata = chain_metadata(
        wing, feather_stroke_deg, segments, modes, flap_strokes_deg, ratios, settings
    )
    metadata["reduction"]["size"] = reduced.mass.shape[0]
    minimum_ratio = BASIS_REACH / modes.lowest_truncated_frequency(RETAINED_MODES, RITZ_TOLERANCE)
    stiffness = FrameRateStiffness(
        reduced, wing.kinematics, feather_stroke_deg, float(np.max(flap_strokes_deg))
    )
    return ChainSegment(segments, stiffness, metadata, minimum_ratio)


def finished_segment(path: Path, metadata: dict, minimum_ratio: float):
    """The per-N diagram at ``path`` if it was made from ``metadata``, else None.

    Parameters
    ----------
    path : Path
        chain_N<N>.npz.
    metadata : dict
        The inputs it must have been made from.
    minimum_ratio : float
        Its basis minimum ratio, written into a file made before that was recorded.

    Returns
    -------
    StabilityDiagram or None
    """
    if not path.exists():
        return None
    done = StabilityDiagram.load(path)
    if {k: done.metadata.get(k) for k in metadata} != metadata:
        return None
    if done.metadata.get("basis_minimum_ratio") != minimum_ratio:  # an older file
        done.metadata["basis_minimum_ratio"] = minimum_ratio
        done.save(path)
    return done


def segment_diagram(
    wing: WingDefinition,
    feather_stroke_deg: float,
    segments: int,
    out: Path,
    flap_strokes_deg,
    ratios,
    settings: SolverSettings = SolverSettings(),
    hinge_order: str = BEND_TWIST,
    progress=None,
    runner=run_locally,
) -> StabilityDiagram:
    """The reduced chain's diagram at N = ``segments``, kept as out/chain_N{N}.npz.

    A finished file of the same inputs is reused; otherwise the sweep resumes from
    out/chain_N{N}.partial.npz (modal.diagram's checkpoint contract).

    Parameters
    ----------
    wing, feather_stroke_deg, segments, out, flap_strokes_deg, ratios, settings, hinge_order
        As for :func:`compute_chain_diagram`, with one N.
    progress : callable, optional
        The sweep's progress(done_rows, total_rows).
    runner : callable
        The block runner.
    """
    segment = chain_segment(
        wing, feather_stroke_deg, segments, flap_strokes_deg, ratios, settings, hinge_order
    )
    metadata, minimum_ratio = segment.metadata, segment.basis_minimum_ratio
    final = out / f"chain_N{segments}.npz"
    done = finished_segment(final, metadata, minimum_ratio)
    if done is not None:
        return done
    diagram = sweep_diagram(
        segment.stiffness,
        metadata,
        flap_strokes_deg,
        ratios,
        settings,
        out / f"chain_N{segments}.partial.npz",
        progress,
        runner=runner,
    )
    diagram.metadata["basis_minimum_ratio"] = minimum_ratio
    diagram.save(final)
    (out / f"chain_N{segments}.partial.npz").unlink(missing_ok=True)
    return diagram


def resolved_points(diagrams) -> np.ndarray:
    """Where every N's max|mu| is resolved (modal.solvers.resolution) and its basis is trusted.

    Parameters
    ----------
    diagrams : sequence of StabilityDiagram
        The per-N diagrams (:func:`segment_diagram`; metadata ``basis_minimum_ratio``, and
        ``stable_values_resolved`` False where a stable point's max|mu| is not a converged
        number of the chain: in a fluid, mjcf.diagrams.air).

    Returns
    -------
    ndarray of bool, shape (ratios, strokes)
    """
    resolved = np.ones(diagrams[0].max_multiplier.shape, dtype=bool)
    for diagram in diagrams:
        resolved &= resolved_values(diagram.max_multiplier, diagram.steps)
        resolved &= (diagram.ratios >= diagram.metadata["basis_minimum_ratio"])[:, None]
        if not diagram.metadata.get("stable_values_resolved", True):
            resolved &= diagram.unstable
    return resolved


def extrapolate(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per point: the Richardson limit in N of max|mu| and the observed order (NaN if not).

    The extrapolation is done on the growth per period sigma = ln max|mu| (Eq. 43's
    quantity, docs/derivations/where_the_paper_is_wrong.md, section 2), not on max|mu| itself. Both
    converge at the same order in N, and near |mu| = 1 they agree to second order in
    sigma; but deep in an unstable region the chain's values at N = 20, 40, 80 can differ by
    orders of magnitude (1e74, 6e71, 1e66 at Phi = 180 deg, s = 0.1, Theta = 120 deg), and a
    linear step in max|mu| then lands below 1: a point unstable at every N was reported
    stable. In sigma the step is 170 -> 151 -> ~137, still unstable.

    Parameters
    ----------
    values : ndarray, shape (len(segments), rows, columns)
        max|mu| for N doubling.

    Returns
    -------
    limit : ndarray, shape (rows, columns)
        exp of the extrapolated sigma, at least 1 (an undamped Hamiltonian map has
        max|mu| >= 1: a limit below is round-off of values at 1; in a fluid a stable point's
        max|mu| < 1 is not extrapolated either, mjcf.diagrams.air).
    order : ndarray
        The observed order used, NaN where the fallback order was used or N converged.
    """
    growth = np.log(np.maximum(values, 1.0))
    # beyond float64 at some N: no number to step; NaN at some N: not computed (a filled
    # point of an adaptive mesh, mjcf/diagrams/adaptive.py)
    limit = np.where(np.isnan(growth).any(axis=0), np.nan, np.inf)
    order = np.full(values.shape[1:], np.nan)
    for index in zip(*np.nonzero(np.isfinite(growth).all(axis=0))):
        column = [float(v) for v in growth[(slice(None), *index)]]
        limit[index], used, observed = richardson(column, FALLBACK_ORDER)
        if observed and used is not None:
            order[index] = used
    return np.exp(np.maximum(limit, 0.0)), order


def compute_chain_diagram(
    wing: WingDefinition,
    feather_stroke_deg: float,
    segments,
    out,
    flap_strokes_deg=None,
    ratios=None,
    settings: SolverSettings = SolverSettings(),
    hinge_order: str = BEND_TWIST,
    progress=None,
    runner=run_locally,
    shortcuts: ChainShortcuts = ChainShortcuts(),
) -> StabilityDiagram:
    """The chain's stability diagram, extrapolated in N (module docstring).

    Parameters
    ----------
    wing : WingDefinition
        Undamped (the chain has joint damping only).
    feather_stroke_deg : float
        Theta, deg.
    segments : tuple of int
        N doubling, e.g. (20, 40, 80).
    out : path
        Folder for the per-N diagrams and their checkpoints.
    flap_strokes_deg, ratios : array_like, optional
        The mesh (default the paper's 601 x 601).
    settings : SolverSettings
    hinge_order : {"bend-twist", "twist-bend"}
    progress : callable, optional
        progress(message) before each N, and the sweep's progress(done, total) through
        ``progress.rows`` if it has one.
    runner : callable
        The block runner (local or validation.runs.cluster.dask_runner).
    shortcuts : ChainShortcuts
        The staged sweep's shortcuts (mjcf/diagrams/sweep.py); ``ChainShortcuts.none()``: the
        uniform sweep of every N, every point refined where strongly unstable.

    Returns
    -------
    StabilityDiagram
        Extrapolated max|mu|; arrays ``max_multiplier_by_segments``, ``segments``,
        ``observed_order`` and ``resolved`` (module docstring).
    """
    flap_strokes_deg, ratios = mesh_axes(flap_strokes_deg, ratios)
    out = Path(out)
    inputs = (wing, feather_stroke_deg, segments, out, flap_strokes_deg, ratios, settings)
    if shortcuts.used:
        diagrams = staged_diagrams(*inputs, hinge_order, progress, runner, shortcuts)
    else:
        diagrams = uniform_diagrams(*inputs, hinge_order, progress, runner)
    return ladder_diagram(diagrams, segments)


def uniform_diagrams(
    wing, feather_stroke_deg, segments, out, flap_strokes_deg, ratios, settings, hinge_order,
    progress, runner,
) -> list[StabilityDiagram]:  # fmt: skip
    """Each N's diagram by the uniform sweep (:func:`segment_diagram`), one after another.

    Parameters
    ----------
    wing, feather_stroke_deg, segments, out, flap_strokes_deg, ratios, settings, hinge_order
        As for :func:`compute_chain_diagram` (checked axes).
    progress, runner
        As for :func:`compute_chain_diagram`.

    Returns
    -------
    list of StabilityDiagram
        One per N.
    """
    diagrams = []
    for count in segments:
        if progress:
            progress(f"chain N = {count}: identify, reduce, sweep")
        diagrams.append(
            segment_diagram(
                wing,
                feather_stroke_deg,
                count,
                out,
                flap_strokes_deg,
                ratios,
                settings,
                hinge_order,
                getattr(progress, "rows", None),
                runner,
            )
        )
    return diagrams


def staged_diagrams(
    wing, feather_stroke_deg, segments, out, flap_strokes_deg, ratios, settings, hinge_order,
    progress, runner, shortcuts: ChainShortcuts,
) -> list[StabilityDiagram]:  # fmt: skip
    """Every N's diagram by the staged sweep (mjcf/diagrams/sweep.py), all N together.

    Finished per-N files of the same inputs (ladder and shortcuts included: which points
    are refined depends on every N) are reused; stages resume from their
    checkpoints, which are removed once the per-N files are written.

    Parameters
    ----------
    wing, feather_stroke_deg, segments, out, flap_strokes_deg, ratios, settings, hinge_order
        As for :func:`compute_chain_diagram` (checked axes).
    progress, runner, shortcuts
        As for :func:`compute_chain_diagram`.

    Returns
    -------
    list of StabilityDiagram
        One per N, with the arrays ``refined`` (the points refined) and
        ``rule_max_multiplier`` (the rule's values before refinement).
    """
    if progress:
        progress(f"chain N = {'/'.join(map(str, segments))}: identify and reduce")
    ladder = []
    for count in segments:
        segment = chain_segment(
            wing, feather_stroke_deg, count, flap_strokes_deg, ratios, settings, hinge_order
        )
        segment.metadata.update(ladder=list(segments), shortcuts=shortcuts.describe())
        ladder.append(segment)
    finished = [
        finished_segment(out / f"chain_N{s.segments}.npz", s.metadata, s.basis_minimum_ratio)
        for s in ladder
    ]
    if all(d is not None for d in finished):
        return finished

    def to_diagrams(results, refined):
        return [
            staged_segment_diagram(s, flap_strokes_deg, ratios, results[s.segments], refined)
            for s in ladder
        ]

    if shortcuts.adaptive is None:
        sweep = StagedSweep(ladder, flap_strokes_deg, ratios, shortcuts, out, runner, progress)
        diagrams = to_diagrams(*sweep.run())
    else:
        oracle = None
        if shortcuts.adaptive.oracle_modes is not None:
            oracle = oracle_diagram(
                wing, feather_stroke_deg, flap_strokes_deg, ratios, settings,
                shortcuts.adaptive, out,
                fingerprint(ladder[0].metadata, flap_strokes_deg, ratios), runner,
            ).unstable  # fmt: skip
        sweep = AdaptiveLadder(
            ladder, flap_strokes_deg, ratios, shortcuts, out, runner, progress, to_diagrams,
            lambda per_n: ladder_diagram(per_n, segments).unstable,
        )  # fmt: skip
        diagrams = sweep.run(oracle)
    for segment, diagram in zip(ladder, diagrams):
        diagram.save(out / f"chain_N{segment.segments}.npz")
    sweep.remove_checkpoints()
    return diagrams


def staged_segment_diagram(
    segment: ChainSegment, flap_strokes_deg, ratios, result, refined
) -> StabilityDiagram:
    """One N's diagram from the staged sweep's values (over T) and refined points.

    Parameters
    ----------
    segment : ChainSegment
    flap_strokes_deg, ratios : ndarray
        The mesh.
    result : mjcf.diagrams.sweep.StageValues
    refined : dict of int to ndarray of bool
        The points refined at each N.

    Returns
    -------
    StabilityDiagram
        Over the flap period, with the arrays ``refined`` and ``rule_max_multiplier``.
    """
    stiffness = segment.stiffness
    metadata = {
        **segment.metadata,
        "elapsed_seconds": result.seconds,
        "basis_minimum_ratio": segment.basis_minimum_ratio,
        "refinement_capped_points": int((result.steps < 0).sum()),
    }
    arrays = {
        "refined": refined[segment.segments],
        "rule_max_multiplier": stiffness.to_flap_period(result.rule_values),
    }
    return StabilityDiagram(
        flap_strokes_deg,
        ratios,
        stiffness.to_flap_period(result.values),
        result.steps.astype(np.int32),
        metadata,
        arrays,
    )


def ladder_diagram(diagrams, segments) -> StabilityDiagram:
    """The chain diagram of a ladder of per-N diagrams: extrapolated in N, resolved mask.

    Parameters
    ----------
    diagrams : sequence of StabilityDiagram
        One per N, same mesh (:func:`segment_diagram`, or mjcf.diagrams.air's in a fluid).
    segments : tuple of int
        The N of each.

    Returns
    -------
    StabilityDiagram
        Extrapolated max|mu|; arrays ``max_multiplier_by_segments``, ``segments``,
        ``observed_order``, ``resolved`` (module docstring).
    """
    flap_strokes_deg, ratios = diagrams[-1].flap_strokes_deg, diagrams[-1].ratios
    by_segments = np.array([d.max_multiplier for d in diagrams])
    limit, order = extrapolate(by_segments)
    resolved = resolved_points(diagrams)
    metadata = {
        **{
            k: v
            for k, v in diagrams[-1].metadata.items()
            if k
            not in (
                "segments",
                "elapsed_seconds",
                "resumed_rows",
                "refinement_capped_points",
                "basis_minimum_ratio",
                "stable_values_resolved",
            )
        },
        "basis_minimum_ratio_by_segments": {
            str(n): d.metadata["basis_minimum_ratio"] for n, d in zip(segments, diagrams)
        },
        "segments": list(segments),
        # fractions of the whole mesh: a filled point (adaptive mesh) counts as neither
        "extrapolation": {
            "method": "Richardson in N of ln max|mu| per point, observed order in "
            f"{list(ORDER_RANGE)}, else order {FALLBACK_ORDER:g}",
            "observed_fraction": float(np.isfinite(order).mean()),
        },
        "resolved_fraction": float(resolved.mean()),
        # the per-N files' own seconds, so that a rerun reusing them reports the same
        "elapsed_seconds": sum(d.metadata.get("elapsed_seconds", 0.0) for d in diagrams),
        "refinement_capped_points": sum(int((np.asarray(d.steps) < 0).sum()) for d in diagrams),
    }
    arrays = {
        "max_multiplier_by_segments": by_segments,
        "segments": np.array(segments),
        "observed_order": order,
        "resolved": resolved,
    }
    if "computed" in diagrams[-1].arrays:  # an adaptive mesh: the verdict at filled points too
        arrays.update(
            computed=diagrams[-1].arrays["computed"],
            unstable=diagrams[-1].arrays["ladder_unstable"],
        )
        metadata["computed_fraction"] = diagrams[-1].metadata["computed_fraction"]
    return StabilityDiagram(
        flap_strokes_deg, ratios, limit, np.zeros_like(diagrams[-1].steps), metadata, arrays
    )
