"""flapwing paper-check: agreement arithmetic, spot checks, fliers, the command end to end.

The synthetic verdict maps below are drawn so that every count can be done by hand; the
real-chain numbers are in docs/derivations/where_the_paper_is_wrong.md and in the slow test at the
end.
"""

import json

import numpy as np
import pytest
from flapwing.mjcf.diagrams.ladder import extrapolate
from flapwing.validation.cli import main
from flapwing.validation.paper import agreement, spot_checks
from flapwing.validation.paper import fliers as flier_check
from flapwing.validation.paper.check import THIN_TONGUE_MODELS
from flapwing.validation.paper.check_records import ModelSummary, PaperCheckReport, ThetaCheck
from flapwing.validation.paper.spot_records import TRUNCATION_TOLERANCE
from flapwing.validation.runs.sweep import ResultStore, run_sweep


def _maps():
    """20 x 20: a 6 x 6 block shifted by one row, and a 5 x 5 block in the model only."""
    reference = np.zeros((20, 20), dtype=bool)
    model = np.zeros((20, 20), dtype=bool)
    reference[2:8, 2:8] = True
    model[3:9, 2:8] = True
    model[12:17, 12:17] = True
    return model, reference


def test_verdict_agreement_counts_far_and_near_points_by_hand():
    model, reference = _maps()
    result = agreement.verdict_agreement(model, reference)
    far, near = result.far, result.near
    # the one-row shift disagrees on row 2 (chain only) and row 8 (model only), 6 points each,
    # all next to a boundary; of the 5 x 5 block only its 3 x 3 interior is a cell away from
    # its edge
    assert far.model_only == 9 and far.reference_only == 0
    assert near.model_only == 6 + 16 and near.reference_only == 6
    assert far.points + near.points == 400
    assert far.agreement == pytest.approx((far.points - 9) / far.points)
    assert result.model_unstable == (36 + 25) / 400
    assert result.agreement == (400 - 6 - 6 - 25) / 400


def test_agreement_fails_on_maps_of_other_shapes():
    with pytest.raises(ValueError):
        agreement.verdict_agreement(np.zeros((3, 3), bool), np.zeros((3, 4), bool))


def test_disagreement_regions_give_phi_and_s_extents():
    model, reference = _maps()
    strokes, ratios = np.linspace(0.0, 190.0, 20), np.linspace(0.0, 3.8, 20)  # 10 deg, 0.2
    found = agreement.disagreement_regions(model, reference, strokes, ratios)
    assert len(found.regions) == 1
    region = found.regions[0]
    assert region.points == 25 and region.far_points == 9 and region.model_unstable
    assert region.phi_deg == [120.0, 160.0]
    assert region.s == pytest.approx([2.4, 3.2])
    assert (found.small_regions, found.small_points) == (2, 12)  # the two shifted rows
    text = agreement.describe_region(region, "paper", "chain")
    assert text.startswith("Φ 120–160°, s 2.40–3.20 (25 points, 9 away from boundaries)")
    assert text.endswith("paper unstable, chain stable")


def test_attribution_names_the_step_that_settles_each_verdict():
    reference = np.array([True, True, True, False, True])
    ladder = [
        np.array([True, False, False, True, False]),  # the paper: agrees only at point 0
        np.array([True, True, False, True, False]),  # step 1 settles point 1
        np.array([True, True, True, True, True]),  # step 2 settles points 2 and 4
        np.array([True, True, True, True, False]),  # step 3 breaks point 4 again
    ]
    cause = agreement.attribute_steps(ladder, reference)
    # point 3 disagrees all the way: a residual (4); point 4 is settled by step 2 and broken
    # again by step 3: the last model disagrees, a residual as well
    assert cause.tolist() == [-1, 1, 2, 4, 4]


def test_chain_extrapolation_keeps_points_unstable_at_every_n_unstable():
    # measured per-N values of the reduced chain at Phi = 180 deg, s = 0.1, Theta = 120 deg;
    # a first-order step in max|mu| itself gives 2 x 9.5e65 - 6.3e71 < 0, i.e. "stable"
    deep = np.array([1.05247152e74, 6.34838588e71, 9.54797968e65]).reshape(3, 1, 1)
    limit, _order = extrapolate(deep)
    assert limit[0, 0] > 1e50
    # near |mu| = 1 the growth converges at first order to 0: the limit is 1 (stable)
    near_one = np.exp(np.array([4e-3, 2e-3, 1e-3])).reshape(3, 1, 1)
    limit, order = extrapolate(near_one)
    assert limit[0, 0] == pytest.approx(1.0, abs=1e-12) and order[0, 0] == pytest.approx(1.0)


