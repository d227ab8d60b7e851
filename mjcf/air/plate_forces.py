"""MuJoCo's drag and lift on the chain, linearised plate by plate (docs/derivations/air_chain.md).

MuJoCo's ellipsoid model computes each plate's force f (local torque and force) from the
plate's own 6D velocity V = B(q) qvel alone (no wind), and applies it as Q = sum B^T f. So

    C_f = -dQ/dqvel = -sum B^T D B,
    K_f = -dQ/dq    = -sum [ (dB/dq_j)^T f + B^T D (dB/dq_j) qvel ]_j,    D = df/dV,

with D of every plate from a probe model that holds each plate alone on a free body (13
evaluations of its fluid forces per drive state: the base and +-delta in each of the six
velocity components, all plates at once), and dB/dq_j in closed form: turning hinge j
rotates everything outboard of it rigidly, so in the plate's axes only the columns of the
hinges inboard of j change,

    d(B col d)/dq_j = R^T ( -a_j x a_d,  a_d x (a_j x (p - p_j)) - a_j x (a_d x (p - p_d)) ).

Summed over those columns this needs only the angular velocity and moment of the hinges
inboard of each j, and K_f costs O(G nv) plus two products of the plates' Jacobians, instead
of 8N evaluations of the whole chain's forces (mjcf.linear.continuous.state_jacobians; tested
equal).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
from numba import njit

from .plate_kinematics import PlateKinematics, _cross

DELTA = 1e-6  # velocity step of the probe's central differences


def central_jacobians(forces_of, velocities: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """f(V) and D = df/dV of every plate by central differences of step DELTA.

    Parameters
    ----------
    forces_of : callable
        ``forces_of(velocities) -> forces``, both shape (G, 6).
    velocities : ndarray, shape (G, 6)

    Returns
    -------
    forces : ndarray, shape (G, 6)
    jacobians : ndarray, shape (G, 6, 6)
    """
    forces = forces_of(velocities)
    jacobians = np.empty((velocities.shape[0], 6, 6))
    for i in range(6):
        step = np.zeros(6)
        step[i] = DELTA
        jacobians[:, :, i] = (forces_of(velocities + step) - forces_of(velocities - step)) / (
            2.0 * DELTA
        )
    return forces, jacobians


class PlateForceProbe:
    """Each plate of a model alone on a free body: its force law f(V) and df/dV.

    Parameters
    ----------
    model : mujoco.MjModel
        The chain; its plates' sizes and ``fluidcoef`` are copied, at unit density with
        the virtual masses zeroed (drag and lift only) and no viscosity.
    """

    def __init__(self, model: mujoco.MjModel):
        geoms = PlateKinematics(model).geoms
        root = ET.fromstring(
            '<mujoco><option density="1" viscosity="0"><flag gravity="disable" '
            'contact="disable"/></option><worldbody/></mujoco>'
        )
        world = root.find("worldbody")
        for geom in geoms:
            body = ET.SubElement(world, "body")
            ET.SubElement(body, "freejoint")
            ET.SubElement(body, "inertial", pos="0 0 0", mass="1", diaginertia="1 1 1")
            ET.SubElement(
                body,
                "geom",
                type="box",
                size=" ".join(f"{v:.17g}" for v in model.geom_size[geom]),
                mass="0",
                contype="0",
                conaffinity="0",
                fluidshape="ellipsoid",
                fluidcoef=" ".join(f"{v:.17g}" for v in model.geom_fluid[geom, 1:6]),
            )
        self.model = mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))
        self.model.geom_fluid[:, 6:12] = 0.0
        self.data = mujoco.MjData(self.model)
        mujoco.mj_kinematics(self.model, self.data)  # every plate at the origin, unturned
        mujoco.mj_comPos(self.model, self.data)

    def forces(self, velocities: np.ndarray) -> np.ndarray:
        """f(V) of every plate, per unit density, in its own axes (torque first).

        Parameters
        ----------
        velocities : ndarray, shape (G, 6)
            (omega, v) of each plate in its own axes.

        Returns
        -------
        ndarray, shape (G, 6)
        """
        model, data = self.model, self.data
        qvel = data.qvel.reshape(-1, 6)  # a free joint: world linear, then local angular
        qvel[:, :3], qvel[:, 3:] = velocities[:, 3:], velocities[:, :3]
        mujoco.mj_comVel(model, data)
        mujoco.mj_passive(model, data)
        generalised = data.qfrc_fluid.reshape(-1, 6)
        return np.hstack([generalised[:, 3:], generalised[:, :3]])

    def derivatives(self, velocities: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f(V) and D = df/dV of every plate by central differences (step DELTA).

        Parameters
        ----------
        velocities : ndarray, shape (G, 6)

        Returns
        -------
        forces : ndarray, shape (G, 6)
        jacobians : ndarray, shape (G, 6, 6)
        """
        return central_jacobians(self.forces, velocities)


