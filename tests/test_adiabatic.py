"""The adiabatic Floquet method (modal.solvers.adiabatic, docs/derivations/floquet_method.md)
against DOP853,
the splitting method and its own exact structure.

Method error, as measured (docs/derivations/floquet_method.md, sections 6 and 7): the step rule
keeps the relative error of max|mu| below 1e-5 per band of Phi (fitted so; the largest seen on
51,686 8 + 4 column points was 9.0e-6, at DOP853 reference points 4.3e-6 for 8 + 4 and
2.3e-6 for 12 + 10), and stable undamped points sit on |mu| = 1 to round-off (6.4e-14).
Tolerances below are set from these: 2e-5 relative on max|mu| (twice the rule's bound,
the room for a point not in the measured sets) and 1e-12 on |mu| - 1 at stable points
(about 15x the round-off measured).
"""

import math
from dataclasses import replace

import numpy as np
import pytest
from flapwing.modal.definition.conditions import FlightCondition, SolverSettings
from flapwing.modal.definition.damping import ModalDamping
from flapwing.modal.definition.wing import baseline
from flapwing.modal.floquet import max_multipliers
from flapwing.modal.solvers.adiabatic import AdiabaticMethod, adiabatic_max_multipliers
from flapwing.modal.solvers.reference import reference_max_multiplier
from flapwing.modal.solvers.stiffness import PeriodicStiffness
from threadpoolctl import threadpool_limits

EPS = 1e-5  # Eq. (43)
RULE_TOLERANCE = 2e-5  # relative, on max|mu| (module docstring)
ROUND_OFF = 1e-12  # on |mu| - 1 at stable undamped points (module docstring)
ADIABATIC, SPLITTING = SolverSettings(method="adiabatic"), SolverSettings(method="splitting")


def _stiffness(modes, theta=120.0, **overrides):
    return PeriodicStiffness(
        baseline(bending_modes=modes[0], torsion_modes=modes[1], **overrides), theta
    )


def _max_mu(stiffness, points, settings=ADIABATIC):
    strokes, ratios = np.array(points, dtype=float).T
    return max_multipliers(stiffness, strokes, ratios, settings)[0]


def _serial(method, steps, phi, s2, indices):
    """run_chunks for adiabatic_max_multipliers without the thread pool."""
    out = np.empty(indices.size)
    for count in np.unique(steps[indices]):
        where = np.flatnonzero(steps[indices] == count)
        out[where] = method.evaluate(int(count), phi[indices[where]], s2[indices[where]])
    return out


# DOP853 at rtol = atol = 1e-12 over pi, squared (K is pi-periodic), Table 2 wing at
# Theta = 120 deg: independent references (scipy's DOP853, not the splitting or adiabatic
# kernels), computed once and copied into this table because a point of 12 + 10 modes takes
# about 3 s: reference_max_multiplier(_stiffness(modes), FlightCondition(phi, s, 120.0)) of
# modal.solvers.reference reproduces them. "thin": unstable mesh points whose two s-neighbours
# (s +- 4/600) are stable, found on full 601-point columns of the splitting method; the
# neighbours are listed with them.
DOP853 = {
    (8, 4): [
        (150.0, 1.0, 7.0787584770772565),  # random, strongly unstable
        (126.0, 0.9066666666666667, 5.23715928020468),  # random
        (150.9, 3.306666666666667, 1.0000000000000044),  # high s, stable
        (120.0, 0.42000000000000004, 1.0000000000000018),  # neighbour of the next
        (120.0, 0.4266666666666667, 1.1629011068401096),  # thin tongue
        (120.0, 0.43333333333333335, 1.0000000000000022),  # neighbour
        (180.0, 1.4200000000000002, 1.0114935594182972),  # thin tongue, weak (1.1e-2)
        (60.0, 2.1333333333333333, 1.026317071144411),  # thin tongue
    ],
    (12, 10): [
        (120.0, 0.42000000000000004, 1.000000000000003),  # neighbour
        (120.0, 0.4266666666666667, 1.1637595308158197),  # thin tongue
        (120.0, 0.43333333333333335, 1.0000000000000022),  # neighbour
        (180.0, 1.4200000000000002, 1.0114951013981268),  # thin tongue, weak
    ],
}


