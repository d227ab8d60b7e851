"""The quasi-steady strip loads: potential flow, strip theory, linearisation, rigid-wing forces.

References: the added mass of a flat plate rebuilt by an independent source-panel solution
of the potential flow around thin ellipses (checked against the exact ellipse values,
rho pi b^2 and rho pi (b^2 - h^2)^2 / 8; Newman 1977, Marine Hydrodynamics, MIT Press, ch. 4),
the strip-theory frequency drop 1/sqrt(1 + rho pi c^2/(4 m)) of a uniform wing, finite
differences of the nonlinear strip loads, and closed forms of the rigid wing's lift and drag
with the force coefficients of Dickinson, Lehmann & Sane (1999).
"""

import math

import numpy as np
import pytest
import scipy.linalg
from flapwing.modal.air.aero_coefficients import lift_drag, section_coefficients
from flapwing.modal.air.aero_matrices import (
    aerodynamic_matrices,
    linearised_strip_loads,
    rigid_wing_forces,
)
from flapwing.modal.air.blade_element import (
    LOAD_TERMS,
    Deformation,
    QuasiSteadyModel,
    rigid_motion,
    section,
    strip_loads,
)
from flapwing.modal.beam.matrices import modal_system
from flapwing.modal.definition.medium import AIR
from flapwing.modal.definition.wing import baseline
from flapwing.modal.wingfile.config import load_wing_file

TAPERED = baseline(
    chord={"xi": [0.0, 1.0], "values": [0.3, 0.15]}, axis_offset=0.05, cg_offset=-0.05
)


# --- potential flow: an independent source-panel solution ---------------------------------
def _ellipse_added_masses(half_chord, half_thickness, axis):
    """(m_normal, m_rotation about (axis, 0)) per unit span and density, by source panels.

    The panel solution converges at first order in the panel count (measured: 4.6e-3,
    2.3e-3, 1.15e-3, 5.8e-4 at 300 to 2400 panels), so 400 and 800 panels are combined by
    Richardson extrapolation (then 1e-5 broadside, 1e-4 to 3e-4 in rotation).
    """
    coarse = _panel_added_masses(half_chord, half_thickness, axis, 400)
    fine = _panel_added_masses(half_chord, half_thickness, axis, 800)
    return [2.0 * f - c for f, c in zip(fine, coarse)]


def _panel_added_masses(half_chord, half_thickness, axis, panels, points=4):
    """Constant-strength source panels on the ellipse x = b cos t, y = h sin t.

    The normal velocity of each panel's own source is sigma/2, the others' by Gauss-Legendre
    on each panel; m_kl = -int phi_k n_l ds with phi_k the potential of unit motion k.
    """
    t = np.linspace(0.0, 2.0 * np.pi, panels + 1)
    nodes = np.stack([half_chord * np.cos(t), half_thickness * np.sin(t)], axis=1)
    start, end = nodes[:-1], nodes[1:]
    middle, tangent = 0.5 * (start + end), end - start
    length = np.linalg.norm(tangent, axis=1)
    normal = np.stack([tangent[:, 1], -tangent[:, 0]], axis=1) / length[:, None]  # outward
    gauss, weights = np.polynomial.legendre.leggauss(points)
    points = middle[:, None, :] + 0.5 * gauss[None, :, None] * tangent[:, None, :]  # (j, g, 2)
    offset = middle[:, None, None, :] - points[None]  # (i, j, g, 2)
    distance2 = np.sum(offset**2, axis=3)
    half = 0.5 * length[None, :, None] * weights[None, None, :]
    velocity = np.einsum("ijgd,id->ijg", offset, normal) / distance2
    influence = (velocity * half).sum(axis=2) / (2.0 * np.pi)
    potential = (0.5 * np.log(distance2) * half).sum(axis=2) / (2.0 * np.pi)
    diagonal = np.arange(panels)
    influence[diagonal, diagonal] = 0.5
    potential[diagonal, diagonal] = length * (np.log(0.5 * length) - 1.0) / (2.0 * np.pi)
    normal_motion = normal[:, 1]
    rotation = (middle[:, 0] - axis) * normal[:, 1] - middle[:, 1] * normal[:, 0]
    masses = []
    for motion in (normal_motion, rotation):
        phi = potential @ np.linalg.solve(influence, motion)
        masses.append(-np.sum(phi * motion * length))
    return masses


