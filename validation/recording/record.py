"""record(): the MuJoCo chain deforming, beside the modal models, as a Rerun recording.

The chain is run homogenised from a tip perturbation (or forced from rest), the modal
models from the same tip deflection (Eq. 36), all sampled at the same frames; the scene
(validation/recording/scene.py) is then written with its blueprint and notes. The entity
tree is described in validation/recording/entities.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from flapwing.mjcf.chain.damping import damping_ratio_to_beta
from flapwing.mjcf.chain.model import build_chain
from flapwing.mjcf.chain.motion import PrescribedMotion
from flapwing.mjcf.estimators import stepping_chain
from flapwing.mjcf.linear.subspace import rollout_growth
from flapwing.modal.definition.conditions import FlightCondition, require_condition
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.wing import WingDefinition, require_wing
from flapwing.modal.solvers.resolution import Resolution

from . import colours
from .chain_frames import frame_aligned, run_chain
from .entities import PER_PERIOD
from .layout import blueprint
from .models import ShownModel, run_model
from .notes import notes
from .scene import Scene, anchored_amplitude, chain_track, display_scale, modal_track
from .writer import write_recording

LARGEST_TIP = 0.02  # the simulated tip deflection stays below this (R): linear, far from folding
START_TIP = 0.01  # the default start, where the growth over the recording allows it


@dataclass
class Recording:
    """What :func:`record` wrote, with the values it logged (for tests and reports).

    Attributes
    ----------
    path : Path
        The .rrd file.
    tau : ndarray (F,)
        The frames' nondimensional times (omega = 1), from 0.
    tip_bending, tip_torsion : ndarray (F,)
        The chain's unscaled tip w-hat (over R) and gamma-hat (rad) against the rigid wing.
    scale : float
        The deformation scale of the 3D views (the plots are unscaled).
    growth_per_period : float or None
        The chain's sigma = ln max|mu| per flap period from restarted rollouts; None for a
        forced run.
    entities : tuple of str
        The entity paths written.
    amplitude : float
        The start's tip deflection (over R).
    frames_per_period : int
        F per flap period.
    modal : dict
        Each shown model's key to its TimeResponse at the chain's frames (empty when
        forced).
    """

    path: Path
    tau: np.ndarray
    tip_bending: np.ndarray
    tip_torsion: np.ndarray
    scale: float
    growth_per_period: float | None
    entities: tuple[str, ...]
    amplitude: float = 0.0
    frames_per_period: int = 0
    modal: dict = field(default_factory=dict)  # model key -> TimeResponse at the frames
    # the chain's growth as the rollouts resolve it (modal.solvers.resolution); None for a forced
    # run
    chain_resolution: Resolution | None = None


def _recording(path, scene: Scene, frames, entities, runs) -> Recording:
    """The Recording of a written file: the chain's frames and each model's response."""
    return Recording(
        path=Path(path),
        tau=frames.tau,
        tip_bending=frames.tip_bending,
        tip_torsion=frames.tip_torsion,
        scale=scene.scale,
        growth_per_period=scene.sigma,
        entities=entities,
        amplitude=scene.amplitude,
        frames_per_period=scene.frames_per_period,
        modal={run.model.key: run.response for run in runs},
        chain_resolution=scene.chain_resolution,
    )


def record(
    path,
    wing: WingDefinition,
    condition: FlightCondition,
    segments: int = 10,
    periods: int = 4,
    frames_per_period: int = 50,
    forced: bool = False,
    amplitude: float | None = None,
    modal_wing: WingDefinition | None = None,
    case_name: str = "",
    joint_damping: float = 0.0,
    description: str = "",
    models: tuple[ShownModel, ...] | None = None,
    explanation: tuple[str, ...] = (),
) -> Recording:
    """Simulate the chain and the modal models and write the recording ``path`` (.rrd).

    Parameters
    ----------
    path : path
        The .rrd file, written atomically.
    wing : WingDefinition
        The chain's wing (no damping: ``joint_damping``).
    condition : FlightCondition
    segments : int
        N of the chain.
    periods : int
        Flap periods recorded.
    frames_per_period : int
        Frames per flap period; must divide 100 (the timeline counts hundredths of a period).
    forced : bool
        The physical run from rest instead of the homogenised run from a tip perturbation
        (then no modal model is shown: Eq. 36 has no forcing).
    amplitude : float, optional
        Start tip deflection (over R). Default START_TIP, or smaller where the growth over
        ``periods`` would take the tip beyond LARGEST_TIP (feathering grows 5.8 times per
        period at N = 10).
    modal_wing : WingDefinition, optional
        The one modal model shown when ``models`` is not given (default: ``wing``).
    case_name : str
        The validation case, for the notes' title.
    description : str
        One line under the title.
    joint_damping : float
        zeta_w1 of the chain's stiffness-proportional joint damping.
    models : tuple of ShownModel, optional
        The modal models drawn beside the chain.
    explanation : tuple of str
        Markdown paragraphs added to the notes (the case, its validation numbers).

    Returns
    -------
    Recording

    Raises
    ------
    SimulationDiverged
        When the chain's run diverges (then no file is written).
    """
    wing, condition = require_wing(wing), require_condition(condition)
    _check_frames(frames_per_period)
    motion = _motion(wing, condition, segments, joint_damping, frames_per_period)
    fit, amplitude = _growth_and_start(motion, forced, periods, amplitude)
    sigma = None if fit is None else fit.growth_per_period
    resolution = None if fit is None else fit.resolution
    frames = run_chain(motion, amplitude, periods, frames_per_period, forced)
    shown = models or (ShownModel("modal", "modal", modal_wing or wing),)
    runs = (
        []
        if forced
        else [run_model(m, condition, amplitude, periods, frames_per_period) for m in shown]
    )
    scale = display_scale(frames, runs, float(wing.chord(np.array([1.0]))[0]), forced)
    chain = motion.chain
    scene = Scene(
        condition=condition,
        tau=frames.tau,
        drives=frames.drives,
        chain=chain_track(chain, frames, wing, scale, f"chain (MuJoCo, N = {segments})"),
        models=[modal_track(run, scale, colours.model_colour(i)) for i, run in enumerate(runs)],
        scale=scale,
        amplitude=amplitude,
        periods=periods,
        frames_per_period=frames_per_period,
        forced=forced,
        chain_facts=dict(
            segments=segments, steps_per_period=motion.steps_per_period, joint_damping=joint_damping
        ),
        case_name=case_name,
        description=description,
        explanation=tuple(explanation),
        sigma=sigma,
        chain_resolution=resolution,
        envelope_amplitude=None
        if forced
        else anchored_amplitude(frames.tau, frames.tip_bending, sigma, frames_per_period),
    )
    entities = write_recording(path, scene, blueprint(scene), notes(scene))
    return _recording(path, scene, frames, entities, runs)


def _growth_and_start(motion, forced: bool, periods: int, amplitude: float | None):
    """The rollout estimator's fit of the chain's growth (None when forced) and the start's
    tip deflection."""
    # the envelope grows at the rollout estimator's rate for the same homogenised problem
    fit = None if forced else rollout_growth(motion, periods=max(24, periods))
    if amplitude is None:
        growth = 0.0 if forced else max(fit.growth_per_period, 0.0)
        amplitude = min(START_TIP, LARGEST_TIP * math.exp(-growth * periods))
    return fit, amplitude


def _check_frames(frames_per_period: int) -> None:
    if (
        not isinstance(frames_per_period, int)
        or frames_per_period < 1
        or PER_PERIOD % frames_per_period
    ):
        raise ParameterError(
            "frames_per_period",
            frames_per_period,
            f"must divide {PER_PERIOD}: the frames fall on hundredths of a flap period",
        )


def _motion(wing, condition, segments, joint_damping, frames_per_period) -> PrescribedMotion:
    """The chain with MuJoCo's step for the flight condition, shortened to whole frames."""
    ratio = condition.cantilever_frequency_ratio
    beta = damping_ratio_to_beta(joint_damping, ratio)
    chain = build_chain(wing, segments, ratio, joint_damping_ratio=beta)
    chain = frame_aligned(stepping_chain(chain, condition, wing.kinematics), frames_per_period)
    return PrescribedMotion(chain, condition, wing.kinematics)
