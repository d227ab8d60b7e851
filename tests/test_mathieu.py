"""Mathieu characteristic values: series, tables, and the Floquet solver as judge."""

import math

import numpy as np
import pytest
from flapwing.modal.beam.mathieu import characteristic_values, mathieu_unstable
from flapwing.modal.solvers import kernels
from flapwing.modal.solvers.splitting import schedule
from flapwing.modal.solvers.stiffness import KernelTables
from scipy.integrate import solve_ivp


def test_small_q_series():
    # Abramowitz & Stegun 20.2.25: a0 = -q^2/2 + 7q^4/128 - 29q^6/2304, a1 = 1 + q - q^2/8 - q^3/64,
    # b1 = 1 - q - q^2/8 + q^3/64, b2 = 4 - q^2/12, a2 = 4 + 5q^2/12; truncation ~q^4 (~1e-4 at q =
    # 0.1)
    q = 0.1
    a, b = characteristic_values(q, 3)
    assert a[0] == pytest.approx(-(q**2) / 2 + 7 * q**4 / 128 - 29 * q**6 / 2304, abs=1e-9)
    assert a[1] == pytest.approx(1 + q - q**2 / 8 - q**3 / 64, abs=2e-6)
    assert b[1] == pytest.approx(1 - q - q**2 / 8 + q**3 / 64, abs=2e-6)
    assert b[2] == pytest.approx(4 - q**2 / 12, abs=1e-7)
    assert a[2] == pytest.approx(4 + 5 * q**2 / 12, abs=1e-5)


@pytest.mark.parametrize(
    "q, expected",
    [
        # Abramowitz & Stegun Table 20.1 (8 decimals): (a0, b1, a1, b2, a2)
        (5.0, (-5.80004602, -5.79008060, 1.85818754, 2.09946045, 7.44910974)),
        (25.0, (-40.25677955, -40.25677898, -21.31489969, -21.31486062, -3.52216473)),
    ],
)
def test_tabulated_values(q, expected):
    a, b = characteristic_values(q, 2)
    got = (a[0], b[1], a[1], b[2], a[2])
    assert np.allclose(got, expected, atol=1e-8)


def _mathieu_monodromy(a: float, q: float) -> np.ndarray:
    """Own splitting solver on y** + (a - 2q cos 2 tau) y = 0 over pi (fine steps)."""
    plan = schedule(400, math.pi)
    stiff = (a - 2 * q * np.cos(2 * plan.kick_times))[:, None, None] * plan.kick_weights[
        :, None, None
    ]
    zeros = np.zeros_like(stiff)
    tables = KernelTables(
        np.zeros((1, 1)),
        plan.kick_weights,
        stiff,
        zeros,
        zeros,
        plan.drifts,
        False,
        zeros[:1],
        zeros[:1],
    )
    return kernels.fundamental_matrix([tables], 0.0, 0.0)


@pytest.mark.parametrize("q", [0.5, 5.0, 25.0, 60.0])
def test_characteristic_values_give_periodic_solutions(q):
    # at a = a_n(q) or b_n(q) the equation has a pi- or 2pi-periodic solution, so the pi-monodromy
    # has trace +-2. Checked with our own Floquet solver (scipy's mathieu_a/b are not trusted at
    # large q, scipy GitHub #4479). |trace| - 2 vanishes quadratically in the error of a, and the
    # slope dTrace/da grows like e^(pi sqrt(2q)) for large q, hence the looser bound there.
    a, b = characteristic_values(q, 6)
    tolerance = 1e-8 * math.exp(math.pi * math.sqrt(2 * q) / 2)
    for value in list(a) + list(b[1:]):
        trace = np.trace(_mathieu_monodromy(value, q))
        assert abs(abs(trace) - 2.0) < tolerance, (value, trace)


def test_independent_dop853_agrees_with_own_solver_at_large_q():
    # a large-q point: the own solver against DOP853, and the trace verdict against the Strutt test
    q, a = 25.0, -10.0

    def rhs(t, z):
        y = z.reshape(2, 2)
        return np.array([[0, 1], [-(a - 2 * q * math.cos(2 * t)), 0]]) @ y

    ivp = (
        solve_ivp(
            lambda t, z: rhs(t, z).ravel(),
            (0, math.pi),
            np.eye(2).ravel(),
            method="DOP853",
            rtol=1e-12,
            atol=1e-12,
        )
        .y[:, -1]
        .reshape(2, 2)
    )
    own = _mathieu_monodromy(a, q)
    # both to ~1e-9 of entries of size up to e^(pi sqrt(2q)) ~ 1e3
    assert np.allclose(own, ivp, rtol=1e-7, atol=1e-7 * np.abs(ivp).max())
    assert (abs(np.trace(own)) > 2) == mathieu_unstable(np.array([a]), q)[0]