@pytest.mark.parametrize("modes", list(DOP853), ids=lambda m: f"{m[0]}+{m[1]}")
def test_against_dop853_including_thin_tongues(modes):
    points = [(phi, s) for phi, s, _ in DOP853[modes]]
    expected = np.array([value for _, _, value in DOP853[modes]])
    values = _max_mu(_stiffness(modes), points)
    assert np.array_equal(values > 1 + EPS, expected > 1 + EPS)
    unstable = expected > 1 + EPS
    assert np.all(np.abs(values - expected)[unstable] <= RULE_TOLERANCE * expected[unstable])
    # a stable point is on the unit circle to round-off, not to the method's error
    assert np.all(values[~unstable] - 1.0 <= ROUND_OFF)


def test_against_dop853_computed_here_three_modes():
    # 2 + 1 is cheap for DOP853 (about 0.05 s a point): computed in the test
    stiffness = _stiffness((2, 1))
    points = [(150.0, 0.85), (170.0, 0.45), (120.0, 2.3), (60.0, 0.2), (90.0, 2.0)]
    reference = np.array(
        [reference_max_multiplier(stiffness, FlightCondition(p, s, 120.0)) for p, s in points]
    )
    values = _max_mu(stiffness, points)
    assert np.array_equal(values > 1 + EPS, reference > 1 + EPS)
    assert np.allclose(values, reference, rtol=RULE_TOLERANCE, atol=ROUND_OFF)


def _symplectic_form(size):
    n = size // 2
    return np.block([[np.zeros((n, n)), np.eye(n)], [-np.eye(n), np.zeros((n, n))]])


@pytest.mark.parametrize(
    "modes, point",
    [((8, 4), (120.0, 0.43333333333333335)), ((8, 4), (150.9, 3.306666666666667)),
     ((12, 10), (120.0, 0.42000000000000004)), ((2, 1), (90.0, 2.0))],
)  # fmt: skip
def test_stable_points_have_every_multiplier_on_the_unit_circle(modes, point):
    # every stage is a symplectic map (exact drifts, symmetric kicks), so the retained
    # fundamental matrix is symplectic to round-off and a stable point's multipliers all
    # have |mu| = 1 to round-off; the eliminated modes have |mu| = 1 by construction.
    # Points: stable DOP853 reference points (above) and a stable 2 + 1 point.
    method = AdiabaticMethod(_stiffness(modes))
    phi = math.radians(point[0])
    steps = int(method.steps_for(np.array([point[0]]))[0])
    q = method.fundamental_matrix(steps, phi, point[1] ** 2)
    omega = _symplectic_form(q.shape[0])
    assert np.abs(q.T @ omega @ q - omega).max() < 1e-13 * max(1.0, np.abs(q).max() ** 2)
    moduli = np.abs(np.linalg.eigvals(q)) ** 2  # over pi, squared: over 2 pi
    assert np.abs(moduli - 1.0).max() <= ROUND_OFF


def test_integration_is_sixth_order_at_a_fixed_cutoff():
    # with omega_e fixed the eliminated system is the same at every N, and SRKN_11^b is of
    # order 6: error against N = 512 at the same cutoff, observed order from N = 32, 48, 64,
    # 96 (measured 5.97, 5.98, 5.96 at this point) must lie in 6 +- 0.5. The point
    # (150 deg, s = 1, 8 + 4) retains the 6 modes below omega_e = 25 and eliminates 6.
    method = AdiabaticMethod(_stiffness((8, 4)))
    phi, s2 = np.array([math.radians(150.0)]), np.array([1.0])

    def value(steps):
        return method.evaluate(steps, phi, s2, cutoff=25.0)[0]

    reference = value(512)
    steps = np.array([32, 48, 64, 96])
    errors = np.array([abs(value(n) - reference) for n in steps])
    orders = np.log(errors[:-1] / errors[1:]) / np.log(steps[1:] / steps[:-1])
    assert np.all(np.abs(orders - 6.0) < 0.5), orders