def test_spot_sample_is_seeded_nested_and_avoids_s_zero():
    strokes, ratios = np.linspace(0, 180, 7), np.linspace(0, 4, 7)
    ten = spot_checks.sample_points(ratios, strokes, 10, seed=3)
    assert spot_checks.sample_points(ratios, strokes, 4, seed=3) == ten[:4]
    assert spot_checks.sample_points(ratios, strokes, 10, seed=3) == ten
    assert len(set(ten)) == 10 and all(row > 0 for row, _ in ten)
    assert spot_checks.sample_points(ratios, strokes, 10, seed=4) != ten


def test_spot_sample_of_an_adaptive_mesh_keeps_the_order_and_skips_filled_points():
    # a filled point of an adaptive chain mesh has no value (NaN at every N): the sample
    # passes over it and keeps the permutation's order, so with every point computed it is
    # the full mesh's sample, bit for bit
    strokes, ratios = np.linspace(0, 180, 7), np.linspace(0, 4, 7)
    everything = spot_checks.sample_points(ratios, strokes, 42, seed=3)
    computed = np.ones((7, 7), dtype=bool)
    assert spot_checks.sample_points(ratios, strokes, 42, 3, computed) == everything
    computed[::2, 1::2] = False
    kept = [p for p in everything if computed[p]]
    assert spot_checks.sample_points(ratios, strokes, 5, 3, computed) == kept[:5]
    first_values = np.where(computed, 2.0, np.nan)
    first_values[:, 0] = 1.0  # stable points for the informative choice
    plan = spot_checks.SpotPlan((8, 3, 1), 2, seed=3)
    for points in spot_checks.checked_points(strokes, ratios, plan, first_values):
        assert points and all(computed[p] for p in points)
    stepped = spot_checks.time_stepped_points(strokes, ratios, plan, first_values)
    assert len(stepped) == 2 and all(computed[p] for p in stepped)


def test_spot_checks_judge_boundaries_of_an_adaptive_mesh_by_the_ladder_verdict():
    # a per-N diagram of an adaptive mesh: at a filled point its own max|mu| is NaN (reads
    # as stable), so the boundaries the spot checks count come from the ladder's verdict there
    from flapwing.modal.diagram import StabilityDiagram

    values = np.array([[2.0, np.nan, np.nan], [1.0, np.nan, 3.0]])
    computed = ~np.isnan(values)
    ladder = np.array([[True, True, True], [False, True, True]])
    diagram = StabilityDiagram(
        np.arange(3.0), np.arange(2.0), values, np.zeros((2, 3), dtype=np.int32), {},
        {"computed": computed, "ladder_unstable": ladder},
    )  # fmt: skip
    assert spot_checks._segment_verdicts(diagram).tolist() == ladder.tolist()
    del diagram.arrays["computed"]
    assert spot_checks._segment_verdicts(diagram).tolist() == diagram.unstable.tolist()


def test_paper_check_adaptive_option_reaches_the_chain_diagrams_and_the_report():
    from flapwing.mjcf.diagrams.adaptive_mesh import AdaptiveMesh
    from flapwing.validation.cli.check import paper_check as command
    from flapwing.validation.cli.main import build_parser
    from flapwing.validation.paper.check_report import _adaptive_note

    arguments = build_parser().parse_args(["paper-check", "--adaptive", "8"])
    assert command._settings(arguments).adaptive == AdaptiveMesh(8)
    assert command._settings(build_parser().parse_args(["paper-check"])).adaptive is None
    chain = ModelSummary("chain", 0.5, 1.0, computed_fraction=0.179)
    nothing = agreement.Regions([], 0, 0)
    same = agreement.verdict_agreement(np.zeros((3, 3), bool), np.zeros((3, 3), bool))
    entry = ThetaCheck(
        theta_deg=120.0,
        models={"chain": chain},
        **dict.fromkeys(("agreement", "mode_convergence", "thin_tongues"), {}),
        **dict.fromkeys(("paper_wrong", "lag_kinematics", "section_residual"), nothing),
        paper_wrong_causes={},
        own_wing_corrected=same,
        own_wing_corrected_regions=nothing,
    )
    report = PaperCheckReport(settings={"adaptive": AdaptiveMesh(8).describe()}, thetas=[entry])
    (note, _) = _adaptive_note(report)
    assert "every 8 points" in note and "17.90 % at Θ = 120°" in note
    assert _adaptive_note(PaperCheckReport(settings={"adaptive": None}, thetas=[])) == []


