"""The chain's continuous-time Floquet map in a fluid (mjcf.air.continuous) against its references.

Table 2 wing at rho_hat = 3.9 (a hawkmoth-sized wing in air, docs/derivations/air_chain.md) unless
stated; the Theta = 0 point is stable in air, the feathering point strongly unstable.
"""

import math
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pytest
from flapwing.mjcf.air import continuous as air_map
from flapwing.mjcf.air.added_mass import AddedMassReaction
from flapwing.mjcf.air.plate_law import plate_law
from flapwing.mjcf.air.stepping import air_linearized_monodromy
from flapwing.mjcf.chain.fluid import FLAT_PLATE, ChainFluid
from flapwing.mjcf.chain.model import build_chain
from flapwing.mjcf.chain.motion import PrescribedMotion
from flapwing.mjcf.estimators import chain_floquet
from flapwing.mjcf.linear.continuous import continuous_model, continuous_monodromy, state_jacobians
from flapwing.modal.air.blade_element import QuasiSteadyModel
from flapwing.modal.beam.frame_form import DriveState, drive_states
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.damping import UNDAMPED
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.wing import baseline
from flapwing.modal.wingfile.config import load_wing
from scipy.integrate import solve_ivp

DENSITY = 3.9
UNFEATHERED = FlightCondition(180.0, 0.873, 0.0)
FEATHERING = FlightCondition(150.0, 0.85, 120.0)
KINEMATICS = baseline().kinematics
EXAMPLES = Path(__file__).parent.parent / "examples"


def _chain(segments, condition, density=DENSITY, law=QuasiSteadyModel(), **options):
    return build_chain(
        baseline(),
        segments,
        condition.cantilever_frequency_ratio,
        fluid=ChainFluid(density, law),
        **options,
    )


@pytest.fixture(scope="module")
def feathering_air():
    chain = _chain(4, FEATHERING)
    return chain, air_map.identify_air(chain)


def _law_force(chain, model, data):
    """The flat-plate law's generalised force through MuJoCo's own mj_applyFT: each plate's
    load (mjcf.air.plate_law.PlateLaw.forces of its velocity from mj_objectVelocity) as a world
    force and torque at its centre, independent of mjcf.air.plate_kinematics."""
    law = plate_law(chain)
    if law is None:
        return np.zeros(model.nv)
    geoms = [model.geom(f"plate_{j:02d}" if j else "plate_root").id for j in range(law.span.size)]
    velocities = np.empty((len(geoms), 6))
    for row, geom in enumerate(geoms):
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_GEOM, geom, velocities[row], 1)
    loads = law.forces(velocities)
    total = np.zeros(model.nv)
    for geom, load in zip(geoms, loads):
        frame = data.geom_xmat[geom].reshape(3, 3)
        mujoco.mj_applyFT(
            model,
            data,
            frame @ load[3:],
            frame @ load[:3],
            data.geom_xpos[geom],
            model.geom_bodyid[geom],
            total,
        )
    return model.opt.density * total


def _direct_jacobians(chain, drive):
    """Everything at once: mj_inverse with the whole fluid plus M_a qacc + h and minus the
    plate law's forces, differenced."""
    full = continuous_model(chain)
    model = full.model
    reaction = AddedMassReaction(model)

    def force(data):
        mujoco.mj_inverse(model, data)
        inertial = data.qfrc_inverse + reaction.inertial_force(data, data.qacc)
        return inertial - _law_force(chain, model, data)

    return state_jacobians(full, drive, force)


def test_identified_air_system_equals_a_direct_linearisation(feathering_air):
    # the polynomial parts (structure and added mass, fifteen matrices each) plus the drag and
    # lift tabulated at t, against central differences of the whole inverse dynamics in air at
    # arbitrary t; both carry O(delta^2) ~ 1e-12 difference errors, and the split into three
    # parts adds round-off (measured 4e-10 of |K|), so 1e-8 catches any wrong term or sign
    chain, linearisation = feathering_air
    polynomial = linearisation.polynomial()
    times = np.array([0.3, 1.7, 4.0, 5.9])
    table = air_map.CirculatoryProbe(chain).table(FEATHERING, KINEMATICS, times)
    for k, drive in enumerate(drive_states(FEATHERING, KINEMATICS, times)):
        expected_stiffness, expected_damping = _direct_jacobians(chain, drive)
        stiffness, damping = polynomial.matrices(drive)
        stiffness = stiffness + DENSITY * table.stiffness[k]
        damping = damping + DENSITY * table.damping[k]
        scale = np.abs(expected_stiffness).max()
        assert np.abs(stiffness - expected_stiffness).max() < 1e-8 * scale
        assert np.abs(damping - expected_damping).max() < 1e-8 * scale
        assert np.abs(table.damping[k]).max() > 1e-2 * np.abs(damping).max()  # drag is there
    # the mass: the structure's plus the supplied added mass, at the rigid state
    model = continuous_model(chain).model
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    added, _ = AddedMassReaction(model).terms(data)
    elastic = np.ix_(chain.elastic_dofs, chain.elastic_dofs)
    np.testing.assert_allclose(polynomial.mass, (mass + added)[elastic], rtol=1e-12, atol=1e-15)


