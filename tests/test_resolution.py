"""Single points say what the diagrams say: refinement, the resolved flag, strict JSON.

The rule (modal.solvers.resolution): max|mu| above RESOLVED_MAX_MULTIPLIER = 100 is not a number of
the wing (it grows with the mode count and with N: docs/derivations/where_the_paper_is_wrong.md,
section 2),
and a refinement that stopped at its cap is not converged. Diagrams carry the mask
``resolved``, single points ``"resolved"`` and ``"unresolved_reasons"``.
"""

import importlib
import json

import numpy as np
import pytest
from flapwing.mjcf.chain.model import build_chain
from flapwing.mjcf.linear import continuous
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.wing import baseline
from flapwing.modal.diagram import compute_diagram
from flapwing.modal.floquet import floquet
from flapwing.modal.response import tip_response
from flapwing.modal.solvers.resolution import (
    BELOW_BASIS_REACH,
    GROWTH_ABOVE_LIMIT,
    REFINEMENT_NOT_CONVERGED,
    RESOLVED_MAX_MULTIPLIER,
    point_resolution,
    resolved_values,
)
from flapwing.validation.cli import main

floquet_module = importlib.import_module("flapwing.modal.floquet")  # the package re-exports floquet
# the soft point of section-rigid feathering: max|mu| 4.5e19 (8 + 4 modes), 4.8e69 (12 + 10),
# 9.5e182 (24 + 24), growing without bound in modes
SOFT = FlightCondition(150.0, 0.01, 120.0)
SECTION_12_10 = baseline(bending_modes=12, torsion_modes=10, lag_kinematics="section")


def test_resolution_rule():
    assert point_resolution(RESOLVED_MAX_MULTIPLIER).resolved  # the limit itself is resolved
    above = point_resolution(100.01, REFINEMENT_NOT_CONVERGED)
    assert above.reasons == (GROWTH_ABOVE_LIMIT, REFINEMENT_NOT_CONVERGED)
    assert above.to_dict() == {
        "resolved": False,
        "unresolved_reasons": [GROWTH_ABOVE_LIMIT, REFINEMENT_NOT_CONVERGED],
    }
    assert "NOT RESOLVED: growth_above_limit" in above.note() and point_resolution(2.0).note() == ""
    with pytest.raises(ValueError, match="unknown resolution reason"):
        point_resolution(2.0, "bad luck")
    mask = resolved_values(np.array([1.0, 50.0, 150.0, 50.0]), np.array([10, 20, 40, -4096]))
    np.testing.assert_array_equal(mask, [True, True, False, False])  # negated steps: capped


def test_strongly_unstable_modal_point_is_refined_and_not_resolved():
    # the splitting's a-priori rule (160 steps over pi) is 3.8e-6 off at max|mu| = 4.8e69
    # against 2560 steps (order 6: 320 steps 5.9e-8, 640 steps 9e-10, measured); the single
    # point doubles to 320, where two values agree to 1e-5 (PeriodicStiffness.refine_tolerance)
    result = floquet(SECTION_12_10, SOFT)
    refinement = result.extra["step_refinement"]
    assert refinement["rule_steps"] == 160 and result.steps == 320 and refinement["converged"]
    assert refinement["relative_change"] <= 1e-5
    reference = floquet(SECTION_12_10, SOFT, steps=2560).max_multiplier
    assert result.max_multiplier == pytest.approx(reference, rel=2e-7)
    rule = floquet(SECTION_12_10, SOFT, steps=160).max_multiplier
    assert abs(rule / reference - 1.0) > 1e-6  # so the refinement did change the value
    assert result.resolution.reasons == (GROWTH_ABOVE_LIMIT,)


def test_a_point_below_the_refinement_threshold_is_unchanged():
    # max|mu| = 8.14 (Phi = 150, s = 0.85, Theta = 120, 2 + 1 modes): the rule's steps, bit for
    # bit the explicit computation at those steps, and resolved
    condition = FlightCondition(150.0, 0.85, 120.0)
    result = floquet(baseline(), condition)
    assert result.steps == result.extra["step_refinement"]["rule_steps"] == 20
    assert result.max_multiplier == floquet(baseline(), condition, steps=20).max_multiplier
    assert result.resolution.resolved and result.to_dict()["resolved"] is True