def test_stepped_points_alternate_moderately_unstable_and_stable():
    values = np.array([[1.0, 3.0, 1e4], [1.0, 50.0, 1.0]])
    sample = [(0, 2), (0, 1), (0, 0), (1, 1), (1, 0)]
    chosen = spot_checks.informative_points(sample, values, 1e-5, 3)
    # 1e4 is too unstable for MuJoCo's finite differences; then unstable, stable, unstable
    assert chosen == [(0, 1), (0, 0), (1, 1)]


def test_flier_boxes_on_the_121_mesh():
    from flapwing.modal.definition.fliers import TABLE_1
    from flapwing.modal.diagram import paper_axes

    strokes, ratios = paper_axes(121)  # 1.5 deg and 1/30 apart
    boxes = {f.name: flier_check.flier_box(f, strokes, ratios) for f in TABLE_1}
    # Manduca: Phi 115.5, 117, 118.5, 120; s = k/30 for k = 35..46
    assert boxes["Manduca sexta"].sum() == 4 * 12
    assert boxes["NASA Langley test bed"].sum() == 1  # Phi = 45, s = 1: mesh points
    assert boxes["University of Maryland test bed"].sum() == 97  # nearest Phi, s 0.8..4
    assert boxes["Robofly test bed"] is None and boxes["Insects"] is None


@pytest.mark.concurrency
def test_spot_check_sweep_resumes_bit_identically(tmp_path):
    from flapwing.modal.definition.wing import baseline

    strokes, ratios = np.linspace(0, 180, 5), np.linspace(0, 4, 5)
    plan = spot_checks.SpotPlan((3, 2, 1), 0, seed=1)
    values = np.ones((5, 5))
    items = spot_checks.spot_items(baseline(), 120.0, strokes, ratios, (4, 8, 16), plan, values)
    assert len(items) == 6

    def interrupt(done, _total):
        if done == 2:
            raise KeyboardInterrupt

    store = ResultStore(tmp_path / "interrupted.jsonl")
    with pytest.raises(KeyboardInterrupt):
        run_sweep(items, store, workers=1, progress=interrupt)
    kept = len(store.load())
    assert 2 <= kept < 6
    resumed = run_sweep(items, store, workers=2)
    assert len(store.path.read_text().splitlines()) == 6  # nothing computed twice
    straight = run_sweep(items, ResultStore(tmp_path / "straight.jsonl"), workers=1)
    for key, record in straight.items():
        ours = {k: v for k, v in resumed[key]["value"].items() if k != "seconds"}
        theirs = {k: v for k, v in record["value"].items() if k != "seconds"}
        assert ours == theirs  # bit for bit: every float compared exactly


TINY = [
    "paper-check",
    "--theta",
    "120",
    "--grid",
    "7",
    "--segments",
    "10,20,40",
    "--modes",
    "1,1",
    "--check-modes",
    "2,1",
    "--spot-points",
    "3,1,0",
    "--stepped-points",
    "1",
    "--quiet",
]


def _strict(text):
    def refuse(constant):
        raise ValueError(constant)

    return json.loads(text, parse_constant=refuse)