def test_elimination_error_falls_like_the_fourth_power_of_the_cutoff():
    # the quasi-static elimination misses the next term of the adiabatic expansion,
    # (nu / omega_f)^2 B^2 / lam_f, so its error falls like omega_e^-4 (measured at this
    # point: 7.9e-7, 1.6e-7, 2.4e-8, 5.1e-9 at omega_e = 25, 40, 60, 90; local orders 3.4,
    # 4.7, 3.8). N = 256 makes the integration error negligible (< 1e-12, the test above).
    # Band: orders in [3, 5.5]. Reference: DOP853 (150 deg, 1.0) in DOP853 above, over pi,
    # as sqrt of the 2 pi value.
    method = AdiabaticMethod(_stiffness((8, 4)))
    phi, s2 = np.array([math.radians(150.0)]), np.array([1.0])
    reference = math.sqrt(7.0787584770772565)
    cutoffs = np.array([25.0, 40.0, 60.0, 90.0])
    errors = np.array([abs(method.evaluate(256, phi, s2, c)[0] - reference) for c in cutoffs])
    orders = np.log(errors[:-1] / errors[1:]) / np.log(cutoffs[1:] / cutoffs[:-1])
    assert np.all((orders > 3.0) & (orders < 5.5)), (errors, orders)


@pytest.mark.parametrize("modes", [(2, 1), (8, 4)], ids=["2+1", "8+4"])
def test_reversible_half_period_equals_the_whole_period(modes):
    # Theta = 0: K(tau) is even and the half period with the n_r x n_r reversible
    # eigenproblem gives the same multipliers as integrating the whole period with the same
    # steps. The two discrete maps are conjugate (a symmetric method on a symmetric
    # schedule), so they agree to round-off amplified by the eigenproblem, not to the
    # method's error: 1e-9 relative (measured: see the assertion message on failure).
    stiffness = _stiffness(modes, theta=0.0)
    assert stiffness.reversible
    # 10 seeded random points (mostly stable at Theta = 0) and 4 in tongues (the splitting
    # method: max|mu| 1.03 to 2.2 at 8 + 4, 1.03 to 1.9 at 2 + 1 where unstable)
    rng = np.random.default_rng(7)
    strokes = np.concatenate([rng.uniform(0.0, 180.0, 10), [110.0, 60.0, 120.0, 130.0]])
    ratios = np.concatenate([rng.uniform(0.0, 4.0, 10), [0.2, 1.0, 0.2, 0.4]])
    half, steps_half = adiabatic_max_multipliers(
        AdiabaticMethod(stiffness), strokes, ratios, _serial
    )
    whole, steps_whole = adiabatic_max_multipliers(
        AdiabaticMethod(stiffness, reversible=False), strokes, ratios, _serial
    )
    assert np.array_equal(steps_half, steps_whole)
    assert np.allclose(half, whole, rtol=1e-9, atol=0.0), np.abs(half / whole - 1).max()
    assert np.any(half > 1 + EPS) and np.any(half <= 1 + EPS)  # both kinds are compared


