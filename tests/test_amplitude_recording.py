"""The Rerun recording of a finite-amplitude run, read back from the .rrd."""

import numpy as np
import pytest
from flapwing.mjcf.amplitude.point import AmplitudeSettings
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.wing import baseline
from flapwing.validation.recording import entity_paths, read_scalars, read_text, timeline_values
from flapwing.validation.recording.amplitude_recording import FRAMES_PER_PERIOD, record_amplitude

FLOAT32 = 2.0**-24  # scalars are stored as float64, vertex positions as float32


@pytest.fixture(scope="module")
def saturating(tmp_path_factory):
    # Phi = 180 deg, s = 0.92, Theta = 0, N = 6, the lag tongue's bounded start: saturates
    # at 22 % of span within 55 periods (test_amplitude.py)
    path = tmp_path_factory.mktemp("saturating") / "run.rrd"
    wing = baseline(cg_offset=0.0, centroid_offset=0.0)
    settings = AmplitudeSettings(periods=100, start_tip=1e-3)
    return record_amplitude(path, wing, FlightCondition(180.0, 0.92, 0.0), 6, settings, -1)


def test_the_recording_carries_the_measured_envelope(saturating):
    result, path = saturating
    run = result.starts[0]
    assert run.outcome == "saturates"
    paths = entity_paths(path)
    for entity in (
        "/tip/w_over_R/chain",
        "/tip/w_over_R/envelope",
        "/tip/log10_abs_w_over_R/envelope",
    ):
        assert entity in paths
    tau, tip = read_scalars(path, "/tip/w_over_R/chain")
    _, envelope = read_scalars(path, "/tip/w_over_R/envelope")
    # the frames are the run's trajectory: 20 per period over the periods it ran
    assert tau.size == run.periods_run * FRAMES_PER_PERIOD + 1
    assert np.array_equal(timeline_values(path, "/tip/w_over_R/chain"), 5 * np.arange(tau.size))
    # the envelope passes through each period's maximum at the period's middle (a frame)
    assert envelope.max() == pytest.approx(run.envelope.max(), rel=1e-12)
    # the frames sample the response (one cycle per period) 20 times per period: their
    # largest |w| per period lies within 1 - cos(pi/20) = 1.2 % below the envelope refined
    # from 32 samples
    per_period = np.abs(tip[1:]).reshape(run.periods_run, FRAMES_PER_PERIOD).max(axis=1)
    assert np.all(per_period <= run.envelope * (1.0 + 1e-9))
    assert np.all(per_period >= run.envelope * (1.0 - 0.013))
    assert "saturates" in read_text(path, "/notes")


def test_a_breaking_wing_is_recorded_up_to_the_break(tmp_path):
    # Theta = 120 deg, Phi = 150, s = 0.85: the wing twists past 90 deg in the 6th period
    result, path = record_amplitude(
        tmp_path / "break.rrd",
        baseline(),
        FlightCondition(150.0, 0.85, 120.0),
        6,
        AmplitudeSettings(periods=20),
        1,
    )
    run = result.starts[0]
    assert run.outcome == "diverges"
    tau, _ = read_scalars(path, "/tip/w_over_R/chain")
    assert tau.size <= run.periods_run * FRAMES_PER_PERIOD + 1
    assert "breaks" in read_text(path, "/notes")