def test_a_time_response_says_whether_its_growth_is_resolved():
    # the response's metadata carries the same flag: 8 + 4 section-rigid modes at Phi = 150,
    # s = 0.3, Theta = 120 grow 1.0e11 per period (above the limit); 2 + 1 at s = 0.85, 8.14
    wing = baseline(bending_modes=8, torsion_modes=4, lag_kinematics="section")
    soft = tip_response(wing, FlightCondition(150.0, 0.3, 120.0), "bending", 0.01, 1)
    assert soft.metadata["max_multiplier"] > 1e10
    assert soft.metadata["unresolved_reasons"] == [GROWTH_ABOVE_LIMIT]
    plain = tip_response(baseline(), FlightCondition(150.0, 0.85, 120.0), "bending", 0.01, 1)
    assert plain.metadata["resolved"] is True and plain.metadata["unresolved_reasons"] == []


def test_a_refinement_at_its_cap_is_marked(monkeypatch):
    monkeypatch.setattr(floquet_module, "MAX_STEPS", 200)  # the rule's 160 cannot double
    result = floquet(SECTION_12_10, SOFT)
    assert result.steps == 160 and not result.extra["step_refinement"]["converged"]
    assert result.resolution.reasons == (GROWTH_ABOVE_LIMIT, REFINEMENT_NOT_CONVERGED)


