"""Floquet analysis in air: against DOP853, Liouville, the damped Mathieu equation, reductions.

The reference is modal.air.reference: DOP853 at rtol = atol = 1e-11 on the paper-state system
with the vacuum reference's K(tau), integrated piecewise between the kinks of the loads.
Tolerances are the measured accuracy of the method at its default step counts
(docs/derivations/air.md
section 4): 1e-4 relative on max|mu| at 2 + 1 and 4 + 2 modes, 1e-3 at 12 + 10, with equal
verdicts.
"""

import math

import numpy as np
import pytest
from flapwing.modal import FlightCondition, baseline, floquet
from flapwing.modal.air.blade_element import QuasiSteadyModel
from flapwing.modal.air.floquet import AirFloquetMethod, air_max_multipliers
from flapwing.modal.air.reference import (
    air_reference_max_multiplier,
    air_reference_monodromy,
    air_state_matrix_function,
    kink_times,
)
from flapwing.modal.air.stiffness import AirCondition, AirStiffness
from flapwing.modal.definition.damping import MatrixDamping
from flapwing.modal.definition.kinematics import HARMONIC, Kinematics, shape_from_coefficients
from flapwing.modal.diagram import compute_diagram
from flapwing.modal.floquet import _run_jobs
from flapwing.modal.solvers.reference import reference_max_multiplier
from flapwing.modal.solvers.stiffness import PeriodicStiffness
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

TABLE2_AIR = (
    3.917757  # rho-hat of Table 2 at its physical size in sea-level air (docs/derivations/air.md)
)


def _values(stiffness, points):
    phi = np.array([p for p, _ in points])
    ratios = np.array([s for _, s in points])
    values, _ = air_max_multipliers(AirFloquetMethod(stiffness), phi, ratios, _run_jobs)
    return values


@pytest.mark.parametrize(
    "modes, points",
    [
        ((2, 1), [(150.0, 0.85), (60.0, 0.3), (120.0, 1.24), (170.0, 2.0)]),
        ((4, 2), [(15.0, 1.2667)]),
    ],
)
def test_against_dop853(modes, points):
    # (60, 0.3) is unstable (2.5), (15, 1.2667) a thin tongue of the 4 + 2 diagram in air
    wing = baseline().with_modes(*modes)
    stiffness = AirStiffness(wing, 120.0, TABLE2_AIR)
    values = _values(stiffness, points)
    for value, (phi, s) in zip(values, points):
        reference = air_reference_max_multiplier(stiffness, FlightCondition(phi, s, 120.0), 1e-11)
        assert value == pytest.approx(reference, rel=1e-4)
        assert (value > 1 + 1e-5) == (reference > 1 + 1e-5)


# The five thin tongues of the 121 x 121 diagram of Table 2 in air at Theta = 120 deg, 12 + 10
# modes (unstable with both s-neighbours stable), and seven more points across the mesh.
THIN_12_10 = [(169.5, 0.1667), (171.0, 0.1667), (1.5, 0.9667), (15.0, 1.2667), (0.0, 2.3)]
SPREAD_12_10 = [(150.0, 0.85), (120.0, 1.24), (90.0, 0.5), (170.0, 2.0), (60.0, 0.3)]
SPREAD_12_10 += [(180.0, 3.5), (40.0, 3.9)]


@pytest.mark.slow
def test_against_dop853_4_2_modes():
    wing = baseline().with_modes(4, 2)
    stiffness = AirStiffness(wing, 120.0, TABLE2_AIR)
    points = [(1.5, 0.9667), (0.0, 2.3), (27.0, 0.1667), (171.0, 3.3), (76.5, 3.5), (57.0, 1.0)]
    values = _values(stiffness, points)
    for value, (phi, s) in zip(values, points):
        reference = air_reference_max_multiplier(stiffness, FlightCondition(phi, s, 120.0), 1e-11)
        assert value == pytest.approx(reference, rel=1e-4), (phi, s)
        assert (value > 1 + 1e-5) == (reference > 1 + 1e-5), (phi, s)


@pytest.mark.slow
def test_against_dop853_at_twelve_points_12_10_modes():
    wing = baseline().with_modes(12, 10)
    stiffness = AirStiffness(wing, 120.0, TABLE2_AIR)
    points = THIN_12_10 + SPREAD_12_10
    values = _values(stiffness, points)
    for value, (phi, s) in zip(values, points):
        reference = air_reference_max_multiplier(stiffness, FlightCondition(phi, s, 120.0), 1e-11)
        assert value == pytest.approx(reference, rel=1e-3), (phi, s)
        assert (value > 1 + 1e-5) == (reference > 1 + 1e-5), (phi, s)


