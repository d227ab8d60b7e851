"""Time-stepped runs of the chain in a fluid, with the added-mass reaction solved implicitly.

MuJoCo cannot take the acceleration reaction -M_a qacc (mjcf.air.added_mass) through its
passive-force callback without lagging it: qfrc_passive is computed before qacc, so a
callback can only apply -M_a qacc of the previous step. That partitioned iteration
multiplies the error in qacc by -M^-1 M_a every step and diverges as soon as the added mass
exceeds the structure's (the added-mass instability of partitioned fluid-structure coupling;
tests/test_mjcf_air.py shows it with MuJoCo's own callback). Insect wings are in that regime:
a damselfly wing's natural frequency falls from 249-299 Hz at 13 kPa to 168-198 Hz at
atmospheric pressure (Talukder & Shivakumar 2016), so M_a ~ 1.2 M.

So each step here is MuJoCo's semi-implicit Euler step done by hand with MuJoCo computing
every force: mj_fwdPosition and mj_fwdVelocity (springs, joint damping, the fluid model,
bias forces), then

    (M + M_a + h D) qacc = qfrc_passive - qfrc_bias + qfrc_applied - h_a,
    qvel += h qacc,   qpos += h qvel,

with D the joint damping, taken implicitly exactly as MuJoCo's Euler integrator does, and
h_a the velocity part of the reaction. M + M_a is positive definite whatever the mass ratio,
so the step is as stable as in vacuum (added mass only lowers the frequencies).

The homogenising force of the discrete rigid trajectory (mjcf.chain.motion) is computed for this
step (:meth:`AirStepper.inverse`), so the undeformed wing is an exact solution in air too.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import scipy.linalg
from flapwing.modal.definition.errors import SimulationDiverged

from ..chain import messages
from ..chain.motion import PrescribedMotion
from ..chain.rollouts import MAX_HINGE_ANGLE, MAX_SPEED
from ..linear.results import MujocoFloquet
from .added_mass import AddedMassReaction
from .plate_kinematics import PlateKinematics
from .plate_law import PlateLaw, generalised_force, plate_law


class AirStepper:
    """MuJoCo's semi-implicit Euler step with the added mass on the left (module docstring).

    Parameters
    ----------
    model : mujoco.MjModel
        Semi-implicit Euler; its ``opt.timestep`` is the step. A model without plates
        steps as MuJoCo's ``mj_step`` would (without contacts and constraints).
    law : PlateLaw, optional
        The plates' flat-plate law (mjcf.air.plate_law.plate_law of the chain), applied with
        MuJoCo's forces; None: MuJoCo's own drag and lift (or vacuum).
    """

    def __init__(self, model: mujoco.MjModel, law: PlateLaw | None = None):
        self.model = model
        self.reaction = AddedMassReaction(model)
        self.law = law
        self._plates = PlateKinematics(model) if law is not None else None
        self._mass = np.zeros((model.nv, model.nv))

    def _left_and_right(self, data: mujoco.MjData):
        """(M + M_a + h D, the forces except qfrc_applied) at the state in ``data``."""
        model = self.model
        mujoco.mj_fwdPosition(model, data)
        mujoco.mj_fwdVelocity(model, data)
        mujoco.mj_fullM(model, data, self._mass)
        added, velocity_term = self.reaction.terms(data)
        left = self._mass + added
        left[np.diag_indices_from(left)] += model.opt.timestep * model.dof_damping
        right = data.qfrc_passive - data.qfrc_bias - velocity_term
        if self.law is not None:
            right = right + generalised_force(self.law, self._plates, data, model.opt.density)
        return left, right

    def acceleration(self, data: mujoco.MjData, applied: np.ndarray) -> np.ndarray:
        """qacc of the step from the state in ``data`` under the generalised force ``applied``.

        Parameters
        ----------
        data : mujoco.MjData
            The state (qpos, qvel, time); its derived fields are recomputed.
        applied : ndarray, shape (nv,)
            qfrc_applied.

        Returns
        -------
        ndarray, shape (nv,)
        """
        left, right = self._left_and_right(data)
        # Cholesky without a condition estimate: the drives' armature (mjcf.chain.motion) puts
        # cond(M) near 1/eps at N = 20, which scipy.linalg.solve warns about at every step;
        # the factorisation is backward stable and the drive rows are not used
        return scipy.linalg.cho_solve(scipy.linalg.cho_factor(left), right + applied)

    def step(self, data: mujoco.MjData, applied: np.ndarray) -> None:
        """Advance ``data`` by one step (in place).

        Parameters
        ----------
        data : mujoco.MjData
        applied : ndarray, shape (nv,)
            qfrc_applied during the step.
        """
        qacc = self.acceleration(data, applied)
        data.qvel[:] += self.model.opt.timestep * qacc
        mujoco.mj_integratePos(self.model, data.qpos, data.qvel, self.model.opt.timestep)
        data.time += self.model.opt.timestep

    def inverse(self, data: mujoco.MjData, qacc: np.ndarray) -> np.ndarray:
        """The qfrc_applied under which :meth:`step` produces ``qacc`` from ``data``'s state.

        Parameters
        ----------
        data : mujoco.MjData
        qacc : ndarray, shape (nv,)

        Returns
        -------
        ndarray, shape (nv,)
        """
        left, right = self._left_and_right(data)
        return left @ qacc - right


def homogenising_forces(motion: PrescribedMotion, stepper: AirStepper) -> np.ndarray:
    """The applied force of every step of one period that keeps the rigid wing rigid in air.

    Parameters
    ----------
    motion : PrescribedMotion
        Its chain's model is the stepper's.
    stepper : AirStepper

    Returns
    -------
    ndarray, shape (steps_per_period, nv)
        :meth:`AirStepper.inverse` of the discrete rigid trajectory (mjcf.chain.motion), on every
        joint.
    """
    data = mujoco.MjData(stepper.model)
    qpos, qvel, qacc = motion.rigid_trajectory()
    forces = np.empty_like(qacc)
    for k in range(qpos.shape[0]):
        data.qpos[:], data.qvel[:] = qpos[k], qvel[k]
        forces[k] = stepper.inverse(data, qacc[k])
    return forces


def _check_state(motion: PrescribedMotion, data: mujoco.MjData, run: int, mark: int) -> None:
    elastic = motion.chain.elastic_dofs
    state = np.concatenate([data.qpos, data.qvel])
    cause = None
    if not np.all(np.isfinite(state)):
        cause = "non-finite state"
    elif np.abs(data.qpos[elastic]).max() > MAX_HINGE_ANGLE:
        cause = f"elastic hinge angle {np.abs(data.qpos[elastic]).max():.3g} rad beyond +-pi"
    elif np.abs(data.qvel).max() > MAX_SPEED:
        cause = f"speed {np.abs(data.qvel).max():.3g} beyond {MAX_SPEED:g}"
    warnings = messages.warnings_since(mark)
    if cause is None and not warnings:
        return
    chain = motion.chain
    raise SimulationDiverged(
        f"the MuJoCo chain in air diverged at t = {data.time:.4g} "
        f"(flap period {data.time / (2.0 * math.pi):.2f}), run {run} with "
        f"N = {chain.layout.segments}, h = {motion.timestep:.3g}: "
        f"{cause or 'MuJoCo warning'}{'; MuJoCo: ' + warnings[0] if warnings else ''}"
    )


def air_rollouts(
    motion: PrescribedMotion,
    initial_states: np.ndarray,
    periods: int,
    homogenised: bool = True,
) -> np.ndarray:
    """Elastic states after each flap period of runs stepped by :class:`AirStepper`.

    Parameters
    ----------
    motion : PrescribedMotion
        Its chain in a fluid (or in vacuum: the same step without added mass).
    initial_states : ndarray, shape (runs, 4N)
        Elastic (qpos, qvel) at t = 0, added to the rigid state.
    periods : int
        Flap periods to run.
    homogenised : bool, optional
        The full homogenising force (default) or its drive part only (the forced run).

    Returns
    -------
    ndarray, shape (runs, periods, 4N)

    Raises
    ------
    SimulationDiverged
        At the first bad state or MuJoCo warning.
    """
    chain = motion.chain
    stepper = AirStepper(chain.model, plate_law(chain))
    forces = homogenising_forces(motion, stepper)
    if not homogenised:
        forces[:, chain.elastic_dofs] = 0.0
    elastic, size = chain.elastic_dofs, chain.elastic_dofs.size
    qpos, qvel, _ = motion.rigid_trajectory()
    data = mujoco.MjData(chain.model)
    records = np.empty((initial_states.shape[0], periods, 2 * size))
    for run, start in enumerate(np.atleast_2d(initial_states)):
        data.time = 0.0
        data.qpos[:], data.qvel[:] = qpos[0], qvel[0]
        data.qpos[elastic] += start[:size]
        data.qvel[elastic] += start[size:]
        mark = messages.warning_count()
        for period in range(periods):
            for k in range(motion.steps_per_period):
                stepper.step(data, forces[k])
                _check_state(motion, data, run, mark)
            records[run, period] = np.concatenate([data.qpos[elastic], data.qvel[elastic]])
    return records


def air_linearized_monodromy(motion: PrescribedMotion, delta: float = 1e-7) -> MujocoFloquet:
    """MuJoCo's time-stepped one-period map in a fluid, by forward differences.

    The homogenised map sends the rigid state to itself exactly, so each column is one
    perturbed run over delta (mjcf.linear.stepped, scheme "forward").

    Parameters
    ----------
    motion : PrescribedMotion
    delta : float, optional
        Perturbation of each elastic position and velocity (default 1e-7).

    Returns
    -------
    MujocoFloquet
        Method ``"linearized"``; ``extra`` holds the monodromy and delta.
    """
    size = 2 * motion.chain.elastic_dofs.size
    final = air_rollouts(motion, delta * np.eye(size), periods=1)[:, -1]
    monodromy = (final / delta).T
    return MujocoFloquet(
        np.linalg.eigvals(monodromy),
        "linearized",
        motion.chain.layout.segments,
        motion.timestep,
        {"monodromy": monodromy, "delta": delta, "scheme": "forward", "rollouts": size},
    )
