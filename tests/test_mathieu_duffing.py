"""The single-mode finite-amplitude theory (modal/beam/mathieu_duffing.py,
docs/derivations/finite_amplitude.md section 6): its coefficients, and multiple scales against
the direct integration."""

import math

import numpy as np
import pytest
from flapwing.mjcf.amplitude.envelope import period_envelope
from flapwing.modal.beam.mathieu_duffing import (
    integrate_single_mode,
    mathieu_parameters,
    multiple_scales,
    single_mode_coefficients,
)
from flapwing.modal.definition.wing import baseline

PER = 32
STROKE = 180.0  # the widest principal tongue of Fig. 8: q = 0.119


@pytest.fixture(scope="module")
def coefficients():
    return single_mode_coefficients(baseline())


def test_the_linear_part_is_eqs_37_to_40(coefficients):
    # Southwell's P11/C11 = 1.193336 (README, two independent quadratures), K = 0.298334,
    # and a = s^2 + 2q, q = Phi^2 (K - 1/4)/4 (Eqs. 39-40)
    assert coefficients.southwell == pytest.approx(1.193336, abs=5e-7)
    assert coefficients.coefficient == pytest.approx(0.298334, abs=5e-7)
    a, q = mathieu_parameters(coefficients, STROKE, 0.873)
    assert q == pytest.approx(math.pi**2 * (0.298334 - 0.25) / 4.0, rel=1e-5)
    assert a == pytest.approx(0.873**2 + 2.0 * q, rel=1e-12)


def test_the_nonlinear_coefficients_against_a_fine_trapezoid(coefficients):
    # the same integrals on 200,001 points by the trapezoid rule and cumulative trapezoids
    # (error ~1e-10 at this spacing), from the mode shape alone: an independent quadrature
    from flapwing.modal.beam.modes import bending_mode
    from scipy.integrate import cumulative_trapezoid

    x = np.linspace(0.0, 1.0, 200_001)
    tip = float(bending_mode(1, 1.0))
    w, psi = bending_mode(1, x) / tip, bending_mode(1, x, 1) / tip
    u, cubes, quartics = (cumulative_trapezoid(psi**k, x, initial=0.0) for k in (2, 3, 4))
    m0 = np.trapezoid(w**2, x)
    assert coefficients.mass == pytest.approx(m0, rel=1e-8)
    assert coefficients.inertia == pytest.approx(np.trapezoid(u**2 - w * cubes, x) / m0, rel=1e-7)
    centrifugal = np.trapezoid(u**2 / 4 + x * quartics / 12 - w * cubes / 3, x) / m0
    assert coefficients.centrifugal == pytest.approx(centrifugal, rel=1e-7)
    assert coefficients.euler == pytest.approx(
        np.trapezoid((u * w - x * cubes) / 2, x) / m0, rel=1e-7
    )
    assert coefficients.tip_cubic == pytest.approx(np.trapezoid(psi**3, x) / 6, rel=1e-7)


def test_the_inertial_nonlinearity_is_the_cantilevers_known_hardening(coefficients):
    # without rotation the equation is (1 + mu x^2) x** + mu x x*^2 + s^2 x = 0, whose
    # frequency shift at amplitude A is omega = s (1 - mu A^2 / 4 + ...) (Lindstedt: the
    # x^2 x** and x x*^2 terms give -3/4 mu A^2 s^2 + 1/4 mu A^2 s^2 = -mu A^2 s^2 / 2 in
    # omega^2); mu = -0.0775 < 0: hardening, the first cantilever mode's known behaviour
    # (Crespo da Silva & Glynn, J. Struct. Mech. 1978; in slope coordinates the curvature
    # nonlinearity is in the inertia)
    assert coefficients.inertia == pytest.approx(-0.0775342, abs=1e-6)
    amplitude, ratio = 0.2, 1.0
    tip = integrate_single_mode(coefficients, 0.0, ratio, amplitude, 40)
    x = tip + coefficients.tip_cubic * tip**3  # close enough to invert for the zero crossings
    crossings = np.flatnonzero(np.diff(np.sign(x)) > 0)
    period = (crossings[-1] - crossings[0]) / (crossings.size - 1) / PER * 2.0 * math.pi
    expected = ratio * (1.0 - coefficients.inertia * amplitude**2 / 4.0)
    assert 2.0 * math.pi / period == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("fraction", [pytest.param(0.005, marks=pytest.mark.slow), 0.01, 0.02])
