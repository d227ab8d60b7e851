"""Kinematics of the plates on a chain of hinges: their Jacobians and how they change.

For a hinge d of axis a_d and anchor p_d that turns a plate centred at p with orientation R
(world from plate), the plate's 6D Jacobian in its own axes has column R^T (a_d, a_d x
(p - p_d)) (rotation rows first, as MuJoCo orders 6D quantities). mjcf.air.added_mass needs
these columns' rates and mjcf.air.plate_forces their derivatives with respect to each hinge;
both are built from the hinge axes and anchors of one mj_kinematics in compiled loops
(tested against mj_jacGeom, mj_jacDot and finite differences).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numba import njit

from ..chain.fluid import plate_geoms


class PlateKinematics:
    """Which hinges turn which plates and hinges, and the plates' Jacobians.

    Parameters
    ----------
    model : mujoco.MjModel
        Hinge joints only, with plates (``geom_fluid[:, 0] > 0``).

    Raises
    ------
    ValueError
        If the model has a joint other than a hinge.
    """

    def __init__(self, model: mujoco.MjModel):
        if np.any(model.jnt_type != mujoco.mjtJoint.mjJNT_HINGE):
            raise ValueError("the plates' kinematics are built for hinge joints only")
        self.model = model
        self.geoms = plate_geoms(model)
        self.joints = model.dof_jntid
        # moves[g, d]: hinge d turns plate g; carries[d, e]: hinge e turns hinge d's axis
        self.moves = np.array(
            [
                [_turns(model, d, body) for d in range(model.nv)]
                for body in model.geom_bodyid[self.geoms]
            ],
            dtype=np.bool_,
        ).reshape(self.geoms.size, model.nv)
        self.carries = np.array(
            [
                [_turns(model, e, model.dof_bodyid[d], d) for e in range(model.nv)]
                for d in range(model.nv)
            ],
            dtype=np.bool_,
        )

    def frame(self, data: mujoco.MjData):
        """(axes, anchors, centres, orientations) of the hinges and plates, world frame.

        Parameters
        ----------
        data : mujoco.MjData
            Kinematics computed (mj_kinematics or any later stage).

        Returns
        -------
        axes, anchors : ndarray, shape (nv, 3)
        centres : ndarray, shape (G, 3)
        orientations : ndarray, shape (G, 3, 3)
            World from plate.
        """
        return (
            data.xaxis[self.joints],
            data.xanchor[self.joints],
            data.geom_xpos[self.geoms],
            data.geom_xmat[self.geoms].reshape(-1, 3, 3),
        )

    def jacobians(self, data: mujoco.MjData):
        """B = R^T J of every plate, and R^T Jdot qvel - (0, omega_b x v_b).

        Column d of a plate's world Jacobian is (a_d, a_d x (p - p_d)) for a hinge d that
        turns it; its rate is (da_d/dt, da_d/dt x (p - p_d) + a_d x (dp/dt - dp_d/dt)),
        da_d/dt = omega x a_d with omega the angular velocity of what the hinge is mounted on.

        Parameters
        ----------
        data : mujoco.MjData
            Kinematics computed at its qpos; its qvel is used.

        Returns
        -------
        jacobians : ndarray, shape (G, 6, nv)
            The plates' 6D Jacobians in their own axes (rotation rows first).
        rates : ndarray, shape (G, 6)
            dV_b/dt at zero joint acceleration (V_b = B qvel).
        """
        axes, anchors, centres, orientations = self.frame(data)
        return _plate_kinematics(
            axes, anchors, centres, orientations, np.array(data.qvel), self.moves, self.carries
        )


@njit(cache=True, error_model="numpy")
def _cross(a, b):
    """a x b of two length-3 arrays, as a tuple (no allocation in the loops below)."""
    return (
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )


@njit(cache=True, error_model="numpy")
def _plate_kinematics(axes, anchors, centres, frames, qvel, moves, carries):
    """(B, dV_b/dt at zero qacc) of every plate (AddedMassReaction.plate_jacobians).

    With spin_d = a_d qvel_d and, for hinge d, Omega_d the angular velocity of what it is
    mounted on: da_d/dt = Omega_d x a_d, dp_d/dt = sum_e spin_e x (p_d - p_e) over the
    hinges e that carry it; for a plate at p, omega = sum spin_d, v = sum spin_d x (p - p_d),
    and the rates of its Jacobian's columns follow by the product rule.
    """
    plates = centres.shape[0]
    dofs = axes.shape[0]
    spin = axes * qvel.reshape(-1, 1)
    axis_rate, anchor_velocity = _hinge_rates(axes, anchors, qvel, carries, spin)
    jacobians = np.zeros((plates, 6, dofs))
    rates = np.zeros((plates, 6))
    world = np.empty((4, 3))  # omega, v, d omega/dt, the rate of v at zero qacc
    for g in range(plates):
        world[:] = 0.0
        frame = frames[g]
        for d in range(dofs):
            if moves[g, d]:
                lever = (
                    centres[g, 0] - anchors[d, 0],
                    centres[g, 1] - anchors[d, 1],
                    centres[g, 2] - anchors[d, 2],
                )
                linear = _cross(axes[d], lever)
                turned = _cross(axis_rate[d], lever)
                for i in range(3):
                    world[0, i] += spin[d, i]
                    world[1, i] += linear[i] * qvel[d]
                    world[2, i] += axis_rate[d, i]
                    world[3, i] += turned[i]
                    jacobians[g, i, d] = (
                        frame[0, i] * axes[d, 0]
                        + frame[1, i] * axes[d, 1]
                        + frame[2, i] * axes[d, 2]
                    )
                    jacobians[g, 3 + i, d] = (
                        frame[0, i] * linear[0] + frame[1, i] * linear[1] + frame[2, i] * linear[2]
                    )
        for d in range(dofs):
            if moves[g, d]:
                relative = (
                    world[1, 0] - anchor_velocity[d, 0],
                    world[1, 1] - anchor_velocity[d, 1],
                    world[1, 2] - anchor_velocity[d, 2],
                )
                carried = _cross(spin[d], relative)
                for i in range(3):
                    world[3, i] += carried[i]
        local = _in_plate_axes(frame, world)
        spin_cross = _cross(local[0], local[1])
        for i in range(3):
            rates[g, i] = local[2, i]
            rates[g, 3 + i] = local[3, i] - spin_cross[i]
    return jacobians, rates


@njit(cache=True, error_model="numpy")
def _hinge_rates(axes, anchors, qvel, carries, spin):
    """Per hinge d: (da_d/dt) qvel_d, and dp_d/dt = sum_e spin_e x (p_d - p_e) over its carriers."""
    dofs = axes.shape[0]
    moment = np.empty((dofs, 3))  # spin_e x p_e
    for e in range(dofs):
        moment[e] = _cross(spin[e], anchors[e])
    axis_rate = np.empty((dofs, 3))
    anchor_velocity = np.empty((dofs, 3))
    carried, carried_moment = np.empty(3), np.empty(3)
    for d in range(dofs):
        carried[:], carried_moment[:] = 0.0, 0.0
        for e in range(dofs):
            if carries[d, e]:
                carried += spin[e]
                carried_moment += moment[e]
        rate = _cross(carried, axes[d])
        shift = _cross(carried, anchors[d])
        for i in range(3):
            axis_rate[d, i] = rate[i] * qvel[d]
            anchor_velocity[d, i] = shift[i] - carried_moment[i]
    return axis_rate, anchor_velocity


@njit(cache=True, error_model="numpy")
def _in_plate_axes(frame, world):
    """The rows of ``world`` (world axes) in the plate's axes (the columns of ``frame``)."""
    local = np.zeros((world.shape[0], 3))
    for k in range(world.shape[0]):
        for i in range(3):
            local[k, i] = (
                frame[0, i] * world[k, 0] + frame[1, i] * world[k, 1] + (frame[2, i] * world[k, 2])
            )
    return local


def _turns(model: mujoco.MjModel, dof: int, body: int, after: int | None = None) -> bool:
    """Whether hinge ``dof`` turns ``body``: it sits on ``body`` or on one of its parents.

    With ``after`` (a dof of ``body``), a hinge of the same body turns only the hinges that
    come after it (MuJoCo composes a body's joints in order), and itself.
    """
    owner = model.dof_bodyid[dof]
    if owner == body:
        return after is None or dof <= after
    while body > 0:
        body = model.body_parentid[body]
        if body == owner:
            return True
    return False
