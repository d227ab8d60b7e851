"""Continuous-time linearised monodromy of the chain (the h -> 0 limit of MuJoCo's map).

About the rigid trajectory the elastic dofs obey M q** + C(t) q* + K(t) q = 0 (the chain's
counterpart of Eq. 36), with M, C, K the derivatives of mj_inverse's generalised force
with respect to elastic acceleration, velocity and position. The time stepping is then
done by a fourth-order Magnus integrator instead of MuJoCo's Euler steps, so there is no
time-step error to extrapolate and the step count no longer follows the stiffest element.

The chain hangs from the feather frame, whose origin is fixed, so in that frame the
elastic forces depend on the drive only through the frame's angular velocity w and
angular acceleration a (feather frame components):

    w = (theta*, phi* sin(theta), phi* cos(theta)),
    a = (theta**, phi** sin(theta) + phi* theta* cos(theta), phi** cos(theta) - phi* theta* sin(theta)),

and exactly polynomially: K = K_e + sum_ij w_i w_j Q_ij + sum_i a_i L_i (centrifugal and
Euler terms) and C = D + sum_i w_i G_i (Coriolis, joint damping); M is the elastic block
of the mass matrix, which the drive angles do not change. The fifteen matrices are
identified once from central differences of mj_inverse at eleven drive states, after
which K(t), C(t) cost a weighted sum each (test: equal to a direct linearisation at
arbitrary t to ~1e-9).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import mujoco
import numpy as np
import scipy.linalg

from flapwing.modal.floquet import FlightCondition
from flapwing.modal.kinematics import Kinematics

from .chain import ChainModel
from .growth import MujocoFloquet

# the symmetric pairs (i, j), i <= j, of the quadratic form in w
PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


@dataclass(frozen=True)
class DriveState:
    """Feather angle, flap and feather rates and accelerations at one instant."""

    feather_angle: float = 0.5 * math.pi
    flap_rate: float = 0.0
    feather_rate: float = 0.0
    flap_acceleration: float = 0.0
    feather_acceleration: float = 0.0


def drive_states(condition: FlightCondition, kinematics: Kinematics, t: np.ndarray) -> list[DriveState]:
    """phi, theta of Eqs. (28-29) with omega = 1 and their derivatives at times t."""
    half_flap, half_feather = 0.5 * condition.flap_stroke, 0.5 * condition.feather_stroke
    theta = half_feather * kinematics.feather.derivative(t, 0) + 0.5 * math.pi
    rates = [half_flap * kinematics.flap.derivative(t, 1), half_feather * kinematics.feather.derivative(t, 1),
             half_flap * kinematics.flap.derivative(t, 2), half_feather * kinematics.feather.derivative(t, 2)]
    return [DriveState(*map(float, values)) for values in zip(np.atleast_1d(theta), *map(np.atleast_1d, rates))]


def frame_rates(drive: DriveState) -> tuple[np.ndarray, np.ndarray]:
    """Angular velocity and acceleration of the feather frame in its own axes (module docstring)."""
    sin, cos = math.sin(drive.feather_angle), math.cos(drive.feather_angle)
    flap, feather = drive.flap_rate, drive.feather_rate
    velocity = np.array([feather, flap * sin, flap * cos])
    acceleration = np.array([drive.feather_acceleration,
                             drive.flap_acceleration * sin + flap * feather * cos,
                             drive.flap_acceleration * cos - flap * feather * sin])
    return velocity, acceleration


def inverse_dynamics_jacobians(chain: ChainModel, drive: DriveState, delta: float = 1e-6,
                               data: mujoco.MjData | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(K, C): central differences of the elastic qfrc_inverse about the undeformed wing.

    The model's invdiscrete flag must be off (continuous_model) so that mj_inverse is the
    continuous-time inverse dynamics.
    """
    model = chain.model
    data = data or mujoco.MjData(model)
    elastic, (flap, feather) = chain.elastic_dofs, chain.drive_dofs

    def force(array, index, step):
        data.qpos[:] = 0.0
        data.qvel[:] = 0.0
        data.qacc[:] = 0.0
        data.qpos[feather] = drive.feather_angle
        data.qvel[flap], data.qvel[feather] = drive.flap_rate, drive.feather_rate
        data.qacc[flap], data.qacc[feather] = drive.flap_acceleration, drive.feather_acceleration
        getattr(data, array)[index] += step
        mujoco.mj_inverse(model, data)
        return data.qfrc_inverse[elastic].copy()

    size = elastic.size
    stiffness, damping = np.empty((size, size)), np.empty((size, size))
    for column, dof in enumerate(elastic):
        stiffness[:, column] = (force("qpos", dof, delta) - force("qpos", dof, -delta)) / (2.0 * delta)
        damping[:, column] = (force("qvel", dof, delta) - force("qvel", dof, -delta)) / (2.0 * delta)
    return stiffness, damping


