"""Prescribed motion, homogenisation and MuJoCo's growth estimators (docs/derivations/model.md, 5)."""

import math

import numpy as np
import pytest
from flapwing.mjcf.chain.model import build_chain
from flapwing.mjcf.chain.motion import PrescribedMotion, state_slices
from flapwing.mjcf.chain.rollouts import SimulationDiverged, run_rollouts
from flapwing.mjcf.estimators import stepping_chain
from flapwing.mjcf.linear.stepped import linearized_monodromy
from flapwing.mjcf.linear.subspace import rollout_growth
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.wing import baseline
from flapwing.modal.floquet import floquet

BENDING_LAG = baseline(
    cg_offset=0.0, centroid_offset=0.0
)  # the bending-lag case (validation.crosscheck.cases)
CASE_POINT = FlightCondition(180.0, 0.873, 0.0)


def _motion(wing, condition, segments=8, **options):
    chain = build_chain(wing, segments, condition.cantilever_frequency_ratio, **options)
    return PrescribedMotion(chain, condition, wing.kinematics)


@pytest.mark.parametrize("theta", [0.0, 120.0])
def test_homogenised_rigid_motion_is_exact_and_tracked(theta):
    # unperturbed homogenised run: elastic joints stay at zero (round-off), drive angles equal the
    # prescription phi(t), theta(t) at every step to far better than 1e-6 rad
    motion = _motion(baseline(), FlightCondition(150.0, 0.85, theta))
    states = run_rollouts(motion, motion.initial_state(), periods=2, record_every=1)[0]
    qpos, _ = state_slices(motion.chain.model)
    positions = states[:, qpos]
    assert np.abs(positions[:, motion.chain.elastic_dofs]).max() < 1e-12
    times = motion.timestep * np.arange(1, states.shape[0] + 1)
    phi, feather = motion.drive_angles(times)
    tracking = max(
        np.abs(positions[:, motion.chain.drive_dofs[0]] - phi).max(),
        np.abs(positions[:, motion.chain.drive_dofs[1]] - feather).max(),
    )
    assert tracking < 1e-9


def test_forced_run_deflects_and_keeps_tracking():
    # without the homogenising force the inertial loading (Eq. 21's F) bends the wing
    motion = _motion(baseline(), FlightCondition(150.0, 2.0, 120.0))
    states = run_rollouts(
        motion, motion.initial_state(), periods=1, homogenised=False, record_every=1
    )[0]
    qpos, _ = state_slices(motion.chain.model)
    assert np.abs(states[:, qpos][:, motion.chain.elastic_dofs]).max() > 1e-3
    times = motion.timestep * np.arange(1, states.shape[0] + 1)
    phi, _ = motion.drive_angles(times)
    assert np.abs(states[:, qpos][:, motion.chain.drive_dofs[0]] - phi).max() < 1e-6


def test_homogenisation_stays_exact_with_joint_damping():
    # implicit joint damping in MuJoCo's Euler step is matched by discrete inverse dynamics
    # (invdiscrete)
    motion = _motion(baseline(), FlightCondition(150.0, 0.85, 120.0), joint_damping_ratio=0.02)
    states = run_rollouts(motion, motion.initial_state(), periods=1, record_every=1)[0]
    qpos, _ = state_slices(motion.chain.model)
    assert np.abs(states[:, qpos][:, motion.chain.elastic_dofs]).max() < 1e-12


@pytest.mark.concurrency
@pytest.mark.parametrize(
    "condition, unstable",
    [(CASE_POINT, True), (FlightCondition(120.0, 2.3, 0.0), False)],
    ids=["unstable", "stable"],
)
def test_both_estimators_agree(condition, unstable):
    # linearised monodromy (all multipliers) vs restarted rollouts (subspace iteration). Unstable:
    # the dominant Ritz pair converges, its uncertainty is ~1e-5 and covers the difference (1e-6
    # measured; the finite differences themselves carry ~1e-7). Stable: the spectrum is neutral,
    # the Ritz value stays inside the unit circle and the reported uncertainty says it is loose.
    motion = _motion(BENDING_LAG, condition)
    linear = linearized_monodromy(motion)
    fitted = rollout_growth(motion)
    assert (linear.max_multiplier > 1 + 1e-5) == unstable
    sigma, error = fitted.extra["growth_per_period"], fitted.extra["growth_uncertainty"]
    assert abs(sigma - math.log(linear.max_multiplier)) < error + 1e-6
    if unstable:
        assert error < 1e-3 and fitted.resolution.resolved
    else:
        # the residual stalls (mjcf.linear.subspace.STALL_PERIODS): the run stops after 5 of 24
        # periods, and the value is marked, not passed off as the chain's growth
        assert sigma < 1e-5 and error > 1e-3 and fitted.extra["periods_run"] == 5
        assert fitted.resolution.reasons == ("rollout_not_converged",)
    # undamped: the multipliers come in (mu, 1/conj mu) pairs up to finite-difference error
    mu = linear.multipliers
    assert np.prod(np.abs(mu)) == pytest.approx(1.0, abs=1e-4)