def test_source_panels_reproduce_the_exact_ellipse():
    # the panel solution is checked on an ellipse of thickness ratio 0.1, where the exact
    # values are known: rho pi b^2 (broadside) and rho pi (b^2 - h^2)^2 / 8 (about its centre)
    normal, rotation = _ellipse_added_masses(1.0, 0.1, 0.0)
    assert normal == pytest.approx(math.pi, rel=5e-5)
    assert rotation == pytest.approx(math.pi * (1.0 - 0.01) ** 2 / 8.0, rel=5e-4)


@pytest.mark.parametrize("leading_edge", [0.5, 0.21, 0.0, 1.0])
def test_flat_plate_added_mass_from_potential_flow(leading_edge):
    # The plate is the zero-thickness limit: the broadside mass does not depend on h, and
    # the rotational inertia (b^2 - h^2)^2 is extrapolated from h/b = 0.04 and 0.02
    # (Richardson in h^2). Axis at a b aft of mid-chord: (1/8 + a^2) rho pi b^4; 9/8 at an
    # edge (a = -1: the elastic axis at the leading edge, a = +1 at the trailing edge).
    chord = 0.25
    b = chord / 2.0
    middle = (leading_edge - 0.5) * chord  # mid-chord ahead of the elastic axis
    a = -middle / b
    _, coarse = _ellipse_added_masses(1.0, 0.04, a)
    normal, fine = _ellipse_added_masses(1.0, 0.02, a)
    plate_rotation = (4.0 * fine - coarse) / 3.0
    model = QuasiSteadyModel(leading_edge=leading_edge)
    wing = baseline(chord=chord)
    geometry = section(wing, model, np.array([0.5]))
    rest = rigid_motion(wing.kinematics, 0.0, 0.0, np.array([0.0]))
    derivatives = linearised_strip_loads(model, 1.0, geometry, rest)
    assert -derivatives[("lift", "w_acceleration")][0, 0] == pytest.approx(normal * b**2, 1e-3)
    moment = -derivatives[("moment", "twist_acceleration")][0, 0]
    assert moment == pytest.approx(plate_rotation * b**4, rel=1e-3)
    assert moment == pytest.approx((1.0 / 8.0 + a**2) * math.pi * b**4, rel=1e-14)
    coupling = -derivatives[("lift", "twist_acceleration")][0, 0]
    assert coupling == pytest.approx(math.pi * b**2 * middle, rel=1e-14, abs=1e-16)


# --- strip theory: the still-air frequency drop -----------------------------------------
@pytest.mark.parametrize("chord, density_ratio", [(0.25, 3.918), (0.25, 0.5321), (0.1, 3000.0)])
def test_uniform_wing_frequency_drop_is_strip_theory(chord, density_ratio):
    # At rest only the added mass acts (every quasi-steady velocity term vanishes with the
    # speed), and for a uniform wing in pure bending it is rho pi c^2/4 per length, the same
    # shape as the wing's own mass: every bending frequency drops by 1/sqrt(1 + that/m).
    wing = baseline(chord=chord).with_modes(4, 0)
    structure = modal_system(wing)
    aero = aerodynamic_matrices(wing, QuasiSteadyModel(), density_ratio)
    vacuum = scipy.linalg.eigh(structure.strain, structure.mass, eigvals_only=True)
    air = scipy.linalg.eigh(structure.strain, structure.mass + aero.added_mass, eigvals_only=True)
    expected = 1.0 / math.sqrt(1.0 + density_ratio * math.pi * chord**2 / 4.0)
    np.testing.assert_allclose(np.sqrt(air / vacuum), expected, rtol=1e-12)


def test_at_rest_only_the_added_mass_remains():
    rest = rigid_motion(TAPERED.kinematics, 0.0, 0.0, np.linspace(0.0, 6.0, 7))
    aero = aerodynamic_matrices(TAPERED, QuasiSteadyModel(), 3.9)
    assert np.abs(aero.damping(rest)).max() == 0.0
    assert np.abs(aero.stiffness(rest)).max() == 0.0
    assert np.linalg.eigvalsh(aero.added_mass).min() > 0.0


