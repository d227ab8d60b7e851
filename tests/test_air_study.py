"""The air study (validation.paper.air): families, margins, the mass-ratio axis and the command.

Its bad inputs (exit 2, one line) are classes of tests/bad_inputs.py.
"""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from flapwing.modal.air.stiffness import AirCondition
from flapwing.modal.definition.medium import AIR, HELIUM, WATER
from flapwing.modal.diagram import StabilityDiagram, compute_diagram, paper_axes
from flapwing.validation.paper.air import families, margins, mass_ratio
from flapwing.validation.paper.air.wings import WINGS

TABLE2 = WINGS["table2"]
MANDUCA = WINGS["manduca"]


def _vacuum(modes, theta, grid=13):
    wing = TABLE2.modal_wing(modes)
    strokes, ratios = paper_axes(grid)
    return wing, compute_diagram(wing, theta, strokes, ratios)


@pytest.mark.parametrize(
    ("modes", "theta", "family"),
    [((1, 0), 120.0, "bending"), ((0, 1), 0.0, "torsion"), ((0, 1), 120.0, "torsion")],
)
def test_a_single_family_wing_has_only_tongues_of_its_family(modes, theta, family):
    # with no torsion (bending) modes the torsion share of every Floquet vector is exactly
    # 0 (1), below 0.2 (above 0.8): every tongue is of the one family the wing has
    wing, vacuum = _vacuum(modes, theta)
    tongues = families.vacuum_tongues(wing, theta, vacuum, {"vacuum": vacuum})
    assert tongues, "the mesh crosses the paper's low-s tongues"
    assert {t.family for t in tongues} == {family}
    assert sum(t.points for t in tongues) == int(vacuum.unstable.sum())
    assert all(t.surviving["vacuum"] == 1.0 for t in tongues)  # a diagram keeps itself


def test_family_summary_shares_add_up_and_a_stable_medium_leaves_nothing():
    wing, vacuum = _vacuum((2, 1), 120.0, grid=11)
    stable = StabilityDiagram(
        flap_strokes_deg=vacuum.flap_strokes_deg,
        ratios=vacuum.ratios,
        max_multiplier=np.ones_like(vacuum.max_multiplier),
        steps=vacuum.steps,
    )
    media = {"vacuum": vacuum, "stable": stable}
    tongues = families.vacuum_tongues(wing, 120.0, vacuum, media)
    summary = families.family_summary(tongues, vacuum, media)
    shares = summary.families.values()
    assert sum(f.vacuum_fraction for f in shares) == pytest.approx(vacuum.unstable.mean())
    assert sum(f.tongues for f in shares) == len(tongues)
    for share in shares:
        if share.tongues:
            assert share.surviving == {"vacuum": 1.0, "stable": 0.0}
        else:
            assert share.surviving == {"vacuum": None, "stable": None}
    assert summary.outside_vacuum_tongues == {"vacuum": 0.0, "stable": 0.0}


def test_nearest_unstable_on_a_line_with_a_known_answer():
    axis = np.linspace(0.0, 4.0, 41)  # step 0.1
    unstable = (np.abs(axis - 0.5) < 0.15) | (axis > 3.05)  # [0.4, 0.6] and [3.1, 4]
    margin = margins.nearest_unstable(axis, unstable, 1.2)
    assert margin.below == pytest.approx(0.6) and margin.above == pytest.approx(1.9)
    assert margin.unstable_at is False and margin.resolution == pytest.approx(0.1)
    inside = margins.nearest_unstable(axis, unstable, 0.5)
    assert (inside.below, inside.above, inside.unstable_at) == (0.0, 0.0, True)
    none = margins.nearest_unstable(axis, np.zeros_like(unstable), 1.2)
    assert none.below is None and none.above is None