def test_fourth_order_in_the_step():
    # exact damped kicks in SRKN_11^b: the order conditions of the general (non-Nystrom)
    # splitting hold to fourth order (docs/derivations/air.md section 4)
    stiffness = AirStiffness(baseline(), 120.0, TABLE2_AIR)
    method = AirFloquetMethod(stiffness)
    reference = method.evaluate(math.radians(120.0), np.array([0.5**2]), 512)[0]
    errors = [
        abs(method.evaluate(math.radians(120.0), np.array([0.5**2]), n)[0] - reference)
        for n in (16, 32)
    ]
    order = math.log2(errors[0] / errors[1])
    assert 3.5 < order < 4.7


def test_liouville_discrete_and_continuous():
    # det Q = exp(-int_0^T tr C(tau) dtau) in the mass-normalised coordinates (tr(M^-1 C),
    # M constant). The kernel keeps the discrete form exp(-sum b_k tr C(tau_k)) to round-off
    # (each kick's det is exp(-b tr C), each drift's 1); the kick quadrature differs from the
    # integral by 1e-9 or less at 64 steps. No mode is eliminated at s = 0.3 (2 + 1 modes).
    stiffness = AirStiffness(baseline(), 120.0, TABLE2_AIR)
    method = AirFloquetMethod(stiffness)
    phi = math.radians(150.0)
    result = method.monodromy(phi, 0.3**2, 64)
    assert result.retained == stiffness.size
    det = np.linalg.det(result.matrix)
    assert det == pytest.approx(math.exp(-result.trace_integral), rel=1e-12)
    edges = [0.0, *kink_times(stiffness, phi, stiffness.period), stiffness.period]

    def trace(tau):
        return float(np.trace(stiffness.damping(phi, [tau])[0]))

    integral = sum(
        quad(trace, a, b, epsabs=1e-13, epsrel=1e-13)[0] for a, b in zip(edges, edges[1:])
    )
    assert result.trace_integral == pytest.approx(integral, rel=1e-9)
    # and the independent reference obeys the same law in the paper's coordinates
    monodromy = air_reference_monodromy(stiffness, FlightCondition(150.0, 0.3, 120.0), 1e-11)
    assert np.linalg.det(monodromy) == pytest.approx(math.exp(-integral), rel=1e-8)


def test_half_wave_symmetry_gives_pi_periodicity_and_its_absence_two_pi():
    # every time function of the loads is invariant under tau -> tau + pi for odd harmonics
    # (docs/derivations/air.md section 4): Q over 2 pi is Q over pi squared
    stiffness = AirStiffness(baseline(), 120.0, TABLE2_AIR)
    condition = FlightCondition(140.0, 0.7, 120.0)
    half = air_reference_monodromy(stiffness, condition, 1e-11)
    whole = air_reference_monodromy(stiffness, condition, 1e-11, period=2 * math.pi)
    np.testing.assert_allclose(whole, half @ half, rtol=0, atol=1e-8 * np.abs(whole).max())
    # a second flap harmonic breaks it, and the period found is 2 pi
    flap = shape_from_coefficients("kinematics.flap", (0.0, 1.0, 0.2), (0.0, 0.0, 0.0))
    skewed = baseline(kinematics=Kinematics(flap=flap, feather=HARMONIC.feather))
    assert AirStiffness(skewed, 120.0, TABLE2_AIR).period == pytest.approx(2 * math.pi)


def test_no_reversibility_or_symplecticity_in_air():
    # Theta = 0 makes K(tau) even in vacuum; in air the drag damping breaks time reversal
    # and the monodromy is neither reversible (R Q R = Q^-1, R = diag(I, -I)) nor symplectic
    stiffness = AirStiffness(baseline(), 0.0, TABLE2_AIR)
    assert not stiffness.reversible
    monodromy = air_reference_monodromy(stiffness, FlightCondition(150.0, 0.85, 0.0), 1e-11)
    n = stiffness.size
    flip = np.diag(np.r_[np.ones(n), -np.ones(n)])
    assert np.abs(flip @ monodromy @ flip - np.linalg.inv(monodromy)).max() > 1e-2
    assert abs(np.linalg.det(monodromy)) < 0.9
    assert PeriodicStiffness(baseline(), 0.0).reversible  # and in vacuum it is