def _finite_difference_table(chain, drive):
    """K_f, C_f by central differences of the whole chain's drag and lift (unit density):
    MuJoCo's qfrc_fluid, or the plate law's loads through mj_applyFT (:func:`_law_force`)."""
    variant = air_map.fluid_variant(chain, 1.0, circulatory=True, added_mass=False)
    model = variant.model

    def force(data):
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_comVel(model, data)
        mujoco.mj_passive(model, data)
        return -data.qfrc_fluid - _law_force(chain, model, data)

    return state_jacobians(variant, drive, force)


@pytest.mark.parametrize("law", [QuasiSteadyModel(), FLAT_PLATE], ids=["plate-law", "mujoco"])
@pytest.mark.parametrize(
    "wing, hinge_order",
    [
        (baseline(), "bend-twist"),
        (baseline(), "twist-bend"),
        (replace(load_wing(EXAMPLES / "hawkmoth.toml"), damping=UNDAMPED), "bend-twist"),
    ],
    ids=["table-2", "twist-bend", "tapered"],
)
def test_plate_by_plate_linearisation_equals_differences_of_the_whole_chain(wing, hinge_order, law):
    # the closed-form assembly (mjcf.air.plate_forces) against 8N evaluations of the whole
    # chain's drag and lift (MuJoCo's fluid forces, or the plate law applied through
    # mj_applyFT), at drive states with every rate and angle non-zero, in both hinge orders
    # and on a tapered wing whose EA steps sideways at every joint: both carry O(delta^2)
    # difference errors (measured 1e-9 of the largest entry; 1e-8 allowed)
    chain = build_chain(wing, 5, 0.85, hinge_order, fluid=ChainFluid(DENSITY, law))
    probe = air_map.CirculatoryProbe(chain)
    for drive in (DriveState(2.2, 1.1, 0.7, 0.3, -0.2), DriveState(1.0, -0.4, 1.3)):
        stiffness, damping = probe.jacobians(drive)
        expected_stiffness, expected_damping = _finite_difference_table(chain, drive)
        for ours, theirs in ((stiffness, expected_stiffness), (damping, expected_damping)):
            scale = np.abs(theirs).max()
            assert scale > 0.0
            np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-8 * scale)


