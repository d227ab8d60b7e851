"""Prescribed flap and feather motion, and the homogenised problem (docs/derivations/model.md, 5).

The drive joints carry a huge armature, and every step applies (as qfrc_applied) the
generalised force that mj_inverse gives for the *discrete* rigid trajectory: drive angles
exactly phi(t_k), theta(t_k) at the step times, with the velocities and accelerations that
MuJoCo's semi-implicit Euler step implies (v_k = (q_k - q_(k-1))/h, a_k = (q_(k+1) - 2 q_k +
q_(k-1))/h^2), elastic joints at rest. Forward dynamics then reproduces that trajectory to
round-off, so:

* homogenised runs apply the full force, on drive and elastic joints: the undeformed wing
  is an exact solution and perturbations obey the linear homogeneous theory;
* forced (physical) runs apply only the drive part: the inertial loading (F of Eq. 21)
  then deflects the wing.

The armature makes the drive deaf to the wing's reaction (its accelerations change by
reaction / 1e10), so the drive angles follow the prescription to ~1e-10 rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.kinematics import Kinematics

from .model import ChainModel

FULL_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS


@dataclass(frozen=True)
class PrescribedMotion:
    """A chain driven through one flight condition (module docstring).

    Attributes
    ----------
    chain : ChainModel
        Its step h must divide 2 pi (``build_chain`` and ``with_timestep`` ensure it).
    condition : FlightCondition
        Phi and Theta of the drive.
    kinematics : Kinematics
        The shapes phi-hat, theta-hat.
    """

    chain: ChainModel
    condition: FlightCondition
    kinematics: Kinematics

    @property
    def timestep(self) -> float:
        """MuJoCo's step h, in units of t = tau."""
        return float(self.chain.model.opt.timestep)

    @property
    def steps_per_period(self) -> int:
        """Steps per flap period, round(2 pi / h)."""
        return int(round(2.0 * math.pi / self.timestep))

    def drive_angles(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """phi = (Phi/2) phi-hat, theta = (Theta/2) theta-hat + pi/2 (Eqs. 28-29, omega = 1).

        Parameters
        ----------
        t : float or array_like
            Times t = tau.

        Returns
        -------
        phi, theta : ndarray
            The drive angles, in radians.
        """
        phi = 0.5 * self.condition.flap_stroke * self.kinematics.flap.derivative(t, 0)
        theta = (
            0.5 * self.condition.feather_stroke * self.kinematics.feather_shape(t) + 0.5 * math.pi
        )
        return phi, theta

    def rigid_trajectory(self):
        """(qpos, qvel, qacc) of the discrete rigid motion at the steps of one period.

        Returns
        -------
        qpos, qvel, qacc : ndarray, shape (steps_per_period, nq or nv)
            At t_k = k h, k = 0..steps_per_period - 1: drive angles exactly phi(t_k),
            theta(t_k), the backward-difference velocity and the central second difference
            (module docstring); elastic joints at rest.
        """
        model, h, n = self.chain.model, self.timestep, self.steps_per_period
        t = h * np.arange(-1, n + 1)
        phi, theta = self.drive_angles(t)
        drives = np.column_stack([phi, theta])
        qpos = np.zeros((n, model.nq))
        qvel = np.zeros((n, model.nv))
        qacc = np.zeros((n, model.nv))
        dofs = self.chain.drive_dofs
        qpos[:, dofs] = drives[1:-1]
        qvel[:, dofs] = (drives[1:-1] - drives[:-2]) / h
        qacc[:, dofs] = (drives[2:] - 2.0 * drives[1:-1] + drives[:-2]) / h**2
        return qpos, qvel, qacc

    def one_period_forces(self, homogenised: bool = True) -> np.ndarray:
        """qfrc_applied for each step of one period (the discrete trajectory is periodic).

        Parameters
        ----------
        homogenised : bool, optional
            True (default): the full mj_inverse force on every joint (the undeformed wing
            is an exact solution); False: the drive joints only (the physical, forced run).

        Returns
        -------
        ndarray, shape (steps_per_period, nv)
        """
        model = self.chain.model
        data = mujoco.MjData(model)
        qpos, qvel, qacc = self.rigid_trajectory()
        forces = np.empty((qpos.shape[0], model.nv))
        for k in range(qpos.shape[0]):
            data.qpos[:], data.qvel[:], data.qacc[:] = qpos[k], qvel[k], qacc[k]
            mujoco.mj_inverse(model, data)
            forces[k] = data.qfrc_inverse
        if not homogenised:
            forces[:, self.chain.elastic_dofs] = 0.0
        return forces

    def initial_state(self, elastic_qpos=None, elastic_qvel=None) -> np.ndarray:
        """Full physics state at t = 0: rigid drive state plus an elastic perturbation.

        Parameters
        ----------
        elastic_qpos : array_like, optional
            Angles of the 2N elastic hinges (bending, then torsion), in radians; default 0.
        elastic_qvel : array_like, optional
            Their rates, rad per unit time; default 0.

        Returns
        -------
        ndarray
            A ``mjSTATE_FULLPHYSICS`` state vector (time first).
        """
        model = self.chain.model
        data = mujoco.MjData(model)
        qpos, qvel, _ = self.rigid_trajectory()
        data.qpos[:], data.qvel[:] = qpos[0], qvel[0]
        if elastic_qpos is not None:
            data.qpos[self.chain.elastic_dofs] = (
                elastic_qpos  # hinge joints: qpos index = dof index
            )
        if elastic_qvel is not None:
            data.qvel[self.chain.elastic_dofs] = elastic_qvel
        state = np.empty(mujoco.mj_stateSize(model, FULL_STATE))
        mujoco.mj_getState(model, data, state, FULL_STATE)
        return state


def state_slices(model: mujoco.MjModel) -> tuple[slice, slice]:
    """Where qpos and qvel sit in a FULLPHYSICS state vector (time comes first).

    Parameters
    ----------
    model : mujoco.MjModel

    Returns
    -------
    qpos, qvel : slice
    """
    return slice(1, 1 + model.nq), slice(1 + model.nq, 1 + model.nq + model.nv)