@pytest.mark.concurrency
def test_rollout_estimator_separates_close_multipliers():
    # feathering, N = 10: the two largest multipliers are 5.84 and 4.35 (ratio 0.75 per period),
    # where a single-run slope fit of the norm was biased by 1 %. Subspace iteration recovers
    # both: the dominant within 1e-5 of the linearised map, the second within 1e-4.
    motion = _motion(baseline(), FlightCondition(150.0, 0.85, 120.0), segments=10)
    linear = np.sort(np.abs(linearized_monodromy(motion, scheme="forward").multipliers))[::-1]
    rollout = rollout_growth(motion)
    assert rollout.extra["growth_per_period"] == pytest.approx(math.log(linear[0]), rel=1e-5)
    assert abs(rollout.multipliers[1]) == pytest.approx(linear[1], rel=1e-4)
    assert rollout.extra["growth_uncertainty"] < 1e-5


@pytest.mark.concurrency
def test_strong_growth_keeps_both_time_stepped_estimators_linear():
    # Phi = 150 deg, s = 0.85, Theta = 359 deg, N = 10: max|mu| = 2.894e5 per period. The
    # default perturbations grew beyond MuJoCo's linear range (linearised 1.75e5 at delta =
    # 1e-6, rollouts 3.18e5 +- 4e-8 at 1e-7): now delta and the rollouts' amplitude scale as
    # 100 / max|mu|. Reference: central differences at delta = 1e-10, where 1e-8..1e-10 agree
    # to 5e-5 (mjcf.linear.stepped); the rollouts must agree with it within their own uncertainty
    condition = FlightCondition(150.0, 0.85, 359.0)
    chain = stepping_chain(build_chain(baseline(), 10, 0.85), condition, baseline().kinematics)
    motion = PrescribedMotion(chain, condition, baseline().kinematics)
    reference = linearized_monodromy(motion, delta=1e-10).max_multiplier
    linear = linearized_monodromy(motion)
    assert linear.max_multiplier == pytest.approx(reference, rel=1e-5)
    assert linear.extra["delta"] < 1e-9  # rescaled from 1e-6
    fitted = rollout_growth(motion)
    error = abs(fitted.extra["growth_per_period"] - math.log(reference))
    assert error < fitted.extra["growth_uncertainty"] < 1e-3
    assert fitted.resolution.reasons == ("growth_above_limit",)


def test_mujoco_results_round_trip_through_strict_json(tmp_path):
    import json

    from flapwing.modal.results import write_json_atomic

    result = linearized_monodromy(_motion(BENDING_LAG, CASE_POINT, segments=4))
    write_json_atomic(tmp_path / "result.json", result.to_dict(arrays=True))
    saved = json.loads((tmp_path / "result.json").read_text())
    assert (
        saved["max_multiplier"] == pytest.approx(result.max_multiplier)
        and len(saved["multipliers"]) == 16
    )
    assert np.array(saved["monodromy"]).shape == (16, 16)


def test_bending_lag_case_agrees_with_the_modal_model():
    # the bending-lag case (validation.crosscheck.cases) at s = 0.873, Phi = 180, Theta = 0: modal
    # (6 bending modes) 1.33860; the chain
    # converges at second order in N (tests/test_mjcf_chain.py), so Richardson from N = 10, 20
    # must agree within 0.5 % (the bending case's tolerance, validation/crosscheck/cases.py).
    modal = floquet(
        baseline(bending_modes=6, torsion_modes=0, cg_offset=0.0, centroid_offset=0.0), CASE_POINT
    ).max_multiplier
    values = [
        linearized_monodromy(_motion(BENDING_LAG, CASE_POINT, segments=n)).max_multiplier
        for n in (10, 20)
    ]
    richardson = values[1] + (values[1] - values[0]) / 3.0
    assert abs(richardson - modal) < 5e-3 * modal


