"""Wings in SI units: the conversion to the nondimensional model is exact, and back.

The reference is an independent computation in SI: the Galerkin mass and stiffness matrices
of Eq. (19) integrated over x in metres with the SI distributions (their own Gauss-Legendre
rule, split at the table stations), whose generalised eigenvalues are the nonrotating
natural frequencies in rad/s. The model gets them as s omega sqrt(eig K_omega) (Eqs.
31-36). Both are exact up to quadrature round-off (piecewise-linear tables times smooth
modes, 60 points per segment), so they must agree to 1e-10.
"""

import math

import numpy as np
import pytest
import scipy.linalg
from flapwing.modal.beam.matrices import modal_matrices, modal_system
from flapwing.modal.beam.modes import bending_modes, cantilever_root, torsion_modes
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.medium import AIR, HELIUM, VACUUM, WATER, Medium
from flapwing.modal.definition.wing import baseline
from flapwing.modal.wingfile.config import load_wing, load_wing_file, wing_file_from_mapping
from flapwing.modal.wingfile.physical import PhysicalWing

EXAMPLES = "examples"

TAPERED = dict(
    span_m=0.05,
    chord_m={"xi": [0.0, 0.3, 0.7, 1.0], "values": [0.011, 0.017, 0.014, 0.005]},
    mass_per_length_kg_m={"xi": [0.0, 1.0], "values": [1.4e-3, 0.3e-3]},
    bending_stiffness_n_m2={"xi": [0.0, 0.3, 1.0], "values": [4.0e-5, 1.5e-5, 0.2e-5]},
    torsion_stiffness_n_m2=lambda xi: 6.0e-6 * np.exp(-1.5 * xi),
    flap_frequency_hz=26.0,
    cg_offset=-0.12,
    axis_offset=0.08,
    mass_gyration2={"xi": [0.0, 1.0], "values": [0.06, 0.08]},
    bending_modes=4,
    torsion_modes=3,
)


def _si_rule(breakpoints_m):
    nodes, weights = np.polynomial.legendre.leggauss(60)
    x, w = [], []
    for left, right in zip(breakpoints_m[:-1], breakpoints_m[1:]):
        x.append(0.5 * (left + right) + 0.5 * (right - left) * nodes)
        w.append(0.5 * (right - left) * weights)
    return np.concatenate(x), np.concatenate(w)


def _si_nonrotating_frequencies_hz(physical: PhysicalWing) -> np.ndarray:
    """Eq. (19) at rest in SI: [[A, B], [B^T, C]] and blockdiag(D, E), in kg m^2 and N m."""
    span = physical.span_m
    x, weight = _si_rule(np.array([0.0, 0.3, 0.7, 1.0]) * span)
    xi = x / span
    m = physical.mass_per_length_kg_m(xi)
    chord = physical.chord_m(xi)
    e = physical.cg_offset(xi) * chord
    k_m2 = physical.mass_gyration2(xi) * chord**2
    n_w, n_g = physical.bending_modes, physical.torsion_modes
    # dimensional shapes: w = R chi-hat q (Eq. 24), gamma = chi-hat q (Eq. 26)
    w, w2 = span * bending_modes(n_w, xi), bending_modes(n_w, xi, 2) / span
    g, g1 = torsion_modes(n_g, xi), torsion_modes(n_g, xi, 1) / span

    def gram(density, left, right):
        return (left * (density * weight)) @ right.T

    mass = np.block([[gram(m * k_m2, g, g), gram(m * e, g, w)], [gram(m * e, w, g), gram(m, w, w)]])
    stiffness = scipy.linalg.block_diag(
        gram(physical.torsion_stiffness_n_m2(xi), g1, g1),
        gram(physical.bending_stiffness_n_m2(xi), w2, w2),
    )
    return np.sqrt(scipy.linalg.eigh(stiffness, mass, eigvals_only=True)) / (2 * math.pi)


def test_nonrotating_frequencies_equal_an_independent_si_computation():
    physical = PhysicalWing(**TAPERED)
    model = modal_system(physical.wing())
    s = physical.cantilever_frequency_ratio()
    model_hz = model.nonrotating_frequencies() * s * physical.flap_frequency_hz
    np.testing.assert_allclose(model_hz, _si_nonrotating_frequencies_hz(physical), rtol=1e-10)


