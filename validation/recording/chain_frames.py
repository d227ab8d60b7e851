"""The MuJoCo chain run for a recording: its frames, tip values and section geometry.

A frame is one recorded state; its geometry is given in the feather frame (x span, y chord
towards the leading edge, z normal = +w; docs/derivations/model.md, 5), so that the flapping and
feathering rotations are the frame's own and only the deformation is left. The displayed
wing multiplies every elastic hinge angle by the deformation scale and runs MuJoCo's
kinematics again, so each segment stays a rigid plate of the right chord.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from flapwing.mjcf.chain.model import ChainModel, with_timestep
from flapwing.mjcf.chain.motion import PrescribedMotion, state_slices
from flapwing.mjcf.chain.rollouts import run_rollouts
from flapwing.mjcf.linear.subspace import first_bending_shape

from .sections import sections_from_axis


@dataclass
class ChainFrames:
    """The recorded states of the chain and what is measured on them.

    Attributes
    ----------
    tau : ndarray (F,)
        Nondimensional time of each frame (omega = 1).
    states : ndarray (F, nstate)
        MuJoCo FULLPHYSICS states.
    drives : ndarray (F, 2)
        Flap and feather angles phi, theta (rad) as the drives followed them.
    tip_bending, tip_torsion : ndarray (F,)
        w-hat (over R) and gamma-hat (rad) of the tip section against the rigid wing.
    """

    tau: np.ndarray
    states: np.ndarray
    drives: np.ndarray
    tip_bending: np.ndarray
    tip_torsion: np.ndarray


def frame_aligned(chain: ChainModel, frames_per_period: int) -> ChainModel:
    """The chain with its step shortened so that a period holds whole frames of whole steps.

    The step picked for the flight condition (mjcf.chain.timestep) is a stability and accuracy
    bound; a shorter step keeps both, and recorded frames then fall exactly on k/F periods.

    Parameters
    ----------
    chain : ChainModel
    frames_per_period : int
        F.

    Returns
    -------
    ChainModel
        With a multiple of F steps per flap period.
    """
    steps = round(2.0 * math.pi / chain.timestep)
    aligned = math.ceil(steps / frames_per_period) * frames_per_period
    return chain if aligned == steps else with_timestep(chain, 2.0 * math.pi / aligned)


def run_chain(
    motion: PrescribedMotion,
    amplitude: float,
    periods: int,
    frames_per_period: int,
    forced: bool,
) -> ChainFrames:
    """Run the chain from its first bending shape (or from rest) and measure every frame.

    Parameters
    ----------
    motion : PrescribedMotion
        Its steps per period a multiple of ``frames_per_period`` (:func:`frame_aligned`).
    amplitude : float
        The start's tip deflection (homogenised runs).
    periods, frames_per_period : int
    forced : bool
        The physical run from rest instead of the homogenised run.

    Returns
    -------
    ChainFrames
        The start and ``periods`` x ``frames_per_period`` frames.

    Raises
    ------
    SimulationDiverged
    """
    chain = motion.chain
    shape = None if forced else first_bending_shape(chain, amplitude)
    start = motion.initial_state(shape)
    every = motion.steps_per_period // frames_per_period
    recorded = run_rollouts(motion, start, periods, homogenised=not forced, record_every=every)
    states = np.concatenate([start[None], recorded[0]], axis=0)
    tips = np.array([_tip_values(chain, state) for state in states])
    drives = states[:, state_slices(chain.model)[0]][:, chain.drive_dofs]
    return ChainFrames(states[:, 0].copy(), states, drives, tips[:, 0], tips[:, 1])


def _tip_values(chain: ChainModel, state: np.ndarray) -> tuple[float, float]:
    """Tip w-hat along the rigid tip's normal and the twist about its span."""
    model = chain.model
    qpos, _ = state_slices(model)
    data, rigid = mujoco.MjData(model), mujoco.MjData(model)
    data.qpos[:] = state[qpos]
    rigid.qpos[chain.drive_dofs] = data.qpos[chain.drive_dofs]
    mujoco.mj_kinematics(model, data)
    mujoco.mj_kinematics(model, rigid)
    rigid_axes = rigid.site("tip").xmat.reshape(3, 3)
    tip_w = float((data.site("tip").xpos - rigid.site("tip").xpos) @ rigid_axes[:, 2])
    relative = rigid_axes.T @ data.site("tip").xmat.reshape(3, 3)
    return tip_w, math.atan2(relative[2, 1], relative[1, 1])


def chain_stations(chain: ChainModel) -> np.ndarray:
    """Spanwise stations of the displayed chain.

    Parameters
    ----------
    chain : ChainModel

    Returns
    -------
    ndarray (N + 3,)
        The root, the first hinge (the clamped piece [0, D/2] is part of the hub), each
        body's middle and the tip.
    """
    layout = chain.layout
    return np.concatenate([[0.0, 0.5 * layout.element], layout.body_middles(), [1.0]])


def chain_sections(
    chain: ChainModel, state: np.ndarray, scale: float, chord: np.ndarray
) -> np.ndarray:
    """The chain's sections in the feather frame, every elastic hinge angle times ``scale``.

    Parameters
    ----------
    chain : ChainModel
    state : ndarray
        A FULLPHYSICS state.
    scale : float
        The deformation scale (0: the rigid wing).
    chord : ndarray (N + 3,)
        The chord at :func:`chain_stations`.

    Returns
    -------
    ndarray (N + 3, 3, 3)
        LE, EA, TE at :func:`chain_stations`.
    """
    model = chain.model
    data = mujoco.MjData(model)
    qpos, _ = state_slices(model)
    data.qpos[:] = state[qpos]
    data.qpos[chain.elastic_dofs] *= scale  # hinge joints: qpos index = dof index
    mujoco.mj_kinematics(model, data)
    frame = model.body("feather_frame").id
    to_frame = data.xmat[frame].reshape(3, 3)  # columns: the feather axes in world
    origin = data.xpos[frame]
    bodies = [model.body(f"seg_{j:02d}").id for j in range(1, chain.layout.segments + 1)]
    lengths = chain.layout.body_lengths()
    body_axes = data.xmat[bodies].reshape(-1, 3, 3)
    middles = data.xpos[bodies] + 0.5 * lengths[:, None] * body_axes[:, :, 0]
    axis_offset = chain.properties.axis_offset[0]  # the root joint's offset
    hub = np.array([[0.0, axis_offset, 0.0], [0.5 * chain.layout.element, axis_offset, 0.0]])
    points = np.vstack([hub, (np.vstack([middles, data.site("tip").xpos]) - origin) @ to_frame])
    chords = np.vstack(
        [
            np.tile([0.0, 1.0, 0.0], (2, 1)),
            body_axes[:, :, 1] @ to_frame,
            body_axes[-1:, :, 1] @ to_frame,
        ]
    )
    return sections_from_axis(points, chords, chord)