def test_floquet_json_is_strict_where_the_determinant_overflows(capsys):
    # det Q overflows a double at 12 + 10 modes (|det| ~ 1e2397 in round-off): null, with
    # log10 |det Q| beside it; before, json.dumps refused inf and the command exited 1
    argv = ["floquet", "--phi", "150", "--ratio", "0.01", "--theta", "120", "--modes", "12,10"]
    assert main([*argv, "--lag-kinematics", "section", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["determinant"] is None and np.isfinite(record["log10_abs_determinant"])
    assert record["resolved"] is False and record["unresolved_reasons"] == [GROWTH_ABOVE_LIMIT]
    assert main([*argv, "--lag-kinematics", "section"]) == 0
    assert "NOT RESOLVED: growth_above_limit" in capsys.readouterr().out
    # an undamped resolved point: det Q = 1 (docs/derivations/model.md) to round-off, both
    # representations
    assert main(["floquet", "--phi", "150", "--ratio", "0.85", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["determinant"] == pytest.approx(1.0, abs=1e-10) and record["resolved"] is True
    assert abs(record["log10_abs_determinant"]) < 1e-10


def test_an_overflowing_modal_map_is_a_divergence(tmp_path, monkeypatch, capsys):
    # a wing with the feathering axis on the chord's edge, 24 + 24 section-rigid modes, Phi =
    # 359, s = 0.003, Theta = 300: the one-period map overflows float64. Before, eigvals of an
    # infinite matrix ended in exit 1 ("Array must not contain infs or NaNs")
    (tmp_path / "w.toml").write_text(
        "[wing]\naxis_offset = 1.0\ncg_offset = -0.9\nmass_gyration2 = 0.9\n"
    )
    monkeypatch.chdir(tmp_path)
    argv = ["floquet", "--phi", "359", "--ratio", "0.003", "--theta", "300", "--modes", "24,24"]
    assert main([*argv, "--lag-kinematics", "section", "--wing", "w.toml"]) == 3
    err = capsys.readouterr().err
    assert err.startswith("flapwing: diverged:") and "overflowed float64" in err


def test_modal_diagram_marks_unresolved_growth():
    # section-rigid feathering at 8 + 4 modes: low s is far above 100, s >= 1 mostly resolved
    strokes, ratios = np.linspace(60.0, 180.0, 5), np.array([0.01, 0.3, 1.0, 2.0])
    wing = baseline(bending_modes=8, torsion_modes=4, lag_kinematics="section")
    diagram = compute_diagram(wing, 120.0, strokes, ratios)
    resolved = diagram.arrays["resolved"]
    np.testing.assert_array_equal(
        resolved, (diagram.max_multiplier <= 100.0) & (np.asarray(diagram.steps) >= 0)
    )
    assert not resolved[0].any() and resolved[-1].all()
    assert diagram.metadata["resolved_fraction"] == pytest.approx(resolved.mean())


# --- the chain's single points (mjcf.estimators) ------------------------------------------
FEATHERING = FlightCondition(150.0, 0.85, 120.0)


def test_continuous_magnus_steps_double_until_two_values_agree(monkeypatch):
    # from 16 first steps (N = 6, the feathering point): 32, 64, 128, where 64 and 128 agree
    # to 7.7e-5 < 1e-3 (MAGNUS_REFINE_TOLERANCE); the kept 128-step value is the default's
    # bit for bit and within 7.2e-6 of 2048 steps (measured; 256 steps are 4.5e-7 from those),
    # inside 3 times its Richardson estimate change / 15 = 5.1e-6 (the slack of
    # tests/test_mjcf_continuous.py)
    chain = build_chain(baseline(), 6, FEATHERING.cantilever_frequency_ratio)
    system, kinematics = continuous.identify(chain), baseline().kinematics

    def run(first):
        return continuous.continuous_monodromy(chain, FEATHERING, kinematics, first, system)

    refined = run(16)
    extra = refined.extra
    assert extra["magnus_first_steps"] == 16 and extra["magnus_steps"] == 128
    assert extra["magnus_converged"] and extra["magnus_relative_change"] <= 1e-3
    assert extra["magnus_relative_error"] == pytest.approx(extra["magnus_relative_change"] / 15)
    error = abs(refined.max_multiplier / run(256).max_multiplier - 1.0)
    assert error < 3 * extra["magnus_relative_error"]
    assert refined.max_multiplier == run(128).max_multiplier and refined.resolution.resolved
    monkeypatch.setattr(continuous, "MAGNUS_STEP_CAP", 32)  # stops at 32, 3.9e-2 apart
    capped = run(16)
    assert capped.extra["magnus_steps"] == 32 and not capped.extra["magnus_converged"]
    assert capped.resolution.reasons == (REFINEMENT_NOT_CONVERGED,)


def test_soft_wing_chain_point_says_not_resolved(capsys):
    # Table 2 at Phi = 60 deg, s = 0.01, N = 10: max|mu| = 4.5e4 (4.7e8 at N = 20, 1.9e14 at
    # N = 40; docs/results/reliability.md), above the limit. The error is relative: 2.2e-6 (the
    # absolute 0.10 read like garbage)
    assert main(["mujoco", "--phi", "60", "--ratio", "0.01", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["max_multiplier"] == pytest.approx(45325.9, rel=1e-5)
    assert record["resolved"] is False and record["unresolved_reasons"] == [GROWTH_ABOVE_LIMIT]
    assert record["magnus_relative_error"] < 1e-5 and "magnus_error" not in record
    assert main(["mujoco", "--phi", "60", "--ratio", "0.01"]) == 0
    assert "NOT RESOLVED: growth_above_limit" in capsys.readouterr().out


def test_reduced_chain_point_carries_the_diagram_flags(capsys):
    # N = 40, s = 0.01: max|mu| = 3.2e243, and the 38-coordinate basis leaves out omega_17 =
    # 63.4 s = 0.634 flap frequencies, within BASIS_REACH = 10: both of the chain diagram's
    # reasons (before: printed with no flag, where the continuous map overflows, exit 3)
    argv = ["mujoco", "--method", "reduced", "--phi", "150", "--ratio", "0.01", "--theta", "120"]
    assert main([*argv, "--segments", "40", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["unresolved_reasons"] == [GROWTH_ABOVE_LIMIT, BELOW_BASIS_REACH]
    assert record["lowest_truncated_frequency"] == pytest.approx(0.6344, abs=1e-3)
    assert record["refinement_converged"] is True