# --- the linearisation --------------------------------------------------------------------
@pytest.mark.parametrize("theta", [120.0, 60.0])
def test_linearisation_equals_finite_differences_of_the_strip_loads(theta):
    # central differences with h = 1e-6: truncation h^2 f''' ~ 1e-12 and round-off
    # 1e-16/h ~ 1e-10 of the loads, so 1e-7 of the largest derivative bounds both
    model = QuasiSteadyModel()
    geometry = section(TAPERED, model, np.linspace(0.05, 1.0, 7))
    tau = np.array([0.3, 1.1, 2.0, 2.9, 4.0, 5.5])
    motion = rigid_motion(TAPERED.kinematics, math.radians(150.0), math.radians(theta), tau)
    linear = linearised_strip_loads(model, 3.9, geometry, motion)
    step = 1e-6
    for variable in Deformation._fields:
        plus = strip_loads(model, 3.9, geometry, motion, Deformation(**{variable: step}))
        minus = strip_loads(model, 3.9, geometry, motion, Deformation(**{variable: -step}))
        for output in ("lift", "moment"):
            difference = (getattr(plus, output) - getattr(minus, output)) / (2.0 * step)
            scale = max(np.abs(difference).max(), 1e-12)
            np.testing.assert_allclose(
                linear[(output, variable)], difference, rtol=0.0, atol=1e-7 * scale
            )


def test_modal_matrices_are_the_projected_strip_derivatives():
    # C_a, K_a (at mass level) against the strip derivatives integrated with the modes by
    # an independent rule (composite Simpson on 4001 points, error ~ 1e-12)
    model = QuasiSteadyModel()
    wing = TAPERED.with_modes(3, 2)
    aero = aerodynamic_matrices(wing, model, 2.0)
    motion = rigid_motion(wing.kinematics, math.radians(140.0), math.radians(100.0), [0.7, 2.2])
    xi = np.linspace(0.0, 1.0, 4001)
    derivatives = linearised_strip_loads(model, 2.0, section(wing, model, xi), motion)
    from flapwing.modal.beam.modes import bending_modes, torsion_modes
    from scipy.integrate import simpson

    shapes = {"twist": torsion_modes(2, xi), "w": bending_modes(3, xi)}
    rows = {"moment": shapes["twist"], "lift": shapes["w"]}
    damping, stiffness = aero.damping(motion), aero.stiffness(motion)
    for output, row in rows.items():
        r = slice(0, 2) if output == "moment" else slice(2, 5)
        for variable, column in shapes.items():
            c = slice(0, 2) if variable == "twist" else slice(2, 5)
            for matrix, suffix in ((stiffness, ""), (damping, "_rate")):
                weight = derivatives[(output, variable + suffix)]
                expected = -simpson(
                    weight[:, None, None, :] * row[None, :, None, :] * column[None, None, :, :],
                    x=xi,
                    axis=-1,
                )
                np.testing.assert_allclose(matrix[:, r, c], expected, rtol=0, atol=1e-9)


def test_air_terms_vanish_continuously_with_the_density():
    # every aerodynamic matrix is rho-hat times a matrix of the wing and motion alone
    motion = rigid_motion(TAPERED.kinematics, math.radians(150.0), math.radians(120.0), [0.4, 2.5])
    unit = aerodynamic_matrices(TAPERED, QuasiSteadyModel(), 1.0)
    for density_ratio in (1e-3, 1e-6, 1e-9):
        scaled = aerodynamic_matrices(TAPERED, QuasiSteadyModel(), density_ratio)
        for a, b in (
            (scaled.added_mass, unit.added_mass),
            (scaled.damping(motion), unit.damping(motion)),
            (scaled.stiffness(motion), unit.stiffness(motion)),
        ):
            np.testing.assert_allclose(a, density_ratio * b, rtol=1e-13, atol=1e-300)


def test_every_term_is_switchable():
    motion = rigid_motion(TAPERED.kinematics, math.radians(150.0), math.radians(120.0), [0.4, 2.5])
    geometry = section(TAPERED, QuasiSteadyModel(), np.linspace(0.1, 1.0, 5))
    parts = {
        name: strip_loads(
            QuasiSteadyModel(**{term: term == name for term in LOAD_TERMS}),
            3.9,
            geometry,
            motion,
        )
        for name in LOAD_TERMS
    }
    total = strip_loads(QuasiSteadyModel(), 3.9, geometry, motion)
    for output in ("normal", "chordwise", "moment"):
        summed = sum(getattr(part, output) for part in parts.values())
        np.testing.assert_allclose(getattr(total, output), summed, rtol=1e-13, atol=1e-15)
        for part in parts.values():
            assert np.abs(getattr(part, output)).max() > 0.0 or output == "chordwise"
    off = QuasiSteadyModel(**{term: False for term in LOAD_TERMS})
    assert not aerodynamic_matrices(TAPERED, off, 3.9).damping_terms


