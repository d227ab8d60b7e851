"""Wing definitions and TOML input: every bad value is named with its allowed range."""

import math

import numpy as np
import pytest
from flapwing.modal.definition.damping import MatrixDamping, ModalDamping
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.kinematics import HARMONIC
from flapwing.modal.definition.wing import baseline
from flapwing.modal.wingfile.config import load_wing, wing_from_mapping

BASELINE_TOML = """
[wing]                        # Table 2 defaults; offsets in chords, + = ahead of the EA
chord = 0.25                  # c/R
cg_offset = -0.10             # e/c
centroid_offset = -0.10       # e_A/c
axis_offset = 0.10            # e_O/c
mass_gyration2 = 0.068        # k_m^2/c^2
area_gyration2 = 0.068        # k_A^2/c^2
torsion_bending_ratio = 2.84  # omega_gamma1/omega_w1
[modes]
bending = 2
torsion = 1
"""


def test_baseline_wing_file_is_the_baseline(tmp_path):
    path = tmp_path / "wing.toml"
    path.write_text(BASELINE_TOML)
    assert load_wing(path).describe() == baseline().describe()


@pytest.mark.parametrize(
    "document, field, hint",
    [
        ({"wing": {"chords": 0.25}}, "wing.chords", "unknown key"),
        ({"wings": {}}, "wings", "unknown key"),
        ({"modes": {"bending": 2, "flap": 1}}, "modes.flap", "unknown key"),
        ({"wing": {"chord": "wide"}}, "wing.chord", "number"),
        ({"wing": {"chord": math.nan}}, "wing.chord", "finite"),
        ({"wing": {"torsion_bending_ratio": math.inf}}, "wing.torsion_bending_ratio", "finite"),
        ({"wing": {"bending_stiffness": -1.0}}, "wing.bending_stiffness", "[0.0001, 10000]"),
        ({"wing": {"torsion_stiffness": 0.0}}, "wing.torsion_stiffness", "[0.0001, 10000]"),
        ({"wing": {"torsion_bending_ratio": -2.84}}, "wing.torsion_bending_ratio", "(0, 1000]"),
        ({"wing": {"cg_offset": 5.0}}, "wing.cg_offset", "[-1, 1]"),  # the CG off the chord
        ({"wing": {"axis_offset": 1e6}}, "wing.axis_offset", "[-1, 1]"),
        ({"wing": {"mass": 1e300}}, "wing.mass", "[0.0001, 10000]"),  # would overflow
        ({"wing": {"mass_gyration2": 0.005}}, "wing.mass_gyration2", "(e/c)^2"),  # k_m^2 < e^2
        ({"modes": {"bending": 2.5}}, "modes.bending", "integer"),
        ({"modes": {"bending": 99}}, "modes.bending", "0..24"),
        ({"modes": {"bending": 0, "torsion": 0}}, "modes", "at least one"),
        ({"damping": {"zeta": -0.1}}, "damping.zeta", "[0, 1)"),
        ({"damping": {"matrix": [[1, 2], [3, 4]]}}, "damping.matrix", "symmetric"),
        (
            {"damping": {"matrix": [[1.0, 0, 0], [0, -1.0, 0], [0, 0, 1.0]]}},
            "damping.matrix",
            "semi-definite",
        ),
        ({"wing": {"chord": {"xi": [0, 0.5], "values": [1, 2]}}}, "wing.chord.xi", "from 0 to 1"),
        ({"kinematics": {"feather": {"square": 3}}}, "kinematics.feather", "must be"),
        ({"kinematics": {"flap": {"samples": [1, 1, 1, 1]}}}, "kinematics.flap", "constant"),
    ],
)
def test_bad_input_is_named(document, field, hint):
    with pytest.raises(ParameterError) as info:
        wing_from_mapping(document)
    assert info.value.field == field
    assert hint in str(info.value)


