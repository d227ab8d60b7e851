"""MuJoCo's fluid model on a hinged flat plate and on the chain, and the supplied added mass.

The plate is 20 x 50 mm, 40 mg, hinged along a long edge (MuJoCo's ellipsoid model on a
box geom), in SI units; the chain is the Table 2 wing (mjcf.chain.fluid, mjcf.air.added_mass,
mjcf.air.stepping; docs/derivations/air_chain.md).
"""

import math

import mujoco
import numpy as np
import pytest
from flapwing.mjcf.air.added_mass import AddedMassReaction
from flapwing.mjcf.air.stepping import AirStepper
from flapwing.mjcf.chain.fluid import (
    MUJOCO_DEFAULT,
    ChainFluid,
    FluidCoefficients,
    plate_geoms,
    strip_added_mass,
)
from flapwing.mjcf.chain.model import build_chain
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.wing import baseline

SPAN, CHORD, MASS, THICKNESS = 0.05, 0.02, 40e-6, 1e-4  # m, m, kg, m
EDGE_INERTIA = MASS * CHORD**2 / 3.0  # the plate about its hinge edge
AIR_DENSITY = 1.225  # kg/m^3, ISA sea level (ISO 2533:1975)
VACUUM_FREQUENCY = 20.0  # Hz, set by the hinge spring
NO_FLUID = FluidCoefficients(0.0, 0.0, 0.0, 0.0, 0.0)


