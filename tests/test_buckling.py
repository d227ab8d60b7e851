"""Lateral-torsional buckling: the textbook anchor of the section-rigid lag term Y'' = -gamma w''.

Reference values: Timoshenko & Gere (Theory of Elastic Stability, cantilever with the load
through the shear centre) give 4.013 (tip load, P R^2 / sqrt(EI GJ)) and 12.85 (uniform,
q R^3 / sqrt(EI GJ)) to four figures; the shooting solution of gamma'' + (M^2 / EI GJ) gamma
= 0 gives 4.012599, 12.853763 and, for f = lambda x, 16.739864 (docs/derivations/buckling.md).
"""

import json
import math
from dataclasses import replace

import mujoco
import numpy as np
import pytest
from flapwing.mjcf.chain.model import build_chain
from flapwing.mjcf.linear.buckling import chain_critical_load, load_points, load_stiffness
from flapwing.modal.beam.buckling import (
    TEXTBOOK,
    coefficient_by_modes,
    critical_load,
    euler_load_critical,
    load_coupling,
    load_moment,
    shooting_critical_load,
)
from flapwing.modal.beam.quadrature import span_quadrature
from flapwing.modal.beam.section_lag import section_lag_couplings
from flapwing.modal.definition.wing import baseline
from flapwing.validation.cli import main
from flapwing.validation.crosscheck.buckling import extrapolate

SECTION = baseline(lag_kinematics="section", bending_modes=12, torsion_modes=12)
# a tapered spar (EI to 0.3, GJ to 0.5 at the tip): the non-uniform distributions path
TAPERED = baseline(
    lag_kinematics="section",
    bending_stiffness={"xi": [0.0, 1.0], "values": [1.0, 0.3]},
    torsion_stiffness={"xi": [0.0, 1.0], "values": [1.0, 0.5]},
    bending_modes=16,
    torsion_modes=16,
)
QUICK = (10, 20, 40)  # the quick validation ladder
LOADS = ["tip", "uniform", "linear"]


def _chain_limit(wing, load, segments=QUICK, hinge_order="bend-twist"):
    values = [chain_critical_load(wing, load, n, hinge_order).coefficient for n in segments]
    return extrapolate(values), values


def test_load_moment_is_the_tail_moment_and_the_linear_one_is_section_lags_W():
    # M(x) = int_x^1 f(x1) (x1 - x) dx1 (the closed forms against quadrature, to round-off),
    # and for f = x it is the W weight of modal.beam.section_lag on a uniform wing (m = 1): the
    # buckling coupling of the linear load IS the a_z coupling G[W] of the feathering case
    rule = span_quadrature()
    xi = rule.nodes
    for load, f in (("uniform", lambda x: np.ones_like(x)), ("linear", lambda x: x)):
        tail = rule.tail_integral(lambda x, f=f: f(x) * x) - xi * rule.tail_integral(f)
        assert np.allclose(load_moment(load, xi), tail, atol=1e-14)
    assert np.allclose(
        load_coupling(SECTION, "linear"), section_lag_couplings(SECTION)["W"], atol=1e-13
    )


def test_modal_coefficients_meet_the_textbook_at_12_plus_12_modes():
    # 0.5 % is the tolerance asked of the modal model; measured at 12 + 12 modes: 4.012726
    # (-0.007 %) and 12.853885 (+0.030 %), i.e. within the textbook's four-figure rounding
    for load in ("tip", "uniform"):
        value = critical_load(SECTION, load).coefficient
        assert value == pytest.approx(TEXTBOOK[load], rel=5e-3)


def test_modal_ritz_values_fall_monotonically_to_the_shooting_solution():
    # 1/lambda_cr is the maximum of a Rayleigh quotient over the mode space, so adding modes
    # can only lower lambda_cr; at 24 + 24 modes the Ritz values sit within 4e-6 of the
    # exact ODE values (measured +4.0e-6 tip, +2.5e-7 uniform, +1.0e-7 linear): 1e-5
    ladder = [(n, n) for n in (2, 4, 8, 12, 16, 24)]
    for load in ("tip", "uniform", "linear"):
        values = list(coefficient_by_modes(SECTION, load, ladder).values())
        assert all(a > b for a, b in zip(values, values[1:]))
        assert values[-1] == pytest.approx(shooting_critical_load(SECTION, load), rel=1e-5)
    # the shooting values against the textbook's four figures (4.012599, 12.853763)
    assert shooting_critical_load(SECTION, "tip") == pytest.approx(4.013, abs=5e-4)
    assert shooting_critical_load(SECTION, "uniform") == pytest.approx(12.85, abs=5e-3)


