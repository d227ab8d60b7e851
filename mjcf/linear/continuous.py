"""Continuous-time linearised monodromy of the chain (the h -> 0 limit of MuJoCo's map).

About the rigid trajectory the elastic dofs obey M q** + C(t) q* + K(t) q = 0 (the chain's
counterpart of Eq. 36), with M, C, K the derivatives of mj_inverse's generalised force
with respect to elastic acceleration, velocity and position. The time stepping is then
done by the fourth-order Magnus integrator of modal.beam.frame_form instead of MuJoCo's Euler
steps, so there is no time-step error to extrapolate and the step count no longer
follows the stiffest element.

The chain hangs from the feather frame, so K and C are exact polynomials in the frame's
angular velocity and acceleration (modal.beam.frame_form). Their fifteen matrices are
identified once from central differences of mj_inverse at ten drive states, after
which K(t), C(t) cost a weighted sum each (test: equal to a direct linearisation at
arbitrary t to 1e-8 of |K|). M is the elastic block of the mass matrix, which the drive
angles do not change.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import replace

import mujoco
import numpy as np
from flapwing.modal.beam.frame_form import (
    DEFAULT_MAGNUS_STEPS,
    DriveState,
    FrameRateSystem,
    magnus_monodromy,
)
from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.kinematics import Kinematics
from flapwing.modal.solvers.resolution import REFINEMENT_NOT_CONVERGED

from ..chain.model import ChainModel, compile_xml
from .results import MujocoFloquet


def inverse_dynamics_jacobians(
    chain: ChainModel, drive: DriveState, delta: float = 1e-6, data: mujoco.MjData | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(K, C): central differences of the elastic qfrc_inverse about the undeformed wing.

    The model's invdiscrete flag must be off (continuous_model) so that mj_inverse is the
    continuous-time inverse dynamics.

    Parameters
    ----------
    chain : ChainModel
    drive : DriveState
        The drive angles, rates and accelerations; the elastic dofs are at rest.
    delta : float, optional
        The finite-difference step in position and velocity (default 1e-6).
    data : mujoco.MjData, optional
        Scratch data to reuse (it is overwritten).

    Returns
    -------
    stiffness, damping : ndarray, shape (2N, 2N)
        d qfrc_inverse / d qpos and d qfrc_inverse / d qvel of the elastic dofs.
    """
    model = chain.model

    def inverse(data):
        mujoco.mj_inverse(model, data)
        return data.qfrc_inverse

    return state_jacobians(chain, drive, inverse, delta, data)


