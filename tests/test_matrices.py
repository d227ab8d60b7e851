"""Eq. (20) matrices and Eq. (36) stiffnesses against analytic values."""

import math

import numpy as np
import pytest
from flapwing.modal.beam.matrices import TERM_NAMES, modal_matrices, modal_system
from flapwing.modal.beam.modes import bending_mode, cantilever_root, torsion_mode
from flapwing.modal.definition.wing import baseline
from scipy.integrate import quad


def test_southwell_coefficient_and_first_eigenvalue(paper_wing, southwell_coefficient):
    mats = modal_matrices(paper_wing)
    # P11/C11 for the first cantilever mode, the Southwell coefficient, against scipy.quad of
    # the textbook (cosh - cos) form (conftest.py; docs/derivations/model.md, 3: 1.193336; the
    # paper's K = P11/(4 C11) = 0.298334): 1e-10 leaves 1e4 times both quadratures' errors
    assert mats.P[0, 0] / mats.C[0, 0] == pytest.approx(southwell_coefficient, abs=1e-10)
    # (lambda R)^4_w1 = beta_1^4 = 1.8751041^4 = 12.36236 (Eq. 35, exact modes)
    assert modal_system(paper_wing).bending_eigenvalue == pytest.approx(
        cantilever_root(1) ** 4, rel=1e-12
    )
    assert modal_system(paper_wing).bending_eigenvalue == pytest.approx(12.362, abs=5e-4)


def test_uniform_torsion_eigenvalue_is_analytic(paper_wing):
    # one shaft mode: (lambda R)^2 = D11/A11 = (pi/2)^2 / (k_m^2/c^2 c^2) (Eq. 34)
    k_m2 = 0.068 * 0.25**2
    assert modal_system(paper_wing).torsion_eigenvalue == pytest.approx(
        (math.pi / 2) ** 2 / k_m2, rel=1e-12
    )


def test_second_bending_frequency_ratio_is_6_27():
    # the paper quotes omega_w2/omega_w1 = 6.27 = (beta_2/beta_1)^2 for e = 0 (uncoupled)
    wing = baseline(cg_offset=0.0, centroid_offset=0.0, bending_modes=2, torsion_modes=0)
    frequencies = modal_system(wing).nonrotating_frequencies()
    assert frequencies[0] == pytest.approx(1.0, rel=1e-12)
    assert frequencies[1] == pytest.approx(
        (cantilever_root(2) / cantilever_root(1)) ** 2, rel=1e-12
    )
    assert frequencies[1] == pytest.approx(6.27, abs=5e-3)


def test_f_and_m_carry_the_factor_x():
    # Eq. (20) repaired (docs/derivations/model.md, 2): F = int m e x chi_g chi_g.
    # For a uniform wing, F11 = e (1/2 + 2/pi^2)
    # since int_0^1 2 xi sin^2(pi xi / 2) = 1/2 + 2/pi^2 (by parts).
    wing = baseline()
    e = -0.10 * 0.25
    mats = modal_matrices(wing)
    assert mats.F[0, 0] == pytest.approx(e * (0.5 + 2 / math.pi**2), rel=1e-12)
    m_expected = quad(
        lambda x: e * x * torsion_mode(1, x) * bending_mode(1, x, 1), 0, 1, epsabs=1e-14
    )[0]
    assert mats.M[0, 0] == pytest.approx(m_expected, rel=1e-10)


def test_terms_with_nonzero_s_e_against_independent_quadrature():
    # e_O != -e makes S_e = m (e_O + e)(1 - xi) non-zero, switching on G, J, K (Eqs. 15, 20).
    wing = baseline(axis_offset=0.30)
    c = 0.25
    e, e_a, e_o, k_a2 = -0.10 * c, -0.10 * c, 0.30 * c, 0.068 * c**2

    def s_e(x):
        return (e_o + e) * (1 - x)

    def s_x(x):
        return (1 - x * x) / 2

    mats = modal_matrices(wing)
    expected = {
        "G": quad(lambda x: k_a2 * s_e(x) * torsion_mode(1, x, 1) ** 2, 0, 1)[0],
        "J": quad(lambda x: e_a * s_e(x) * torsion_mode(1, x) * bending_mode(2, x, 2), 0, 1)[0],
        "K": quad(lambda x: s_e(x) * bending_mode(1, x, 1) * bending_mode(2, x, 1), 0, 1)[0],
        "N": quad(lambda x: e_a * s_x(x) * torsion_mode(1, x) * bending_mode(1, x, 2), 0, 1)[0],
        "H": quad(
            lambda x: (e_o * e + 0.068 * c**2) * torsion_mode(1, x) * bending_mode(2, x, 1), 0, 1
        )[0],
        "Q": quad(lambda x: e_o * e * torsion_mode(1, x) ** 2, 0, 1)[0],
    }
    got = {
        "G": mats.G[0, 0],
        "J": mats.J[0, 1],
        "K": mats.K[0, 1],
        "N": mats.N[0, 0],
        "H": mats.H[0, 1],
        "Q": mats.Q[0, 0],
    }
    for name in expected:
        assert abs(expected[name]) > 1e-6, name  # the term is really switched on
        assert got[name] == pytest.approx(expected[name], rel=1e-9), name


def test_every_stiffness_is_symmetric_at_mass_level():
    # docs/derivations/model.md, 2: with the repairs every block of Eq. (19) is symmetric, so the
    # system is Hamiltonian
    wing = baseline(axis_offset=0.25, bending_modes=4, torsion_modes=3)
    system = modal_system(wing)
    for name in TERM_NAMES:
        level = system.inertial[name]
        assert np.abs(level - level.T).max() < 1e-14 * max(1.0, np.abs(level).max()), name
    assert np.allclose(
        system.stiffness_matrix("flap_rate2_sin2"), 0.25 * np.eye(system.size), atol=1e-14
    )


def test_tapered_table_wing_matches_its_callable_twin():
    # the same linear taper given as a two-station table and as a callable: panel breaks at
    # the stations make both exact to quadrature round-off
    table = baseline(
        chord={"xi": [0.0, 1.0], "values": [0.35, 0.15]},
        mass={"xi": [0.0, 1.0], "values": [1.5, 0.5]},
    )
    function = baseline(chord=lambda x: 0.35 - 0.2 * x, mass=lambda x: 1.5 - x)
    a, b = modal_matrices(table), modal_matrices(function)
    for name in "ABCDEFGHJKLMNPQ":
        assert np.allclose(getattr(a, name), getattr(b, name), rtol=1e-12, atol=1e-15), name