def test_modal_damping_is_the_exact_shift_and_factor():
    # q = e^(-zeta tau) u: max|mu| with the paper's 2 zeta I is e^(-2 pi zeta) times the
    # undamped system's with K - zeta^2 I. At a point stable with the shift the u-system is
    # symplectic and stable, so max|mu| = e^(-2 pi zeta) to round-off; elsewhere the
    # adiabatic method matches the splitting method (which uses the same reduction, with
    # its own, much smaller, error ~4e-8) within the rule's tolerance, and DOP853 with the
    # damping integrated directly in the paper's state (no reduction) at one point.
    zeta = 0.05
    for modes in ((2, 1), (8, 4)):
        stiffness = _stiffness(modes, damping=ModalDamping(zeta))
        points = [(150.0, 1.0), (120.0, 0.4266666666666667), (90.0, 2.0), (40.0, 3.0)]
        adiabatic = _max_mu(stiffness, points)
        splitting = _max_mu(stiffness, points, SPLITTING)
        assert np.allclose(adiabatic, splitting, rtol=RULE_TOLERANCE, atol=0.0)
        assert adiabatic.max() > 1.0 + EPS  # a damped point still unstable is compared
        floor = math.exp(-2 * math.pi * zeta)
        at_floor = np.abs(splitting / floor - 1) < 1e-9
        assert at_floor.sum() >= 2
        assert np.abs(adiabatic[at_floor] / floor - 1).max() <= ROUND_OFF
    wing = baseline(damping=ModalDamping(zeta))
    condition = FlightCondition(150.0, 0.85, 120.0)
    expected = reference_max_multiplier(PeriodicStiffness(wing, 120.0), condition)
    assert _max_mu(PeriodicStiffness(wing, 120.0), [(150.0, 0.85)])[0] == pytest.approx(
        expected, rel=RULE_TOLERANCE
    )


@pytest.mark.parametrize("modes", [(2, 1), (8, 4)], ids=["2+1", "8+4"])
def test_agrees_with_the_splitting_method_at_random_points(modes):
    # 30 seeded random points of the Theta = 120 deg mesh's range: same verdicts, and max|mu|
    # within the rule's tolerance (over 61,302 points of whole 601-point columns the largest
    # difference is 1.5e-5 relative at 12 + 10, 9.0e-6 at 8 + 4: docs/derivations/floquet_method.md)
    rng = np.random.default_rng(2024)
    strokes, ratios = rng.uniform(0.0, 180.0, 30), rng.uniform(0.0, 4.0, 30)
    stiffness = _stiffness(modes)
    adiabatic = max_multipliers(stiffness, strokes, ratios, ADIABATIC)[0]
    splitting = max_multipliers(stiffness, strokes, ratios, SPLITTING)[0]
    assert np.array_equal(adiabatic > 1 + EPS, splitting > 1 + EPS)
    assert np.allclose(adiabatic, splitting, rtol=RULE_TOLERANCE, atol=0.0)
    assert 3 <= (splitting > 1 + EPS).sum() <= 27  # both verdicts are represented


def test_a_point_with_every_mode_eliminated_is_neutral():
    # s up to 1000 is a valid diagram ratio. At (90 deg, 50) the rule's 24 steps over T = pi
    # put the cutoff at omega_e = 42 while omega_1 ~ 0.99 s, so every mode is eliminated and
    # none is integrated (retained size 0, checked): the point is neutral, |mu| = 1 exactly, as
    # the splitting method finds to round-off (ROUND_OFF); the paper's 2 zeta I gives
    # e^(-2 pi zeta). Also with the time-reversible path (Theta = 0), the MuJoCo chain (N = 20,
    # whole) and at s = 1000. At (180 deg, 50), 32 steps: omega_e = 58, one mode retained.
    from flapwing.mjcf.linear.reduced import chain_modes
    from flapwing.modal.solvers.frame_stiffness import FrameRateStiffness

    wing = baseline()
    chain = FrameRateStiffness(chain_modes(wing, 20).reduced(), wing.kinematics, 120.0)
    for stiffness in (_stiffness((8, 4)), _stiffness((8, 4), theta=0.0), chain):
        method = AdiabaticMethod(stiffness)
        steps = int(method.steps_for(np.array([90.0]))[0])
        setup = method._setup(
            method.schedule(steps), np.radians([90.0]), np.array([2500.0]), method.cutoff(steps)
        )
        assert setup[2][0] == 0  # no retained mode
        assert np.array_equal(_max_mu(stiffness, [(90.0, 50.0), (90.0, 1000.0)]), [1.0, 1.0])
    points = [(90.0, 50.0), (180.0, 50.0)]
    for settings in (ADIABATIC, SPLITTING):
        values = _max_mu(_stiffness((8, 4)), points, settings)
        np.testing.assert_allclose(values, 1.0, rtol=0.0, atol=ROUND_OFF)
    damped = _max_mu(_stiffness((8, 4), damping=ModalDamping(0.02)), points[:1])
    np.testing.assert_allclose(damped, math.exp(-2.0 * math.pi * 0.02), rtol=1e-14)


