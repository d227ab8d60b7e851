"""The pieces of the air cross-checks: harmonic-balance damping, forced response, chain forces."""

import math
from dataclasses import replace

import numpy as np
import pytest
from flapwing.mjcf.air.rigid_forces import chain_wing_forces
from flapwing.mjcf.air.still_modes import equivalent_damping as chain_equivalent_damping
from flapwing.mjcf.air.still_modes import still_modes
from flapwing.mjcf.chain.fluid import FLAT_PLATE, ChainFluid
from flapwing.mjcf.chain.model import build_chain
from flapwing.modal.air.aero_coefficients import section_coefficients
from flapwing.modal.air.aero_matrices import rigid_wing_forces
from flapwing.modal.air.blade_element import QuasiSteadyModel, rigid_motion
from flapwing.modal.air.forced_response import inertial_forcing_vectors, periodic_response
from flapwing.modal.air.stiffness import AirCondition
from flapwing.modal.air.still_air_damping import equivalent_damping
from flapwing.modal.beam.modes import bending_modes
from flapwing.modal.beam.quadrature import span_quadrature
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.medium import AIR, VACUUM
from flapwing.modal.definition.wing import baseline
from flapwing.modal.wingfile.physical import table2_physical

# a section with the CG, the feathering axis and the plate's mid-chord on the EA: the first
# bending mode is pure bending and both models load the strip at the same point
SYMMETRIC = dict(cg_offset=0.0, centroid_offset=0.0, axis_offset=0.0)
CENTRED_PLATE = 0.5  # leading edge c/2 ahead of the EA


def test_modal_equivalent_damping_is_the_harmonic_balance_of_quadratic_drag():
    # one bending mode, w = a chi/chi(1) sin(omega t), drag -1/2 rho c C_N(90) w*|w*|:
    # W = 1/2 rho c C_N (a omega)^3 (8/3) / omega int |chi/chi1|^3 and the kinetic scale
    # omega^2 a^2 int (m + rho pi c^2/4) (chi/chi1)^2, so
    # zeta = (2/(3 pi)) rho c C_N a int|chi|^3 / (|chi1| int (m + m_a) chi^2) (uniform wing,
    # model units). 64 Gauss nodes over the cycle (kinks of |cos|^3): 2e-4 measured
    physical = replace(table2_physical(1, 0), **SYMMETRIC)
    model = QuasiSteadyModel(leading_edge=CENTRED_PLATE)
    amplitude = 0.05
    zeta = equivalent_damping(physical, AIR, "bending", amplitude, model)
    rho = physical.density_ratio(AIR)
    chord = 0.25
    normal = float(section_coefficients(np.array([math.pi / 2]))[0][0])
    rule = span_quadrature()
    chi = bending_modes(1, rule.nodes)[0]
    tip = bending_modes(1, np.array([1.0]))[0, 0]
    cubic = float(np.abs(chi) ** 3 @ rule.weights)
    inertia = (1.0 + rho * math.pi * chord**2 / 4.0) * float(chi**2 @ rule.weights)
    expected = 2.0 / (3.0 * math.pi) * rho * chord * normal * amplitude * cubic / (tip * inertia)
    assert zeta == pytest.approx(expected, rel=1e-3)
    assert equivalent_damping(physical, VACUUM, "bending", amplitude) == 0.0


def test_modal_and_chain_equivalent_damping_agree_on_a_symmetric_section():
    # the same plate, loaded at the same point: the quadratic drag of both models dissipates
    # the same energy; the chain converges in N (measured -0.21 % at N = 20, -0.06 % at 40)
    physical = replace(table2_physical(12, 10), **SYMMETRIC)
    modal = equivalent_damping(
        physical, AIR, "bending", 0.05, QuasiSteadyModel(leading_edge=CENTRED_PLATE)
    )
    fluid = ChainFluid(physical.density_ratio(AIR), FLAT_PLATE, leading_edge=CENTRED_PLATE)
    mode = next(m for m in still_modes(physical.wing(), fluid, 20) if m.family == "bending")
    chain = chain_equivalent_damping(build_chain(physical.wing(), 20, 1.0, fluid=fluid), mode, 0.05)
    assert chain == pytest.approx(modal, rel=5e-3)


