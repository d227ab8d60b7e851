"""Independent reference in air: DOP853 on (M + M_a) q** + C(tau) q* + K(tau) q = 0.

No mass normalisation, no elimination, no splitting: the paper-state system z* = A(tau) z,

    A = [[0, I], [-(M + M_a)^-1 (M K_vac(tau) + K_a(tau)), -(M + M_a)^-1 (C_s + C_a(tau))]],

with K_vac taken from the vacuum reference (modal.solvers.reference, Eq. 36 assembled from its own
matrices), the structural damping C_s at mass level (2 zeta M or the damping matrix) and the
aerodynamic matrices at mass level (modal.air.aero_matrices). The strip
loads are not smooth where the flap rate or cos(theta) changes sign (|phi*| and the signs of
the velocities enter), so the period is integrated piece by piece between those times.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..definition.conditions import FlightCondition
from ..solvers.reference import state_matrix_function
from .aero_matrices import combine_terms
from .blade_element import rigid_motion
from .stiffness import AirStiffness

_KINK_SAMPLES = 4096


def kink_times(stiffness: AirStiffness, flap_stroke: float, period: float) -> list[float]:
    """The times in (0, period) where phi*, cos(theta) or sin(theta) changes sign.

    Parameters
    ----------
    stiffness : AirStiffness
    flap_stroke : float
        Phi, rad.
    period : float

    Returns
    -------
    list of float
        Sorted.
    """
    tau = np.linspace(0.0, period, _KINK_SAMPLES + 1)

    def signals(t):
        motion = rigid_motion(stiffness.kinematics, flap_stroke, stiffness.feather_stroke, t)
        return (motion.flap_rate, np.cos(motion.feather), np.sin(motion.feather))

    found = []
    for index in range(3):
        values = signals(tau)[index]
        for k in np.flatnonzero(values[:-1] * values[1:] < 0.0):
            found.append(
                brentq(lambda t, i=index: float(signals(np.array([t]))[i][0]), tau[k], tau[k + 1])
            )
    return sorted(t for t in found if 1e-12 < t < period - 1e-12)


def air_state_matrix_function(stiffness: AirStiffness, condition: FlightCondition):
    """tau -> A(tau) of the module docstring, in the paper's state (q, q*).

    Parameters
    ----------
    stiffness : AirStiffness
    condition : FlightCondition

    Returns
    -------
    callable
        ``state_matrix(tau) -> ndarray (2n, 2n)`` (a new array at each call).
    """
    vacuum = state_matrix_function(stiffness, condition)
    n = stiffness.size
    structure = stiffness.system.mass
    inverse = np.linalg.inv(stiffness.mass)
    flap_stroke = condition.flap_stroke
    aero = stiffness.aero
    structural = stiffness.structural_damping_level

    def state_matrix(tau):
        a = vacuum(tau).copy()
        motion = rigid_motion(
            stiffness.kinematics, flap_stroke, stiffness.feather_stroke, np.array([tau])
        )
        stiffness_level = -structure @ a[n:, :n] + combine_terms(aero.stiffness_terms, motion, n)[0]
        damping_level = structural + combine_terms(aero.damping_terms, motion, n)[0]
        a[n:, :n] = -inverse @ stiffness_level
        a[n:, n:] = -inverse @ damping_level
        return a

    return state_matrix


def air_reference_monodromy(
    stiffness: AirStiffness,
    condition: FlightCondition,
    rtol: float = 1e-12,
    period: float | None = None,
) -> np.ndarray:
    """Q over ``period`` (default the stiffness's) by DOP853, piecewise between kinks.

    Parameters
    ----------
    stiffness : AirStiffness
    condition : FlightCondition
        Phi and s (its Theta must be the stiffness's).
    rtol : float, optional
        Relative and absolute tolerance of DOP853 (default 1e-12).
    period : float, optional
        The interval from tau = 0 (default ``stiffness.period``).

    Returns
    -------
    ndarray (2n, 2n)
        In the paper's state z = (q, q*), from z(0) = I.

    Raises
    ------
    RuntimeError
        If an integration piece fails.
    """
    period = stiffness.period if period is None else period
    state_matrix = air_state_matrix_function(stiffness, condition)
    size = 2 * stiffness.size

    def rhs(tau, flat):
        return (state_matrix(tau) @ flat.reshape(size, size)).ravel()

    edges = [0.0, *kink_times(stiffness, condition.flap_stroke, period), period]
    state = np.eye(size)
    for start, end in zip(edges[:-1], edges[1:]):
        solution = solve_ivp(
            rhs, (start, end), state.ravel(), method="DOP853", rtol=rtol, atol=rtol
        )
        if not solution.success:
            raise RuntimeError(f"reference integration failed: {solution.message}")
        state = solution.y[:, -1].reshape(size, size)
    return state


def air_reference_max_multiplier(
    stiffness: AirStiffness, condition: FlightCondition, rtol: float = 1e-12
) -> float:
    """max|mu| over one flap period (2 pi) from :func:`air_reference_monodromy`.

    Parameters
    ----------
    stiffness : AirStiffness
    condition : FlightCondition
    rtol : float, optional
        DOP853 tolerance (default 1e-12).

    Returns
    -------
    float
    """
    monodromy = air_reference_monodromy(stiffness, condition, rtol=rtol)
    repeats = 2.0 * math.pi / stiffness.period
    return float(np.max(np.abs(np.linalg.eigvals(monodromy))) ** repeats)


def air_fundamentals(
    stiffness: AirStiffness, condition: FlightCondition, samples: int, rtol: float = 1e-10
) -> np.ndarray:
    """Phi(tau_j) at tau_j = j T / samples, j = 0..samples, in the paper's state, by DOP853.

    Parameters
    ----------
    stiffness : AirStiffness
    condition : FlightCondition
    samples : int
        Intervals over the period T.
    rtol : float, optional
        DOP853 tolerance, relative and absolute (default 1e-10).

    Returns
    -------
    ndarray (samples + 1, 2n, 2n)

    Raises
    ------
    RuntimeError
        If an integration piece fails.
    """
    period = stiffness.period
    state_matrix = air_state_matrix_function(stiffness, condition)
    size = 2 * stiffness.size

    def rhs(tau, flat):
        return (state_matrix(tau) @ flat.reshape(size, size)).ravel()

    times = period * np.arange(samples + 1) / samples
    edges = sorted({*kink_times(stiffness, condition.flap_stroke, period), *times.tolist()})
    result, state = {0.0: np.eye(size)}, np.eye(size)
    for start, end in zip(edges[:-1], edges[1:]):
        solution = solve_ivp(
            rhs, (start, end), state.ravel(), method="DOP853", rtol=rtol, atol=rtol
        )
        if not solution.success:
            raise RuntimeError(f"reference integration failed: {solution.message}")
        state = solution.y[:, -1].reshape(size, size)
        result[end] = state
    return np.array([result[float(t)] for t in times])
