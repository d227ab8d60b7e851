"""Continuous-time linearisation of the chain (mjcf.linear.continuous) against MuJoCo's own map."""

import numpy as np
import pytest
from flapwing.mjcf.chain.model import build_chain
from flapwing.mjcf.chain.motion import PrescribedMotion
from flapwing.mjcf.linear import continuous
from flapwing.mjcf.linear.stepped import linearized_monodromy
from flapwing.modal.beam import frame_form
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.wing import baseline
from flapwing.modal.floquet import floquet

BENDING_LAG = baseline(
    cg_offset=0.0, centroid_offset=0.0
)  # the bending-lag case (validation.crosscheck.cases)
FEATHERING = FlightCondition(
    150.0, 0.85, 120.0
)  # the feathering case of validation.crosscheck.cases


@pytest.fixture(scope="module")
def feathering_chain():
    return build_chain(baseline(), 8, FEATHERING.cantilever_frequency_ratio)


@pytest.fixture(scope="module")
def feathering_linearisation(feathering_chain):
    return continuous.identify(feathering_chain)


def _max_multiplier(linearisation, condition, steps, wing=baseline()):
    return float(
        np.max(
            np.abs(
                np.linalg.eigvals(
                    frame_form.magnus_monodromy(linearisation, condition, wing.kinematics, steps)
                )
            )
        )
    )


def test_identified_polynomial_equals_direct_linearisation(
    feathering_chain, feathering_linearisation
):
    # K(t), C(t) assembled from the fifteen matrices against central differences of mj_inverse
    # at the drive state itself; both carry the same O(delta^2) ~ 1e-12 difference error, so
    # 1e-8 of |K| leaves room only for round-off, not for a wrong term or sign
    direct_chain = continuous.continuous_model(feathering_chain)
    for drive in frame_form.drive_states(
        FEATHERING, baseline().kinematics, np.array([0.3, 1.7, 4.0, 5.9])
    ):
        stiffness, damping = feathering_linearisation.matrices(drive)
        expected_stiffness, expected_damping = continuous.inverse_dynamics_jacobians(
            direct_chain, drive
        )
        scale = np.abs(expected_stiffness).max()
        assert np.abs(stiffness - expected_stiffness).max() < 1e-8 * scale
        assert np.abs(damping - expected_damping).max() < 1e-8 * scale


def test_terms_the_wing_plane_forbids_vanish(feathering_linearisation):
    # the undeformed chain is symmetric under reflection in its chord plane, and every elastic
    # coordinate is odd under it, so the linear forces must be even in (w_x, w_y) -> -(w_x, w_y):
    # no w_x w_z, w_y w_z, a_x or a_y terms (these are also the ones Eq. 36 has no term for)
    lin = feathering_linearisation
    scale = np.abs(lin.elastic_stiffness).max()
    assert np.abs(lin.centrifugal[4:]).max() < 1e-9 * scale  # Q_xz, Q_yz
    assert np.abs(lin.euler[:2]).max() < 1e-9 * scale  # L_x, L_y
    assert np.abs(lin.centrifugal[:4]).max(axis=(1, 2)).min() > 1e-2 * scale  # the others are there
    assert np.abs(lin.euler[2]).max() > 1e-2 * scale


def test_magnus_integration_is_fourth_order(feathering_linearisation):
    # errors against 1024 steps at 32, 64, 128 steps; measured orders 3.88, 3.94
    reference = _max_multiplier(feathering_linearisation, FEATHERING, 1024)
    errors = np.array(
        [
            abs(_max_multiplier(feathering_linearisation, FEATHERING, n) - reference)
            for n in (32, 64, 128)
        ]
    )
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all((orders > 3.6) & (orders < 4.4))