def test_uncoupled_first_frequencies_equal_the_si_first_eigenvalues():
    # Eqs. (32-35) in SI: omega_w1^2 = min eig(C^-1 E), omega_gamma1^2 = min eig(A^-1 D).
    physical = PhysicalWing(**TAPERED)
    span, m0 = physical.span_m, physical.root_mass_per_length
    x, weight = _si_rule(np.array([0.0, 0.3, 0.7, 1.0]) * span)
    xi = x / span
    m = physical.mass_per_length_kg_m(xi)
    w, w2 = span * bending_modes(4, xi), bending_modes(4, xi, 2) / span
    mass = (w * m * weight) @ w.T
    stiffness = (w2 * physical.bending_stiffness_n_m2(xi) * weight) @ w2.T
    first = math.sqrt(scipy.linalg.eigh(stiffness, mass, eigvals_only=True)[0])
    assert physical.bending_frequency_hz() == pytest.approx(first / (2 * math.pi), rel=1e-12)
    # and the nondimensional matrices are the SI ones over m_0 R^3 (mass) and EI_0 R (E)
    hat = modal_matrices(physical.wing())
    np.testing.assert_allclose(hat.C, mass / (m0 * span**3), rtol=1e-11)
    ei0 = physical.root_bending_stiffness
    np.testing.assert_allclose(hat.E, stiffness / (ei0 / span), rtol=1e-11, atol=1e-9)


def test_centrifugal_matrix_scales_as_the_mass_matrix():
    # P = int S_x chi' chi' with S_x = int_x^R m x (Eqs. 14, 20) is m_0 R^3 P-hat in SI.
    physical = PhysicalWing(**TAPERED)
    span, m0 = physical.span_m, physical.root_mass_per_length
    x, weight = _si_rule(np.array([0.0, 1.0]) * span)
    xi = x / span
    tail = np.array([_tail_moment(physical, point) for point in x])
    w1 = span * bending_modes(4, xi, 1) / span
    p_si = (w1 * tail * weight) @ w1.T
    np.testing.assert_allclose(modal_matrices(physical.wing()).P, p_si / (m0 * span**3), rtol=1e-9)


def _tail_moment(physical, x0):
    x, weight = _si_rule(np.array([x0, physical.span_m]))
    return float(np.sum(physical.mass_per_length_kg_m(x / physical.span_m) * x * weight))


def test_distributions_are_over_root_values_and_the_chord_over_the_span():
    physical = PhysicalWing(**TAPERED)
    wing = physical.wing()
    xi = np.linspace(0, 1, 11)
    np.testing.assert_allclose(wing.mass(xi), physical.mass_per_length_kg_m(xi) / 1.4e-3, 1e-15)
    np.testing.assert_allclose(wing.chord(xi), physical.chord_m(xi) / 0.05, rtol=1e-15)
    torsion = wing.torsion_stiffness(xi)
    np.testing.assert_allclose(torsion, np.exp(-1.5 * xi), rtol=1e-15)
    assert wing.mass(np.zeros(1))[0] == 1.0
    assert wing.bending_stiffness(np.zeros(1))[0] == 1.0
    assert wing.cg_offset(xi) == pytest.approx(-0.12)  # chords stay chords


def test_table2_physical_example_is_the_baseline():
    # Table 2 at R = 52.2 mm, m' = 0.852 mg/mm, c = R/4: its nondimensional wing is
    # baseline(); the ratio 2.84 comes back from the file's GJ (given to 11 digits).
    wing = load_wing(f"{EXAMPLES}/table2_physical.toml")
    reference = baseline()
    xi = np.linspace(0, 1, 33)
    for name in ("mass", "bending_stiffness", "torsion_stiffness", "cg_offset", "axis_offset"):
        np.testing.assert_array_equal(getattr(wing, name)(xi), getattr(reference, name)(xi))
    np.testing.assert_allclose(wing.chord(xi), 0.25, rtol=1e-15)
    assert wing.torsion_bending_ratio == pytest.approx(2.84, rel=1e-9)
    physical = load_wing_file(f"{EXAMPLES}/table2_physical.toml").physical
    # EI of the file gives the 31 Hz it is derived from (to its 6 digits)
    assert physical.bending_frequency_hz() == pytest.approx(31.0, rel=1e-5)


