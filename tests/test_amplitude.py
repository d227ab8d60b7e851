"""Finite amplitude of the MuJoCo chain (mjcf/amplitude/point.py,
docs/derivations/finite_amplitude.md): the linear phase against the Floquet map, the response
period against the critical multiplier, the energy balance, the forced response, the
single-mode theory, and the command line."""

import json
import math
from dataclasses import replace

import pytest
from flapwing.mjcf.amplitude.envelope import multiplier_kind
from flapwing.mjcf.amplitude.point import AmplitudeSettings, finite_amplitude
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.kinematics import Kinematics, shape_from_coefficients
from flapwing.modal.definition.wing import baseline
from flapwing.validation.cli import main
from threadpoolctl import threadpool_limits

UNCOUPLED = baseline(cg_offset=0.0, centroid_offset=0.0)  # the bending-lag family alone
# a flap shape with a second harmonic: the drive is no longer pi-periodic, and a tongue at
# half the flap frequency has a negative real multiplier over one flap period (period 2)
SECOND_HARMONIC = replace(
    baseline(), kinematics=Kinematics(flap=shape_from_coefficients("flap", cos=[0, 1, 0.3]))
)
FAST = 6  # segments of the fast tests: the same equations, 1/20 of the N = 20 cost


def _run(wing, stroke, ratio, theta=0.0, segments=FAST, **settings):
    return finite_amplitude(
        wing, FlightCondition(stroke, ratio, theta), segments, AmplitudeSettings(**settings)
    )


@pytest.mark.parametrize("segments", [FAST, pytest.param(20, marks=pytest.mark.slow)])
def test_the_linear_phase_grows_at_the_floquet_rate(segments):
    # the first bending tongue at Theta = 0 (Phi = 180 deg, s = 0.873, a positive real
    # multiplier): a start on the critical vector grows at ln max|mu| of the chain's
    # continuous-time map while the tip is below 1 % of span. What is left: MuJoCo's Euler
    # step (its map is within 3e-7 of the continuous one in max|mu| at N = 20, README) and
    # the nonlinear departure, small below 1 % of span here (the growth departs by 10 %
    # only near 0.2 R); measured +0.07 % at N = 6 and +0.05 % at N = 20. Tolerance 1 %.
    result = _run(UNCOUPLED, 180.0, 0.873, segments=segments, periods=60, signs=(1,))
    start = result.starts[0]
    assert multiplier_kind(result.critical.multiplier) == "periodic"
    assert start.linear_growth_per_period == pytest.approx(
        result.critical.growth_per_period, rel=0.01
    )


@pytest.mark.parametrize(
    "wing, stroke, ratio, theta, kind",
    [
        (UNCOUPLED, 180.0, 0.873, 0.0, "periodic"),  # mu = +1.45: the lag tongue
        (SECOND_HARMONIC, 120.0, 0.4, 0.0, "period-2"),  # mu = -1.18
        (baseline(), 180.0, 0.6, 0.0, "quasi-periodic"),  # a bending-torsion pair, arg/2pi 0.28
    ],
)
def test_the_response_period_is_the_critical_multipliers(wing, stroke, ratio, theta, kind):
    # mu = |mu| e^(i theta) puts the response's lines at theta/2pi + n cycles per flap period
    # (mjcf.amplitude.envelope): 1 period, 2 periods, or quasi-periodic; the nonlinear response
    # keeps it
    # through saturation or until the wing breaks (here: all but the lag tongue's bounded
    # start break, in torsion). The points were found by a scan of the N = 6 chain's
    # multipliers.
    result = _run(wing, stroke, ratio, theta, periods=60, energy=False)
    assert multiplier_kind(result.critical.multiplier) == kind
    for start in result.starts:
        assert start.response.kind == kind, start


def test_a_stable_point_stays_at_the_forced_response():
    # Phi = 30 deg, s = 3, Theta = 0: stable, with a small forced response (3.7 % of span).
    # The forced run started on the linear forced orbit stays on it: its tip departs from
    # the orbit by 0.58 % of the orbit's amplitude over 20 periods (measured; the quadratic
    # correction of a 3.7 % response and MuJoCo's step); tolerance 2 %. The starts on the
    # critical vector do not grow.
    result = _run(baseline(), 30.0, 3.0, periods=20, homogenised=False)
    assert result.critical.stable
    forced = result.forced_response
    assert forced["outcome"] == "bounded" and forced["periods_run"] == 20
    assert forced["orbit_deviation"] < 0.02
    assert forced["tip_deflection_amplitude"] == pytest.approx(
        forced["linear_tip_deflection_amplitude"], rel=0.02
    )
    assert [s.outcome for s in result.starts] == ["decays", "decays"]