def test_air_terms_vanish_continuously():
    # max|mu| of the reference in air tends to the vacuum reference linearly in rho-hat
    wing = baseline()
    condition = FlightCondition(150.0, 0.85, 120.0)
    vacuum = reference_max_multiplier(PeriodicStiffness(wing, 120.0), condition, 1e-12)
    gaps = []
    for density_ratio in (1e-3, 1e-4):
        stiffness = AirStiffness(wing, 120.0, density_ratio)
        gaps.append(abs(air_reference_max_multiplier(stiffness, condition, 1e-12) - vacuum))
    assert gaps[0] / gaps[1] == pytest.approx(10.0, rel=0.05)


def test_vacuum_is_the_vacuum_code_to_the_bit():
    wing = baseline()
    condition = FlightCondition(150.0, 0.85, 120.0)
    plain, zero = floquet(wing, condition), floquet(wing, condition, air=AirCondition(0.0))
    assert plain.monodromy.tobytes() == zero.monodromy.tobytes()
    assert "air" not in zero.extra
    axes = np.linspace(0, 180, 9), np.linspace(0, 4, 9)
    a = compute_diagram(wing, 120.0, *axes)
    b = compute_diagram(wing, 120.0, *axes, air=AirCondition(0.0))
    assert a.max_multiplier.tobytes() == b.max_multiplier.tobytes()
    assert "air" not in b.metadata


def test_single_point_in_air():
    wing = baseline()
    condition = FlightCondition(150.0, 0.85, 120.0)
    result = floquet(wing, condition, air=AirCondition(TABLE2_AIR))
    stiffness = AirStiffness(wing, 120.0, TABLE2_AIR)
    reference = air_reference_monodromy(stiffness, condition, 1e-11)
    assert result.max_multiplier == pytest.approx(
        float(np.max(np.abs(np.linalg.eigvals(reference @ reference)))), rel=1e-4
    )
    assert result.to_dict()["air"]["density_ratio"] == TABLE2_AIR


# --- the damped Mathieu equation ----------------------------------------------------------
def _single_mode(density_ratio, model, damping=None, flap_stroke_deg=128.0):
    """x** + c(tau) x* + (A0 + A2 cos 2 tau) x = 0 of one bending mode at Theta = 0."""
    wing = baseline(bending_modes=1, torsion_modes=0)
    if damping is not None:
        wing = baseline(bending_modes=1, torsion_modes=0, damping=MatrixDamping(((damping,),)))
    stiffness = AirStiffness(wing, 0.0, density_ratio, model, flap_stroke_deg)
    phi = math.radians(flap_stroke_deg)
    rest = stiffness.rest_stiffness(phi, [0.0, math.pi / 2])[:, 0, 0]
    a0, a2 = 0.5 * (rest[0] + rest[1]), 0.5 * (rest[0] - rest[1])
    return stiffness, phi, a0, a2


def _transitions(stiffness, phi, a0, centre):
    """The two values of a = s^2 S + A0 where max|mu| over 2 pi crosses 1 (bisection)."""
    method = AirFloquetMethod(stiffness)
    strain = float(stiffness.strain[0, 0])

    def excess(a):
        s2 = (a - a0) / strain
        return method.evaluate(phi, np.array([s2]), 64)[0] ** 2 - 1.0

    found = []
    for inside, outside in ((centre, centre - 0.2), (centre, centre + 0.2)):
        assert excess(inside) > 0.0 > excess(outside)
        for _ in range(40):
            middle = 0.5 * (inside + outside)
            inside, outside = (middle, outside) if excess(middle) > 0.0 else (inside, middle)
        found.append(0.5 * (inside + outside))
    return found


def _scalar_transitions(q, damping, centre):
    """The first tongue's edges of x** + c(tau) x* + (a - 2 q cos 2 tau) x = 0 by DOP853."""

    def excess(a):
        def rhs(t, z):
            state = z.reshape(2, 2)
            matrix = np.array([[0.0, 1.0], [-(a - 2.0 * q * math.cos(2.0 * t)), -damping(t)]])
            return (matrix @ state).ravel()

        solution = solve_ivp(
            rhs, (0.0, math.pi), np.eye(2).ravel(), "DOP853", rtol=1e-12, atol=1e-12
        )
        return np.max(np.abs(np.linalg.eigvals(solution.y[:, -1].reshape(2, 2)))) ** 2 - 1.0

    return [
        brentq(excess, centre - 0.1, centre, xtol=1e-13),
        brentq(excess, centre, centre + 0.1, xtol=1e-13),
    ]