def test_manduca_example_is_within_the_papers_table_1_range():
    physical = load_wing_file(f"{EXAMPLES}/manduca_sexta.toml").physical
    # the frequencies the file's EI and GJ are derived from, to the digits given
    assert physical.bending_frequency_hz() == pytest.approx(31.0, rel=1e-5)
    assert physical.torsion_frequency_hz() == pytest.approx(88.0, rel=1e-5)
    # Table 1: Manduca sexta, omega_w1/omega = 1.15-1.55, Phi = 115-120 deg
    assert 1.15 <= physical.cantilever_frequency_ratio() <= 1.55
    assert 115.0 <= physical.flap_stroke_deg <= 120.0
    # the measured wing: 774 mm^2 (the chord is area/R to 3 digits), 44.3 mg (0.852 mg/mm
    # is the paper's rounded mean, 0.4 % above 44.3/52.2)
    assert physical.wing_area_m2() == pytest.approx(774e-6, rel=2e-3)
    assert physical.wing_mass_kg() == pytest.approx(44.3e-6, rel=5e-3)


def test_density_and_mass_ratios():
    physical = PhysicalWing(**TAPERED)
    rho_hat = physical.density_ratio(AIR)
    assert rho_hat == pytest.approx(1.225 * 0.05**2 / 1.4e-3, rel=1e-15)
    c_hat0 = 0.011 / 0.05
    # mu = m_0/(pi rho b^2) = 4/(pi rho_hat c_hat^2) at the root (docs/derivations/air.md section 1)
    assert physical.mass_ratio(AIR) == pytest.approx(4 / (math.pi * rho_hat * c_hat0**2), 1e-14)
    assert physical.density_ratio(VACUUM) == 0.0
    assert physical.mass_ratio(VACUUM) is None
    # rho_hat is linear in the density: helium over air is the density ratio
    ratio = physical.density_ratio(HELIUM) / physical.density_ratio(AIR)
    assert ratio == pytest.approx(0.1664 / 1.225, rel=1e-15)
    # and does not depend on the flap frequency (s changes omega, not R or m_0)
    faster = PhysicalWing(**{**TAPERED, "flap_frequency_hz": 52.0})
    assert faster.density_ratio(WATER) == physical.density_ratio(WATER)
    assert faster.cantilever_frequency_ratio() == pytest.approx(
        physical.cantilever_frequency_ratio() / 2, rel=1e-15
    )


def test_reynolds_number_by_hand():
    physical = load_wing_file(f"{EXAMPLES}/manduca_sexta.toml").physical
    tip_speed = 2 * math.radians(120.0) * 25.0 * 0.0522  # 2 Phi f R
    expected = tip_speed * 0.0148 * 1.225 / 1.7894e-5
    assert physical.reynolds_number(AIR, 120.0) == pytest.approx(expected, rel=1e-12)
    assert physical.reynolds_number(VACUUM, 120.0) is None
    inviscid = Medium("inviscid", 1.0, 0.0)
    assert physical.reynolds_number(inviscid, 120.0) is None


def test_si_conversions_round_trip():
    physical = PhysicalWing(**TAPERED)
    omega = 2 * math.pi * 26.0
    assert physical.time_s(2 * math.pi) == pytest.approx(1 / 26.0, rel=1e-15)
    assert physical.frequency_hz(2.0) == pytest.approx(52.0, rel=1e-15)
    assert physical.length_mm(0.5) == pytest.approx(25.0, rel=1e-15)
    # a rigid wing spinning at omega: F = int m' x omega^2 dx; nondimensionally int m-hat xi
    x, weight = _si_rule(np.array([0.0, 0.05]))
    force = float(np.sum(physical.mass_per_length_kg_m(x / 0.05) * x * weight)) * omega**2
    xi, w_hat = _si_rule(np.array([0.0, 1.0]))
    nondimensional = float(np.sum(physical.wing().mass(xi) * xi * w_hat))
    assert physical.force_n(nondimensional) == pytest.approx(force, rel=1e-13)
    moment = float(np.sum(physical.mass_per_length_kg_m(x / 0.05) * x**2 * weight)) * omega**2
    moment_hat = float(np.sum(physical.wing().mass(xi) * xi**2 * w_hat))
    assert physical.moment_n_m(moment_hat) == pytest.approx(moment, rel=1e-13)
    assert physical.load_per_span_n_m(1.0) == pytest.approx(1.4e-3 * omega**2 * 0.05, 1e-15)


