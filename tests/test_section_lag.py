"""Section-rigid lag kinematics (modal.beam.section_lag) and the attribution that found them."""

from dataclasses import replace

import numpy as np
import pytest
from flapwing.modal.beam.frame_form import modal_frame_system
from flapwing.modal.beam.modes import bending_modes, torsion_modes
from flapwing.modal.beam.quadrature import span_quadrature
from flapwing.modal.beam.section_lag import section_lag_couplings
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.wing import baseline
from flapwing.modal.floquet import floquet
from flapwing.modal.solvers.reference import reference_max_multiplier
from flapwing.modal.solvers.stiffness import PeriodicStiffness
from flapwing.validation.crosscheck.attribution import attribute, projected_differences
from flapwing.validation.crosscheck.cases import named_cases

FEATHERING = FlightCondition(150.0, 0.85, 120.0)
LIKE = dict(
    area_gyration2=0.0, bending_modes=3, torsion_modes=2
)  # e_A = e, k_A = 0: like with like


def test_spanwise_weight_is_the_analytic_double_integral():
    # uniform m = 1: W(x) = int_x^1 x1 (x1 - x) dx1 = 1/3 - x/2 + x^3/6, so the coupling is
    # the Gauss-Legendre Gram of that polynomial (exact to round-off)
    wing = baseline(**LIKE)
    rule = span_quadrature(wing.breakpoints())
    x = rule.nodes
    expected = (torsion_modes(2, x) * ((1 / 3 - x / 2 + x**3 / 6) * rule.weights)) @ bending_modes(
        3, x, 2
    ).T
    np.testing.assert_allclose(section_lag_couplings(wing)["W"], expected, atol=1e-13)
    # and W_e vanishes for the baseline: e_O + e = 0.1c - 0.1c
    assert np.abs(section_lag_couplings(wing)["W_e"]).max() < 1e-15


def test_frame_form_carries_exactly_the_derived_terms():
    paper = modal_frame_system(baseline(**LIKE), 0.85)
    section = modal_frame_system(baseline(**LIKE, lag_kinematics="section"), 0.85)
    couplings = section_lag_couplings(baseline(**LIKE))
    block = slice(0, 2), slice(2, 5)  # torsion rows, bending columns
    np.testing.assert_allclose(
        (section.euler[2] - paper.euler[2])[block], -(couplings["W"] + couplings["U"]), atol=1e-14
    )
    np.testing.assert_allclose(
        (section.centrifugal[3] - paper.centrifugal[3])[block],
        0.5 * (couplings["U"] - couplings["W"]),
        atol=1e-14,
    )
    np.testing.assert_array_equal(section.centrifugal[1], paper.centrifugal[1])  # w_y^2: unchanged


def test_section_kinematics_change_nothing_without_feathering():
    # Theta = 0: a_z = w_x = w_z = 0 at every instant, so every added term is multiplied by zero
    wing = baseline(area_gyration2=0.0, bending_modes=6, torsion_modes=4)
    condition = FlightCondition(180.0, 0.873, 0.0)
    assert floquet(
        replace(wing, lag_kinematics="section"), condition
    ).max_multiplier == pytest.approx(floquet(wing, condition).max_multiplier, rel=1e-13)


def test_fast_solver_integrates_the_section_terms():
    # the splitting solver against DOP853 (rtol 1e-10) on the section-rigid model: 11.7696 (12+10
    # modes)
    wing = baseline(area_gyration2=0.0, bending_modes=6, torsion_modes=4, lag_kinematics="section")
    fast = floquet(wing, FEATHERING).max_multiplier
    assert fast == pytest.approx(
        reference_max_multiplier(PeriodicStiffness(wing, 120.0), FEATHERING, rtol=1e-10), rel=1e-8
    )
    assert fast > 1.3 * floquet(replace(wing, lag_kinematics="paper"), FEATHERING).max_multiplier


def test_bad_lag_kinematics_is_rejected():
    with pytest.raises(ParameterError, match="lag_kinematics"):
        baseline(lag_kinematics="hodges")


def test_chain_matrices_converge_to_the_section_model():
    # Ritz projection of the MuJoCo chain's identified matrices onto 3+2 modes. With the
    # section-rigid kinematics the torsion-bending blocks of a_z and w_x w_y differ by O(D):
    # measured 8 % / 4 % / 2 % at N = 20 / 40 / 80; with the paper's v = 0 they are ~140 times
    # too small (difference 1.4e4 %), and stay so with N (docs/derivations/lag_kinematics.md,
    # 4). The first-order ratio (2, within 1.6..2.5) is the theory; the bounds at N = 40 are
    # regression bounds over the values this projection gives (measured): 0.06
    # over 0.040 (L_z, Q_xy), 0.08 over 0.065 (the largest of the others, Q_yy's gamma-w
    # block), 50 under 138 and 142 (the paper's v = 0)
    wings = {"paper": baseline(**LIKE), "section": baseline(**LIKE, lag_kinematics="section")}
    coarse, fine = (
        projected_differences(baseline(), wings, 0.85, n)["differences"] for n in (20, 40)
    )
    for term in ("L_z", "Q_xy"):
        assert fine["section"][term]["gamma-w"] < 0.06
        assert (
            1.6 < coarse["section"][term]["gamma-w"] / fine["section"][term]["gamma-w"] < 2.5
        )  # first order
        assert fine["paper"][term]["gamma-w"] > 50.0
    for term in (
        "mass",
        "K_e",
        "Q_xx",
        "Q_yy",
        "Q_zz",
    ):  # the rest: both kinematics agree with the chain
        assert max(fine["paper"][term].values()) < 0.08


def test_attribution_switches_terms_on_both_sides():
    # coupled, Theta = 0: only w_y^2 acts; switching it off leaves the nonrotating undamped wing,
    # whose multipliers lie on the unit circle on both sides (exactly 1 to Magnus round-off)
    case = named_cases()["coupled"]
    case = case.with_reference_modes(4, 2)
    like = case.like_with_like
    result = attribute(case, segments=(4, 8, 16))
    assert [row.switched_off for row in result.rows] == ["none", "Q_yy"]
    off = result.rows[1]
    assert (
        all(abs(v - 1.0) < 1e-9 for v in off.chain.values()) and abs(off.modal[like] - 1.0) < 1e-9
    )
    full = result.rows[0]
    expected = floquet(case.reference.wing, FlightCondition(180.0, 0.873, 0.0)).max_multiplier
    assert full.modal[like] == pytest.approx(expected, rel=1e-6)  # same Eq. (36), other integrator
    assert (
        list(full.chain) == [4, 8, 16] and full.chain[16] < full.chain[4]
    )  # converging from above
