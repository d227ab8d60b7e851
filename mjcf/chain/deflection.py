"""The deflection of the chain measured on MuJoCo states, exactly (no small-angle sums).

Everything is measured in the feather frame, where the rigid wing does not move: the tip
deflection w-hat is the tip site's displacement along the rigid tip's normal (the feather
frame's z, +w), the tip twist the rotation of the tip body about the rigid span, and the
segment rotation the angle of each segment's rotation against the rigid wing, the angle
that the hinges between it and the root add up to (arccos((tr R - 1)/2)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from .model import ChainModel
from .motion import state_slices


@dataclass(frozen=True)
class Deflection:
    """Deflection measures at a sequence of states.

    Attributes
    ----------
    tip_deflection : ndarray (K,)
        w-hat of the tip over R: along the rigid tip's normal, signed.
    tip_twist : ndarray (K,)
        gamma-hat of the tip body, rad, signed (nose up positive).
    segment_rotation : ndarray (K,)
        The largest rotation of any segment against the rigid wing, rad, in [0, pi].
    rotated_segment : ndarray (K,) of int
        Which segment (1 = root) has it.
    """

    tip_deflection: np.ndarray
    tip_twist: np.ndarray
    segment_rotation: np.ndarray
    rotated_segment: np.ndarray


def measure(chain: ChainModel, states: np.ndarray) -> Deflection:
    """Tip deflection, tip twist and largest segment rotation at each state (module docstring).

    Parameters
    ----------
    chain : ChainModel
    states : ndarray, shape (K, nstate)
        MuJoCo FULLPHYSICS states.

    Returns
    -------
    Deflection
    """
    model = chain.model
    data = mujoco.MjData(model)
    qpos, _ = state_slices(model)
    frame = model.body("feather_frame").id
    bodies = np.array([model.body(f"seg_{j:02d}").id for j in range(1, chain.layout.segments + 1)])
    tip = model.site("tip").id
    rigid_tip = _rigid_tip(chain, data, frame, tip)
    tips, twists, angles, which = (np.empty(len(states)) for _ in range(4))
    for k, state in enumerate(states):
        data.qpos[:] = state[qpos]
        mujoco.mj_kinematics(model, data)
        to_frame = data.xmat[frame].reshape(3, 3)
        local = to_frame.T @ (data.site_xpos[tip] - data.xpos[frame])
        tips[k] = local[2] - rigid_tip[2]
        relative = to_frame.T @ data.site_xmat[tip].reshape(3, 3)
        twists[k] = math.atan2(relative[2, 1], relative[1, 1])
        rotations = np.einsum("ji,bjk->bik", to_frame, data.xmat[bodies].reshape(-1, 3, 3))
        cosines = np.clip(0.5 * (np.trace(rotations, axis1=1, axis2=2) - 1.0), -1.0, 1.0)
        largest = int(np.argmin(cosines))
        angles[k], which[k] = math.acos(cosines[largest]), largest + 1
    return Deflection(tips, twists, angles, which.astype(int))


def _rigid_tip(chain: ChainModel, data: mujoco.MjData, frame: int, tip: int) -> np.ndarray:
    """The undeformed tip site in feather-frame coordinates (the same at every drive angle)."""
    data.qpos[:] = 0.0
    mujoco.mj_kinematics(chain.model, data)
    return data.xmat[frame].reshape(3, 3).T @ (data.site_xpos[tip] - data.xpos[frame])


def linear_tip_deflection(chain: ChainModel, elastic_qpos: np.ndarray) -> np.ndarray:
    """The tip deflection of small elastic hinge angles: sum of bend angle times lever arm.

    Parameters
    ----------
    chain : ChainModel
    elastic_qpos : ndarray, shape (..., 2N)
        Bending hinge angles first, then torsion (``ChainModel.elastic_dofs`` order).

    Returns
    -------
    ndarray, shape (...)
        w-hat over R to first order in the angles (the tip site lies on the elastic axis,
        so twist does not move it).
    """
    arms = 1.0 - chain.layout.spring_stations()
    return np.asarray(elastic_qpos)[..., : chain.layout.segments] @ arms