def test_without_torsion_modes_the_torsion_frequency_comes_from_one_mode():
    physical = PhysicalWing(**{**TAPERED, "torsion_modes": 0})
    with_torsion = PhysicalWing(**{**TAPERED, "torsion_modes": 1})
    assert physical.torsion_frequency_hz() == pytest.approx(
        with_torsion.torsion_frequency_hz(), rel=1e-14
    )


def test_medium_table_of_a_wing_file():
    document = {
        "physical": {
            key: value
            for key, value in TAPERED.items()
            if not callable(value) and "modes" not in key
        }
        | {"torsion_stiffness_n_m2": 6.0e-6},
        "medium": {"density_kg_m3": 0.1664, "viscosity_pa_s": 1.96e-5},
    }
    wing_file = wing_file_from_mapping(document)
    assert wing_file.medium.density_kg_m3 == 0.1664
    assert wing_file.physical.density_ratio(wing_file.medium) == pytest.approx(
        0.1664 * 0.05**2 / 1.4e-3, rel=1e-15
    )
    assert wing_file_from_mapping({"wing": {}}).medium is None


_GOOD = {
    "span_m": 0.05,
    "chord_m": 0.0125,
    "mass_per_length_kg_m": 1e-3,
    "bending_stiffness_n_m2": 2e-5,
    "torsion_stiffness_n_m2": 4e-6,
    "flap_frequency_hz": 25.0,
}


@pytest.mark.parametrize(
    "change, field, hint",
    [
        ({"span_m": -0.05}, "physical.span_m", "(0, 100]"),
        ({"chord_m": 0.08}, "physical.chord_m (over span_m)", "(0, 1]"),  # chord > span
        ({"bending_stiffness_n_m2": -1e-5}, "physical.bending_stiffness_n_m2", "(0, 1e+12]"),
        ({"mass_per_length_kg_m": {"xi": [0, 1], "values": [1e-3, 0.0]}}, "physical.mass", "(0,"),
        ({"flap_frequency_hz": 0.0}, "physical.flap_frequency_hz", "(0, 10000]"),
        ({"torsion_stiffness_n_m2": 1e11}, "physical.torsion_stiffness_n_m2", "(0, 1000]"),
        ({"spam_m": 1.0}, "physical.spam_m", "unknown key"),
        ({"torsion_bending_ratio": 2.84}, "physical.torsion_bending_ratio", "unknown key"),
        ({"flap_stroke_deg": 400.0}, "physical.flap_stroke_deg", "[0, 360)"),
        ({"body_mass_kg": -1.0}, "physical.body_mass_kg", "(0, 10000]"),
        ({"span_m": "long"}, "physical.span_m", "number"),
    ],
)
def test_bad_physical_input_is_named(change, field, hint):
    with pytest.raises(ParameterError) as error:
        wing_file_from_mapping({"physical": {**_GOOD, **change}})
    assert error.value.field.startswith(field)
    assert hint in str(error.value)


def test_missing_key_and_both_tables_are_refused():
    incomplete = {key: value for key, value in _GOOD.items() if key != "flap_frequency_hz"}
    with pytest.raises(ParameterError, match="physical.flap_frequency_hz"):
        wing_file_from_mapping({"physical": incomplete})
    with pytest.raises(ParameterError, match="not both"):
        wing_file_from_mapping({"physical": _GOOD, "wing": {"chord": 0.25}})


def test_uniform_wing_frequency_is_the_cantilever_formula():
    # omega_w1 = beta_1^2 sqrt(EI/(m R^4)) for a uniform clamped-free beam (Blevins 1979,
    # Formulas for Natural Frequency and Mode Shape, Table 8-1).
    physical = PhysicalWing(**_GOOD)
    expected = cantilever_root(1) ** 2 * math.sqrt(2e-5 / (1e-3 * 0.05**4)) / (2 * math.pi)
    assert physical.bending_frequency_hz() == pytest.approx(expected, rel=1e-12)


def test_table2_physical_function_is_the_example_file():
    from flapwing.modal.wingfile.physical import table2_physical

    from_file = load_wing_file(f"{EXAMPLES}/table2_physical.toml").physical
    built = table2_physical()
    assert built.describe(AIR) == from_file.describe(AIR)