def test_reduced_chain_through_both_methods():
    # the MuJoCo chain (N = 20) reduced onto its 8 lowest modes with static corrections to
    # 1e-6 (17 dof; the diagrams' default basis is the whole chain at N = 20 and makes the
    # splitting reference take minutes, while the paper-check spot checks test that one) as
    # a FrameRateStiffness: another tabulated K(tau), whose drive has a second harmonic 5e-2
    # of the first (Eq. 36: 5e-3). The step rule, fitted on Eq. 36, was measured 2.2e-5 off
    # at (150, 1.0) and 1.6e-4 of ln max|mu| at (120, 0.43), where the chain diverges
    # (max|mu| ~ 9e5); the a posteriori refinement of every point above 1.25 brings them to
    # the chain's refine_tolerance (1e-4 between doublings, which does not bound the error;
    # the refined values were measured within 2e-5 of the reference): checked at
    # RULE_TOLERANCE on max|mu| itself, as measured. The splitting
    # reference is within 1e-13 of DOP853 at these points. The (150, 1.0) point also needs the
    # validity bump: at the rule's N = 32 an eliminated mode is too soft for the drive.
    from flapwing.mjcf.linear.reduced import chain_modes
    from flapwing.modal.solvers.frame_stiffness import FrameRateStiffness

    wing = baseline()
    reduced = chain_modes(wing, 20).reduced(modes=8, ritz_tolerance=1e-6)
    stiffness = FrameRateStiffness(reduced, wing.kinematics, 120.0)
    points = [(150.0, 1.0), (150.0, 0.85), (90.0, 2.0), (30.0, 3.5), (120.0, 2.3), (120.0, 0.43)]
    adiabatic = _max_mu(stiffness, points)
    splitting = _max_mu(stiffness, points, SPLITTING)
    assert np.array_equal(adiabatic > 1 + EPS, splitting > 1 + EPS)
    assert np.allclose(adiabatic, splitting, rtol=RULE_TOLERANCE, atol=ROUND_OFF)
    assert splitting[-1] > 1e5 and splitting[:2].min() > 2.0  # the points are as described


def test_deep_points_are_refined_until_the_growth_converges():
    # the whole chain at N = 20 (the default basis there), Phi = 154.5 deg, s = 1/30,
    # Theta = 150 deg: max|mu| = 3.3e160, the deepest spot check of the paper check. The
    # rule's 32 steps per pi give 1.4e161 (4.2x); the refinement doubles until two values
    # agree to the chain's refine_tolerance, 1e-4: 256 and 512 steps over T (change 3.5e-5;
    # 512 is 5.6e-7 from 1024, and 2.4e-7 from the unreduced map by 4th-order Magnus at
    # 4096 steps, whose own change from 2048 is 4.8e-6, so its error is ~3e-7). A change
    # below the tolerance does not bound the error (docs/derivations/floquet_method.md, section 5),
    # so the check is on the measured value: 2e-5, 80 times the error of that comparison and a
    # fifth of the tolerance, so that a refinement stopping one doubling early fails it.
    from flapwing.mjcf.linear.reduced import chain_modes
    from flapwing.modal.beam.frame_form import magnus_monodromy
    from flapwing.modal.solvers.frame_stiffness import FrameRateStiffness

    wing, (phi, s, theta) = baseline(), (154.5, 1.0 / 30.0, 150.0)
    modes = chain_modes(wing, 20)
    whole = modes.scaled(modes.system, s)
    # 80 x 80 matrices: one BLAS thread (6 s; threaded BLAS beside other work took 60 s)
    with threadpool_limits(limits=1, user_api="blas"):
        monodromy = magnus_monodromy(whole, FlightCondition(phi, s, theta), wing.kinematics, 4096)
    reference = np.abs(np.linalg.eigvals(monodromy)).max()
    stiffness = FrameRateStiffness(modes.reduced(), wing.kinematics, theta)
    value, steps = max_multipliers(stiffness, [phi], [s])
    # the point is as described: a regression value of this Magnus reference, the deepest
    # spot check's 3.34e160 (docs/derivations/floquet_method.md, section 5)
    assert reference == pytest.approx(3.3418e160, rel=1e-4)
    assert value[0] == pytest.approx(reference, rel=2e-5)
    # a regression value too: where the refinement stopped when this test was written (its
    # changes above), so a change of the refinement rule shows in this test first
    assert steps[0] == 512