def test_a_stable_point_keeps_a_homogenised_start_small():
    # the undamped linear point is elliptic: the start neither grows nor decays
    result = _run(baseline(), 120.0, 1.5, periods=20)
    assert result.critical.stable
    assert all(s.outcome == "decays" for s in result.starts)
    assert all(s.envelope.max() < 2.0 * 1e-4 for s in result.starts)


def test_the_energy_fed_in_is_dissipated_over_the_limit_cycle():
    # Phi = 180 deg, s = 0.93, N = 6, joint damping zeta_w1 = 0.005: the bounded start settles
    # on the limit cycle (2.1 % of span). Over its last 4 periods the energy of the
    # deformation returns (change 2e-4 of the peak) and the energy fed in by the prescribed
    # joints equals the dissipated one up to the bookkeeping's own error, first order in
    # MuJoCo's step: residual -2.1 % of the peak energy at h omega_max = 1.5 (measured;
    # docs/derivations/finite_amplitude.md has its order in h). Tolerances: 3 % on the residual and
    # 15 % of the dissipation on the balance.
    result = _run(UNCOUPLED, 180.0, 0.93, periods=300, joint_damping=0.005, signs=(-1,))
    start = result.starts[0]
    assert start.outcome == "saturates" and start.energy is not None
    energy = start.energy
    assert abs(energy.change) < 1e-3 * energy.peak
    assert abs(energy.residual) < 0.03
    assert abs(energy.cycle_balance) < 0.15
    assert energy.dissipated > 0.0


