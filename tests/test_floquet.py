"""Floquet analysis (Eqs. 41-43) against theory and an independent integrator."""

import math
from dataclasses import replace

import numpy as np
import pytest
from flapwing.modal.beam.mathieu import single_mode_reduction
from flapwing.modal.beam.matrices import modal_system
from flapwing.modal.definition.conditions import FlightCondition, SolverSettings
from flapwing.modal.definition.damping import MatrixDamping, ModalDamping
from flapwing.modal.definition.kinematics import (
    Kinematics,
    rounded_square_shape,
    shape_from_coefficients,
)
from flapwing.modal.definition.wing import baseline
from flapwing.modal.floquet import floquet, max_multipliers
from flapwing.modal.solvers.reference import reference_monodromy
from flapwing.modal.solvers.stiffness import PeriodicStiffness
from scipy.ndimage import maximum_filter, minimum_filter

EPS = 1e-5  # Eq. (43)


def test_single_mode_stiffness_is_the_mathieu_form():
    # Eqs. (37-38): one bending mode at Theta = 0 gives K(tau) = a - 2 q cos 2 tau exactly
    wing = baseline(bending_modes=1, torsion_modes=0)
    stiffness = PeriodicStiffness(wing, 0.0)
    reduction = single_mode_reduction(wing)
    phi, ratio = math.radians(150.0), 0.85
    a, q = reduction.parameters(phi, ratio)
    for tau in np.linspace(0, math.pi, 7):
        assert stiffness.stiffness(tau, phi, ratio)[0, 0] == pytest.approx(
            a - 2 * q * math.cos(2 * tau), rel=1e-13
        )


def _boundary_distance_mask(exact: np.ndarray, cells: int) -> np.ndarray:
    """True where every point within ``cells`` mesh cells (in s and Phi) has the same verdict."""
    window = 2 * cells + 1
    as_int = exact.astype(np.int8)
    return maximum_filter(as_int, size=window, mode="nearest") == minimum_filter(
        as_int, size=window, mode="nearest"
    )


def test_single_mode_floquet_matches_strutt_diagram():
    # exact verdict from Mathieu characteristic values vs the Floquet solver on an 81 x 81 mesh;
    # agreement is required everywhere except within one cell of an exact boundary, where
    # epsilon = 1e-5 legitimately flips thin tongues.
    wing = baseline(bending_modes=1, torsion_modes=0)
    strokes, ratios = np.linspace(0, 180, 81), np.linspace(0, 4, 81)
    exact = single_mode_reduction(wing).unstable(strokes, ratios)
    mesh_strokes, mesh_ratios = np.meshgrid(strokes, ratios)
    values, _ = max_multipliers(PeriodicStiffness(wing, 0.0), mesh_strokes, mesh_ratios)
    numeric = (values > 1 + EPS).reshape(exact.shape)
    away = _boundary_distance_mask(exact, 1)
    assert exact.sum() > 40  # the first tongue is really sampled
    assert np.array_equal(numeric[away], exact[away])


def test_uncoupled_two_modes_are_two_mathieu_equations():
    # e = e_A = 0, Theta = 0: bending and torsion decouple (Fig. 12a/b); union of two Strutt
    # verdicts
    wing = baseline(cg_offset=0.0, centroid_offset=0.0, bending_modes=1, torsion_modes=1)
    strokes, ratios = np.linspace(0, 180, 61), np.linspace(0, 4, 121)
    exact = single_mode_reduction(wing, "bending").unstable(
        strokes, ratios
    ) | single_mode_reduction(wing, "torsion").unstable(strokes, ratios)
    mesh_strokes, mesh_ratios = np.meshgrid(strokes, ratios)
    values, _ = max_multipliers(PeriodicStiffness(wing, 0.0), mesh_strokes, mesh_ratios)
    numeric = (values > 1 + EPS).reshape(exact.shape)
    away = _boundary_distance_mask(exact, 1)
    assert exact[ratios < 0.5].sum() >= 4  # the thin first torsion tongue (s ~ 1/2.84) is sampled
    assert np.array_equal(numeric[away], exact[away])