def test_forced_response_of_a_slowly_flapped_wing_is_the_static_one():
    # Theta = 0, Phi = 0.5 deg, one bending mode in vacuum: the parametric terms are
    # O((Phi/2)^2) = 2e-5, so q'' + s^2 q = phi** F_B with phi = (Phi/2) cos(tau) gives
    # q = -(Phi/2) F_B cos(tau) / (s^2 - 1) to 1e-4
    wing = baseline(bending_modes=1, torsion_modes=0)
    condition = FlightCondition(0.5, 2.0, 0.0)
    response = periodic_response(wing, condition, samples=64)
    flap, _ = inertial_forcing_vectors(wing)
    half = 0.5 * math.radians(0.5)
    expected = -half * flap[0] * np.cos(response.tau) / (2.0**2 - 1.0)
    assert response.modal[:, 0] == pytest.approx(expected, rel=1e-4, abs=1e-4 * abs(expected).max())
    assert response.periodicity_error < 1e-7


def test_forced_response_in_air_tends_to_vacuum_with_the_density():
    # every aerodynamic term is rho-hat times a function of the motion: at rho-hat = 1e-6
    # the response differs from vacuum's by O(1e-6) of it
    wing = baseline(bending_modes=2, torsion_modes=1)
    condition = FlightCondition(60.0, 1.5, 60.0)
    vacuum = periodic_response(wing, condition, samples=32, tolerance=1e-10)
    thin = periodic_response(wing, condition, AirCondition(1e-6), samples=32, tolerance=1e-10)
    scale = np.abs(vacuum.modal).max()
    assert np.abs(thin.modal - vacuum.modal).max() < 1e-4 * scale


def test_chain_added_mass_forces_equal_the_blade_element_ones():
    # the chain's added mass (MuJoCo's velocity terms plus the supplied reaction) and the
    # modal model's potential-flow loads are the same Kirchhoff forces of the same plates:
    # the rigid wing's lift and drag histories agree to round-off (measured 1e-15 of the peak)
    wing = baseline()
    condition = FlightCondition(120.0, 1.0, 110.0)
    rho = 3.918
    chain = chain_wing_forces(
        wing, condition, 6, ChainFluid(rho, FLAT_PLATE), ("added_mass",), samples=64
    )
    motion = rigid_motion(
        wing.kinematics, condition.flap_stroke, condition.feather_stroke, chain.tau
    )
    modal = rigid_wing_forces(
        wing,
        QuasiSteadyModel(translational=False, rotational=False, rotational_damping=False),
        rho,
        motion,
    )
    peak = np.abs(modal.lift).max()
    assert np.abs(chain.lift - modal.lift).max() < 1e-9 * peak
    assert np.abs(chain.drag - modal.drag).max() < 1e-9 * peak


def test_chain_kutta_lift_is_the_translational_lift_of_the_fits():
    # MuJoCo's Kutta lift on a thin plate, (pi/4) C_K sin(2 alpha) with C_K from the peak of
    # Dickinson's C_L (mjcf.chain.fluid), against the fits' C_L(alpha): the mean lift of the
    # Manduca stroke agrees to 0.2 % (measured 9.94 against 9.92 mN at N = 20); 1 %
    wing = baseline()
    condition = FlightCondition(120.0, 1.0, 110.0)
    chain = chain_wing_forces(
        wing, condition, 10, ChainFluid(3.918, FLAT_PLATE), ("kutta_lift",), samples=64
    )
    motion = rigid_motion(
        wing.kinematics, condition.flap_stroke, condition.feather_stroke, chain.tau
    )
    modal = rigid_wing_forces(
        wing,
        QuasiSteadyModel(rotational=False, rotational_damping=False, added_mass=False),
        3.918,
        motion,
    )
    assert chain.mean_lift == pytest.approx(modal.mean_lift, rel=1e-2)