@pytest.mark.concurrency
@pytest.mark.parametrize("order", ["wild first", "quiet first"])
def test_divergence_is_reported_whichever_thread_runs_which_rollout(order, tmp_path, monkeypatch):
    # one wild item among quiet ones, on all rollout threads: mujoco.rollout resets each item's
    # MjData (its warning counters read 0 afterwards) and with auto-reset off the blown-up state
    # freezes at a finite 3.8e11, so detection must come from every item's own states, per
    # chunk. It used to depend on which thread ran which item (failed in half the runs).
    monkeypatch.chdir(tmp_path)
    motion = _motion(BENDING_LAG, CASE_POINT)
    quiet = motion.initial_state()
    wild = motion.initial_state(elastic_qvel=np.full(motion.chain.elastic_dofs.size, 1e6))
    index = 0 if order == "wild first" else 3
    batch = [quiet] * 4
    batch[index] = wild
    with pytest.raises(SimulationDiverged) as info:
        run_rollouts(motion, np.array(batch), periods=2)
    message = str(info.value)
    assert f"rollout {index}" in message and "N = 8" in message and "t = " in message
    assert list(tmp_path.iterdir()) == []  # MuJoCo's log is routed, never a file here


@pytest.mark.concurrency
def test_divergence_is_reported_not_returned():
    # an absurd perturbation throws the chain far outside the linear range: it must raise
    motion = _motion(BENDING_LAG, CASE_POINT)
    start = motion.initial_state(elastic_qvel=np.full(motion.chain.elastic_dofs.size, 1e6))
    with pytest.raises(SimulationDiverged):
        run_rollouts(motion, start, periods=2)


def test_mujoco_warnings_reach_python_logging_not_a_file(tmp_path, monkeypatch, caplog):
    import logging

    import mujoco

    monkeypatch.chdir(tmp_path)
    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>'
        '<joint type="hinge"/></body></worldbody></mujoco>'
    )
    data = mujoco.MjData(model)
    data.qvel[0] = 1e20
    logger = logging.getLogger("flapwing")
    propagate = logger.propagate
    logger.propagate = True  # let caplog see it (the CLI keeps it off)
    try:
        with caplog.at_level(logging.WARNING, logger="flapwing.mujoco"):
            mujoco.mj_step(model, data)
    finally:
        logger.propagate = propagate
    assert any("QVEL" in record.getMessage() for record in caplog.records)
    assert list(tmp_path.iterdir()) == []


def test_joint_damping_matches_its_exported_modal_matrix():
    # the same damping model on both sides (docs/derivations/model.md, 5). Joint damping beta * k_j
    # in the
    # chain; on the modal
    # side the exported C-hat = beta s^2 S_omega (stiffness-proportional), 6 bending modes. Damping
    # lowers the multiplier; both sides must agree within the same 0.5 % after Richardson in N.
    from dataclasses import replace

    from flapwing.mjcf.chain.damping import damping_ratio_to_beta, equivalent_modal_damping

    beta = damping_ratio_to_beta(0.01, CASE_POINT.cantilever_frequency_ratio)
    modal_wing = baseline(bending_modes=6, torsion_modes=0, cg_offset=0.0, centroid_offset=0.0)
    modal_wing = replace(
        modal_wing,
        damping=equivalent_modal_damping(modal_wing, CASE_POINT.cantilever_frequency_ratio, beta),
    )
    modal = floquet(modal_wing, CASE_POINT).max_multiplier
    undamped = floquet(replace(modal_wing, damping=baseline().damping), CASE_POINT).max_multiplier
    assert modal < undamped - 0.01  # the damping is really felt
    values = [
        linearized_monodromy(
            _motion(BENDING_LAG, CASE_POINT, segments=n, joint_damping_ratio=beta)
        ).max_multiplier
        for n in (10, 20)
    ]
    richardson = values[1] + (values[1] - values[0]) / 3.0
    assert abs(richardson - modal) < 5e-3 * modal


def test_forward_differences_match_central():
    # forward differences need half the rollouts; their O(delta) error at delta = 1e-7 is ~1e-7
    motion = _motion(baseline(), FlightCondition(150.0, 0.85, 120.0))
    central = linearized_monodromy(motion)
    forward = linearized_monodromy(motion, scheme="forward")
    assert forward.extra["rollouts"] * 2 == central.extra["rollouts"]
    assert forward.max_multiplier == pytest.approx(central.max_multiplier, rel=1e-6)