def test_refinement_that_reaches_its_cap_is_flagged(monkeypatch):
    # a strongly unstable point of the reduced chain (max|mu| ~ 9e5 at (120, 0.43)) whose
    # refinement may not double past its first step count: kept, with its steps negated
    from flapwing.mjcf.linear.reduced import chain_modes
    from flapwing.modal.solvers import adiabatic
    from flapwing.modal.solvers.frame_stiffness import FrameRateStiffness

    wing = baseline()
    reduced = chain_modes(wing, 20).reduced(modes=8, ritz_tolerance=1e-6)
    method = AdiabaticMethod(FrameRateStiffness(reduced, wing.kinematics, 120.0))
    monkeypatch.setattr(adiabatic, "MAX_REFINED_STEPS", 1)  # one doubling, then the cap
    values, capped = adiabatic_max_multipliers(method, [120.0], [0.43], _serial)
    assert capped[0] < 0 and method.stiffness.to_flap_period(values)[0] > 1e5
    monkeypatch.setattr(adiabatic, "MAX_REFINED_STEPS", 4096)
    _, steps = adiabatic_max_multipliers(method, [120.0], [0.43], _serial)
    assert steps[0] > -capped[0]  # converged, unflagged, at more steps


def test_modal_points_within_the_verified_range_keep_the_rule():
    # Eq. (36) at 8 + 4 modes: the rule was verified up to max|mu| = 94 (modal.solvers.stiffness,
    # refine_above = 100), so an unstable point below it keeps the rule's steps (the
    # re-check of weak points aside: max|mu| = 7.08 here, above its band)
    stiffness = _stiffness((8, 4))
    value, steps = max_multipliers(stiffness, [150.0], [1.0])
    method = AdiabaticMethod(stiffness)
    assert 1.25 < value[0] < stiffness.refine_above
    assert steps[0] >= method.steps_for(np.array([150.0]))[0]  # the rule, or its validity bump
    assert steps[0] < 2 * method.steps_for(np.array([150.0]))[0]


def test_damping_matrix_is_refused_by_the_method_and_routed_to_splitting():
    from flapwing.modal.definition.damping import MatrixDamping
    from flapwing.modal.definition.errors import ParameterError

    damping = MatrixDamping(((0.01, 0, 0), (0, 0.02, 0.005), (0, 0.005, 0.03)))
    stiffness = PeriodicStiffness(replace(baseline(), damping=damping), 120.0)
    with pytest.raises(ParameterError):
        AdiabaticMethod(stiffness)
    chosen = max_multipliers(stiffness, [150.0], [0.85], ADIABATIC)[0]
    assert chosen == pytest.approx(max_multipliers(stiffness, [150.0], [0.85], SPLITTING)[0])