def continuous_model(chain: ChainModel) -> ChainModel:
    """A copy of the chain whose mj_inverse is continuous-time (invdiscrete off)."""
    model = mujoco.MjModel.from_xml_string(chain.xml)
    model.opt.enableflags &= ~mujoco.mjtEnableBit.mjENBL_INVDISCRETE.value
    return ChainModel(model, chain.xml, chain.layout, chain.properties, chain.bending_scale, chain.torsion_scale,
                      chain.metadata)


@dataclass(frozen=True)
class ChainLinearisation:
    """M, and K(t), C(t) as polynomials in the feather frame's rates (module docstring)."""

    mass: np.ndarray
    elastic_stiffness: np.ndarray          # K_e: springs, and nothing else (gravity off)
    joint_damping: np.ndarray              # D
    centrifugal: np.ndarray                # Q_ij for PAIRS, shape (6, n, n)
    euler: np.ndarray                      # L_i, shape (3, n, n)
    coriolis: np.ndarray                   # G_i, shape (3, n, n)

    def matrices(self, drive: DriveState) -> tuple[np.ndarray, np.ndarray]:
        velocity, acceleration = frame_rates(drive)
        weights = np.array([velocity[i] * velocity[j] * (1.0 if i == j else 2.0) for i, j in PAIRS])
        stiffness = (self.elastic_stiffness + np.tensordot(weights, self.centrifugal, 1)
                     + np.tensordot(acceleration, self.euler, 1))
        return stiffness, self.joint_damping + np.tensordot(velocity, self.coriolis, 1)

    def state_matrix(self, drive: DriveState) -> np.ndarray:
        """A(t) of x* = A x, x = (q, q*)."""
        stiffness, damping = self.matrices(drive)
        size = self.mass.shape[0]
        solved = scipy.linalg.cho_solve(self._mass_factor, np.hstack([stiffness, damping]))
        return np.block([[np.zeros((size, size)), np.eye(size)], [-solved[:, :size], -solved[:, size:]]])

    @property
    def _mass_factor(self):
        cached = self.__dict__.get("_factor")
        if cached is None:
            cached = scipy.linalg.cho_factor(self.mass)
            object.__setattr__(self, "_factor", cached)
        return cached


def identify(chain: ChainModel, delta: float = 1e-6) -> ChainLinearisation:
    """The fifteen coefficient matrices from eleven linearisations at chosen drive states.

    Each probe is a feather angle and rates chosen so that w and a isolate a term, e.g.
    theta = 0, phi* = 1 gives w = (0, 0, 1), a = 0, hence K = K_e + Q_zz, C = D + G_z.
    """
    chain = continuous_model(chain)
    data = mujoco.MjData(chain.model)

    def probe(**fields):
        return inverse_dynamics_jacobians(chain, DriveState(**fields), delta, data)

    quarter = 0.5 * math.pi
    rest_k, rest_c = probe()
    yy_k, y_c = probe(feather_angle=quarter, flap_rate=1.0)          # w = (0, 1, 0)
    zz_k, z_c = probe(feather_angle=0.0, flap_rate=1.0)              # w = (0, 0, 1)
    xx_k, x_c = probe(feather_rate=1.0)                              # w = (1, 0, 0)
    euler = np.array([probe(feather_acceleration=1.0)[0],            # a = (1, 0, 0)
                      probe(feather_angle=quarter, flap_acceleration=1.0)[0],
                      probe(feather_angle=0.0, flap_acceleration=1.0)[0]]) - rest_k
    diagonal = np.array([xx_k, yy_k, zz_k]) - rest_k
    # w = (1, 1, 0) at theta = pi/2 comes with a = (0, 0, -1); w = (1, 0, 1) at theta = 0 with a = (0, 1, 0)
    xy = probe(feather_angle=quarter, flap_rate=1.0, feather_rate=1.0)[0] - rest_k + euler[2]
    xz = probe(feather_angle=0.0, flap_rate=1.0, feather_rate=1.0)[0] - rest_k - euler[1]
    yz = probe(feather_angle=0.25 * math.pi, flap_rate=math.sqrt(2.0))[0] - rest_k   # w = (0, 1, 1)
    centrifugal = np.array([*diagonal,
                            0.5 * (xy - diagonal[0] - diagonal[1]),
                            0.5 * (xz - diagonal[0] - diagonal[2]),
                            0.5 * (yz - diagonal[1] - diagonal[2])])
    coriolis = np.array([x_c, y_c, z_c]) - rest_c
    mass = np.zeros((chain.model.nv, chain.model.nv))
    mujoco.mj_fullM(chain.model, data, mass)   # data holds the last probe's mj_inverse
    elastic = chain.elastic_dofs
    return ChainLinearisation(mass[np.ix_(elastic, elastic)], rest_k, rest_c, centrifugal, euler, coriolis)