@pytest.mark.concurrency
def test_paper_check_command_end_to_end_and_resumes(tmp_path, capsys):
    out = tmp_path / "check"
    assert main([*TINY, "--out", str(out)]) == 0
    report = _strict((out / "report.json").read_text())
    entry = report["thetas"][0]
    assert entry["theta_deg"] == 120.0
    assert set(entry["agreement"]) >= {"section", "paper", "printed"}
    # ladders start at N = 10 (options.LADDER_MINIMUM_SEGMENTS); no whole-chain check at N = 40,
    # whose Magnus reference alone would triple the test's time
    assert [p["segments"] for p in entry["spot_checks"]["points"]] == [10, 10, 10, 20]
    assert len(entry["spot_checks"]["stepped"]) == 1
    assert entry["hawkmoth"]["verdicts"]["chain"]["unstable"] is not None
    for name in ("report.md", "theta120.png", "spot_checks.png", "theta120/section.npz"):
        assert (out / name).exists(), name
    assert "Where the paper's verdict" in (out / "report.md").read_text()
    assert set(entry["thin_tongues"]) == {*THIN_TONGUE_MODELS, "printed-vs-converged"}
    assert "Thin tongues" in (out / "report.md").read_text()
    assert not list(out.rglob("*.partial.npz"))
    stored = (out / "spot_checks.jsonl").read_text()
    before = (out / "report.json").read_bytes()
    capsys.readouterr()
    # the rerun reuses every diagram and spot check: the same report, byte for byte
    assert main([*TINY, "--out", str(out)]) == 0
    assert (out / "spot_checks.jsonl").read_text() == stored
    assert (out / "report.json").read_bytes() == before


@pytest.mark.slow
def test_reduced_chain_within_the_truncation_tolerance_at_real_points():
    # The truncation target (1e-3 relative on max|mu|) at N = 20, Theta = 120 deg, against the
    # whole chain in continuous time, at points of moderate growth (max|mu| <= 100: the range
    # in which the reduction is claimed to hold, docs/derivations/where_the_paper_is_wrong.md,
    # section 2).
    # The reduced value is the chain diagram's own (the sweep kernel on the reduced system).
    from flapwing.mjcf.estimators import chain_floquet
    from flapwing.modal.definition.conditions import FlightCondition
    from flapwing.modal.definition.wing import baseline

    wing = baseline()
    for phi, ratio in ((150.0, 0.85), (150.0, 1.3), (120.0, 1.1), (60.0, 2.1), (90.0, 3.0)):
        whole = spot_checks.unreduced_point(wing, phi, ratio, 120.0, 20)
        assert whole["magnus_converged"]
        reduced = chain_floquet(wing, FlightCondition(phi, ratio, 120.0), 20, "reduced")
        error = abs(reduced.max_multiplier - whole["max_multiplier"]) / whole["max_multiplier"]
        assert error <= TRUNCATION_TOLERANCE, (phi, ratio, error)


def test_thin_tongues_are_counted_by_tongue_and_by_point():
    # a hand-made pair of verdict maps, s = 0.4 .. 2.6 in steps of 0.2 (rows 6..11 above the
    # band edge s = 1.5: 72 points). The reference has four tongues: A (column 1, rows 7..10),
    # B (a diagonal of three cells, 8-connected), C (rows 4..7 of columns 10..11, crossing
    # s = 1.5: its band part counts) and D (below the band: not counted). The model has A
    # shifted by one column (found, not overlapping), B exactly, no C, and one spurious cell
    # two cells from B (beyond the one-cell widening)
    ratios = np.round(np.linspace(0.4, 2.6, 12), 12)
    reference = np.zeros((12, 12), dtype=bool)
    model = np.zeros_like(reference)
    reference[7:11, 1] = True  # A
    model[7:11, 2] = True  # A shifted
    for row, column in ((7, 5), (8, 6), (9, 7)):  # B
        reference[row, column] = model[row, column] = True
    reference[4:8, 10:12] = True  # C
    reference[0:3, 5] = True  # D
    model[11, 9] = True  # spurious
    result = agreement.tongue_agreement(model, reference, ratios)
    assert (result.reference_tongues, result.found, result.overlapped) == (3, 2, 1)
    assert (result.model_tongues, result.spurious) == (3, 1)
    # widths per column in the band: A 4; B 1, 1, 1; C's band part 2, 2
    assert (result.width_cells.median, result.width_cells.max) == (1.5, 4)
    # by point: 72 in the band, of which A, A shifted, C's band part and the spurious cell
    # disagree (4 + 4 + 4 + 1); all but one next to a verdict change: (6, 11), whose 3 x 3
    # neighbourhood, clipped at the mesh edge, lies inside C
    far, near = result.far, result.near
    assert far.points + near.points == 72
    assert far.agree + near.agree == 72 - 13
    assert far.differ == 1