def test_predicted_refusals_reach_the_step_counts_of_the_bumps():
    # The refusal test lam_f >= kappa sum |B_fj| depends on the point, not on the steps, and
    # the cutoff retains mode f iff lam_f <= omega_e^2 (modal.solvers.adiabatic_setup): the first
    # candidate whose cutoff retains every failing mode is the count the bumps climb to.
    # The reduced chain at N = 20 is refused at most points of moderate s under feathering
    # (a correction direction soft against the drive); points across s, both verdicts
    from flapwing.mjcf.linear.reduced import chain_modes
    from flapwing.modal.solvers import adiabatic
    from flapwing.modal.solvers.frame_stiffness import FrameRateStiffness

    wing = baseline()
    method = AdiabaticMethod(
        FrameRateStiffness(chain_modes(wing, 20).reduced(), wing.kinematics, 120.0)
    )
    strokes = np.array([30.0, 90.0, 150.0, 180.0] * 4)
    ratios = np.repeat([0.3, 0.9, 1.6, 2.6], 4)
    phi, s2 = adiabatic.flattened_points(strokes, ratios)
    bumped_values, bumped = adiabatic.rule_values(method, phi, s2, _serial)
    predicted = method.unrefused_steps(method.steps_for(strokes), phi, s2)
    assert (bumped > method.steps_for(strokes)).sum() >= 4  # the bumps did climb
    np.testing.assert_array_equal(predicted, bumped)
    values, steps = adiabatic.rule_values(method, phi, s2, _serial, predict_refusals=True)
    np.testing.assert_array_equal(steps, bumped)
    # the same steps; only the chunks' make-up differs, and with it the round-off of the
    # chunk's eigenproblems, which the growth amplifies (measured 1.2e-12 at max|mu| = 2.2e6):
    # 1e-10 is a hundred times that and a millionth of the refinement's tolerance, 1e-4
    np.testing.assert_allclose(values, bumped_values, rtol=1e-10)


def test_diagram_points_certainly_unresolved_keep_the_rule_value():
    # A diagram refines a point only up to refine_below = CERTAINLY_UNRESOLVED (316): above,
    # the refined value is certainly above RESOLVED_MAX_MULTIPLIER (not resolved) and
    # unstable, since the rule's growth is within RULE_GROWTH_ERROR (0.1) of the refined one
    # (measured at most 0.055 for Eq. 36: docs/derivations/floquet_method.md, section 5; here
    # 1.6e-7 and 1.6e-4).
    # Section-rigid lag, 12 + 10 modes, Theta = 120 deg; the points, from the 121 x 121
    # diagram: max|mu| 2.67 (below refine_above), 172 (refined, below the ceiling), 5.1e3 and
    # 4.2e11 (above it). Against the same stiffness without a ceiling: the first two to the
    # bit, the last two at the rule's steps and within the bound, all verdicts the same.
    from flapwing.modal.solvers.resolution import (
        CERTAINLY_UNRESOLVED,
        RESOLVED_MAX_MULTIPLIER,
        RULE_GROWTH_ERROR,
    )

    wing = baseline(bending_modes=12, torsion_modes=10, lag_kinematics="section")
    phi, s = [108.0, 82.5, 114.0, 109.5], [1.1, 13 / 30, 13 / 30, 0.3]
    capped = PeriodicStiffness(wing, 120.0)
    assert capped.refine_below == CERTAINLY_UNRESOLVED
    values, steps = max_multipliers(capped, phi, s)
    everywhere = PeriodicStiffness(wing, 120.0)
    everywhere.refine_below = math.inf
    refined, refined_steps = max_multipliers(everywhere, phi, s)
    assert (
        values[:2].tolist() == refined[:2].tolist()
        and steps[:2].tolist() == refined_steps[:2].tolist()
    )
    rule_steps = AdiabaticMethod(capped).steps_for(np.array(phi))
    assert 100.0 < values[1] < CERTAINLY_UNRESOLVED and steps[1] > 2 * rule_steps[1]  # refined
    # the rule's steps (a refusal bump or the weak re-check at most doubles them)
    assert (steps[2:] <= 2 * rule_steps[2:]).all() and (steps[2:] < refined_steps[2:]).all()
    growth_error = np.abs(np.log(values[2:]) / np.log(refined[2:]) - 1.0)
    assert (growth_error < RULE_GROWTH_ERROR).all()
    assert (refined[2:] > RESOLVED_MAX_MULTIPLIER).all() and (
        values[2:] > CERTAINLY_UNRESOLVED
    ).all()