def state_jacobians(
    chain: ChainModel,
    drive: DriveState,
    force: Callable[[mujoco.MjData], np.ndarray],
    delta: float = 1e-6,
    data: mujoco.MjData | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Central differences of a generalised force about the undeformed wing at ``drive``.

    Parameters
    ----------
    chain : ChainModel
    drive : DriveState
        The drive angles, rates and accelerations; the elastic dofs are at rest.
    force : callable
        ``force(data) -> ndarray (nv,)`` at the state in ``data`` (qpos, qvel and qacc
        set); it runs the MuJoCo stages it needs.
    delta : float, optional
        The finite-difference step in position and velocity (default 1e-6).
    data : mujoco.MjData, optional
        Scratch data to reuse (it is overwritten).

    Returns
    -------
    stiffness, damping : ndarray, shape (2N, 2N)
        d force / d qpos and d force / d qvel of the elastic dofs.
    """
    model = chain.model
    data = data or mujoco.MjData(model)
    elastic, (flap, feather) = chain.elastic_dofs, chain.drive_dofs

    def force_at(array, index, step):
        data.qpos[:] = 0.0
        data.qvel[:] = 0.0
        data.qacc[:] = 0.0
        data.qpos[feather] = drive.feather_angle
        data.qvel[flap], data.qvel[feather] = drive.flap_rate, drive.feather_rate
        data.qacc[flap], data.qacc[feather] = drive.flap_acceleration, drive.feather_acceleration
        getattr(data, array)[index] += step
        return force(data)[elastic].copy()

    size = elastic.size
    stiffness, damping = np.empty((size, size)), np.empty((size, size))
    for column, dof in enumerate(elastic):
        stiffness[:, column] = (force_at("qpos", dof, delta) - force_at("qpos", dof, -delta)) / (
            2.0 * delta
        )
        damping[:, column] = (force_at("qvel", dof, delta) - force_at("qvel", dof, -delta)) / (
            2.0 * delta
        )
    return stiffness, damping


def continuous_model(chain: ChainModel) -> ChainModel:
    """A copy of the chain whose mj_inverse is continuous-time (invdiscrete off).

    Parameters
    ----------
    chain : ChainModel

    Returns
    -------
    ChainModel
        A model recompiled from ``chain.xml``, with the fluid density and the plates'
        ``geom_fluid`` of ``chain.model`` (which mjcf.air.continuous changes after compilation),
        sharing the other fields (``metadata`` is the same dict).
    """
    model = compile_xml(chain.xml, chain.strips)
    model.opt.density = chain.model.opt.density
    model.geom_fluid[:] = chain.model.geom_fluid
    model.opt.enableflags &= ~mujoco.mjtEnableBit.mjENBL_INVDISCRETE.value
    return ChainModel(
        model,
        chain.xml,
        chain.layout,
        chain.properties,
        chain.bending_scale,
        chain.torsion_scale,
        chain.metadata,
        chain.fluid,
        chain.strips,
    )


def identify(chain: ChainModel, delta: float = 1e-6) -> FrameRateSystem:
    """The fifteen coefficient matrices from ten linearisations at chosen drive states.

    Each probe is a feather angle and rates chosen so that w and a isolate a term, e.g.
    theta = 0, phi* = 1 gives w = (0, 0, 1), a = 0, hence K = K_e + Q_zz, C = D + G_z.

    Parameters
    ----------
    chain : ChainModel
        Its fluid, if any, is included (pass a model without one: drag is not polynomial
        in the rates; mjcf.air.continuous).
    delta : float, optional
        The finite-difference step (default 1e-6).

    Returns
    -------
    FrameRateSystem
        M, K_e, D and the Q, L, G matrices of the chain's elastic dofs (docs/derivations/model.md,
        section 6).
    """
    chain = continuous_model(chain)
    data = mujoco.MjData(chain.model)
    system = frame_rate_fit(lambda drive: inverse_dynamics_jacobians(chain, drive, delta, data))
    mass = np.zeros((chain.model.nv, chain.model.nv))
    mujoco.mj_fullM(chain.model, data, mass)  # data holds the last probe's mj_inverse
    elastic = chain.elastic_dofs
    return replace(system, mass=mass[np.ix_(elastic, elastic)])


def frame_rate_fit(
    probe: Callable[[DriveState], tuple[np.ndarray, np.ndarray]],
) -> FrameRateSystem:
    """K_e, D, Q_ij, L_i, G_i of a linearisation polynomial in the frame's rates.

    Parameters
    ----------
    probe : callable
        ``probe(drive) -> (K, C)`` at a drive state (:func:`identify` for the schedule).

    Returns
    -------
    FrameRateSystem
        With an empty mass matrix, for the caller to replace.
    """

    def at(**fields):
        return probe(DriveState(**fields))

    quarter = 0.5 * math.pi
    rest_k, rest_c = at()
    yy_k, y_c = at(feather_angle=quarter, flap_rate=1.0)  # w = (0, 1, 0)
    zz_k, z_c = at(feather_angle=0.0, flap_rate=1.0)  # w = (0, 0, 1)
    xx_k, x_c = at(feather_rate=1.0)  # w = (1, 0, 0)
    euler = (
        np.array(
            [
                at(feather_acceleration=1.0)[0],  # a = (1, 0, 0)
                at(feather_angle=quarter, flap_acceleration=1.0)[0],
                at(feather_angle=0.0, flap_acceleration=1.0)[0],
            ]
        )
        - rest_k
    )
    diagonal = np.array([xx_k, yy_k, zz_k]) - rest_k
    # w = (1, 1, 0) at theta = pi/2 comes with a = (0, 0, -1);
    # w = (1, 0, 1) at theta = 0 with a = (0, 1, 0)
    xy = at(feather_angle=quarter, flap_rate=1.0, feather_rate=1.0)[0] - rest_k + euler[2]
    xz = at(feather_angle=0.0, flap_rate=1.0, feather_rate=1.0)[0] - rest_k - euler[1]
    yz = at(feather_angle=0.25 * math.pi, flap_rate=math.sqrt(2.0))[0] - rest_k  # w = (0, 1, 1)
    centrifugal = np.array(
        [
            *diagonal,
            0.5 * (xy - diagonal[0] - diagonal[1]),
            0.5 * (xz - diagonal[0] - diagonal[2]),
            0.5 * (yz - diagonal[1] - diagonal[2]),
        ]
    )
    coriolis = np.array([x_c, y_c, z_c]) - rest_c
    return FrameRateSystem(np.empty((0, 0)), rest_k, rest_c, centrifugal, euler, coriolis)


# Two successive max|mu| (steps/2, steps) must agree to this, relative, before a value is
# accepted: the chain diagrams' truncation target. The order-4 Richardson estimate of the
# accepted value's error is then below 1e-3 / 15 = 6.7e-5, within their refinement tolerance
# (1e-4, modal.solvers.frame_stiffness). Every validation point meets it at the default 128 steps
# and
# keeps its value (64 -> 128 changes at most 6.3e-4: feathering, twist-bend, N = 80);
# the soft wing (Phi = 60 deg, s = 0.01, N = 40), 1.4e-3 off at 128 steps, is refined to 512.
MAGNUS_REFINE_TOLERANCE = 1e-3
MAGNUS_STEP_CAP = int(qty.MAGNUS_STEPS.high)


def _max_modulus(matrix: np.ndarray) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(matrix))))


def refined_magnus(
    system: FrameRateSystem,
    condition: FlightCondition,
    kinematics: Kinematics,
    steps: int,
    tolerance: float,
    max_steps: int,
    credit: float = 1.0,
) -> tuple[np.ndarray, int, float]:
    """The Magnus monodromy with its steps doubled until max|mu| converges.

    :func:`refined_steps` on :func:`modal.beam.frame_form.magnus_monodromy` of ``system``.

    Parameters
    ----------
    system : FrameRateSystem
    condition : FlightCondition
    kinematics : Kinematics
    steps, tolerance, max_steps, credit
        As :func:`refined_steps`.

    Returns
    -------
    monodromy, steps, measure
        As :func:`refined_steps`.
    """

    def period_map(count: int) -> np.ndarray:
        return magnus_monodromy(system, condition, kinematics, count)

    return refined_steps(period_map, steps, tolerance, max_steps, credit)


def refined_steps(
    period_map, steps: int, tolerance: float, max_steps: int, credit: float = 1.0
) -> tuple[np.ndarray, int, float]:
    """A one-period map with its steps doubled until max|mu| converges.

    max|mu| at steps/2 and steps; while |mu_h - mu_2h| / credit / mu_h exceeds ``tolerance``
    and doubling stays within ``max_steps``, the steps double and the finer map is kept.

    Parameters
    ----------
    period_map : callable
        ``period_map(steps) -> monodromy``, the map integrated with that many steps.
    steps : int
        The first (even) step count.
    tolerance : float
        On the relative change between two successive values, divided by ``credit``.
    max_steps : int
        Doubling stops before exceeding it.
    credit : float, optional
        1 (default): accept on the change itself; 15: on the order-4 Richardson estimate of
        the finer value's error.

    Returns
    -------
    monodromy, steps, measure
        The finest map, its steps, and the last |mu_h - mu_2h| / credit / mu_h (the quantity
        compared with ``tolerance``).
    """
    previous = _max_modulus(period_map(steps // 2))
    monodromy = period_map(steps)
    value = _max_modulus(monodromy)
    while abs(value - previous) / credit / value > tolerance and 2 * steps <= max_steps:
        steps *= 2
        monodromy = period_map(steps)
        previous, value = value, _max_modulus(monodromy)
    return monodromy, steps, abs(value - previous) / credit / value


def continuous_monodromy(
    chain: ChainModel,
    condition: FlightCondition,
    kinematics: Kinematics,
    steps: int = DEFAULT_MAGNUS_STEPS,
    linearisation: FrameRateSystem | None = None,
) -> MujocoFloquet:
    """Multipliers of the chain's continuous-time linearised one-period map.

    The map is integrated with ``steps`` and steps/2; while the two max|mu| differ by more
    than MAGNUS_REFINE_TOLERANCE relative, the steps double (at most MAGNUS_STEP_CAP) and the
    finer map is kept (:func:`refined_magnus`). ``extra`` reports the steps, the last
    relative change, the order-4 Richardson estimate change/15 of the value's relative error
    (``magnus_relative_error``) and whether the tolerance was met; a value that reached the
    cap unconverged is marked ``refinement_not_converged`` (modal.solvers.resolution).

    Parameters
    ----------
    chain : ChainModel
    condition : FlightCondition
        Phi and Theta of the drive (s is fixed by the chain's calibration).
    kinematics : Kinematics
    steps : int, optional
        The first Magnus steps per flap period, even, in 8..8192 (default 128).
    linearisation : FrameRateSystem, optional
        The chain's identified system, to skip :func:`identify`.

    Returns
    -------
    MujocoFloquet
        Method ``"continuous"``, timestep 0; ``extra`` holds the monodromy, the steps, the
        refinement and the timings (s).

    Raises
    ------
    SimulationDiverged
        If the map overflows float64.
    """
    first = qty.even_magnus_steps(steps, "magnus_steps")
    start = time.perf_counter()
    linearisation = linearisation or identify(chain)
    identified = time.perf_counter()
    monodromy, steps, change = refined_magnus(
        linearisation, condition, kinematics, first, MAGNUS_REFINE_TOLERANCE, MAGNUS_STEP_CAP
    )
    done = time.perf_counter()
    return refined_result(
        chain,
        monodromy,
        (first, steps, change),
        {"identify_seconds": identified - start, "integrate_seconds": done - identified},
    )


def refined_result(chain, monodromy, refinement, extra: dict) -> MujocoFloquet:
    """The continuous method's result of a refined map (:func:`refined_steps`).

    Parameters
    ----------
    chain : ChainModel
    monodromy : ndarray
        The finest one-period map.
    refinement : tuple
        (first steps, final steps, last relative change).
    extra : dict
        Further entries of ``extra`` (timings, the medium).

    Returns
    -------
    MujocoFloquet
        Method ``"continuous"``; ``extra`` holds the monodromy, the steps, the last relative
        change, its order-4 Richardson estimate change/15 of the relative error
        (``magnus_relative_error``) and whether MAGNUS_REFINE_TOLERANCE was met; unmet, the
        result is marked ``refinement_not_converged`` (modal.solvers.resolution).
    """
    first, steps, change = refinement
    converged = change <= MAGNUS_REFINE_TOLERANCE
    return MujocoFloquet(
        np.linalg.eigvals(monodromy),
        "continuous",
        chain.layout.segments,
        0.0,
        {
            "monodromy": monodromy,
            "magnus_first_steps": first,
            "magnus_steps": steps,
            "magnus_tolerance": MAGNUS_REFINE_TOLERANCE,
            "magnus_relative_change": change,
            "magnus_relative_error": change / 15.0,
            "magnus_converged": converged,
            **extra,
        },
        () if converged else (REFINEMENT_NOT_CONVERGED,),
    )