def test_tapered_wing_modal_against_shooting_and_chain():
    # non-uniform EI, GJ: the modal (16 + 16) and shooting values agree to 1e-4 (measured
    # 4.4e-5 tip, 9e-7 linear); the chain on the quick ladder within 1 % (+0.09 %, +0.17 %)
    for load in ("tip", "linear"):
        exact = shooting_critical_load(TAPERED, load)
        assert critical_load(TAPERED, load).coefficient == pytest.approx(exact, rel=1e-4)
        fit, _ = _chain_limit(TAPERED, load)
        assert fit.limit == pytest.approx(exact, rel=1e-2)


def test_the_papers_kinematics_do_not_buckle():
    # v = 0 in the feather frame: the EA has no in-plane displacement, the load's coupling
    # is identically zero, every eigenvalue of the load term is 0: no finite critical load
    paper = baseline(lag_kinematics="paper", bending_modes=12, torsion_modes=12)
    for load in ("tip", "uniform", "linear"):
        result = critical_load(paper, load)
        assert not load_coupling(paper, load).any()
        assert result.coefficient is None and result.largest_load_eigenvalue == 0.0
    # the Table 2 wing under the frame's a_z itself (the load at the CG, e = -0.1c): the
    # paper's model first fails at |coefficient| 57.2 (a torsional divergence through the
    # CG offset, F of Eq. 20; the other sign 7005), the section-rigid beam at 15.2 and 18.2
    # (16.74 split by the offset): more than three times higher with the paper's kinematics
    paper_az = euler_load_critical(baseline(bending_modes=12, torsion_modes=10))
    section_az = euler_load_critical(
        baseline(bending_modes=12, torsion_modes=10, lag_kinematics="section")
    )
    # regression values, not independent references: euler_load_critical of these two wings
    # (12 + 10 modes) as computed when this test was written and quoted in
    # docs/derivations/buckling.md, section 4 (-57.2 / +7005, -15.21 / +18.23). No textbook
    # value exists for this load, and the chain's L_z meets the section-rigid one only at first
    # order in N, far from 1e-4; the claim tested is the ratio below
    assert paper_az["negative"] == pytest.approx(-57.2285, rel=1e-4)
    assert section_az["negative"] == pytest.approx(-15.2114, rel=1e-4)
    assert section_az["positive"] == pytest.approx(18.2300, rel=1e-4)
    assert min(abs(v) for v in paper_az.values()) > 3 * min(abs(v) for v in section_az.values())


def test_chain_load_stiffness_is_the_hessian_of_the_load_potential():
    # independent of mj_applyFT: second differences of V = -sum F . r at the load points,
    # from body poses alone (h = 1e-4: truncation ~h^2, round-off ~eps/h^2; measured 4e-9,
    # asserted 1e-7);
    # the load is conservative (symmetric) and works only through bend x twist products
    chain = build_chain(baseline(), 4, 1.0)
    model, data = chain.model, mujoco.MjData(chain.model)
    points = load_points(chain, "linear")
    elastic = chain.elastic_dofs

    def potential(q):
        data.qpos[:] = 0.0
        data.qpos[elastic] = q
        mujoco.mj_kinematics(model, data)
        return -sum(
            p.resultant * (data.xpos[p.body] + data.xmat[p.body].reshape(3, 3)[:, 0] * p.offset)[1]
            for p in points
        )

    h, n = 1e-4, elastic.size
    hessian = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            steps = [
                np.eye(n)[i] * si * h + np.eye(n)[j] * sj * h for si in (1, -1) for sj in (1, -1)
            ]
            v = [potential(s) for s in steps]
            hessian[i, j] = (v[0] - v[1] - v[2] + v[3]) / (4 * h * h)
    stiffness = load_stiffness(chain, "linear")
    assert np.abs(stiffness - hessian).max() < 1e-7 * np.abs(stiffness).max()
    assert np.abs(stiffness - stiffness.T).max() < 1e-12 * np.abs(stiffness).max()
    half = n // 2  # bending dofs, then torsion
    assert not stiffness[:half, :half].any() and not stiffness[half:, half:].any()


def test_chain_meets_the_textbook_on_the_quick_ladder():
    # N = 10, 20, 40 and one Richardson step with the observed order (1.05, 1.07): the chain
    # converges at first order, so the step leaves the O(N^-2) term, measured +0.10 % (tip)
    # and +0.27 % (uniform) against the textbook: 1 % holds with a margin of 4 (the full
    # 20/40/80 ladder, test below, gives +0.02 %, +0.09 %)
    for load in ("tip", "uniform"):
        fit, values = _chain_limit(baseline(), load)
        assert all(a > b for a, b in zip(values, values[1:]))  # from above, monotone
        assert 0.9 < fit.order < 1.2 and fit.observed
        assert fit.limit == pytest.approx(TEXTBOOK[load], rel=1e-2)


