"""The acceleration reaction of added mass that MuJoCo's fluid model leaves out.

For a body whose fluid kinetic energy is 2 T = V_b^T M_A V_b, with V_b = (omega_b, v_b) the
6D velocity of its plate in the plate's own axes and M_A = diag(I_A, m_A) constant there
(``geom_fluid``: MuJoCo's virtual inertia and mass, times the density), the fluid's force
is Kirchhoff's (Lamb 1932, Hydrodynamics, 6th ed., Ch. 6):

    f = -d/dt (m_A o v_b) + (m_A o v_b) x omega_b,
    g = -d/dt (I_A o omega_b) + (I_A o omega_b) x omega_b + (m_A o v_b) x v_b,

the time derivatives taken of the components in the moving axes. MuJoCo applies the cross
products (``mj_addedMassForces``, with the acceleration terms disabled "due to dependency on
qacc"); this module supplies the rest, -M_A dV_b/dt, with

    dv_b/dt = R^T a - omega_b x v_b,   d omega_b/dt = R^T alpha,

a and alpha the world-frame acceleration of the plate's centre and its angular acceleration
(R the plate's orientation). With the plate Jacobian B = R^T J (rotation rows first, as MuJoCo
orders 6D quantities), that is the generalised force

    Q = -M_a(q) qacc - h(q, qvel),   M_a = sum B^T M_A B,
    h = sum B_r^T (I_A o R^T Jdot_r qvel) + B_p^T (m_A o (R^T Jdot_p qvel - omega_b x v_b)),

so the equations of motion gain the added-mass matrix M_a on the left. Together with
MuJoCo's cross products this is the Euler-Lagrange force of T (tested: the energy of the
structure plus the fluid is conserved in free motion).
"""

from __future__ import annotations

import mujoco
import numpy as np

from .plate_kinematics import PlateKinematics


class AddedMassReaction:
    """M_a(q) and h(q, qvel) of the plates of a model (module docstring).

    The plates and their virtual mass and inertia are read from the model at construction
    (``geom_fluid`` times ``opt.density``), so the reaction completes exactly the terms
    MuJoCo computes from the same numbers. The plates' Jacobians and their rates are built
    from the hinge axes and anchors in one vectorised pass (tested against mj_jacGeom and
    mj_jacDot): a model of hinge joints only.

    Parameters
    ----------
    model : mujoco.MjModel
        Hinge joints only, with plates (``geom_fluid[:, 0] > 0``); its density and virtual
        masses must not change afterwards.

    Raises
    ------
    ValueError
        If the model has a joint other than a hinge.
    """

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.kinematics = PlateKinematics(model)
        self.geoms = self.kinematics.geoms
        fluid = model.geom_fluid[self.geoms]
        # (G, 6): rotation entries (virtual inertia) first, then translation (virtual mass)
        self.diagonal = model.opt.density * np.hstack([fluid[:, 9:12], fluid[:, 6:9]])

    def plate_jacobians(self, data: mujoco.MjData):
        """B and dV_b/dt at zero qacc of every plate (mjcf.air.plate_kinematics).

        Parameters
        ----------
        data : mujoco.MjData
            Kinematics computed at its qpos (mj_kinematics, or any later stage); its qvel
            is used.

        Returns
        -------
        jacobians : ndarray, shape (G, 6, nv)
        rates : ndarray, shape (G, 6)
        """
        return self.kinematics.jacobians(data)

    def terms(self, data: mujoco.MjData, plates=None) -> tuple[np.ndarray, np.ndarray]:
        """M_a(q) and h(q, qvel) at the state in ``data``.

        Parameters
        ----------
        data : mujoco.MjData
            As for :meth:`plate_jacobians`.
        plates : (ndarray, ndarray), optional
            :meth:`plate_jacobians` of ``data``, when the caller has them.

        Returns
        -------
        mass : ndarray, shape (nv, nv)
            The added-mass matrix, symmetric positive semi-definite.
        velocity_term : ndarray, shape (nv,)
            h: the reaction at zero joint acceleration is -h.
        """
        jacobians, rates = self.plate_jacobians(data) if plates is None else plates
        flat = jacobians.reshape(-1, self.model.nv)  # (6G, nv)
        weights = self.diagonal.ravel()
        mass = flat.T @ (weights[:, None] * flat)
        return mass, flat.T @ (weights * rates.ravel())

    def inertial_force(self, data: mujoco.MjData, qacc: np.ndarray) -> np.ndarray:
        """M_a qacc + h, the reaction with its sign reversed, without forming M_a.

        Parameters
        ----------
        data : mujoco.MjData
            As for :meth:`plate_jacobians`.
        qacc : ndarray, shape (nv,)
            Joint accelerations.

        Returns
        -------
        ndarray, shape (nv,)
            sum B^T M_A (B qacc + dV_b/dt at zero qacc): the added mass's share of the
            inverse dynamics.
        """
        jacobians, rates = self.plate_jacobians(data)
        flat = jacobians.reshape(-1, self.model.nv)
        return flat.T @ (self.diagonal.ravel() * (flat @ qacc + rates.ravel()))