# two-point Gauss nodes of the fourth-order Magnus method
_GAUSS = (0.5 - math.sqrt(3.0) / 6.0, 0.5 + math.sqrt(3.0) / 6.0)
DEFAULT_MAGNUS_STEPS = 128


def magnus_monodromy(linearisation: ChainLinearisation, condition: FlightCondition, kinematics: Kinematics,
                     steps: int = DEFAULT_MAGNUS_STEPS) -> np.ndarray:
    """One-period transition matrix of x* = A(t) x by the 4th-order Magnus method.

    Omega = h/2 (A1 + A2) + sqrt(3) h^2/12 [A2, A1] with A at the two Gauss nodes; the step
    is exp(Omega). Being exact for constant A, it needs no step below 1/omega_max: the
    measured error is set by how fast A(t) varies (bending-lag, N = 40: 64 steps within
    7e-6, 128 within 3e-7 of 256; order 4 at N = 10).
    """
    if not (isinstance(steps, int) and steps >= 8):
        raise ValueError(f"steps = {steps!r}: the Magnus integrator needs an integer >= 8 steps per period")
    h = 2.0 * math.pi / steps
    times = h * (np.arange(steps)[:, None] + np.array(_GAUSS)[None]).ravel()
    matrices = [linearisation.state_matrix(drive) for drive in drive_states(condition, kinematics, times)]
    transition = np.eye(2 * linearisation.mass.shape[0])
    for first, second in zip(matrices[0::2], matrices[1::2]):
        omega = 0.5 * h * (first + second) + (math.sqrt(3.0) / 12.0) * h * h * (second @ first - first @ second)
        transition = scipy.linalg.expm(omega) @ transition
    return transition


def continuous_monodromy(chain: ChainModel, condition: FlightCondition, kinematics: Kinematics,
                         steps: int = DEFAULT_MAGNUS_STEPS,
                         linearisation: ChainLinearisation | None = None) -> MujocoFloquet:
    """Multipliers of the chain's continuous-time linearised one-period map.

    The map is also integrated with steps/2, and the result reports
    |max|mu|(steps) - max|mu|(steps/2)| / 15 (Richardson, order 4) as ``magnus_error``.
    """
    start = time.perf_counter()
    linearisation = linearisation or identify(chain)
    identified = time.perf_counter()
    monodromy = magnus_monodromy(linearisation, condition, kinematics, steps)
    coarse = magnus_monodromy(linearisation, condition, kinematics, steps // 2)
    done = time.perf_counter()
    multipliers = np.linalg.eigvals(monodromy)
    error = abs(np.max(np.abs(multipliers)) - np.max(np.abs(np.linalg.eigvals(coarse)))) / 15.0
    return MujocoFloquet(multipliers, "continuous", chain.layout.segments, 0.0,
                         {"monodromy": monodromy, "magnus_steps": steps, "magnus_error": float(error),
                          "identify_seconds": identified - start, "integrate_seconds": done - identified})