# --- the rigid flapping wing ----------------------------------------------------------------
def test_rigid_wing_translational_forces_are_lift_and_drag_of_the_fits():
    # Translation alone, Theta = 120 deg: the strip moves horizontally at phi* x with the
    # chord at the acute incidence alpha to it, so the vertical force is 1/2 rho c U^2 C_L
    # and the force against the stroke 1/2 rho c U^2 C_D, integrated: int c x^2 = c/3.
    wing = baseline()
    model = QuasiSteadyModel(rotational=False, added_mass=False, rotational_damping=False)
    tau = np.linspace(0.05, 2 * math.pi - 0.05, 37)
    motion = rigid_motion(wing.kinematics, math.radians(150.0), math.radians(120.0), tau)
    forces = rigid_wing_forces(wing, model, 3.9, motion)
    theta = motion.feather
    alpha = np.arctan2(np.abs(np.sin(theta)), np.abs(np.cos(theta)))
    lift_coefficient, drag_coefficient, _, _ = lift_drag(alpha)
    pressure = 0.5 * 3.9 * motion.flap_rate**2 * 0.25 / 3.0
    # (at tau = pi the speed is 1e-17: an absolute floor far below the forces' 0.4)
    np.testing.assert_allclose(forces.lift, pressure * lift_coefficient, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(forces.drag, pressure * drag_coefficient, rtol=1e-12, atol=1e-15)


def test_broadside_wing_has_no_lift_and_the_drag_of_a_plate():
    # Theta = 0: the chord is vertical, alpha = 90 deg; by symmetry no vertical force, and
    # the mean drag is 1/2 rho C_N(90) <phi*^2> c/3 (the added mass averages out:
    # phi** sign(phi*) has zero mean for harmonic flapping)
    wing = baseline()
    tau = 2 * math.pi * (np.arange(4096) + 0.5) / 4096
    motion = rigid_motion(wing.kinematics, math.radians(150.0), 0.0, tau)
    forces = rigid_wing_forces(wing, QuasiSteadyModel(), 3.9, motion)
    assert np.abs(forces.lift).max() < 1e-13
    normal_90 = float(section_coefficients(np.array([math.pi / 2]))[0][0])
    mean_square_rate = (math.radians(150.0) / 2) ** 2 / 2
    expected = 0.5 * 3.9 * normal_90 * mean_square_rate * 0.25 / 3.0
    assert forces.mean_drag == pytest.approx(expected, rel=1e-9)


def test_manduca_hovering_lift_against_its_weight():
    # Two wings of examples/manduca_sexta.toml at the moth's own hovering kinematics (Phi =
    # 120 deg, Theta = 110 deg, 25 Hz) in sea-level air against the weight of its 1.6 g.
    # The quasi-steady model is expected near weight support (hawkmoths need mean lift
    # coefficients ~ 1-2; Willmott & Ellington 1997 II); the measured ratio is in
    # docs/derivations/air.md.
    wing_file = load_wing_file("examples/manduca_sexta.toml")
    physical = wing_file.physical
    tau = 2 * math.pi * (np.arange(2048) + 0.5) / 2048
    motion = rigid_motion(
        wing_file.wing.kinematics,
        math.radians(physical.flap_stroke_deg),
        math.radians(physical.feather_stroke_deg),
        tau,
    )
    forces = rigid_wing_forces(
        wing_file.wing, QuasiSteadyModel(), physical.density_ratio(AIR), motion
    )
    ratio = 2 * physical.force_n(forces.mean_lift) / (physical.body_mass_kg * 9.80665)
    assert 0.5 < ratio < 2.0
    # the added mass alone carries no mean vertical force over a harmonic stroke
    added = rigid_wing_forces(
        wing_file.wing,
        QuasiSteadyModel(translational=False, rotational=False, rotational_damping=False),
        physical.density_ratio(AIR),
        motion,
    )
    assert abs(added.mean_lift) < 1e-9 * np.abs(added.lift).max()
