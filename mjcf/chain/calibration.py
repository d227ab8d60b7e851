"""Calibration of EI_0, GJ_0 from the chain's own mass and stiffness matrices.

With the hub locked (flap and feather fixed) and the wing straight, the chain's linear
dynamics are M q** + K q = 0 with M from mj_fullM and K = diag(joint stiffness). The
uncoupled first bending frequency comes from the bending block alone (torsion locked) and
the torsion one from the torsion block, as in Eqs. (34-35). All bending springs share the
factor EI_0 (torsion: GJ_0), so one scaling makes each frequency exact.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import scipy.linalg


def mass_matrix(model: mujoco.MjModel, qpos: np.ndarray | None = None) -> np.ndarray:
    """The dense joint-space mass matrix at ``qpos`` (default: all zero).

    Parameters
    ----------
    model : mujoco.MjModel
    qpos : ndarray, optional
        Joint positions (length nq); default the straight wing at theta = 0.

    Returns
    -------
    ndarray, shape (nv, nv)
        From mj_fullM, armatures included.
    """
    data = mujoco.MjData(model)
    if qpos is not None:
        data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    dense = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, dense)
    return dense


def joint_stiffness(model: mujoco.MjModel, dofs: np.ndarray) -> np.ndarray:
    """Spring stiffness of the hinge joints of ``dofs`` (hinges: one dof each).

    Parameters
    ----------
    model : mujoco.MjModel
    dofs : ndarray of int
        Dof indices of hinge joints.

    Returns
    -------
    ndarray
        ``jnt_stiffness`` of each, in the model's units (torque per radian).
    """
    return model.jnt_stiffness[model.dof_jntid[dofs]]


def block_frequencies(model: mujoco.MjModel, dofs: np.ndarray) -> np.ndarray:
    """Natural frequencies of the sub-chain ``dofs`` with every other dof locked.

    Parameters
    ----------
    model : mujoco.MjModel
    dofs : ndarray of int
        The dofs that move, e.g. the bending hinges.

    Returns
    -------
    ndarray
        Ascending, rad per unit time (omega = 1: per unit tau).
    """
    mass = mass_matrix(model)[np.ix_(dofs, dofs)]
    stiffness = np.diag(joint_stiffness(model, dofs))
    return np.sqrt(np.clip(scipy.linalg.eigh(stiffness, mass, eigvals_only=True), 0.0, None))


def fastest_frequency(
    model: mujoco.MjModel, dofs: np.ndarray, bending_scale: float, torsion_scale: float
) -> float:
    """Highest natural frequency of the calibrated, hub-locked chain.

    ``dofs`` are the bending dofs followed by as many torsion dofs; the model is the unit
    one (EI_0 = GJ_0 = 1), scaled here.

    Parameters
    ----------
    model : mujoco.MjModel
        The unit chain.
    dofs : ndarray of int
        N bending dofs, then N torsion dofs.
    bending_scale, torsion_scale : float
        EI_0 and GJ_0 applied to the two halves.

    Returns
    -------
    float
        omega_max, rad per unit time.
    """
    mass = mass_matrix(model)[np.ix_(dofs, dofs)]
    half = dofs.size // 2
    stiffness = np.diag(
        np.concatenate(
            [
                joint_stiffness(model, dofs[:half]) * bending_scale,
                joint_stiffness(model, dofs[half:]) * torsion_scale,
            ]
        )
    )
    return float(math.sqrt(scipy.linalg.eigh(stiffness, mass, eigvals_only=True)[-1]))
