"""Tip-perturbation responses (Figs. 9, 10, 13) against DOP853."""

import numpy as np
import pytest
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.damping import ModalDamping
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.wing import baseline
from flapwing.modal.response import initial_state, tip_response
from flapwing.modal.solvers.reference import state_matrix_function
from flapwing.modal.solvers.stiffness import PeriodicStiffness
from scipy.integrate import solve_ivp


@pytest.mark.parametrize(
    "condition, perturb, zeta",
    [
        (FlightCondition(150.0, 0.5, 0.0), "bending", 0.0),
        (FlightCondition(150.0, 0.44, 0.0), "torsion", 0.0),
        (FlightCondition(150.0, 0.85, 120.0), "bending", 0.05),
    ],
)
def test_response_matches_dop853(condition, perturb, zeta):
    # DOP853 at rtol 1e-11 on the paper's first-order form; the splitting response is exact up
    # to its step error (~1e-9 relative to the response size here)
    wing = baseline(bending_modes=1, torsion_modes=1, damping=ModalDamping(zeta))
    response = tip_response(wing, condition, perturb, 0.01, periods=4)
    stiffness = PeriodicStiffness(wing, condition.feather_stroke_deg)
    state = state_matrix_function(stiffness, condition)
    solution = solve_ivp(
        lambda t, z: state(t) @ z,
        (0, response.tau[-1]),
        initial_state(stiffness, perturb, 0.01),
        method="DOP853",
        rtol=1e-11,
        atol=1e-14,
        t_eval=response.tau,
    )
    n = stiffness.system.size
    tip_w, tip_g = stiffness.system.tip_displacements(solution.y[:n].T)
    scale = max(np.abs(tip_w).max(), np.abs(tip_g).max())
    assert np.abs(response.tip_bending - tip_w).max() < 1e-7 * scale
    assert np.abs(response.tip_torsion - tip_g).max() < 1e-7 * scale


def test_initial_tip_value_and_stroke_bands():
    response = tip_response(
        baseline(bending_modes=1, torsion_modes=0), FlightCondition(150.0, 0.85), periods=3
    )
    assert response.tip_bending[0] == pytest.approx(0.01, rel=1e-14)
    bands = response.stroke_bands()
    kinds = [kind for _, _, kind in bands]
    assert kinds[:2] == ["down", "up"]  # phi = (Phi/2) cos tau decreases first
    assert all(a != b for a, b in zip(kinds, kinds[1:]))
    assert len(bands) == 6  # three flap periods, two half-strokes each
    assert bands[1][0] == pytest.approx(np.pi, abs=2 * np.pi / 200)


def test_perturbing_an_absent_family_is_an_error():
    with pytest.raises(ParameterError, match="torsion mode"):
        tip_response(
            baseline(bending_modes=1, torsion_modes=0), FlightCondition(150.0, 0.85), "torsion"
        )


@pytest.mark.parametrize(
    "condition, zeta",
    [(FlightCondition(180.0, 0.873, 0.0), 0.0), (FlightCondition(150.0, 0.85, 120.0), 0.05)],
)
def test_response_reports_the_floquet_multiplier_of_its_propagator(condition, zeta):
    # the response's monodromy and the Floquet solver's integrate Eq. (36) with the same step
    # control over differently cut periods: max|mu| agree to accumulated round-off (measured
    # 1e-12 relative, at 36 modes too), far inside 1e-9
    from flapwing.modal.floquet import floquet

    wing = baseline(bending_modes=2, torsion_modes=1, damping=ModalDamping(zeta))
    response = tip_response(wing, condition, "bending", 0.01, periods=1, samples_per_period=50)
    expected = floquet(wing, condition).max_multiplier
    assert response.metadata["max_multiplier"] == pytest.approx(expected, rel=1e-9)
