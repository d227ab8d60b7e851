"""Linearised continuous-time dynamics of the chain about a steady rotation.

For a constant flap rate Omega at a fixed feathering angle the rigid state is steady; the
elastic accelerations are differentiated by central differences of mj_forward with the
homogenising force held fixed, and the eigenvalues give the rotating frequencies. This is
the chain's counterpart of the Southwell problem: omega^2 = omega_w1^2 + Omega^2 (P/C - sin^2 theta)
for the single assumed mode (flap: theta = 0, lag: theta = pi/2).
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..chain.model import ChainModel


def rotating_frequencies(
    chain: ChainModel,
    rate: float,
    feather_angle: float,
    dofs: np.ndarray | None = None,
    delta: float = 1e-7,
) -> np.ndarray:
    """Frequencies (sorted) of the dofs ``dofs`` (default: bending) rotating at ``rate``.

    Parameters
    ----------
    chain : ChainModel
    rate : float
        Omega, the constant flap rate phi*, rad per unit time.
    feather_angle : float
        theta, in radians, held fixed.
    dofs : ndarray of int, optional
        The dofs perturbed and whose accelerations are differentiated (default the
        bending hinges); the other dofs are left at the steady state, not eliminated.
    delta : float, optional
        The finite-difference step (default 1e-7).

    Returns
    -------
    ndarray
        The positive imaginary parts of the linearised eigenvalues, ascending, rad per
        unit time (over omega_w1 they compare with the Southwell values).
    """
    model = chain.model
    dofs = chain.bending_dofs if dofs is None else dofs
    data = mujoco.MjData(model)
    flap, feather = chain.drive_dofs
    data.qpos[feather] = feather_angle
    data.qvel[flap] = rate
    data.qacc[:] = 0.0
    mujoco.mj_inverse(model, data)
    base_qpos, base_qvel = data.qpos.copy(), data.qvel.copy()
    data.qfrc_applied[:] = data.qfrc_inverse

    def accelerations(qpos, qvel):
        data.qpos[:], data.qvel[:] = qpos, qvel
        mujoco.mj_forward(model, data)
        return data.qacc[dofs].copy()

    size = dofs.size
    position_jacobian = np.empty((size, size))
    velocity_jacobian = np.empty((size, size))
    for column, dof in enumerate(dofs):
        for target, jacobian in ((base_qpos, position_jacobian), (base_qvel, velocity_jacobian)):
            plus, minus = target.copy(), target.copy()
            plus[dof] += delta
            minus[dof] -= delta
            if target is base_qpos:
                jacobian[:, column] = (
                    accelerations(plus, base_qvel) - accelerations(minus, base_qvel)
                ) / (2 * delta)
            else:
                jacobian[:, column] = (
                    accelerations(base_qpos, plus) - accelerations(base_qpos, minus)
                ) / (2 * delta)
    state = np.block(
        [[np.zeros((size, size)), np.eye(size)], [position_jacobian, velocity_jacobian]]
    )
    eigenvalues = np.linalg.eigvals(state)
    return np.sort(np.abs(eigenvalues.imag[eigenvalues.imag > 0]))
