"""The air cases of flapwing validate: still-air, rigid-flap-forces, air-vs-helium."""

import subprocess
import sys
from dataclasses import replace

import pytest
from flapwing.modal.wingfile.physical import table2_physical
from flapwing.validation.crosscheck.air.cases import (
    AirHeliumCase,
    air_cases,
    combes_daniel_stiffness,
    manduca,
)
from flapwing.validation.crosscheck.air.chain_points import air_work_items
from flapwing.validation.crosscheck.air.records import (
    air_helium_report,
    rigid_flap_report,
    still_air_report,
)
from flapwing.validation.runs.sweep import ResultStore, run_sweep


def _results(case, segments, tmp_path):
    items = air_work_items([case], segments)
    return run_sweep(items, ResultStore(tmp_path / "points.jsonl"), workers=1)


def test_still_air_case_on_a_small_wing(tmp_path):
    # Table 2 at its physical size, 2 + 1 modes, chain N = 10, 20: the first bending and
    # torsion frequencies agree within the case's 1 % (the chain's extrapolation is within
    # 1e-4 of the modal value at N = 40, docs/derivations/air_chain.md), the drop within 3 %
    # of the Rayleigh strip estimate, and neither model has linear damping at rest
    case = replace(
        air_cases()["still-air"], wings=(("Table 2", table2_physical()),), media=("vacuum", "air")
    )
    report = still_air_report(case, _results(case, (10, 20), tmp_path), (10, 20))
    assert report.passed, [(m.family, m.modal_vs_chain, m.drop_vs_rayleigh) for m in report.modes]
    air = [m for m in report.modes if m.medium == "air"]
    assert all(m.modal_damping == m.chain_damping == 0.0 for m in air)
    bending = next(m for m in air if m.family == "bending")
    # docs/derivations/air.md section 5: 30.71 -> 27.95 Hz, the strip estimate's 0.916
    assert bending.modal_hz == pytest.approx(27.95, abs=0.01)
    assert bending.strip_closed_form == pytest.approx(0.9158, abs=1e-4)
    # quadratic drag at 5 % of the span: zeta_eq of order 0.02 on both models (measured
    # 0.022 modal and 0.025 chain; the chain loads the plate at its mid-chord, 0.19 c behind
    # the modal model's reference point, which the coupled mode's twist moves)
    assert 0.01 < bending.modal_equivalent < bending.chain_equivalent < 0.04


def test_rigid_flap_case_explains_its_differences(tmp_path):
    # Manduca's hovering stroke in air, 64 samples: the mean lifts agree within 2 %, the
    # chain's blunt drag is the fits' translational drag times the predicted ratio of the
    # thin plate's constant C_D to C_D(alpha) within 5 %, and the added mass is the same to
    # round-off; the two wings carry 1.26-1.27 times the 1.6 g moth (docs/derivations/air.md)
    case = replace(air_cases()["rigid-flap-forces"], samples=64)
    report = rigid_flap_report(case, _results(case, (10,), tmp_path))
    assert report.passed
    assert report.drag_ratio > 2.0  # the thin-plate drag finding: twice the fits' drag
    assert 1.2 < report.modal_lift_to_weight < 1.3
    assert 1.2 < report.chain_lift_to_weight < 1.3


def test_combes_daniel_stiffness_reads_the_scaling_in_consistent_units():
    # log10 EI = 2.97 log10(span) + 0.08 with EI in uN m^2 and the span in cm: 5.22 cm gives
    # 10^2.2116 uN m^2 = 1.628e-4 N m^2 (Combes & Daniel 2003, Fig. 4A); GJ keeps 88/31
    moth = manduca()
    stiff = combes_daniel_stiffness(moth)
    assert stiff.root_bending_stiffness == pytest.approx(1.628e-4, rel=1e-3)
    ratio = stiff.torsion_frequency_hz() / stiff.bending_frequency_hz()
    assert ratio == pytest.approx(moth.torsion_frequency_hz() / moth.bending_frequency_hz())


@pytest.mark.slow
def test_air_vs_helium_case_on_the_stiff_wing(tmp_path):
    # the wing with Combes & Daniel's EI, 2 + 1 modes, chain N = 6, in air and helium: both
    # models' orbits exist, and the peak tip deflection changes by less than a third between
    # media, as Combes & Daniel saw "only slight changes" (the case reports the numbers)
    case = AirHeliumCase(
        "air-vs-helium",
        "test",
        (("stiff", combes_daniel_stiffness(manduca())),),
        media=("air", "helium"),
        modes=(2, 1),
    )
    report = air_helium_report(case, _results(case, (6,), tmp_path), (6,))
    air, helium = report.rows
    assert air.chain_error is None and helium.chain_error is None
    assert abs(helium.modal_peak_mm / air.modal_peak_mm - 1.0) < 1.0 / 3.0


def test_forced_orbits_are_compared_only_in_the_linear_range():
    # the rule of the air-vs-helium tolerance: both orbits exist and attract, and the modal
    # one stays within LINEAR_TIP_DEFLECTION = 0.3 R (Manduca's R = 52.2 mm: 15.66 mm). The
    # rows are the measured ones of docs/results/air_validation.md: the soft wing in air
    # (53.5 mm, 1.02 R) is left out, the stiff one (12.0 mm) and a repelling orbit are not
    from flapwing.validation.crosscheck.air.records import ForcedRow, _compared

    def row(modal_mm, chain_mm, modal_mu, chain_mu):
        return ForcedRow(
            "w", "air", modal_mm, chain_mm, 0.1, 0.1, modal_mu, chain_mu, [], [], None, 52.2
        )

    assert _compared(row(12.006, 11.300, 0.0906, 0.3397))
    assert not _compared(row(53.462, 39.416, 0.1411, 0.3436))  # beyond 0.3 R
    assert not _compared(row(12.006, 11.300, 1.001, 0.3397))  # the modal orbit repels
    assert not _compared(row(12.006, None, 0.0906, None))  # no chain orbit
    assert _compared(row(0.3 * 52.2, 15.0, 0.5, 0.5))  # the bound itself is inside


def test_validate_lists_the_air_cases():
    # an unknown case is refused with the air cases among the choices
    result = subprocess.run(
        [sys.executable, "-m", "flapwing.validation.cli", "validate", "--case", "nope"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2
    assert all(
        name in result.stderr for name in ("still-air", "rigid-flap-forces", "air-vs-helium")
    )


@pytest.mark.slow
def test_the_air_cases_pass(tmp_path):
    # the three cases as flapwing validate runs them (--quick ladder): every tolerance of
    # validation/crosscheck/air/cases.py holds (docs/results/air_validation.md; ~15 min)
    from flapwing.validation.crosscheck.validate import run_validation

    report = run_validation(
        tmp_path, ["still-air", "rigid-flap-forces", "air-vs-helium"], quick=True
    )
    assert report.passed and len(report.air) == 3