def test_damped_mathieu_transition_curves_constant_damping():
    # x** + c x* + (a - 2 q cos 2 tau) x = 0, first tongue. The published first-order curves
    # a = 1 +- sqrt(q^2 - c^2) (Nayfeh & Mook 1979, Nonlinear Oscillations, Wiley, chapter 5;
    # u** + 2 mu u* + (delta + 2 eps cos 2t) u = 0 has delta = 1 +- sqrt(eps^2 - 4 mu^2))
    # are reproduced to their own accuracy, the second-order terms (-q^2/8, Abramowitz &
    # Stegun 20.2.25, and +c^2/4 from x = e^(-c tau/2) y: 7e-4 at q = 0.060, c = 0.03), and
    # the exact edges of the scalar equation (DOP853 and root finding, 1e-12) to 1e-8. The
    # damping is structural and the aerodynamic terms are off: the kernel's damping is tested.
    off = QuasiSteadyModel(
        translational=False, rotational=False, added_mass=False, rotational_damping=False
    )
    stiffness, phi, a0, a2 = _single_mode(1.0, off, damping=0.03)
    damping = float(stiffness.damping(phi, [0.0])[0, 0, 0])
    assert damping == pytest.approx(0.03, rel=1e-12)  # no added mass: the mass is 1
    q = abs(a2) / 2.0
    edges = _transitions(stiffness, phi, a0, 1.0)
    half_width = math.sqrt(q**2 - damping**2)
    for edge, sign in zip(edges, (-1, 1)):
        assert edge == pytest.approx(1.0 + sign * half_width, abs=q**2 / 8 + damping**2 / 4)
    exact = _scalar_transitions(q, lambda _: damping, 1.0)
    np.testing.assert_allclose(edges, exact, rtol=0, atol=1e-8)


def test_damped_mathieu_transition_curves_of_an_aerodynamic_strip():
    # One bending mode broadside (Theta = 0) with translational drag only: the linearised drag
    # is c(tau) = c0 |sin tau| (the flap speed), no aerodynamic stiffness. Its mean 2 c0/pi
    # and its 2 tau harmonic -4 c0/(3 pi) in the multiple-scales solution of the damped
    # Mathieu equation (docs/derivations/air.md section 4.4) give a = 1 +- sqrt(q^2 - (32/(9 pi^2))
    # c0^2)
    # to first order; checked as above (rho-hat = 0.05: c0 = 0.039, q = 0.060).
    model = QuasiSteadyModel(rotational=False, added_mass=False)
    stiffness, phi, a0, a2 = _single_mode(0.05, model)
    c0 = float(stiffness.damping(phi, [math.pi / 2])[0, 0, 0])
    tau = np.linspace(0.1, 3.0, 7)
    np.testing.assert_allclose(
        stiffness.damping(phi, tau)[:, 0, 0], c0 * np.abs(np.sin(tau)), rtol=1e-12
    )
    q = abs(a2) / 2.0
    edges = _transitions(stiffness, phi, a0, 1.0)
    half_width = math.sqrt(q**2 - 32.0 / (9.0 * math.pi**2) * c0**2)
    for edge, sign in zip(edges, (-1, 1)):
        assert edge == pytest.approx(1.0 + sign * half_width, abs=q**2 / 8 + c0**2 / 4)
    exact = _scalar_transitions(q, lambda t: c0 * abs(math.sin(t)), 1.0)
    np.testing.assert_allclose(edges, exact, rtol=0, atol=1e-8)


def test_state_matrix_matches_the_kernel_system():
    # the reference's A(tau) and the kernel's normalised system are the same equations
    stiffness = AirStiffness(baseline().with_modes(3, 2), 120.0, TABLE2_AIR)
    condition = FlightCondition(130.0, 1.1, 120.0)
    state = air_state_matrix_function(stiffness, condition)(0.9)
    mass, damping, stiff = stiffness.mass_level(condition.flap_stroke, 1.1, 0.9)
    n = stiffness.size
    np.testing.assert_allclose(state[n:, :n], -np.linalg.solve(mass, stiff), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(
        state[n:, n:], -np.linalg.solve(mass, damping), rtol=1e-10, atol=1e-12
    )