@pytest.mark.parametrize("theta", [0.0, 120.0])
@pytest.mark.parametrize("point", [(150.0, 0.85), (170.0, 0.45), (120.0, 2.3)])
def test_undamped_monodromy_is_symplectic(paper_wing, theta, point):
    # Q^T Omega Q = Omega with Omega the mass-weighted symplectic form of (q, q*):
    # Omega = [[0, M], [-M, 0]]; hence det Q = 1 and multipliers in (mu, 1/conj(mu)) pairs
    result = floquet(paper_wing, FlightCondition(point[0], point[1], theta))
    mass = modal_system(paper_wing).mass
    n = mass.shape[0]
    omega = np.block([[np.zeros((n, n)), mass], [-mass, np.zeros((n, n))]])
    q = result.monodromy
    scale = max(1.0, np.abs(q).max() ** 2)
    assert np.abs(q.T @ omega @ q - omega).max() < 1e-11 * scale
    assert np.linalg.det(q) == pytest.approx(1.0, abs=1e-10 * scale)
    mu = result.multipliers
    partners = 1.0 / np.conj(mu)
    assert all(np.min(np.abs(mu - p)) < 1e-8 * max(1.0, abs(p)) for p in partners)


def test_stable_points_sit_on_the_unit_circle_to_round_off(paper_wing):
    # the point of a symplectic integrator: stable multipliers have |mu| = 1 to round-off,
    # not to integration error (RK methods drift by their truncation error)
    result = floquet(
        paper_wing, FlightCondition(90.0, 2.0, 120.0), SolverSettings(steps_per_cycle=2.5)
    )
    assert result.stable
    assert np.abs(np.abs(result.multipliers) - 1.0).max() < 1e-9


@pytest.mark.parametrize("zeta", [0.02, 0.10])
def test_determinant_with_paper_damping(paper_wing, zeta):
    # Liouville: det Q = exp(-trace(2 zeta I) 2 pi) = exp(-2 zeta 2 pi n), n = 3 modes
    wing = replace(paper_wing, damping=ModalDamping(zeta))
    result = floquet(wing, FlightCondition(150.0, 0.85, 120.0))
    assert np.linalg.det(result.monodromy) == pytest.approx(
        math.exp(-2 * zeta * 2 * math.pi * 3), rel=1e-10
    )


def test_matrix_damping_path_reproduces_modal_damping(paper_wing):
    # C-hat = 2 zeta M is the paper's damping written as a matrix: a different kernel path
    # (exact damped drifts, no exponential transform) must give the same multipliers to the
    # splitting error (~1e-9 at these steps)
    zeta = 0.05
    mass = modal_system(paper_wing).mass
    as_matrix = replace(paper_wing, damping=MatrixDamping(tuple(map(tuple, 2 * zeta * mass))))
    as_modal = replace(paper_wing, damping=ModalDamping(zeta))
    condition = FlightCondition(150.0, 0.85, 120.0)
    a, b = floquet(as_matrix, condition), floquet(as_modal, condition)
    assert a.max_multiplier == pytest.approx(b.max_multiplier, rel=1e-7)
    assert np.allclose(a.monodromy, b.monodromy, rtol=1e-6, atol=1e-8 * np.abs(b.monodromy).max())


REFERENCE_CASES = [
    ("baseline", baseline(), FlightCondition(150.0, 0.85, 120.0)),
    ("baseline theta 0", baseline(), FlightCondition(170.0, 0.45, 0.0)),
    ("axis offset (S_e != 0)", baseline(axis_offset=0.3), FlightCondition(140.0, 0.6, 120.0)),
    ("8+8 modes", baseline(bending_modes=8, torsion_modes=8), FlightCondition(120.0, 0.3, 60.0)),
    (
        "rounded square feathering",
        baseline(kinematics=Kinematics(feather=rounded_square_shape(3.0))),
        FlightCondition(130.0, 1.0, 120.0),
    ),
    (
        "flap with 2nd harmonic (2 pi periodic)",
        baseline(kinematics=Kinematics(flap=shape_from_coefficients("flap", cos=[0, 1, 0.2]))),
        FlightCondition(150, 0.9, 90),
    ),
    (
        "paper damping zeta = 0.1",
        baseline(damping=ModalDamping(0.1)),
        FlightCondition(150.0, 0.85, 120.0),
    ),
    (
        "stiffness-like matrix damping",
        baseline(damping=MatrixDamping(((0.001, 0, 0), (0, 0.002, 0.0005), (0, 0.0005, 0.003)))),
        FlightCondition(150.0, 0.85, 120.0),
    ),
]


@pytest.mark.parametrize(
    "_label, wing, condition", REFERENCE_CASES, ids=[c[0] for c in REFERENCE_CASES]
)
def test_against_dop853_reference(_label, wing, condition):
    # DOP853 at rtol = atol = 1e-12 over the full 2 pi in the paper's coordinates: an
    # independent integrator, no symmetry used. Default steps keep max|mu| within 1e-7
    # relative (measured ~1e-9 to 3e-8), far inside epsilon = 1e-5. The entries of Q carry
    # a larger, nearly similarity-shaped error at default steps (~1e-5: the eigenvalues are
    # insensitive to it), so the whole matrix is compared at 8x the default steps, where
    # the 6th-order error falls by 8^6 ~ 3e5.
    result = floquet(wing, condition)
    reference = reference_monodromy(
        PeriodicStiffness(wing, condition.feather_stroke_deg), condition
    )
    expected = np.max(np.abs(np.linalg.eigvals(reference)))
    assert result.max_multiplier == pytest.approx(expected, rel=1e-7)
    refined = floquet(wing, condition, steps=8 * result.steps)
    assert np.abs(refined.monodromy - reference).max() < 1e-8 * np.abs(reference).max()


