"""Independent reference: Eq. (41) integrated by scipy's DOP853 in the paper's coordinates.

No splitting, no mass normalisation, no half-period or damping reduction: the first-order
system z* = A(tau) z, A = [[0, I], [-K(tau), -D]], with K(tau) assembled from the Eq. (36)
matrices K_omega, K_phi**c, ... (each mass^-1 S, precomputed) and the scalar coefficient
functions, is integrated over the full flap period 2 pi from z(0) = I. This is also the
"plain solve_ivp per point" baseline of ``flapwing benchmark``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from ..beam.matrices import TERM_NAMES
from ..definition.conditions import FlightCondition
from ..definition.damping import MatrixDamping
from .stiffness import PeriodicStiffness


def state_matrix_function(stiffness: PeriodicStiffness, condition: FlightCondition):
    """tau -> A(tau) of Eq. (41) for the paper's state (q, q*).

    A = [[0, I], [-K(tau), -D]] with K(tau) of Eq. (36) and D = 2 zeta I, or mass^-1 C-hat
    for a ``MatrixDamping``.

    Parameters
    ----------
    stiffness : PeriodicStiffness
        Supplies the wing's ``ModalSystem``, damping and kinematics.
    condition : FlightCondition
        Phi, s and Theta (its Theta is used, not the stiffness's).

    Returns
    -------
    callable
        ``state_matrix(tau) -> ndarray (2n, 2n)``. The same array is filled in place and
        returned at every call: copy it to keep a value.
    """
    system = stiffness.system
    n = system.size
    phi, theta = condition.flap_stroke, condition.feather_stroke
    strain = condition.cantilever_frequency_ratio**2 * system.stiffness_matrix("strain")
    k = {name: system.stiffness_matrix(name) for name in TERM_NAMES}
    damping = stiffness.wing.damping
    if isinstance(damping, MatrixDamping):
        velocity = -np.linalg.solve(system.mass, damping.as_array())
    else:
        velocity = -2.0 * stiffness.zeta * np.eye(n)
    kinematics = stiffness.wing.kinematics
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, n:] = velocity

    def state_matrix(tau):
        flap_rate, flap_acc, feather_shape, feather_rate = kinematics.scalar_state(tau)
        half = 0.5 * theta * feather_shape
        sin_theta, cos_theta = math.cos(half), -math.sin(half)
        stiff = (
            strain
            - phi * flap_acc * cos_theta * k["flap_acceleration_cos"]
            + phi**2
            * flap_rate**2
            * (
                k["flap_rate2"]
                - sin_theta**2 * k["flap_rate2_sin2"]
                + cos_theta**2 * k["flap_rate2_cos2"]
            )
            - theta**2 * feather_rate**2 * k["feather_rate2"]
            + phi * theta * flap_rate * feather_rate * sin_theta * k["flap_feather_sin"]
        )
        a[n:, :n] = -stiff
        return a

    return state_matrix


def reference_monodromy(
    stiffness: PeriodicStiffness,
    condition: FlightCondition,
    rtol: float = 1e-12,
    atol: float | None = None,
    period: float = 2.0 * math.pi,
) -> np.ndarray:
    """Q over ``period`` by DOP853 at the given tolerances (atol defaults to rtol).

    Parameters
    ----------
    stiffness : PeriodicStiffness
    condition : FlightCondition
    rtol : float, optional
        Relative tolerance of ``solve_ivp`` (default 1e-12).
    atol : float, optional
        Absolute tolerance (default ``rtol``).
    period : float, optional
        The interval integrated from tau = 0, in units of tau (default 2 pi).

    Returns
    -------
    ndarray, shape (2n, 2n)
        The monodromy in the paper's state z = (q, q*), from z(0) = I.

    Raises
    ------
    RuntimeError
        If the integration fails.
    """
    state_matrix = state_matrix_function(stiffness, condition)
    size = 2 * stiffness.system.size

    def rhs(tau, flat):
        return (state_matrix(tau) @ flat.reshape(size, size)).ravel()

    solution = solve_ivp(
        rhs,
        (0.0, period),
        np.eye(size).ravel(),
        method="DOP853",
        rtol=rtol,
        atol=rtol if atol is None else atol,
    )
    if not solution.success:
        raise RuntimeError(f"reference integration failed: {solution.message}")
    return solution.y[:, -1].reshape(size, size)


def reference_max_multiplier(
    stiffness: PeriodicStiffness, condition: FlightCondition, rtol: float = 1e-12
) -> float:
    """max|mu| over one flap period (2 pi) from :func:`reference_monodromy` (Eq. 42).

    Parameters
    ----------
    stiffness : PeriodicStiffness
    condition : FlightCondition
    rtol : float, optional
        Relative and absolute tolerance of DOP853 (default 1e-12).

    Returns
    -------
    float
    """
    return float(
        np.max(np.abs(np.linalg.eigvals(reference_monodromy(stiffness, condition, rtol=rtol))))
    )