def test_undamped_monodromy_is_symplectic(feathering_chain):
    result = continuous.continuous_monodromy(feathering_chain, FEATHERING, baseline().kinematics)
    moduli = np.sort(np.abs(result.multipliers))
    # Hamiltonian flow: det = 1 and moduli in reciprocal pairs (round-off level, 1e-9)
    assert abs(abs(np.prod(result.multipliers)) - 1.0) < 1e-9
    np.testing.assert_allclose(moduli * moduli[::-1], 1.0, atol=1e-9)
    assert result.max_multiplier > 4.0  # the feathering point is strongly unstable (5.008)
    # 64 and 128 steps agree to 1e-4 (MAGNUS_REFINE_TOLERANCE), so 128 are kept; the steps/2
    # Richardson estimate of the relative error is an estimate: within 3x of the relative
    # error against 512 steps
    assert result.extra["magnus_steps"] == 128 and result.extra["magnus_converged"]
    reference = _max_multiplier(continuous.identify(feathering_chain), FEATHERING, 512)
    error = abs(result.max_multiplier / reference - 1.0)
    assert error / 3 < result.extra["magnus_relative_error"] < 3 * error


@pytest.mark.parametrize(
    "wing, condition, beta, order",
    [
        (BENDING_LAG, FlightCondition(180.0, 0.873, 0.0), 0.0, 2.0),
        (baseline(), FEATHERING, 0.0, 1.0),
        (BENDING_LAG, FlightCondition(180.0, 0.873, 0.0), 0.02, 1.0),
    ],
    ids=["bending-lag", "feathering", "damped"],
)
def test_mujoco_time_stepping_converges_to_the_continuous_map(wing, condition, beta, order):
    # MuJoCo's discrete map at h, h/2, h/4 (N = 8). Measured: bending-lag converges at second
    # order, but with feathering rates or joint damping the semi-implicit Euler map is first
    # order (errors halve exactly: 4.4e-2, 2.2e-2, 1.1e-2 with feathering). Richardson with the
    # observed order then meets the continuous value to 2e-5 (the next order's remainder).
    ratio = condition.cantilever_frequency_ratio
    chain = build_chain(wing, 8, ratio, joint_damping_ratio=beta)
    target = continuous.continuous_monodromy(chain, condition, wing.kinematics).max_multiplier
    values = []
    for fraction in (1.0, 0.5, 0.25):
        stepped = build_chain(
            wing, 8, ratio, timestep=chain.model.opt.timestep * fraction, joint_damping_ratio=beta
        )
        values.append(
            linearized_monodromy(
                PrescribedMotion(stepped, condition, wing.kinematics), scheme="forward"
            ).max_multiplier
        )
    errors = np.abs(np.array(values) - target)
    observed = np.log2(errors[:-1] / errors[1:])
    assert np.all(np.abs(observed - order) < 0.35)
    extrapolated = values[-1] + (values[-1] - values[-2]) / (2.0**order - 1.0)
    assert abs(extrapolated - target) < 2e-5 * target


def test_switching_a_term_off_changes_the_answer(feathering_linearisation):
    # the attribution runs zero one identified matrix; removing the Euler term L_z (phi** cos
    # theta) changes max|mu| by O(1) at this point, so a switch that silently did nothing fails
    full = _max_multiplier(feathering_linearisation, FEATHERING, 64)
    switched = _max_multiplier(feathering_linearisation.without("L_z"), FEATHERING, 64)
    assert abs(switched - full) > 0.1
    assert np.all(feathering_linearisation.without("L_z").euler[2] == 0.0)
    assert np.array_equal(
        feathering_linearisation.without("L_z").centrifugal, feathering_linearisation.centrifugal
    )
    with pytest.raises(ValueError, match="Q_ab"):
        feathering_linearisation.without("Q_ab")


@pytest.mark.parametrize(
    "wing, condition",
    [
        (baseline(), FEATHERING),
        (baseline(bending_modes=4, torsion_modes=3), FlightCondition(180.0, 0.873, 60.0)),
    ],
)
def test_modal_frame_form_is_eq_36(wing, condition):
    # Eq. (36) rewritten in w, a (frame_form.modal_frame_system) integrated by the Magnus method
    # against the symplectic splitting solver of modal.floquet: the same multiplier to 1e-7
    # (Magnus 256 steps: its error is ~1e-8 at these points), so every sign of the mapping is right
    system = frame_form.modal_frame_system(wing, condition.cantilever_frequency_ratio)
    magnus = _max_multiplier(system, condition, 256, wing)
    assert magnus == pytest.approx(floquet(wing, condition).max_multiplier, rel=1e-7)


def test_bad_step_count_is_rejected(feathering_linearisation):
    with pytest.raises(ValueError, match="steps"):
        frame_form.magnus_monodromy(feathering_linearisation, FEATHERING, baseline().kinematics, 3)