def test_multiple_scales_meets_the_integration_near_the_upper_edge(coefficients, fraction):
    # inside the principal tongue by eps = fraction x q from a_1(q): the beat's largest tip
    # deflection is 2 eps/g at leading order; measured against DOP853 at rtol 1e-11:
    # -0.09 %, -0.15 %, -0.30 % (the error is first order in eps, the next order of the
    # expansion); the tolerance is 0.2 x fraction, 1.3 times the measured error at 0.02
    theory = multiple_scales(coefficients, STROKE)
    ratio = math.sqrt(theory.upper_ratio**2 - fraction * theory.q)
    growth = 0.5 * math.sqrt(theory.detuning(ratio) * (ratio**2 - theory.lower_ratio**2))
    periods = int(2.5 * math.log(2.0 * theory.beat_maximum(ratio) / 1e-5) / (2 * math.pi * growth))
    envelope = period_envelope(
        integrate_single_mode(coefficients, STROKE, ratio, 1e-5, periods), PER
    )
    assert envelope.max() == pytest.approx(theory.beat_maximum(ratio), rel=0.2 * fraction)
    assert envelope[-1] < 0.5 * envelope.max()  # the beat has returned: bounded


def test_the_other_start_escapes(coefficients):
    # the transcritical branch is one-sided: the start of the other sign leaves the small
    # loop and the expansion (|x| -> 1) within the time the bounded one takes to come back
    theory = multiple_scales(coefficients, STROKE)
    ratio = math.sqrt(theory.upper_ratio**2 - 0.01 * theory.q)
    tip = integrate_single_mode(coefficients, STROKE, ratio, -1e-5, 400)
    assert np.abs(tip).max() > 30 * theory.beat_maximum(ratio)


def test_the_lower_edge_is_subcritical(coefficients):
    # just inside the lower edge b_1 the slaved quartic g^2/(16 q) > 0 leaves no small branch
    # inside the tongue: both starts grow far beyond what the upper edge's formula would
    # give at the same distance (2 eps/g = 0.0105 at eps = 0.01 q)
    theory = multiple_scales(coefficients, STROKE)
    assert theory.supercritical_edge == "upper"
    ratio = math.sqrt(theory.lower_ratio**2 + 0.01 * theory.q)
    for start in (1e-5, -1e-5):
        tip = integrate_single_mode(coefficients, STROKE, ratio, start, 700)
        assert np.abs(tip).max() > 0.3


def test_the_damped_limit_cycle_is_the_slow_flows_focus(coefficients):
    # with zeta_w1 = 0.005 (eps = 0.04 q: the growth 0.0169 per unit time beats the damping
    # 0.0047) the beat spirals onto the focus of the slow flow; the integration settles to
    # its amplitude, measured -0.24 % (the first-order error of the expansion at this eps,
    # as for the beat); tolerance 0.5 %
    theory = multiple_scales(coefficients, STROKE)
    ratio = math.sqrt(theory.upper_ratio**2 - 0.04 * theory.q)
    envelope = period_envelope(
        integrate_single_mode(coefficients, STROKE, ratio, 1e-5, 400, zeta=0.005), PER
    )
    assert np.std(envelope[-50:]) < 1e-3 * envelope[-1]  # settled
    assert envelope[-1] == pytest.approx(theory.limit_cycle(ratio, 0.005), rel=5e-3)
    assert theory.limit_cycle(ratio, 0.0) == pytest.approx(theory.centre(ratio), rel=1e-10)