def test_malformed_toml_and_missing_file(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[wing\nchord = ")
    with pytest.raises(ParameterError, match="not valid TOML"):
        load_wing(path)
    with pytest.raises(ParameterError, match="could not be read"):
        load_wing(tmp_path / "missing.toml")


def test_tables_kinematics_and_damping_load(tmp_path):
    path = tmp_path / "hawkmoth.toml"
    path.write_text("""
[wing]
chord = { xi = [0.0, 0.3, 1.0], values = [0.30, 0.34, 0.12] }
mass = { xi = [0.0, 1.0], values = [1.6, 0.4] }
[modes]
bending = 3
torsion = 2
[kinematics]
feather = { rounded_square = 3.0 }
[damping]
zeta = 0.02
""")
    wing = load_wing(path)
    assert wing.chord(0.3) == pytest.approx(0.34)
    assert wing.kinematics != HARMONIC and wing.damping == ModalDamping(0.02)
    assert wing.mode_count == 5


def test_matrix_damping_size_must_match_modes():
    with pytest.raises(ParameterError, match="3 x 3"):
        baseline(damping=MatrixDamping(((1.0,),)))


def test_callable_that_fails_is_reported():
    with pytest.raises(ParameterError, match="could not be evaluated"):
        baseline(chord=lambda _xi: 1 / 0)


def test_singular_mass_matrix_is_reported():
    # k_m^2 = e^2 exactly with one torsion and one bending mode of the same shape family is
    # allowed by the pointwise check, but modes can still align: Cholesky catches it
    from flapwing.modal.beam.matrices import modal_system

    wing = baseline(mass_gyration2=0.0, cg_offset=0.0)
    with pytest.raises(ParameterError, match="not positive definite"):
        modal_system(wing)


def test_hawkmoth_example_runs_and_matches_reference():
    # the shipped non-uniform example (tables, rounded-square feathering, damping) against DOP853
    from pathlib import Path

    import numpy as np
    from flapwing.modal.definition.conditions import FlightCondition
    from flapwing.modal.floquet import floquet
    from flapwing.modal.solvers.reference import reference_max_multiplier
    from flapwing.modal.solvers.stiffness import PeriodicStiffness

    wing = load_wing(Path(__file__).parent.parent / "examples" / "hawkmoth.toml")
    condition = FlightCondition(120.0, 1.3, 120.0)
    value = floquet(wing, condition).max_multiplier
    reference = reference_max_multiplier(PeriodicStiffness(wing, 120.0), condition)
    assert np.isfinite(value) and value == pytest.approx(reference, rel=1e-7)


def test_exported_joint_damping_of_twelve_bending_modes_is_accepted():
    # validate's damped case exports the chain's stiffness-proportional damping to the modal
    # ladder; at 12 bending modes the last diagonal entry is 4.8e3 (beta (lambda_12 R)^4 s^2),
    # which an earlier entry bound of 1e3 refused with exit 2 in the full validation
    from dataclasses import replace

    from flapwing.mjcf.chain.damping import damping_ratio_to_beta, equivalent_modal_damping

    wing = baseline(bending_modes=12, torsion_modes=0)
    damping = equivalent_modal_damping(wing, 0.873, damping_ratio_to_beta(0.02, 0.873))
    assert np.abs(damping.as_array()).max() > 1e3
    assert replace(wing, damping=damping).damping is damping


def test_chain_limit_is_the_section_rigid_beam_like_with_like():
    # The chain's sections have no trapeze term and carry the tension through each segment's
    # mass centre, and its hinges give the section-rigid lag (docs/derivations/model.md,
    # section 5; docs/derivations/lag_kinematics.md): k_A = 0, e_A = e, section lag; the
    # rest of the wing, its modes included, as it was. For the baseline (e_A = e already) it
    # is the paper check's "section" model.
    from dataclasses import replace

    wing = replace(baseline(bending_modes=6, torsion_modes=4), centroid_offset=0.05)
    limit = wing.chain_limit()
    described = limit.describe()
    assert described["area_gyration2"] == 0.0 and described["lag_kinematics"] == "section"
    assert described["centroid_offset"] == wing.describe()["cg_offset"]
    assert replace(limit, area_gyration2=wing.area_gyration2, centroid_offset=0.05,
                   lag_kinematics=wing.lag_kinematics) == wing  # fmt: skip
    like = baseline(area_gyration2=0.0, lag_kinematics="section")
    assert baseline().chain_limit().describe() == like.describe()
