"""Assumed modes against beam theory (clamped-free uniform beam and shaft)."""

import math

import numpy as np
import pytest
from flapwing.modal.beam.modes import (
    bending_mode,
    bending_modes,
    cantilever_root,
    torsion_modes,
)
from flapwing.modal.beam.quadrature import span_quadrature

# Roots of 1 + cos(b) cosh(b) = 0, Blevins, "Formulas for natural frequency and mode
# shape", Table 8-1 (clamped-free): 1.87510407, 4.69409113, 7.85475744, 10.99554073, 14.13716839.
KNOWN_ROOTS = (1.87510407, 4.69409113, 7.85475744, 10.99554073, 14.13716839)


@pytest.mark.parametrize("j, expected", list(enumerate(KNOWN_ROOTS, start=1)))
def test_cantilever_roots_match_tables(j, expected):
    # tables give 9 significant digits; brentq is solved to 1e-15
    assert cantilever_root(j) == pytest.approx(expected, abs=5e-9)


def test_high_roots_approach_the_asymptote():
    # beta_j -> (2j - 1) pi / 2 with an error ~ 2 e^(-beta) (from cos b = -1/cosh b)
    for j in (10, 20, 40):
        assert (
            abs(cantilever_root(j) - (2 * j - 1) * math.pi / 2)
            < 3 * math.exp(-cantilever_root(j)) + 1e-14
        )


@pytest.mark.parametrize("j", [1, 2, 6, 12, 24])
def test_bending_modes_satisfy_clamped_free_conditions_stably(j):
    # chi(0) = chi'(0) = 0, chi''(1) = chi'''(1) = 0. The naive cosh - sinh form loses
    # e^beta ~ 1e32 at j = 24; the stable form keeps these at round-off relative to beta^n.
    beta = cantilever_root(j)
    assert abs(bending_mode(j, 0.0)) < 1e-13
    assert abs(bending_mode(j, 0.0, 1)) < 1e-13 * beta
    assert abs(bending_mode(j, 1.0, 2)) < 1e-12 * beta**2
    assert abs(bending_mode(j, 1.0, 3)) < 1e-12 * beta**3
    assert bending_mode(j, 1.0) == pytest.approx(
        2.0 * (-1) ** (j + 1), abs=1e-12
    )  # tip value of the unit-RMS form


def test_modes_are_orthonormal_and_diagonalise_stiffness():
    # uniform-beam modes: int chi_i chi_j = delta_ij and int chi_i'' chi_j'' = beta^4 delta_ij
    rule = span_quadrature()
    count = 16
    shapes = bending_modes(count, rule.nodes)
    curvature = bending_modes(count, rule.nodes, 2)
    mass = (shapes * rule.weights) @ shapes.T
    stiffness = (curvature * rule.weights) @ curvature.T
    betas4 = np.array([cantilever_root(j) ** 4 for j in range(1, count + 1)])
    assert np.abs(mass - np.eye(count)).max() < 1e-12
    assert np.abs(stiffness / np.sqrt(np.outer(betas4, betas4)) - np.eye(count)).max() < 1e-10
    torsion = torsion_modes(count, rule.nodes)
    assert np.abs((torsion * rule.weights) @ torsion.T - np.eye(count)).max() < 1e-12


def test_mode_derivatives_match_finite_differences():
    # central differences, error ~ h^2 chi''' / 6 with h = 1e-5 -> ~1e-9 relative
    xi = np.linspace(0.05, 0.95, 7)
    h = 1e-5
    for j in (1, 3, 7):
        for order in (1, 2, 3):
            numeric = (bending_mode(j, xi + h, order - 1) - bending_mode(j, xi - h, order - 1)) / (
                2 * h
            )
            exact = bending_mode(j, xi, order)
            assert np.allclose(numeric, exact, rtol=1e-6, atol=1e-6 * cantilever_root(j) ** order)