def test_modal_margins_follow_the_diagram_lines_through_the_point():
    # the margins are the distances on compute_diagram's own lines: rebuild them by hand
    settings = margins.MarginSettings(ratio_points=41, stroke_points=37, modes=(1, 1))
    point = margins.OperatingPoint(flap_stroke_deg=120.0, feather_stroke_deg=0.0, ratio=1.2)
    result = margins.modal_lines(MANDUCA, point, settings)
    wing = MANDUCA.modal_wing((1, 1))
    ratios = np.linspace(0.0, 4.0, 41)
    for name, air in (("vacuum", None), ("air", MANDUCA.air(AIR))):
        line = compute_diagram(wing, 0.0, [120.0], ratios, air=air).unstable[:, 0]
        expected = margins.nearest_unstable(ratios, line, 1.2)
        assert result[name].ratio == expected
        assert result[name].max_multiplier > 0.0


def test_stroke_averaged_damping_agrees_between_the_two_models():
    # independent models of the same loads: the modal strip loads (modal.air.aero_matrices) and
    # the chain's plates (mjcf.air.continuous) at N = 8; first bending and first torsion, 2 %
    # (the chain's discretisation at N = 8 moves the still-air frequencies by < 0.3 %)
    point = margins.OperatingPoint.of(MANDUCA)
    settings = margins.MarginSettings(modes=(2, 1), reported_modes=2)
    modal = margins.modal_damping_ratios(MANDUCA, point, settings)
    chain = margins.chain_damping_ratios(MANDUCA, point, 8, 2)
    assert [m.family for m in modal] == [c.family for c in chain] == ["bending", "torsion"]
    for m, c in zip(modal, chain):
        assert m.damping_ratio > 0.0
        assert c.damping_ratio == pytest.approx(m.damping_ratio, rel=0.02)
        assert c.frequency_hz == pytest.approx(m.frequency_hz, rel=0.005)


def test_mass_ratio_and_density_ratio_are_the_same_number_both_ways():
    # mu = 4/(pi rho-hat c-hat_0^2) (docs/derivations/air.md section 1.2) against
    # PhysicalWing.mass_ratio's m_0/(pi rho b_0^2) in SI
    for wing in (TABLE2, MANDUCA):
        for medium in (AIR, HELIUM, WATER):
            mu = wing.physical.mass_ratio(medium)
            assert mass_ratio.density_ratio(wing, mu) == pytest.approx(
                wing.physical.density_ratio(medium), rel=1e-12
            )


def test_mass_ratio_axis_ends_and_its_vacuum_limit_is_the_vacuum_diagram_to_the_bit(tmp_path):
    settings = mass_ratio.MassRatioSettings(ratios=9, mass_ratios=3, modes=(1, 1))
    ratios, mus = settings.axes()
    assert (ratios[0], ratios[-1]) == (0.0, 4.0)
    assert mus[0] == pytest.approx(mass_ratio.MU_RANGE[0], rel=1e-14)
    assert mus[-1] == pytest.approx(mass_ratio.MU_RANGE[1], rel=1e-14)
    record = mass_ratio.modal_mass_ratio_diagram(TABLE2, settings, tmp_path / "m.npz")
    wing = TABLE2.modal_wing((1, 1))
    vacuum = compute_diagram(wing, 120.0, [120.0], ratios).max_multiplier[:, 0]
    assert np.array_equal(record.vacuum, vacuum)
    # rho-hat -> 0 (mu -> infinity) is the vacuum path itself, bit for bit
    limit = mass_ratio.density_ratio(TABLE2, math.inf)
    assert limit == 0.0
    at_limit = compute_diagram(wing, 120.0, [120.0], ratios, air=AirCondition(limit))
    assert np.array_equal(at_limit.max_multiplier[:, 0], vacuum)
    # and the air terms vanish continuously: mu = 1e10 is vacuum to 1e-6
    far = compute_diagram(
        wing, 120.0, [120.0], ratios, air=AirCondition(mass_ratio.density_ratio(TABLE2, 1e10))
    )
    np.testing.assert_allclose(far.max_multiplier[:, 0], vacuum, rtol=1e-6)
    # a rerun reads the file back, unchanged
    again = mass_ratio.modal_mass_ratio_diagram(TABLE2, settings, tmp_path / "m.npz")
    assert np.array_equal(again.max_multiplier, record.max_multiplier)


