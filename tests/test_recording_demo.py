"""Rerun recordings read back from the .rrd (no viewer), and the baseline cross-check (flapwing
demo --quick)."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.wing import baseline
from flapwing.modal.floquet import floquet
from flapwing.validation.crosscheck.cases import named_cases
from flapwing.validation.crosscheck.recordings import record_case, shown_models
from flapwing.validation.recording import (
    blueprint_fields,
    entity_paths,
    panel_states,
    read_mesh,
    read_rotations,
    read_scalars,
    read_text,
    record,
    timeline_values,
)

FRAMES = 25  # frames per flap period: divides 100, so each frame is a whole hundredth of one
PERIODS = 2
FLOAT32 = 2.0**-24  # the .rrd keeps vertex positions in float32: half an ulp relative
UNITS = ("_over_R", "_rad", "_deg")  # every plotted quantity names its unit in its path


def _record(path, wing, forced=False, ratio=0.85):
    # Phi = 150 deg at s = 0.85, Theta = 0: an unstable point of the bending-lag family, small
    # enough (N = 6, 2 periods) for a test
    return record(
        path,
        wing,
        FlightCondition(150.0, ratio, 0.0),
        segments=6,
        periods=PERIODS,
        frames_per_period=FRAMES,
        forced=forced,
        case_name="test wing",
    )


@pytest.fixture(scope="module")
def uncoupled(tmp_path_factory):
    wing = baseline(cg_offset=0.0, centroid_offset=0.0)
    return _record(tmp_path_factory.mktemp("uncoupled") / "wing.rrd", wing)


@pytest.fixture(scope="module")
def coupled(tmp_path_factory):
    # Table 2's CG offset e = -0.1c couples bending and torsion: the wing twists
    return _record(tmp_path_factory.mktemp("coupled") / "wing.rrd", baseline())


@pytest.mark.parametrize("forced", [False, True], ids=["homogenised", "forced"])
def test_recording_reads_back_with_the_simulated_tip(tmp_path, forced):
    wing = baseline(cg_offset=0.0, centroid_offset=0.0)
    # forced: a stiffer wing (s = 2) whose forced response stays small and linear-ish
    result = _record(tmp_path / "wing.rrd", wing, forced, 2.0 if forced else 0.85)
    paths = entity_paths(result.path)
    for entity in result.entities:
        assert entity in paths, entity
    tau, tip = read_scalars(result.path, "/tip/w_over_R/chain")
    # every simulated frame is logged: 2 periods x 25 frames + the start
    assert tau.size == result.tau.size == PERIODS * FRAMES + 1
    assert np.array_equal(tip, result.tip_bending)  # logged = simulated, bit for bit
    assert np.allclose(tau, result.tau, atol=1e-9)  # the timeline's hundredths are the frames
    if forced:
        # starts undeformed, the loading bends it
        assert abs(tip[0]) < 1e-12 and np.abs(tip).max() > 1e-4
        assert "/tip/w_over_R/modal" not in paths  # Eq. (36) has no forcing: no modal model
    else:
        # the prescribed tip perturbation, set with small-angle lever arms: 1 - cos terms
        # ~ 1e-4 relative
        assert tip[0] == pytest.approx(result.amplitude, rel=1e-3)
        assert np.isfinite(result.growth_per_period)
    _, flap = read_scalars(result.path, "/angles_deg/flap")
    # Phi/2 in degrees: the drives follow phi(t) to ~1e-10 rad (docs/derivations/model.md, 5) and
    # every
    # whole period, where phi-hat = cos 0 = 1, is a frame
    assert np.abs(flap).max() == pytest.approx(75.0, abs=1e-6)


def test_the_start_stays_small_enough_for_the_recorded_growth(uncoupled):
    # the start is 0.01, or shrunk so that the growth exp(sigma P) keeps the tip below 0.02 R
    sigma = uncoupled.growth_per_period
    assert uncoupled.amplitude == pytest.approx(min(0.01, 0.02 * math.exp(-sigma * PERIODS)))
    assert np.abs(uncoupled.tip_bending).max() < 0.02


def test_the_wing_is_a_surface_and_the_modal_shape_stands_beside_it(uncoupled):
    paths = entity_paths(uncoupled.path)
    for surface in ("/world/wing/chain/surface", "/world/wing/beside/modal/surface"):
        assert surface in paths
        tau, vertices, triangles = read_mesh(uncoupled.path, surface)
        # rows of (LE, EA, TE) per station, 4 triangles between two rows, one mesh per frame
        stations = vertices.shape[1] // 3
        assert vertices.shape == (PERIODS * FRAMES + 1, 3 * stations, 3) and stations >= 8
        assert triangles.shape == (4 * (stations - 1), 3)
        assert triangles.min() == 0 and triangles.max() == 3 * stations - 1
        assert np.allclose(tau, uncoupled.tau, atol=1e-9)
    for marker in ("/world/hinge", "/world/axes", "/world/wing/root", "/world/wing/rigid"):
        assert marker in paths, marker


def test_the_world_view_turns_the_wing_by_mujocos_feather_frame(uncoupled):
    # /world/wing carries the feather frame for the world view; it must be MuJoCo's own at the
    # logged drive angles (rotations stored in float32: 2^-24 per entry)
    import mujoco
    from flapwing.mjcf.chain.model import build_chain

    chain = build_chain(baseline(), 2, 0.85)
    data = mujoco.MjData(chain.model)
    _, rotations = read_rotations(uncoupled.path, "/world/wing")
    _, flap = read_scalars(uncoupled.path, "/angles_deg/flap")
    _, feather = read_scalars(uncoupled.path, "/angles_deg/feather")
    for rotation, phi, theta in zip(rotations, flap, feather):
        data.qpos[chain.drive_dofs] = np.radians([phi, theta])
        mujoco.mj_kinematics(chain.model, data)
        expected = data.xmat[chain.model.body("feather_frame").id].reshape(3, 3)
        assert np.allclose(rotation, expected, rtol=0.0, atol=2 * FLOAT32)


def test_plots_carry_units_and_the_timeline_counts_hundredths_of_a_period(uncoupled):
    plotted = [p for p in entity_paths(uncoupled.path) if p.startswith(("/tip/", "/angles"))]
    assert plotted and all(any(unit in p for unit in UNITS) for p in plotted), plotted
    # frame k is at k/25 of a period: 4 hundredths apart, and the last at 100 x periods
    steps = timeline_values(uncoupled.path, "/tip/w_over_R/chain")
    assert np.array_equal(steps, 4 * np.arange(PERIODS * FRAMES + 1))
    # the modal model runs on the same timeline and frames
    assert np.array_equal(timeline_values(uncoupled.path, "/tip/w_over_R/modal"), steps)


def test_the_modal_shape_at_the_tip_is_the_modal_response(coupled):
    # the drawn modal surface is sum q chi (Eqs. 17-18) times the deformation scale; its tip
    # EA vertex is w-hat(1) and its tip chord is turned by gamma-hat(1), both times the scale
    response = coupled.modal["modal"]
    _, vertices, _ = read_mesh(coupled.path, "/world/wing/beside/modal/surface")
    leading, axis, trailing = vertices[:, -3], vertices[:, -2], vertices[:, -1]
    w = axis[:, 2] / coupled.scale
    assert np.allclose(w, response.tip_bending, rtol=FLOAT32, atol=0.0)
    chord = leading - trailing
    gamma = np.arctan2(chord[:, 2], chord[:, 1]) / coupled.scale
    # float32 LE and TE within a chord (0.25 R) of the EA: an angle error of about
    # 2 x FLOAT32 x |coordinates| / chord, |coordinates| <= 1.2 R
    assert np.allclose(gamma, response.tip_torsion, rtol=0.0, atol=20 * FLOAT32 / coupled.scale)
    assert np.abs(response.tip_torsion).max() > 1e-3 * np.abs(response.tip_bending).max()
    # the plotted modal tip is the response's, bit for bit
    _, plotted = read_scalars(coupled.path, "/tip/w_over_R/modal")
    assert np.array_equal(plotted, response.tip_bending)


def test_a_twist_that_does_not_move_is_not_plotted_and_the_notes_say_why(uncoupled, coupled):
    # e = e_A = 0 at Theta = 0: bending and torsion decouple (docs/derivations/model.md, 3); the
    # chain's
    # twist is round-off (1e-13 rad measured)
    assert np.abs(uncoupled.tip_torsion).max() < 1e-8 * np.abs(uncoupled.tip_bending).max()
    assert not any(p.startswith("/tip/gamma_rad") for p in entity_paths(uncoupled.path))
    assert "**Twist.**" in read_text(uncoupled.path, "/notes")
    assert "/tip/gamma_rad/chain" in entity_paths(coupled.path)
    assert "**Twist.**" not in read_text(coupled.path, "/notes")


def test_the_envelope_is_anchored_at_the_last_period(uncoupled):
    tau, envelope = read_scalars(uncoupled.path, "/tip/w_over_R/envelope")
    tip = np.abs(uncoupled.tip_bending)
    last = slice(-FRAMES - 1, None)
    # it touches the highest peak of the last period and bounds that period
    assert np.max(tip[last] / envelope[last]) == pytest.approx(1.0, rel=1e-12)
    # and grows by exp(sigma) per period (the chain's fitted rate)
    ratio = envelope[FRAMES:] / envelope[:-FRAMES]
    assert np.allclose(ratio, math.exp(uncoupled.growth_per_period), rtol=1e-12)
    _, log_envelope = read_scalars(uncoupled.path, "/tip/log10_abs_w_over_R/envelope")
    assert np.allclose(log_envelope, np.log10(envelope), rtol=1e-12)


def test_the_notes_name_the_case_the_colours_the_angles_and_the_growth(uncoupled):
    text = read_text(uncoupled.path, "/notes")
    assert text.startswith("# test wing")
    for phrase in (
        "**Colours.**",
        "blue −w",
        "Θ = 0 holds the chord vertical (feather angle θ = 90°",
        "σ = ln max|μ|",
        f"**Deformation × {uncoupled.scale:.4g}**",
        "flap_cycle_percent",
        # the modal prediction, from the propagator that drew the modal response
        f"max|μ| = {uncoupled.modal['modal'].metadata['max_multiplier']:.4g}",
        f"max|μ| = {math.exp(uncoupled.growth_per_period):.4g}",  # the chain's
    ):
        assert phrase in text, phrase


def test_the_side_panels_start_collapsed(uncoupled):
    states = panel_states(uncoupled.path)
    assert states == {
        "blueprint_panel": "Collapsed",
        "selection_panel": "Collapsed",
        "time_panel": "Collapsed",
    }


def test_the_time_panel_plays_one_period_in_two_seconds_on_the_flap_timeline(uncoupled):
    # the blueprint is built and read back by the installed rerun-sdk: a field that a release
    # renames or removes fails here (as TimePanel's play_state did in rerun-sdk 0.46)
    import rerun.blueprint as rrb
    from flapwing.validation.recording import entities, layout

    fields = blueprint_fields(uncoupled.path, "time_panel")
    assert fields["timeline"] == entities.TIMELINE
    assert fields["fps"] == entities.PER_PERIOD / layout.PLAY_SECONDS_PER_PERIOD
    assert fields["loop_mode"] == rrb.components.LoopMode.All.value


def test_the_feathering_case_shows_both_lag_kinematics_beside_the_chain(tmp_path):
    # one period at N = 6: the case's modal variants, not its convergence, are tested here
    case = named_cases()["feathering"]
    result = record_case(tmp_path / "feathering.rrd", case, segments=6, periods=1)
    paths = entity_paths(result.path)
    for key in ("like_12_10", "section_20_16"):
        assert f"/world/wing/beside/{key}/surface" in paths
        assert f"/tip/w_over_R/{key}" in paths and f"/world/wing/overlay/{key}/outline" in paths
    text = read_text(result.path, "/notes")
    # max|mu| of the paper's and the section-rigid lag models at (150 deg, 0.85), 120 deg, as
    # the Floquet solver gives them (7.956 and 11.72, docs/derivations/lag_kinematics.md: they
    # differ by half); the notes quote the response's propagator, equal to 1e-9 relative
    # (tests/test_response.py), far inside the 4 digits printed
    condition = FlightCondition(*case.points[0], case.feather_stroke_deg)
    shown = {m.key: m for m in shown_models(case, condition.cantilever_frequency_ratio)}
    for key in ("like_12_10", "section_20_16"):
        expected = floquet(shown[key].wing, condition).max_multiplier
        assert f"max|μ| = {expected:.4g}" in text, key
    assert "paper's lag (v = 0)" in text and "section-rigid lag" in text
    assert "Θ = 120° turns the chord between 30° and 150°" in text


def test_quick_demo_writes_a_passing_report(tmp_path):
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "flapwing.validation.cli",
            "demo",
            "--quick",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stderr + run.stdout
    report = json.loads((tmp_path / "report.json").read_text())
    cases = {c["case"]: c for c in report["cases"]}
    # bending-lag and uncoupled agree (0.5 % on max|mu|, 1 % on the growth) after Richardson in N
    assert all(
        point["agrees"] for name in ("bending-lag", "uncoupled") for point in cases[name]["points"]
    )
    assert cases["uncoupled"]["grid"]["far_agreement"] == 1.0
    assert report["recording"]["frames"] > 100
    for name in ("report.md", "overlay_uncoupled.png", "scatter_convergence.png", "recording.rrd"):
        assert (tmp_path / name).stat().st_size > 0
    recording = tmp_path / "recording.rrd"
    assert "/world/wing/beside/bending_6/surface" in entity_paths(recording)
    assert "**Validation** of this point" in read_text(recording, "/notes")