def _plate(density, steps_per_period, strip=False, integrator="Euler"):
    """The hinged plate; ``strip`` replaces MuJoCo's virtual mass by the strip theory's."""
    stiffness = EDGE_INERTIA * (2.0 * math.pi * VACUUM_FREQUENCY) ** 2
    xml = f"""<mujoco><option timestep="{1.0 / VACUUM_FREQUENCY / steps_per_period:.17g}"
      density="{density}" viscosity="0" integrator="{integrator}">
      <flag gravity="disable" contact="disable"/></option>
    <worldbody><body name="plate"><joint name="hinge" type="hinge" axis="1 0 0"
      stiffness="{stiffness:.17g}"/>
    <inertial pos="0 {CHORD / 2} 0" mass="{MASS}" diaginertia="{MASS * CHORD**2 / 12:.17g}
      {MASS * SPAN**2 / 12:.17g} {MASS * (CHORD**2 + SPAN**2) / 12:.17g}"/>
    <geom name="plate" type="box" size="{SPAN / 2} {CHORD / 2} {THICKNESS / 2}"
      pos="0 {CHORD / 2} 0" mass="0" contype="0" conaffinity="0" fluidshape="ellipsoid"/>
    </body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    if strip:
        model.geom_fluid[0, 6:9], model.geom_fluid[0, 9:12] = strip_added_mass(SPAN, CHORD)
    return model


def _edge_added_inertia(density):
    # potential flow about the edge: 9/8 rho pi b^4 per unit span (b = c/2; Theodorsen 1935,
    # pi rho b^4 (1/8 + a^2) about an axis a b behind the mid-chord, a = -1 at the edge)
    return 9.0 / 8.0 * density * math.pi * (CHORD / 2.0) ** 4 * SPAN


def _frequency(angles, timestep):
    """Mean frequency from downward zero crossings, linearly interpolated."""
    index = np.flatnonzero((angles[:-1] > 0.0) & (angles[1:] <= 0.0))
    crossings = (index + 1 + angles[index] / (angles[index] - angles[index + 1])) * timestep
    return 1.0 / np.diff(crossings).mean()


def _free_decay(model, amplitude, periods, step):
    data = mujoco.MjData(model)
    data.qpos[0] = amplitude
    count = int(round(periods / (VACUUM_FREQUENCY * model.opt.timestep)))
    angles = np.empty(count)
    for k in range(count):
        step(data)
        angles[k] = data.qpos[0]
    return angles


def test_mujoco_fluid_alone_keeps_the_frequency_and_damps_by_quadratic_drag():
    # MuJoCo's own stepping with its default fluidcoef: the velocity-dependent added-mass terms
    # give no moment about the hinge, so the frequency stays at 20 Hz (crossings resolved to
    # ~1e-6 at 4000 RK4 steps per period); the damping is the quadratic drag of the ellipsoid
    # model, -c2 |theta*| theta*, with (MuJoCo's fluid documentation, a, b the semi-axes along
    # span and chord) c2 = rho [C_blunt pi a b^4 + (8 pi/15)(C_angular a b^4 + C_slender
    # (b a^4 - a b^4))], whose equivalent linear damping over a cycle of amplitude A is
    # zeta = 4 c2 A / (3 pi I) (harmonic balance). The measured first-cycle decrement matches
    # it at the cycle's mean amplitude to 0.1 % (the O(zeta) end effect), i.e. 0.0049 at 0.02
    # rad, the measurement the fluid model was first judged by.
    model = _plate(AIR_DENSITY, 4000, integrator="RK4")
    angles = _free_decay(model, 0.02, 3, lambda data: mujoco.mj_step(model, data))
    frequency = _frequency(angles, model.opt.timestep)
    assert frequency == pytest.approx(VACUUM_FREQUENCY, rel=1e-5)
    first_peak = angles[2000:6000].max()  # one period after the release, 4000 steps
    decrement = math.log(0.02 / first_peak)
    a, b = SPAN / 2, CHORD / 2
    c = MUJOCO_DEFAULT
    c2 = AIR_DENSITY * (
        c.blunt_drag * math.pi * a * b**4
        + 8.0
        * math.pi
        / 15.0
        * (c.angular_drag * a * b**4 + c.slender_drag * (b * a**4 - a * b**4))
    )
    mean_amplitude = 0.5 * (0.02 + first_peak)
    predicted = 4.0 * c2 * mean_amplitude / (3.0 * math.pi * EDGE_INERTIA)
    assert decrement / (2.0 * math.pi) == pytest.approx(predicted, rel=1e-3)
    assert 0.0045 < decrement / (2.0 * math.pi) < 0.0055


def test_supplied_added_mass_gives_the_potential_flow_frequency_drop():
    # with the strip-theory virtual mass and the reaction solved implicitly, the plate's
    # frequency is f0 / sqrt(1 + I_a/I), I_a = 9/8 rho pi b^4 L: a 15.7 % drop in air.
    # The linear added inertia is exact (1e-12); the stepped frequency carries semi-implicit
    # Euler's (h omega)^2/24 = 1e-5 at 400 steps per period, hence 1e-4
    added = _edge_added_inertia(AIR_DENSITY)
    expected = VACUUM_FREQUENCY / math.sqrt(1.0 + added / EDGE_INERTIA)
    assert 1.0 - expected / VACUUM_FREQUENCY == pytest.approx(0.157, abs=1e-3)
    model = _plate(AIR_DENSITY, 400, strip=True)
    model.opt.timestep = 1.0 / expected / 400.0
    stepper = AirStepper(model)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    added_matrix, _ = stepper.reaction.terms(data)
    assert added_matrix[0, 0] == pytest.approx(added, rel=1e-12)
    angles = _free_decay(model, 1e-3, 6, lambda data: stepper.step(data, np.zeros(1)))
    assert _frequency(angles, model.opt.timestep) == pytest.approx(expected, rel=1e-4)


def test_lagged_reaction_diverges_where_the_implicit_step_is_stable():
    # the plain explicit approach, MuJoCo's passive-force callback applying -I_a qacc of the
    # previous step, multiplies the acceleration error by -I_a/I every step: stable in air
    # (I_a/I = 0.41), divergent at 4 kg/m^3 (I_a/I = 1.33; an insect wing's added mass
    # exceeds its own). The implicit step keeps the amplitude (drag only shrinks it) and the
    # potential-flow frequency there.
    results = {}
    for density in (AIR_DENSITY, 4.0):
        added = _edge_added_inertia(density)
        model = _plate(density, 400, strip=True)

        def lagged(_model, data, added=added):
            data.qfrc_passive[0] -= added * data.qacc[0]

        mujoco.set_mjcb_passive(lagged)
        try:
            angles = _free_decay(model, 1e-3, 2, lambda data, m=model: mujoco.mj_step(m, data))
        finally:
            mujoco.set_mjcb_passive(None)
        results[density] = np.nanmax(np.abs(angles))
    assert results[AIR_DENSITY] <= 1e-3 * (1.0 + 1e-9)
    assert not results[4.0] < 1.0  # grown a thousandfold (or overflowed) within two periods
    added = _edge_added_inertia(4.0)
    assert added / EDGE_INERTIA > 1.3
    model = _plate(4.0, 400, strip=True)
    stepper = AirStepper(model)
    angles = _free_decay(model, 1e-3, 2, lambda data: stepper.step(data, np.zeros(1)))
    assert np.abs(angles).max() <= 1e-3 * (1.0 + 1e-9)
    frequency = _frequency(angles, model.opt.timestep)
    expected = VACUUM_FREQUENCY / math.sqrt(1.0 + added / EDGE_INERTIA)
    assert frequency == pytest.approx(expected, rel=2e-4)  # (h omega)^2/24 = 4e-6 here


def _fluid_kinetic_energy(model, data):
    """1/2 V_b^T M_A V_b from MuJoCo's own plate velocities (not the reaction's Jacobians)."""
    velocity = np.zeros(6)
    energy = 0.0
    for geom in plate_geoms(model):
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_GEOM, geom, velocity, 1)
        fluid = model.geom_fluid[geom]
        diagonal = model.opt.density * np.concatenate([fluid[9:12], fluid[6:9]])
        energy += 0.5 * float(velocity @ (diagonal * velocity))
    return energy


@pytest.fixture(scope="module")
def added_mass_chain():
    # 3 segments, added mass only (every fluidcoef 0), the density of a hawkmoth-sized wing
    return build_chain(baseline(), 3, 1.0, fluid=ChainFluid(3.9, NO_FLUID))


def test_added_mass_matrix_is_the_fluid_kinetic_energy(added_mass_chain):
    # 1/2 qvel^T M_a qvel against MuJoCo's own plate velocities at a random state (round-off)
    model = added_mass_chain.model
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    data.qpos[:] = 0.5 * rng.normal(size=model.nq)
    data.qvel[:] = rng.normal(size=model.nv)
    mujoco.mj_forward(model, data)
    added, _ = AddedMassReaction(model).terms(data)
    energy = _fluid_kinetic_energy(model, data)
    assert 0.5 * data.qvel @ added @ data.qvel == pytest.approx(energy, rel=1e-12)
    np.testing.assert_allclose(added, added.T, atol=1e-15)


@pytest.mark.parametrize("hinge_order", ["bend-twist", "twist-bend"])
def test_plate_jacobians_and_their_rates_are_mujocos(hinge_order):
    # the vectorised Jacobians against mj_jacGeom and mj_jacDot at a random state, in both
    # hinge orders (two hinges on one body: only the later one turns the earlier's axis);
    # round-off (measured 1e-15)
    chain = build_chain(baseline(), 5, 1.0, hinge_order=hinge_order, fluid=ChainFluid(3.9))
    model = chain.model
    data = mujoco.MjData(model)
    rng = np.random.default_rng(7)
    data.qpos[:], data.qvel[:] = rng.normal(size=model.nq), rng.normal(size=model.nv)
    mujoco.mj_forward(model, data)
    reaction = AddedMassReaction(model)
    jacobians, rates = reaction.plate_jacobians(data)
    jacp, jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    dotp, dotr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    for index, geom in enumerate(reaction.geoms):
        mujoco.mj_jacGeom(model, data, jacp, jacr, geom)
        mujoco.mj_jacDot(model, data, dotp, dotr, data.geom_xpos[geom], model.geom_bodyid[geom])
        to_plate = data.geom_xmat[geom].reshape(3, 3).T
        expected = np.vstack([to_plate @ jacr, to_plate @ jacp])
        omega, velocity = expected[:3] @ data.qvel, expected[3:] @ data.qvel
        expected_rates = np.concatenate(
            [to_plate @ dotr @ data.qvel, to_plate @ dotp @ data.qvel - np.cross(omega, velocity)]
        )
        np.testing.assert_allclose(jacobians[index], expected, rtol=0, atol=1e-13)
        np.testing.assert_allclose(rates[index], expected_rates, rtol=0, atol=1e-12)


def _free_energy_drift(chain, with_velocity_term):
    """Relative energy change over 2 time units of free large-amplitude motion (RK4)."""
    model = chain.model
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    data = mujoco.MjData(model)
    reaction = AddedMassReaction(model)
    mass = np.zeros((model.nv, model.nv))

    def acceleration(q, v):
        data.qpos[:], data.qvel[:] = q, v
        mujoco.mj_fwdPosition(model, data)
        mujoco.mj_fwdVelocity(model, data)
        mujoco.mj_fullM(model, data, mass)
        added, velocity_term = reaction.terms(data)
        force = data.qfrc_passive - data.qfrc_bias - with_velocity_term * velocity_term
        return np.linalg.solve(mass + added, force)

    def energy(q, v):
        data.qpos[:], data.qvel[:] = q, v
        mujoco.mj_forward(model, data)
        return data.energy[0] + data.energy[1] + _fluid_kinetic_energy(model, data)

    rng = np.random.default_rng(1)
    q, v = np.zeros(model.nq), np.zeros(model.nv)
    elastic = chain.elastic_dofs
    q[elastic], v[elastic] = 0.6 * rng.normal(size=elastic.size), 2 * rng.normal(size=elastic.size)
    start, h = energy(q, v), 2e-3
    for _ in range(1000):
        k1 = v, acceleration(q, v)
        k2 = v + 0.5 * h * k1[1], acceleration(q + 0.5 * h * k1[0], v + 0.5 * h * k1[1])
        k3 = v + 0.5 * h * k2[1], acceleration(q + 0.5 * h * k2[0], v + 0.5 * h * k2[1])
        k4 = v + h * k3[1], acceleration(q + h * k3[0], v + h * k3[1])
        q = q + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v = v + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return (energy(q, v) - start) / start


def test_reaction_and_mujoco_terms_together_conserve_energy(added_mass_chain):
    # free motion of the chain (drives held by their armature), hinges swinging up to 0.75
    # rad, the fluid's kinetic energy ~14 % of the total: structure + fluid energy is
    # conserved to RK4's error (measured 6e-10 at h = 1e-3; 1e-8 allowed at 2e-3), which holds
    # only if MuJoCo's cross products and the supplied -M_A dV_b/dt form Kirchhoff's force;
    # without the velocity part h_a it drifts by 4 %
    assert abs(_free_energy_drift(added_mass_chain, 1.0)) < 1e-8
    assert abs(_free_energy_drift(added_mass_chain, 0.0)) > 1e-2


def test_air_stepper_is_mujocos_euler_step_in_vacuum():
    # without plates the hand-made step is MuJoCo's own (implicit joint damping included),
    # so the time-stepped runs in air differ from vacuum's only by the fluid: 1e-12 of the state
    chain = build_chain(baseline(), 4, 0.873, joint_damping_ratio=0.05)
    model = chain.model
    rng = np.random.default_rng(5)
    ours, theirs = mujoco.MjData(model), mujoco.MjData(model)
    for data in (ours, theirs):
        data.qpos[:] = 1e-2 * np.sin(np.arange(model.nq))
        data.qvel[:] = 1e-2 * np.cos(np.arange(model.nv))
    stepper = AirStepper(model)
    for _ in range(20):
        applied = 1e-4 * rng.normal(size=model.nv)
        theirs.qfrc_applied[:] = applied
        mujoco.mj_step(model, theirs)
        stepper.step(ours, applied)
    np.testing.assert_allclose(ours.qpos, theirs.qpos, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ours.qvel, theirs.qvel, rtol=0, atol=1e-10)


def test_vacuum_chain_is_unchanged_and_air_adds_plates():
    # a fluid of density 0 writes nothing: the vacuum chain's XML to the character
    plain = build_chain(baseline(), 6, 0.873)
    assert build_chain(baseline(), 6, 0.873, fluid=ChainFluid(0.0)).xml == plain.xml
    assert plain.fluid is None and "density" not in plain.xml
    air = build_chain(baseline(), 6, 0.873, fluid=ChainFluid(3.9))
    geoms = plate_geoms(air.model)
    assert geoms.size == 7  # the root piece and six segments
    assert air.model.opt.density == 3.9 and air.model.opt.viscosity == 0.0
    # strip theory: the normal virtual masses add up to pi b^2 over the span (c = 1/4)
    total = air.model.geom_fluid[geoms, 8].sum()
    assert total == pytest.approx(math.pi * 0.125**2, rel=1e-12)
    with pytest.raises(ParameterError, match="density_ratio"):
        ChainFluid(-1.0)