def test_the_chain_sub_mesh_is_every_k_th_modal_point_with_s_above_zero():
    settings = mass_ratio.MassRatioSettings(ratios=121, mass_ratios=121)
    ratios, mus = settings.axes()
    chain_ratios, chain_mus = settings.chain_axes()
    assert chain_ratios[0] > 0.0 and set(chain_ratios) <= set(ratios)
    assert chain_mus[0] == mus[0] and chain_mus[-1] == mus[-1] and set(chain_mus) <= set(mus)


def _command(tmp_path, *extra):
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "flapwing.validation.cli",
            "air-study",
            "--wings",
            "table2",
            "--theta",
            "120",
            "--grid",
            "3",
            "--modes",
            "1,1",
            "--segments",
            "10,20,40",
            "--spot-points",
            "1,0,0",
            "--out",
            str(tmp_path / "out"),
            "--quiet",
            *extra,
        ],
        capture_output=True,
        text=True,
    )


def test_the_command_writes_a_strict_json_report_with_its_provenance(tmp_path):
    result = _command(tmp_path, "--no-mass-ratio", "--no-margins")
    assert result.returncode == 0, result.stderr
    out = tmp_path / "out"
    report = json.loads((out / "report.json").read_text())
    assert report["provenance"]["command"].startswith("flapwing air-study")
    (entry,) = report["entries"]
    vacuum = StabilityDiagram.load(out / "table2" / "theta120" / "vacuum.npz")
    assert entry["unstable_fraction"]["vacuum"] == float(vacuum.unstable.mean())
    assert set(entry["unstable_fraction"]) == {"vacuum", "zeta", "air", "helium", "chain-air"}
    assert (out / "table2_theta120.png").exists() and (out / "report.md").exists()
    assert report["margins"] is None and report["mass_ratio"] == {}


@pytest.mark.slow
def test_the_whole_study_runs_on_a_tiny_mesh_and_resumes_to_the_same_report(tmp_path):
    arguments = ("--wings", "table2,manduca", "--margin-points", "21,19")
    first = _command(tmp_path, *arguments)
    assert first.returncode == 0, first.stderr
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    again = _command(tmp_path, *arguments)
    assert again.returncode == 0, again.stderr
    rerun = json.loads((tmp_path / "out" / "report.json").read_text())
    for key in ("entries", "mass_ratio", "margins"):
        assert rerun[key] == report[key]
    assert set(report["mass_ratio"]) == {"table2", "manduca"}
    assert report["margins"]["operating_point"]["ratio"] == pytest.approx(1.24, rel=1e-5)


def test_a_kept_diagram_in_air_is_never_reused_as_the_vacuum_one(tmp_path):
    # validation.paper.check.modal_diagram compares the kept file's inputs, the air included
    from flapwing.validation.paper.check import modal_diagram

    wing = TABLE2.modal_wing((1, 1))
    strokes, ratios = paper_axes(5)
    path = tmp_path / "panel.npz"
    in_air = modal_diagram(path, wing, 120.0, strokes, ratios, air=TABLE2.air(AIR))
    vacuum = modal_diagram(path, wing, 120.0, strokes, ratios)
    expected = compute_diagram(wing, 120.0, strokes, ratios)
    assert np.array_equal(vacuum.max_multiplier, expected.max_multiplier)
    assert not np.array_equal(in_air.max_multiplier, expected.max_multiplier)
    again = modal_diagram(path, wing, 120.0, strokes, ratios)  # now reused, unchanged
    assert np.array_equal(again.max_multiplier, expected.max_multiplier)