def test_period_detection():
    # half-wave symmetric shapes -> K is pi-periodic; a 2nd flap harmonic breaks it
    assert PeriodicStiffness(baseline(), 120.0).period == pytest.approx(math.pi)
    kin = Kinematics(flap=shape_from_coefficients("flap", cos=[0, 1, 0.2]))
    assert PeriodicStiffness(baseline(kinematics=kin), 120.0).period == pytest.approx(2 * math.pi)
    assert PeriodicStiffness(baseline(), 0.0).reversible
    assert not PeriodicStiffness(baseline(), 120.0).reversible


def test_reversible_and_batched_paths_agree_with_single_points(paper_wing):
    # the diagram kernel (Theta = 0: half period and the n x n W matrix; Theta != 0: pi period)
    # against floquet() on the full monodromy, at the same step sizes
    strokes = np.array([150.0, 170.0, 120.0, 60.0, 180.0])
    ratios = np.array([0.85, 0.45, 2.3, 0.2, 0.6])
    for theta in (0.0, 120.0):
        values, _ = max_multipliers(PeriodicStiffness(paper_wing, theta), strokes, ratios)
        singles = [
            floquet(paper_wing, FlightCondition(p, s, theta)).max_multiplier
            for p, s in zip(strokes, ratios)
        ]
        assert np.allclose(values, singles, rtol=1e-7)


@pytest.mark.parametrize(
    "damping",
    [ModalDamping(0.0), MatrixDamping(((0.01, 0, 0), (0, 0.02, 0.005), (0, 0.005, 0.03)))],
    ids=["undamped", "matrix damping"],
)
def test_sixth_order_convergence(damping):
    # Blanes-Moan SRKN_11^b is order 6: halving h divides the monodromy error by ~2^6 = 64. With a
    # damping matrix the drift is an exact linear flow and the splitting stays symmetric, so order 6
    # holds too. Observed order from three step counts must lie within 6 +- 0.5.
    wing = baseline(damping=damping)
    condition = FlightCondition(150.0, 0.85, 120.0)
    reference = floquet(wing, condition, steps=800).monodromy
    errors = [
        np.abs(floquet(wing, condition, steps=n).monodromy - reference).max() for n in (20, 40, 80)
    ]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - 6.0) < 0.5), orders


def test_flight_condition_rejects_bad_input():
    from flapwing.modal.definition.errors import ParameterError

    for bad in (
        dict(flap_stroke_deg=-1, cantilever_frequency_ratio=1),
        dict(flap_stroke_deg=360, cantilever_frequency_ratio=1),
        dict(flap_stroke_deg=90, cantilever_frequency_ratio=-0.5),
        dict(flap_stroke_deg=float("nan"), cantilever_frequency_ratio=1),
        dict(flap_stroke_deg=90, cantilever_frequency_ratio=1, feather_stroke_deg=400),
    ):
        with pytest.raises(ParameterError) as info:
            FlightCondition(**bad)
        assert "must" in str(info.value)


@pytest.mark.parametrize(
    "overrides, modes, expected, digits",
    [
        # values of an independent modal code (a separate implementation of Eq. 36 with an
        # explicit integrator), at s = 0.873, Phi = 180 deg, Theta = 0, to the digits it printed
        (dict(cg_offset=0.0, centroid_offset=0.0), (6, 0), 1.3386, 4),
        (dict(centroid_offset=0.0, area_gyration2=0.0), (8, 4), 1.339, 3),
        (dict(area_gyration2=0.0), (4, 2), 1.132, 3),
        (dict(area_gyration2=0.0), (6, 3), 1.113, 3),
        (dict(area_gyration2=0.0), (8, 4), 1.108, 3),
        (dict(area_gyration2=0.0), (12, 6), 1.1048, 4),
        (dict(area_gyration2=0.0), (12, 10), 1.1037, 4),
    ],
)
def test_reproduces_an_independent_modal_code(overrides, modes, expected, digits):
    wing = baseline(bending_modes=modes[0], torsion_modes=modes[1], **overrides)
    value = floquet(wing, FlightCondition(180.0, 0.873, 0.0)).max_multiplier
    assert abs(value - expected) <= 0.5 * 10.0**-digits
