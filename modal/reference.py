"""Independent reference: Eq. (41) integrated by scipy's DOP853 in the paper's coordinates.

No splitting, no mass normalisation, no half-period or damping reduction: the first-order
system z* = [[0, I], [-K(tau), -D]] z with K from Eq. (36) is integrated over the full
flap period 2 pi from z(0) = I. It is ~1000x slower than the splitting kernels and is
used to check them (tests, ``flapwing benchmark``).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from .damping import MatrixDamping
from .floquet import FlightCondition, PeriodicStiffness


def state_matrix_function(stiffness: PeriodicStiffness, condition: FlightCondition):
    """tau -> A(tau) of Eq. (41) for the paper's state (q, q*)."""
    n = stiffness.system.size
    phi, ratio = condition.flap_stroke, condition.cantilever_frequency_ratio
    damping = stiffness.wing.damping
    if isinstance(damping, MatrixDamping):
        velocity = -np.linalg.solve(stiffness.system.mass, damping.as_array())
    else:
        velocity = -2.0 * stiffness.zeta * np.eye(n)

    def state_matrix(tau):
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -stiffness.stiffness(tau, phi, ratio)
        a[n:, n:] = velocity
        return a

    return state_matrix


def reference_monodromy(stiffness: PeriodicStiffness, condition: FlightCondition, rtol: float = 1e-12,
                        atol: float = 1e-12, period: float = 2.0 * math.pi) -> np.ndarray:
    """Q over ``period`` by DOP853 at the given tolerances."""
    state_matrix = state_matrix_function(stiffness, condition)
    size = 2 * stiffness.system.size

    def rhs(tau, flat):
        return (state_matrix(tau) @ flat.reshape(size, size)).ravel()

    solution = solve_ivp(rhs, (0.0, period), np.eye(size).ravel(), method="DOP853", rtol=rtol, atol=atol)
    if not solution.success:
        raise RuntimeError(f"reference integration failed: {solution.message}")
    return solution.y[:, -1].reshape(size, size)


def reference_max_multiplier(stiffness: PeriodicStiffness, condition: FlightCondition, rtol: float = 1e-12) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(reference_monodromy(stiffness, condition, rtol=rtol, atol=rtol)))))