def test_linear_load_modal_and_chain_agree():
    # no textbook value: modal 16.739927 (12 + 12) against the chain's quick-ladder limit
    # 16.773053 (+0.20 %) within the chain's 1 %; the two hinge orders bracket the limit
    # from opposite sides (bend-twist 17.907 above, twist-bend 15.645 below at N = 20)
    modal = critical_load(SECTION, "linear").coefficient
    fit, _ = _chain_limit(baseline(), "linear")
    assert fit.limit == pytest.approx(modal, rel=1e-2)
    above = chain_critical_load(baseline(), "linear", 20, "bend-twist").coefficient
    below = chain_critical_load(baseline(), "linear", 20, "twist-bend").coefficient
    assert below < modal < above


@pytest.mark.slow
def test_chain_full_ladder_is_within_a_fifth_of_a_percent():
    # N = 20, 40, 80: measured +0.030 % (tip) and +0.058 % (uniform) against the shooting
    # values, +0.050 % (linear) against the modal one; 0.2 % leaves a margin of 3
    for load in ("tip", "uniform", "linear"):
        fit, _ = _chain_limit(baseline(), load, (20, 40, 80))
        assert fit.limit == pytest.approx(shooting_critical_load(SECTION, load), rel=2e-3)


def test_cli_json_modal_and_chain(capsys):
    assert main(["buckling", "--load", "tip", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["coefficient"] == pytest.approx(4.013, rel=5e-3)  # 4.012726, 12 + 12
    assert record["inputs"]["wing"]["lag_kinematics"] == "section"
    assert main(["buckling", "--load", "uniform", "--lag-kinematics", "paper", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["coefficient"] is None  # no finite load
    argv = ["buckling", "--load", "uniform", "--model", "chain", "--segments", "10,20", "--json"]
    assert main(argv) == 0
    record = json.loads(capsys.readouterr().out)
    assert list(record["by_segments"]) == ["10", "20"] and record["order"] == 1.0  # assumed
    first, second = record["by_segments"].values()
    assert record["coefficient"] == pytest.approx(2 * second - first)  # one first-order step
    assert not math.isnan(record["coefficient"])


@pytest.mark.parametrize(
    "argv, names",
    [
        (["--load", "tip", "--model", "chain", "--segments", "10,30"], "--segments"),
        (["--load", "tip", "--model", "chain", "--modes", "4,4"], "--modes"),
        (["--load", "tip", "--modes", "4,0"], "--modes"),
    ],
)
def test_cli_bad_input_is_one_line_exit_2(capsys, argv, names):
    assert main(["buckling", *argv]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and names in lines[0] and captured.out == ""


def test_validate_lateral_buckling_case(tmp_path, capsys):
    # the case through `flapwing validate` (quick ladder, the resumable sweep): passes, and
    # a rerun finds all nine chain values (3 loads x 3 N) in the store
    argv = ["validate", "--case", "lateral-buckling", "--quick", "--quiet", "--out", str(tmp_path)]
    assert main(argv) == 0
    assert "passed (1 of 1 asserted cases)" in capsys.readouterr().out
    report = json.loads((tmp_path / "report.json").read_text())
    (case,) = report["buckling"]
    assert case["passed"] and [load["load"] for load in case["loads"]] == LOADS
    assert all(load["paper_kinematics"] is None for load in case["loads"])
    markdown = (tmp_path / "report.md").read_text()
    assert "## lateral-buckling" in markdown and "DISAGREES" not in markdown
    assert len((tmp_path / "points.jsonl").read_text().splitlines()) == 9
    assert main(argv) == 0
    assert len((tmp_path / "points.jsonl").read_text().splitlines()) == 9  # nothing recomputed


def test_textbook_value_only_for_a_uniform_beam():
    # uniform EI-hat = 2, GJ-hat = 8: the coefficient over sqrt(EI_0 GJ_0) is the textbook's
    # times sqrt(2 x 8) = 4, and the modal value follows it (12 + 12 modes, 0.5 %); a
    # tapered spar, and the linear load, have no textbook value
    from flapwing.modal.beam.buckling import textbook_value

    scaled = replace(SECTION, bending_stiffness=2.0, torsion_stiffness=8.0)
    assert textbook_value(scaled, "tip") == pytest.approx(4 * 4.013)
    assert critical_load(scaled, "tip").coefficient == pytest.approx(4 * 4.013, rel=5e-3)
    assert textbook_value(TAPERED, "tip") is None and textbook_value(SECTION, "linear") is None