@pytest.mark.parametrize(
    "law",
    [QuasiSteadyModel(rotational=False, added_mass=False), FLAT_PLATE],
    ids=["plate-drag", "mujoco"],
)
def test_the_drag_and_lift_are_not_polynomial_in_the_rates(law):
    # why they are tabulated: reversing the frame's rates leaves the drag's damping unchanged
    # (d(|v| v)/dv is even in v), where every velocity term of the frame-rate form, D + sum
    # w_i G_i with D = 0 here, reverses; and the stiffness reverses (|v| v is odd), where the
    # form's stiffness, quadratic in w, cannot. To round-off (1e-9). (The plate law's
    # rotational and Munk terms are bilinear in the velocities: the quadratic ones are shown.)
    chain = _chain(4, FEATHERING, law=law)
    probe = air_map.CirculatoryProbe(chain)
    forward = probe.jacobians(DriveState(feather_angle=2.2, flap_rate=1.1, feather_rate=0.7))
    backward = probe.jacobians(DriveState(feather_angle=2.2, flap_rate=-1.1, feather_rate=-0.7))
    scale = np.abs(forward[1]).max()
    assert scale > 0.0
    np.testing.assert_allclose(backward[1], forward[1], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(
        backward[0], -forward[0], rtol=0, atol=1e-9 * np.abs(forward[0]).max()
    )


def test_air_terms_vanish_continuously_as_the_density_goes_to_zero():
    # the fluid's forces are linear in the density, so max|mu| approaches its vacuum value
    # linearly: against the same map at rho = 0, the differences at rho = 1e-3, 1e-4, 1e-5 fall
    # by 10 each (to 0.5 %: the O(rho^2) remainder); and at rho = 0 the map is the vacuum
    # chain's continuous map (to the Magnus error of the two step patterns, 3e-7)
    vacuum_chain = build_chain(baseline(), 4, UNFEATHERED.cantilever_frequency_ratio)
    vacuum = air_map.air_monodromy(vacuum_chain, UNFEATHERED, KINEMATICS).max_multiplier
    plain = continuous_monodromy(vacuum_chain, UNFEATHERED, KINEMATICS).max_multiplier
    assert vacuum == pytest.approx(plain, rel=3e-7)
    values = [
        air_map.air_monodromy(_chain(4, UNFEATHERED, rho), UNFEATHERED, KINEMATICS).max_multiplier
        for rho in (1e-3, 1e-4, 1e-5)
    ]
    differences = np.abs(np.array(values) - vacuum)
    np.testing.assert_allclose(differences[:-1] / differences[1:], 10.0, rtol=5e-3)
    assert differences[-1] < 1e-4


def test_liouville_determinant(feathering_air):
    # det Q = exp(-int_0^2pi tr(M^-1 C) dt): each Magnus step exp(Omega) has determinant
    # exp(tr Omega), the two-node Gauss sum of tr A, so the identity holds to round-off: the
    # LU determinant of Q, whose multipliers span 17 decades here (ln det = -33.4), is good to
    # ~1e-9 relative (measured 6e-10). An independent 4096-node Gauss sum of the same trace
    # agrees to its quadrature error: the trace has kinks where a plate's velocity vanishes
    # and a notch of width ~t/c in the angle of attack where a plate passes edge-on (MuJoCo's
    # thin-plate drag, docs/derivations/air_chain.md section 4); sums over 128 to 4096 nodes spread
    # by
    # 5e-5 relative, so 1e-4 allowed
    chain, linearisation = feathering_air
    probe = air_map.CirculatoryProbe(chain)
    monodromy = air_map.air_period_map(chain, probe, linearisation, FEATHERING, KINEMATICS, 128)
    _, log_determinant = np.linalg.slogdet(monodromy)

    def trace_integral(steps):
        nodes = air_map.magnus_nodes(steps, math.pi)
        matrices = air_map.state_matrices(
            linearisation, probe.table(FEATHERING, KINEMATICS, nodes), FEATHERING, KINEMATICS
        )
        return 2.0 * (math.pi / steps) * 0.5 * np.trace(matrices, axis1=1, axis2=2).sum()

    assert log_determinant == pytest.approx(trace_integral(64), rel=2e-9)
    assert log_determinant == pytest.approx(trace_integral(2048), rel=1e-4)
    assert log_determinant < -1.0  # the fluid damps: not the vacuum's det Q = 1


def test_half_period_squared_is_the_full_period(feathering_air):
    # the chain and its plates are symmetric under reflection in the wing plane, so for
    # half-wave symmetric kinematics Q_2pi = Q_pi^2: against the whole period integrated at
    # the same step, to the Magnus error (5e-5 relative at this strongly unstable point)
    chain, linearisation = feathering_air
    probe = air_map.CirculatoryProbe(chain)
    nodes = air_map.magnus_nodes(128, 2.0 * math.pi)
    full = air_map.magnus_transition(
        air_map.state_matrices(
            linearisation, probe.table(FEATHERING, KINEMATICS, nodes), FEATHERING, KINEMATICS
        ),
        2.0 * math.pi,
    )
    squared = air_map.air_period_map(chain, probe, linearisation, FEATHERING, KINEMATICS, 128)
    top = np.abs(np.linalg.eigvals(full)).max()
    assert np.abs(np.linalg.eigvals(squared)).max() == pytest.approx(top, rel=1e-4)


def _dop853_max_multiplier(chain, linearisation, condition):
    """Q_pi^2 by DOP853 (rtol 1e-10) on A(t) evaluated at the solver's own times."""
    probe = air_map.CirculatoryProbe(chain)
    size = 2 * chain.elastic_dofs.size

    def rhs(t, y):
        table = probe.table(condition, KINEMATICS, np.array([t]))
        matrix = air_map.state_matrices(linearisation, table, condition, KINEMATICS)[0]
        return (matrix @ y.reshape(size, size)).ravel()

    solution = solve_ivp(
        rhs, (0.0, math.pi), np.eye(size).ravel(), method="DOP853", rtol=1e-10, atol=1e-12
    )
    half = solution.y[:, -1].reshape(size, size)
    return float(np.abs(np.linalg.eigvals(half @ half)).max())


def test_magnus_map_against_dop853_at_the_feathering_point():
    # an independent integrator on the same equations, A(t) built at its own adaptive times
    # (not the Magnus nodes), N = 3: max|mu| = 0.449634 against 0.449632 (5e-6 relative, where
    # the Magnus error estimate says 1e-6 and the edge-on notches of the plates' drag are
    # sampled at fixed nodes; 2e-5 allowed); strongly unstable points are in the slow tests
    chain = _chain(3, FEATHERING)
    linearisation = air_map.identify_air(chain)
    result = air_map.air_monodromy(chain, FEATHERING, KINEMATICS, linearisation=linearisation)
    reference = _dop853_max_multiplier(chain, linearisation, FEATHERING)
    assert result.max_multiplier == pytest.approx(reference, rel=2e-5)


@pytest.mark.slow
@pytest.mark.parametrize(
    "condition",
    [UNFEATHERED, FEATHERING, FlightCondition(120.0, 1.2, 60.0), FlightCondition(90.0, 0.45, 0.0)],
)
def test_magnus_map_against_dop853(condition):
    # four points, stable and unstable (Phi = 150 deg, Theta = 120 deg: max|mu| = 31.33 at
    # N = 4), Theta = 0, 60, 120 deg: within 2e-4
    chain = _chain(4, condition)
    linearisation = air_map.identify_air(chain)
    result = air_map.air_monodromy(chain, condition, KINEMATICS, linearisation=linearisation)
    reference = _dop853_max_multiplier(chain, linearisation, condition)
    assert result.max_multiplier == pytest.approx(reference, rel=2e-4)


@pytest.mark.slow
@pytest.mark.parametrize("condition", [UNFEATHERED, FEATHERING], ids=["unfeathered", "feathering"])
def test_time_stepped_map_in_air_converges_to_the_continuous_map(condition):
    # MuJoCo's forces stepped by semi-implicit Euler with the implicit added mass
    # (mjcf.air.stepping) at h/2, h/4, h/8 (N = 3) approach the continuous map monotonically
    # and, in the limit, at first order in h (the fluid sees the discrete trajectory's
    # backward-difference velocity, h/2 late): error ratios 2.17, 2.07 unfeathered, 2.22, 2.10
    # feathering. Richardson at order 1 from the two finest steps meets the continuous map to
    # 3e-3 (measured 7.8e-4 and 1.9e-3); a fit of first and second order in h to all three
    # to 1.7e-4 and 3.4e-4.
    chain = _chain(3, condition)
    target = air_map.air_monodromy(chain, condition, KINEMATICS).max_multiplier
    values = []
    for fraction in (0.5, 0.25, 0.125):
        stepped = _chain(3, condition, timestep=chain.timestep * fraction)
        motion = PrescribedMotion(stepped, condition, KINEMATICS)
        values.append(air_linearized_monodromy(motion).max_multiplier)
    errors = np.abs(np.array(values) - target)
    assert errors[0] > errors[1] > errors[2]
    assert 2.0 * values[2] - values[1] == pytest.approx(target, rel=3e-3)


def test_vacuum_is_the_vacuum_path_to_the_bit():
    # a medium of density 0 takes the vacuum code path: the same multipliers, bit for bit,
    # and the value the continuous map gave before the fluid existed (5.007992310317528 at
    # N = 8, measured with the code of the previous release on docs/results/constraints.txt).
    # Across the tested version range (the oldest pass of .ci/run: other LAPACK and MuJoCo
    # builds) the last digits move by 6e-14 relative, hence 1e-12 and not equality.
    plain = chain_floquet(baseline(), FEATHERING, 8)
    vacuum = chain_floquet(baseline(), FEATHERING, 8, fluid=ChainFluid(0.0))
    assert np.array_equal(plain.multipliers, vacuum.multipliers)
    assert plain.max_multiplier == pytest.approx(5.007992310317528, rel=1e-12, abs=0.0)
    assert "fluid" not in plain.extra["model"]


def test_estimators_in_a_fluid():
    # the continuous estimator runs the air map (its own value), the time-stepped one the
    # implicit added-mass step; MuJoCo's own rollouts and the reduced chain have no added
    # mass reaction and are refused with the estimators that apply
    air = chain_floquet(baseline(), UNFEATHERED, 4, fluid=ChainFluid(DENSITY))
    direct = air_map.air_monodromy(_chain(4, UNFEATHERED), UNFEATHERED, KINEMATICS)
    assert air.max_multiplier == direct.max_multiplier
    assert air.extra["model"]["fluid"]["density_ratio"] == DENSITY
    for method in ("rollout", "reduced"):
        with pytest.raises(ParameterError, match="continuous, linearized"):
            chain_floquet(baseline(), UNFEATHERED, 4, method, fluid=ChainFluid(DENSITY))