class CirculatoryLinearisation:
    """K_f, C_f of a chain's drag and lift at a state (module docstring), unit density.

    Parameters
    ----------
    model : mujoco.MjModel
        The chain, hinges only, with plates.
    law : PlateLaw, optional
        The flat-plate law of the plates (mjcf.air.plate_law); default MuJoCo's own drag and
        lift (:class:`PlateForceProbe`). Either gives f(V) and D = df/dV per plate.
    """

    def __init__(self, model: mujoco.MjModel, law=None):
        self.kinematics = PlateKinematics(model)
        self.probe = PlateForceProbe(model) if law is None else law

    def matrices(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """(K_f, C_f) of all dofs at the state in ``data``.

        Parameters
        ----------
        data : mujoco.MjData
            Kinematics computed (mj_kinematics) at its qpos; its qvel is used.

        Returns
        -------
        stiffness, damping : ndarray, shape (nv, nv)
        """
        kinematics = self.kinematics
        axes, anchors, centres, orientations = kinematics.frame(data)
        jacobians, _ = kinematics.jacobians(data)
        qvel = np.array(data.qvel)
        forces, derivatives = self.probe.derivatives(jacobians @ qvel)
        shifts, stiffness = _stiffness_terms(
            axes,
            anchors,
            centres,
            orientations,
            qvel,
            kinematics.moves,
            kinematics.carries,
            forces,
            derivatives,
        )
        flat = jacobians.reshape(-1, qvel.size)
        damping = -flat.T @ np.einsum("gij,gjn->gin", derivatives, jacobians).reshape(flat.shape)
        stiffness -= flat.T @ shifts.reshape(flat.shape)
        return stiffness, damping


@njit(cache=True, error_model="numpy")
def _stiffness_terms(axes, anchors, centres, frames, qvel, moves, carries, forces, derivatives):
    """(D dV/dq_j per plate and hinge j, the -(dB/dq_j)^T f part of K_f): module docstring."""
    dofs, plates = axes.shape[0], centres.shape[0]
    inner_omega, inner_moment = _inner_motion(axes, anchors, qvel, carries)
    shifts = np.zeros((plates, 6, dofs))
    first = np.zeros((dofs, 3))  # S1_j
    second = np.zeros((dofs, 3))  # S2_j
    for g in range(plates):
        frame, centre = frames[g], centres[g]
        torque, force = _world_loads(frame, forces[g])
        for j in range(dofs):
            if not moves[g, j]:
                continue
            axis = axes[j]
            lever = (
                centre[0] - anchors[j, 0],
                centre[1] - anchors[j, 1],
                centre[2] - anchors[j, 2],
            )
            swept = _cross(axis, lever)  # a_j x (p - p_j)
            rotation = _cross(inner_omega[j], axis)  # -(a_j x omega_in)
            moving = _cross(inner_omega[j], centre)
            inner_velocity = (
                moving[0] - inner_moment[j, 0],
                moving[1] - inner_moment[j, 1],
                moving[2] - inner_moment[j, 2],
            )
            carried = _cross(inner_omega[j], swept)
            pulled = _cross(axis, inner_velocity)
            change = _frame_change(frame, rotation, carried, pulled)
            for row in range(6):
                total = 0.0
                for column in range(6):
                    total += derivatives[g, row, column] * change[column]
                shifts[g, row, j] = total
            turned = _cross(force, axis)  # F x a_j
            twist = _cross(torque, axis)
            sweep = _cross(swept, force)
            arm = _cross(centre, turned)
            for i in range(3):
                first[j, i] += -twist[i] + sweep[i] - arm[i]
                second[j, i] += turned[i]
    return shifts, _load_stiffness(axes, anchors, carries, first, second)


@njit(cache=True, error_model="numpy")
def _inner_motion(axes, anchors, qvel, carries):
    """Per hinge j: the sum of a_e qvel_e, and of (a_e qvel_e) x p_e, over the hinges inboard."""
    dofs = axes.shape[0]
    inner_omega = np.zeros((dofs, 3))
    inner_moment = np.zeros((dofs, 3))
    for j in range(dofs):
        for e in range(dofs):
            if carries[j, e] and e != j:
                spin = (axes[e, 0] * qvel[e], axes[e, 1] * qvel[e], axes[e, 2] * qvel[e])
                moment = _cross(spin, anchors[e])
                for i in range(3):
                    inner_omega[j, i] += spin[i]
                    inner_moment[j, i] += moment[i]
    return inner_omega, inner_moment


@njit(cache=True, error_model="numpy")
def _world_loads(frame, load):
    """A plate's torque and force (its frame's axes) in world axes."""
    world = np.zeros(6)
    for i in range(3):
        world[i] = frame[i, 0] * load[0] + frame[i, 1] * load[1] + (frame[i, 2] * load[2])
        world[3 + i] = frame[i, 0] * load[3] + frame[i, 1] * load[4] + (frame[i, 2] * load[5])
    return world[:3], world[3:]


@njit(cache=True, error_model="numpy")
def _frame_change(frame, rotation, carried, pulled):
    """The plate velocity's rate with q_j, (rotation; carried - pulled), in the plate's axes."""
    change = np.zeros(6)
    for i in range(3):
        change[i] = (
            frame[0, i] * rotation[0] + frame[1, i] * rotation[1] + (frame[2, i] * rotation[2])
        )
        change[3 + i] = (
            frame[0, i] * (carried[0] - pulled[0])
            + frame[1, i] * (carried[1] - pulled[1])
            + frame[2, i] * (carried[2] - pulled[2])
        )
    return change


@njit(cache=True, error_model="numpy")
def _load_stiffness(axes, anchors, carries, first, second):
    """The -(dB/dq_j)^T f part of K_f from the sums S1_j, S2_j (module docstring)."""
    dofs = axes.shape[0]
    stiffness = np.zeros((dofs, dofs))
    for j in range(dofs):
        for d in range(dofs):
            if carries[j, d] and d != j:
                arm = _cross(anchors[d], second[j])
                stiffness[d, j] = -(
                    axes[d, 0] * (first[j, 0] + arm[0])
                    + axes[d, 1] * (first[j, 1] + arm[1])
                    + axes[d, 2] * (first[j, 2] + arm[2])
                )
    return stiffness