def test_the_wing_breaks_and_the_command_exits_3(tmp_path, capsys):
    # Theta = 120 deg, Phi = 150, s = 0.85 (max|mu| ~ 6 at N = 6): the wing twists past
    # 90 deg within a few periods; exit 3, one line naming where, no result file
    out = tmp_path / "out"
    status = main(
        [
            "amplitude",
            "--phi",
            "150",
            "--ratio",
            "0.85",
            "--theta",
            "120",
            "--segments",
            "6",
            "--quiet",
            "--out",
            str(out),
        ]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 3
    assert len(err) == 1 and "segment" in err[0] and "flap period" in err[0]
    assert not (out / "amplitude.json").exists()


def test_the_command_reports_the_named_fields(tmp_path, capsys):
    # the lag tongue's bounded start at Phi = 180 deg, s = 0.92 (N = 6): saturates at 22 %
    wing = tmp_path / "uncoupled.toml"
    wing.write_text("[wing]\ncg_offset = 0.0\ncentroid_offset = 0.0\n")
    out = tmp_path / "out"
    point = ["--phi", "180", "--ratio", "0.92", "--wing", str(wing), "--segments", "6"]
    start = ["--sign", "-", "--start", "1e-3", "--periods", "100"]
    # --medium vacuum is the default and the only medium the rollout runs in
    status = main(["amplitude", *point, *start, "--medium", "vacuum", "--json", "--out", str(out)])
    assert status == 0
    record = json.loads(capsys.readouterr().out)
    assert record["inputs"]["medium"]["density_kg_m3"] == 0.0
    for name in (
        "outcome",
        "linear_growth_per_period",
        "floquet_growth_per_period",
        "tip_deflection_amplitude",
        "twist_amplitude_deg",
        "response_period_flaps",
        "critical_multiplier",
    ):
        assert name in record, name
    assert record["outcome"] == "saturates"
    assert record["response_period_flaps"] == 1.0  # a positive real multiplier
    assert len(record["critical_multiplier"]) == 2
    written = json.loads((out / "amplitude.json").read_text())
    assert written["tip_deflection_amplitude"] == record["tip_deflection_amplitude"]
    assert len(written["envelope"]) == record["periods_run"]


@pytest.mark.slow
def test_the_chain_meets_multiple_scales_near_the_upper_edge():
    # Phi = 90 deg, Theta = 0, N = 20, the bounded start: the beat's largest tip deflection
    # against 2 eps/g, eps = s_edge^2 - s^2 with s_edge = 0.985084 the chain's own upper edge
    # (bisection of its continuous-time map to 2e-7) and g from the first mode's shape.
    # Measured +4.7 % (the chain's higher modes: +28 % at Phi = 180 deg, growing as Phi^2,
    # docs/derivations/finite_amplitude.md section 6); tolerance 10 %.
    from flapwing.modal.beam.mathieu_duffing import multiple_scales, single_mode_coefficients

    theory = multiple_scales(single_mode_coefficients(UNCOUPLED), 90.0)
    edge, ratio = 0.985084, 0.984
    result = _run(UNCOUPLED, 90.0, ratio, segments=20, periods=600, signs=(-1,))
    start = result.starts[0]
    assert start.outcome == "saturates"
    predicted = 2.0 * (edge**2 - ratio**2) / abs(theory.g)
    assert start.tip_deflection_amplitude == pytest.approx(predicted, rel=0.1)


@pytest.mark.concurrency
def test_a_map_resumes_bit_identically(tmp_path, monkeypatch):
    # a 3 x 3 map of the N = 4 chain on the sweep machinery (local processes): a rerun in the
    # same folder computes nothing and gives the same records; a fresh folder split into
    # blocks of 2 points per item (2 blocks per row), the same records too
    from flapwing.validation.plotting import plot_amplitude_map
    from flapwing.validation.runs import amplitude_map
    from flapwing.validation.runs.amplitude_map import compute_map, map_axes, regions, write_map

    strokes, ratios = map_axes(3, 180.0, 1.2)
    settings = AmplitudeSettings(periods=20)
    first = compute_map(baseline(), 0.0, strokes, ratios, 4, settings, tmp_path / "a")
    lines = (tmp_path / "a" / "points.jsonl").read_text().splitlines()
    assert len(lines) == 3  # one item per row: 3 points fit in one block
    again = compute_map(baseline(), 0.0, strokes, ratios, 4, settings, tmp_path / "a")
    assert (tmp_path / "a" / "points.jsonl").read_text().splitlines() == lines  # nothing rerun
    monkeypatch.setattr(amplitude_map, "POINTS_PER_ITEM", 2)
    fresh = compute_map(baseline(), 0.0, strokes, ratios, 4, settings, tmp_path / "b")
    assert len((tmp_path / "b" / "points.jsonl").read_text().splitlines()) == 6
    assert json.dumps(first.records) == json.dumps(again.records) == json.dumps(fresh.records)
    assert first.outcome[:, 0].tolist() == [0, 0, 0]  # Phi = 0: no motion, stable, not run
    paths = write_map(first, tmp_path / "a")
    assert all(path.exists() for path in paths)
    written = json.loads(paths[0].read_text())
    assert written["regions"] == regions(first)
    figure = tmp_path / "a" / "amplitude_map.png"
    plot_amplitude_map(figure, first.strokes, first.ratios, **first.figure_fields())
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_the_amplitude_converges_in_the_segment_count():
    # Phi = 180 deg, s = 0.93, e = e_A = 0, the bounded start, N = 10, 20, 40: the saturation
    # amplitudes 0.19257, 0.26737, 0.28677 R differ by 0.0748 and 0.0194, observed order 1.95:
    # the order of the chain's linear map at this wing (docs/results/chain_convergence.md:
    # max|mu| at s = 0.873, order 1.95). The amplitude moves with N because the tongue's edge
    # does (the amplitude is linear in the distance to it, docs section 6). Tolerance: order
    # in (1.5, 2.5), second order in 1/N.
    amplitudes = [
        _run(UNCOUPLED, 180.0, 0.93, segments=n, periods=200, signs=(-1,))
        .starts[0]
        .tip_deflection_amplitude
        for n in (10, 20, 40)
    ]
    first, second = amplitudes[1] - amplitudes[0], amplitudes[2] - amplitudes[1]
    assert first > second > 0.0
    assert 1.5 < math.log2(first / second) < 2.5


@pytest.mark.slow
def test_the_amplitude_converges_in_the_time_step():
    # N = 6, Phi = 180 deg, s = 0.92, the bounded start, at h omega_max = 1.5, 0.75, 0.375:
    # the saturation amplitude moves by 3.2e-4 and then 1.1e-4 (observed order 1.6; MuJoCo's
    # semi-implicit Euler is first order, the bending part second,
    # docs/derivations/finite_amplitude.md);
    # the energy bookkeeping's residual is first order (it halves with the step: 2.03, 2.00)
    amplitudes, residuals = [], []
    for h_omega_max in (1.5, 0.75, 0.375):
        result = _run(
            UNCOUPLED,
            180.0,
            0.92,
            periods=100,
            signs=(-1,),
            start_tip=1e-3,
            h_omega_max=h_omega_max,
        )
        amplitudes.append(result.starts[0].tip_deflection_amplitude)
        residuals.append(result.starts[0].energy.residual)
    first, second = amplitudes[1] - amplitudes[0], amplitudes[2] - amplitudes[1]
    order = math.log2(first / second)
    assert 0.8 < order < 2.2
    assert abs(amplitudes[0] - amplitudes[2]) < 2e-3 * amplitudes[2]  # the default step: 0.2 %
    for coarse, fine in zip(residuals, residuals[1:]):
        assert coarse / fine == pytest.approx(2.0, rel=0.05)


@pytest.mark.slow
def test_the_limit_cycle_balances_fed_and_dissipated_energy_as_the_step_shrinks():
    # the damped cycle of the fast energy test at h omega_max = 1.5, 0.75, 0.375: the cycle
    # balance (fed - dissipated)/dissipated is -9.5 %, -4.9 %, -2.4 % (measured): the
    # bookkeeping's first-order error in MuJoCo's step, whose Richardson limit 2 b(h/4) -
    # b(h/2) is +0.04 %. Tolerance on the limit: 0.5 %.
    balances = []
    for h_omega_max in (1.5, 0.75, 0.375):
        result = _run(
            UNCOUPLED,
            180.0,
            0.93,
            periods=300,
            joint_damping=0.005,
            signs=(-1,),
            h_omega_max=h_omega_max,
        )
        balances.append(result.starts[0].energy.cycle_balance)
    assert balances[0] / balances[1] == pytest.approx(2.0, rel=0.1)
    assert balances[1] / balances[2] == pytest.approx(2.0, rel=0.1)
    assert abs(2.0 * balances[2] - balances[1]) < 5e-3


def test_the_critical_multiplier_is_refined_like_the_continuous_estimator():
    # At Phi = 67.5 deg, s = 1.024, Theta = 120 deg, N = 20 a fixed 128-step Magnus map reads a
    # complex pair of modulus 1.047 (the 41 x 41 map counted the point unstable, and its run
    # decayed); doubled until max|mu| changes by less than 1e-3 (MAGNUS_REFINE_TOLERANCE),
    # as `flapwing mujoco --method continuous` does, the map is stable: both give the same
    # max|mu| to that tolerance and the point's start stays small (decays).
    from flapwing.mjcf.amplitude.floquet_start import critical_start
    from flapwing.mjcf.amplitude.point import base_chain
    from flapwing.mjcf.estimators import chain_floquet
    from flapwing.mjcf.linear.continuous import MAGNUS_REFINE_TOLERANCE, identify

    condition = FlightCondition(67.5, 42 / 41, 120.0)
    chain = base_chain(baseline(), condition.cantilever_frequency_ratio, 20, AmplitudeSettings())
    with threadpool_limits(limits=1, user_api="blas"):  # 80 x 80 maps: threads only contend
        critical = critical_start(chain, identify(chain), condition, baseline().kinematics)
    reference = chain_floquet(baseline(), condition, 20, "continuous")
    assert critical.magnus_steps > 128 and critical.magnus_converged
    assert critical.resolution.resolved
    assert abs(critical.max_multiplier / reference.max_multiplier - 1) < MAGNUS_REFINE_TOLERANCE
    assert critical.stable


def test_a_run_too_short_for_the_linear_growth_is_unsettled_not_decays():
    # The lag tongue's middle (Phi = 180 deg, s = 0.873, e = e_A = 0; mu = +1.461, ln max|mu|
    # = 0.379 at N = 6, measured): one period grows a start by e^0.379 = 1.46 < 2, so its
    # envelope stays below twice the start, which a linearly stable point would call decays;
    # an unstable one run too briefly is unsettled. Ten periods grow it e^3.8 = 44 times.
    short = _run(UNCOUPLED, 180.0, 0.873, periods=1)
    assert not short.critical.stable and short.critical.growth_per_period < math.log(2.0)
    assert [s.outcome for s in short.starts] == ["unsettled", "unsettled"]
    longer = _run(UNCOUPLED, 180.0, 0.873, periods=10)
    assert all(s.outcome != "decays" for s in longer.starts)
