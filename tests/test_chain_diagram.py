"""Chain diagrams (mjcf.diagrams.ladder): the reduced chain through the Floquet kernels.

The reduced chain (mjcf.linear.reduced) must give what the unreduced chain gives, the sweep must
run it for every N of a ladder and every Theta, and the command must resume per N.
"""

import json

import numpy as np
import pytest
from flapwing.mjcf.chain.calibration import block_frequencies
from flapwing.mjcf.chain.model import build_chain
from flapwing.mjcf.diagrams.ladder import compute_chain_diagram, extrapolate, resolved_points
from flapwing.mjcf.estimators import chain_floquet
from flapwing.mjcf.linear.reduced import RETAINED_MODES, chain_modes
from flapwing.modal.beam.drive_terms import drive_terms
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.wing import baseline
from flapwing.modal.diagram import StabilityDiagram
from flapwing.modal.solvers.extrapolation import richardson
from flapwing.modal.solvers.frame_stiffness import FrameRateStiffness
from flapwing.validation.cli import main


@pytest.mark.parametrize("segments", [40, 80])
@pytest.mark.parametrize("theta", [0.0, 120.0])
def test_drive_terms_reproduce_every_identified_chain(segments, theta):
    # the identified matrices carry difference noise (1e-13..2e-10 of the largest term); the
    # decomposition must cut it and still rebuild K(tau) to RECONSTRUCTION (it raised at
    # N = 40 before the cut was made relative to the largest term)
    reduced = chain_modes(baseline(), segments).reduced()
    stiffness = FrameRateStiffness(reduced, baseline().kinematics, theta, 180.0)
    terms = drive_terms(stiffness)
    # as Eq. (36): the wing plane's symmetry leaves Q_xx, Q_yy, Q_zz, Q_xy and L_z
    # (docs/derivations/lag_kinematics.md, 1), and at Theta = 0 only Q_yy acts
    assert terms.matrices.shape[0] == (1 if theta == 0.0 else 5)
    assert reduced.mass.shape[0] < 0.75 * 2 * segments  # reduced, not the whole chain


def test_a_basis_of_most_of_the_chain_is_the_whole_chain():
    # mjcf.linear.reduced.WHOLE_CHAIN_FRACTION: at N = 20 the 16 modes and their static corrections
    # would be 37 of the 40 coordinates; the whole chain is used, in its modal coordinates
    # (K_e diagonal: the squared nonrotating frequencies, to round-off of the eigensolver)
    modes = chain_modes(baseline(), 20)
    whole = modes.reduced()
    assert whole.mass.shape[0] == 40
    np.testing.assert_allclose(np.sqrt(np.diag(whole.elastic_stiffness)), modes.frequencies, 1e-9)
    # a true reduction: 8 modes and 9 static corrections, the 17 coordinates
    # docs/derivations/where_the_paper_is_wrong.md quotes (a regression count of
    # mjcf.linear.reduced)
    assert modes.reduced(modes=8, ritz_tolerance=1e-6).mass.shape[0] == 17


def test_points_below_the_basis_reach_are_not_resolved():
    # mjcf.linear.reduced.BASIS_REACH = 10: at N = 40 the lowest truncated nonrotating
    # frequency is omega_17 = 63.4 omega_w1, so below s = 10/63.4 = 0.158 the truncated modes
    # lie within 10 flap frequencies and a point is not resolved whatever its max|mu| (at
    # s = 1/30 a point of max|mu| = 13.6 was measured 2.6e-3 off); at N = 20 the basis is the
    # whole chain and nothing is truncated
    assert chain_modes(baseline(), 20).lowest_truncated_frequency() == np.inf
    reach = chain_modes(baseline(), 40).lowest_truncated_frequency()
    # independently: the 17th frequency of MuJoCo's own mass matrix (mj_fullM) and joint
    # springs, hub locked, s = 1, not of the system identified from mj_inverse differences.
    # At rest those differences act on linear spring forces and carry round-off only
    # (measured 1e-14 relative): 1e-9 has a margin of 1e5, and a wrong mode index fails
    chain = build_chain(baseline(), 40, 1.0)
    frequencies = block_frequencies(chain.model, chain.elastic_dofs)
    assert reach == pytest.approx(frequencies[RETAINED_MODES], rel=1e-9)
    ratios, strokes = np.array([0.1, 0.15, 0.16, 0.5]), np.array([30.0, 90.0])
    values = np.ones((4, 2))
    values[3, 1] = 150.0  # above RESOLVED_MAX_MULTIPLIER
    diagrams = [
        StabilityDiagram(strokes, ratios, values, np.ones((4, 2), int), {"basis_minimum_ratio": r})
        for r in (0.0, 10.0 / reach)
    ]
    expected = np.array([[False, False], [False, False], [True, True], [True, False]])
    np.testing.assert_array_equal(resolved_points(diagrams), expected)


def test_reduced_chain_point_equals_the_unreduced_map():
    # the feathering validation point at N = 20: the chain's default basis (there the whole
    # chain, mjcf.linear.reduced) through the adiabatic kernel against the continuous-time map by
    # 4th-order Magnus at 128 steps, whose own error estimate there is ~3e-5 relative
    condition = FlightCondition(150.0, 0.85, 120.0)
    full = chain_floquet(baseline(), condition, segments=20, method="continuous")
    reduced = chain_floquet(baseline(), condition, segments=20, method="reduced")
    assert reduced.max_multiplier == pytest.approx(full.max_multiplier, rel=1e-4)
    # a regression value, not an independent reference: the continuous map's N = 20 value of
    # the full `flapwing validate` run, as docs/results/validation_full.md records it (8.85418,
    # the feathering case at 150 deg, 0.85, 120 deg)
    assert full.max_multiplier == pytest.approx(8.854, rel=1e-3)


def test_chain_diagram_extrapolates_each_point_and_resumes(tmp_path):
    strokes, ratios = np.linspace(120.0, 180.0, 4), np.linspace(0.7, 1.4, 5)
    first = compute_chain_diagram(baseline(), 120.0, (10, 20, 40), tmp_path, strokes, ratios)
    by_segments = first.arrays["max_multiplier_by_segments"]
    assert by_segments.shape == (3, 5, 4)
    assert list(first.arrays["segments"]) == [10, 20, 40]
    # each point is the Richardson limit of its own three growths ln max|mu| (order observed
    # or 1; mjcf.diagrams.ladder.extrapolate), recomputed here from the per-N values
    for index in [(0, 0), (2, 3), (4, 1)]:
        column = np.log(np.maximum(by_segments[(slice(None), *index)], 1.0))
        limit = np.exp(max(0.0, richardson(list(column), 1.0)[0]))
        assert first.max_multiplier[index] == pytest.approx(limit, rel=1e-14)
    assert (by_segments > 1.0 + 1e-5).any() and (by_segments < 1.0 + 1e-10).any()  # both verdicts
    # resolved: max|mu| <= 100 at every N (modal.solvers.resolution.RESOLVED_MAX_MULTIPLIER);
    # s >= 0.7 is above every basis's reach (N = 40: s >= 0.158)
    resolved = first.arrays["resolved"]
    assert np.array_equal(resolved, (by_segments <= 100.0).all(axis=0))
    assert first.metadata["resolved_fraction"] == pytest.approx(resolved.mean())
    # a rerun reuses the three finished per-N diagrams
    files = {p.name: p.stat().st_mtime_ns for p in tmp_path.glob("chain_N*.npz")}
    again = compute_chain_diagram(baseline(), 120.0, (10, 20, 40), tmp_path, strokes, ratios)
    assert {p.name: p.stat().st_mtime_ns for p in tmp_path.glob("chain_N*.npz")} == files
    np.testing.assert_array_equal(again.max_multiplier, first.max_multiplier)
    ratios_by_n = first.metadata["basis_minimum_ratio_by_segments"]
    assert ratios_by_n["10"] == ratios_by_n["20"] == 0.0 and ratios_by_n["40"] > 0.15
    # a file written before basis_minimum_ratio existed gets it back, its values untouched
    older = StabilityDiagram.load(tmp_path / "chain_N40.npz")
    del older.metadata["basis_minimum_ratio"]
    older.save(tmp_path / "chain_N40.npz")
    compute_chain_diagram(baseline(), 120.0, (10, 20, 40), tmp_path, strokes, ratios)
    restored = StabilityDiagram.load(tmp_path / "chain_N40.npz")
    assert restored.metadata["basis_minimum_ratio"] == ratios_by_n["40"]
    np.testing.assert_array_equal(restored.max_multiplier, older.max_multiplier)
    np.testing.assert_array_equal(restored.steps, older.steps)


def test_extrapolation_of_stable_points_stays_on_the_unit_circle():
    # three values at 1 + round-off: an undamped Hamiltonian map has max|mu| >= 1
    values = np.array([1.0 + 3e-15, 1.0 + 1e-15, 1.0]).reshape(3, 1, 1)
    limit, _ = extrapolate(values)
    assert limit[0, 0] == 1.0


def test_diagram_command_with_the_chain_model(tmp_path, capsys):
    out = tmp_path / "chain"
    arguments = [
        "diagram",
        "--model",
        "chain",
        "--segments",
        "10,20,40",
        "--grid",
        "5",
        "--theta",
        "120",
        "--out",
        str(out),
        "--quiet",
    ]
    assert main(arguments) == 0
    printed = capsys.readouterr()
    assert printed.err == "" and len(printed.out.splitlines()) == 1  # --quiet: the result only
    files = sorted(p.name for p in out.iterdir())
    assert files == [
        "chain_N10.json",
        "chain_N10.npz",
        "chain_N20.json",
        "chain_N20.npz",
        "chain_N40.json",
        "chain_N40.npz",
        "diagram.json",
        "diagram.npz",
        "diagram.png",
    ]
    metadata = json.loads((out / "diagram.json").read_text())
    assert metadata["model"] == "chain" and metadata["segments"] == [10, 20, 40]
    # the wing's modal-only entries are not the chain's inputs, so they are not recorded
    assert not {"bending_modes", "torsion_modes", "lag_kinematics"} & set(metadata["wing"])
    with np.load(out / "diagram.npz") as data:
        assert data["max_multiplier_by_segments"].shape == (3, 5, 5)


def test_full_sweep_option_of_the_diagram_command(tmp_path, capsys):
    # --full runs the uniform sweep (no per-N "refined" array); with the modal model it
    # changes nothing, so it is refused as bad input (exit 2, one line)
    common = ["diagram", "--grid", "3", "--theta", "120", "--quiet"]
    out = tmp_path / "full"
    chain = ["--model", "chain", "--segments", "10,20,40", "--out", str(out)]
    assert main([*common, *chain, "--full"]) == 0
    assert "refined" not in StabilityDiagram.load(out / "chain_N40.npz").arrays
    assert main([*common, *chain[:4], "--out", str(tmp_path / "staged")]) == 0
    assert "refined" in StabilityDiagram.load(tmp_path / "staged" / "chain_N40.npz").arrays
    capsys.readouterr()
    assert main([*common, "--full", "--out", str(tmp_path / "modal")]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_adaptive_option_of_the_diagram_command(tmp_path, capsys):
    # --adaptive STRIDE runs the adaptive mesh (mjcf/diagrams/adaptive.py) with that stride
    # and the default margin and oracle: the diagram records them, stores which points were
    # computed, says how many, and keeps the modal oracle's file. (On a mesh this small the
    # margin of 2 cells reaches every point: the filling is tested by
    # test_adaptive_mesh_keeps_every_verdict_and_the_computed_values.)
    out = tmp_path / "adaptive"
    arguments = ["diagram", "--model", "chain", "--segments", "10,20,40", "--grid", "9"]
    arguments += ["--theta", "120", "--adaptive", "4", "--out", str(out), "--quiet"]
    assert main(arguments) == 0
    printed = capsys.readouterr().out
    diagram = StabilityDiagram.load(out / "diagram.npz")
    computed = diagram.arrays["computed"]
    assert computed.any()
    assert f"{computed.mean() * 100:.1f} % of the points computed" in printed
    oracle = StabilityDiagram.load(out / "modal_oracle.npz").metadata["wing"]
    # the oracle is the chain's continuum limit: section lag, k_A = 0, e_A = e
    assert oracle["lag_kinematics"] == "section" and oracle["area_gyration2"] == 0.0
    assert oracle["centroid_offset"] == oracle["cg_offset"]
    metadata = json.loads((out / "diagram.json").read_text())
    assert metadata["computed_fraction"] == pytest.approx(computed.mean())
    assert metadata["shortcuts"]["adaptive"] == {
        "coarse_stride": 4, "margin": 2, "oracle_modes": [4, 2], "oracle": "chain_limit"
    }  # fmt: skip


CLUSTER_MESH = (np.linspace(100.0, 180.0, 4), np.array([0.1, 0.6, 1.0, 1.4]))


def _assert_same_chain_diagram(remote, local):
    np.testing.assert_array_equal(remote.max_multiplier, local.max_multiplier)
    for name in ("max_multiplier_by_segments", "observed_order", "resolved"):
        np.testing.assert_array_equal(remote.arrays[name], local.arrays[name])
    by_segments = local.arrays["max_multiplier_by_segments"]
    assert (by_segments > 1.0 + 1e-5).any() and (by_segments > 1e10).any()  # deep points too


def test_staged_sweep_resumes_an_interrupted_stage_bit_identically(tmp_path):
    # interrupted after the rule stage's first block (N = 4), the stage's checkpoint keeps
    # it: the rerun computes only the other blocks and the diagram is the uninterrupted one
    from flapwing.modal.diagram import run_locally

    strokes, ratios = CLUSTER_MESH
    whole = compute_chain_diagram(
        baseline(), 120.0, (4, 8, 16), tmp_path / "whole", strokes, ratios
    )
    seen = []

    def interrupted(blocks, task):
        for block, result in run_locally(blocks, task):
            yield block, result
            raise KeyboardInterrupt

    def counting(blocks, task):
        for block, result in run_locally(blocks, task):
            seen.append((task.refine, block.segments))
            yield block, result

    out = tmp_path / "resumed"
    with pytest.raises(KeyboardInterrupt):
        compute_chain_diagram(
            baseline(), 120.0, (4, 8, 16), out, strokes, ratios, runner=interrupted
        )
    assert (out / "chain_N4.rule.partial.npz").exists()
    resumed = compute_chain_diagram(
        baseline(), 120.0, (4, 8, 16), out, strokes, ratios, runner=counting
    )
    assert [n for refine, n in seen if not refine] == [8, 16]
    _assert_same_chain_diagram(resumed, whole)
    assert not list(out.glob("*.partial.npz"))


@pytest.mark.concurrency
@pytest.mark.parametrize("workers", [1, 2])
def test_chain_diagram_on_a_local_cluster_is_bit_identical(tmp_path, workers):
    # both stages' blocks (mjcf.diagrams.sweep) on a real Dask LocalCluster of one and two
    # worker processes give the local result bit for bit: the blocks are the same kernel
    # calls on the same reduced chain, one BLAS thread throughout
    from dask.distributed import LocalCluster
    from flapwing.validation.runs.cluster import dask_runner

    strokes, ratios = CLUSTER_MESH
    local = compute_chain_diagram(
        baseline(), 120.0, (4, 8, 16), tmp_path / "local", strokes, ratios
    )
    with LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        remote = compute_chain_diagram(
            baseline(),
            120.0,
            (4, 8, 16),
            tmp_path / "cluster",
            strokes,
            ratios,
            runner=dask_runner(cluster.scheduler_address),
        )
    _assert_same_chain_diagram(remote, local)


def _kill_a_busy_worker(cluster) -> list:
    """SIGKILL the process of a worker that is computing a block; the keys it held."""
    import os
    import signal
    import time

    from dask.distributed import Client

    with Client(cluster.scheduler_address) as client:
        for _ in range(200):
            busy = {a: keys for a, keys in client.processing().items() if keys}
            if busy:
                break
            time.sleep(0.01)
        address, keys = next(iter(busy.items()))
        nanny = next(n for n in cluster.workers.values() if n.worker_address == address)
        os.kill(nanny.pid, signal.SIGKILL)
    return list(keys)


def _with_a_killed_worker(out, strokes, ratios, shortcuts=None):
    """The chain diagram on a LocalCluster of two worker processes, one of them killed
    (SIGKILL) while it computes a block of the chain's first stage; (diagram, the keys the
    killed worker held, the block indices that arrived in each runner call)."""
    from dask.distributed import LocalCluster
    from flapwing.mjcf.diagrams.sweep import ChainShortcuts
    from flapwing.validation.runs.cluster import dask_runner

    lost, calls = [], []
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        runner = dask_runner(cluster.scheduler_address)

        def killing(blocks, task):
            arrived = []
            calls.append(arrived)
            for block, result in runner(blocks, task):
                arrived.append(block.index)
                if hasattr(task, "refine") and not lost:  # a chain stage, not a modal oracle
                    lost.extend(_kill_a_busy_worker(cluster))
                yield block, result

        diagram = compute_chain_diagram(
            baseline(), 120.0, (4, 8, 16), out, strokes, ratios, runner=killing,
            shortcuts=shortcuts or ChainShortcuts(),
        )  # fmt: skip
    return diagram, lost, calls


@pytest.mark.concurrency
def test_chain_diagram_completes_when_a_worker_is_killed_mid_run(tmp_path):
    # one of two worker processes is killed (SIGKILL) while it computes a block, after the
    # first block has arrived: the scheduler runs the lost block again, each block's result
    # is written once (mjcf.diagrams.sweep raises on a block returned twice or missing), and
    # the diagram is the local one bit for bit
    strokes, ratios = CLUSTER_MESH
    local = compute_chain_diagram(
        baseline(), 120.0, (4, 8, 16), tmp_path / "local", strokes, ratios
    )
    remote, lost, calls = _with_a_killed_worker(tmp_path / "cluster", strokes, ratios)
    assert lost  # the killed worker held a block
    assert all(len(arrived) == len(set(arrived)) for arrived in calls)  # every block once
    _assert_same_chain_diagram(remote, local)


def test_skipped_points_need_every_n_unstable_and_an_unstable_limit():
    # mjcf.linear.resolved.skipped_points on rule values built to sit on each side of its three
    # conditions. The worst limit in N is modal.solvers.extrapolation.richardson's at its least
    # accepted order 0.3: sigma_last - EXTRAPOLATION_FACTOR (1 / (2^0.3 - 1) = 4.3263) times
    # the last drop, every sigma moved by RULE_GROWTH_ERROR (0.1) against the limit
    from flapwing.mjcf.linear.resolved import (
        CERTAINLY_UNRESOLVED,
        EXTRAPOLATION_FACTOR,
        RULE_GROWTH_ERROR,
        skipped_points,
    )

    assert EXTRAPOLATION_FACTOR == pytest.approx(4.3263, rel=1e-4)
    assert RULE_GROWTH_ERROR == 0.1 and CERTAINLY_UNRESOLVED == pytest.approx(316.23, rel=1e-4)
    assert CERTAINLY_UNRESOLVED ** (1 - RULE_GROWTH_ERROR) > 100.0  # refined, still > 100
    columns = [
        (1.3, 50.0, 1e12),  # above CERTAINLY_UNRESOLVED, unstable at every N: skipped
        (1.2, 50.0, 1e12),  # N = 10 below refine_above (1.25): refined
        # never above 316: refined unless below a basis reach; rising with margin, so the
        # worst limit is 0.9 ln 200 = 4.77 (against 1.1 ln 50 = 4.30) and 0.9 ln 4 = 1.25
        (2.0, 50.0, 200.0),
        (2.0, 3.0, 4.0),
        # drops: the worst limit 0.9 ln 1e5 - 4.3263 (1.1 ln 1e12 - 0.9 ln 1e5) = -76.3 and,
        # to 1e11, -10.1 are stable, so the verdict is not certain; to 9.5e11 it is 0.71
        (2.0, 1e12, 1e5),
        (2.0, 1e12, 1e11),
        (2.0, 1e12, 9.5e11),
    ]
    values = np.array(columns).T[:, None, :].repeat(2, axis=1)  # (N, rows, columns)
    ratios = np.array([0.1, 1.0])  # the first row below the N = 40 basis reach, 0.5
    skipped = skipped_points(values, ratios, [0.0, 0.0, 0.5], 1.25)
    expected = [
        [True, False, True, True, False, False, True],
        [True, False, False, False, False, False, True],
    ]
    np.testing.assert_array_equal(skipped, np.array(expected))


def test_staged_sweep_skips_only_points_it_can_settle(tmp_path):
    # the staged sweep (mjcf.diagrams.sweep; the default) against the uniform sweep, every
    # strongly unstable point refined: the same verdicts, the same resolved points and
    # resolved values within 1e-4 (the refinement's own tolerance, modal.solvers.frame_stiffness).
    # The mesh reaches max|mu| > 1e10 at s = 0.1 (the basis reach is the synthetic test's:
    # at N <= 20 the basis is the whole chain)
    from flapwing.mjcf.diagrams.sweep import ChainShortcuts

    strokes, ratios = np.linspace(100.0, 180.0, 5), np.array([0.1, 0.4, 0.8, 1.2, 2.0])
    ladder = (4, 8, 16)
    full = compute_chain_diagram(
        baseline(), 120.0, ladder, tmp_path / "full", strokes, ratios,
        shortcuts=ChainShortcuts.none(),
    )  # fmt: skip
    staged = compute_chain_diagram(baseline(), 120.0, ladder, tmp_path / "staged", strokes, ratios)
    np.testing.assert_array_equal(staged.unstable, full.unstable)
    resolved = full.arrays["resolved"]
    np.testing.assert_array_equal(staged.arrays["resolved"], resolved)
    assert resolved.any() and not resolved.all()
    np.testing.assert_allclose(
        staged.max_multiplier[resolved], full.max_multiplier[resolved], rtol=1e-4
    )
    skipped = np.zeros(resolved.shape, dtype=bool)
    for n in ladder:
        per_n = StabilityDiagram.load(tmp_path / "staged" / f"chain_N{n}.npz")
        uniform = StabilityDiagram.load(tmp_path / "full" / f"chain_N{n}.npz")
        refined = per_n.arrays["refined"]
        # the rule's values are kept where not refined, the uniform sweep's where refined
        left = ~refined & (per_n.arrays["rule_max_multiplier"] >= 1.25)
        skipped |= left
        np.testing.assert_array_equal(
            per_n.max_multiplier[~refined], per_n.arrays["rule_max_multiplier"][~refined]
        )
        np.testing.assert_allclose(
            per_n.max_multiplier[refined], uniform.max_multiplier[refined], rtol=1e-4
        )
        # every skipped value is unstable with margin, as the uniform sweep's is
        assert (uniform.max_multiplier[left] > 1.2).all()
    assert skipped.any() and not (skipped & resolved).any()


def test_adaptive_mesh_keeps_every_verdict_and_the_computed_values(tmp_path):
    # The adaptive mesh (mjcf/diagrams/adaptive.py) against the staged sweep of every point
    # on a 17 x 17 mesh at Theta = 120 deg crossing several tongues: the same verdict at all
    # 289 points (filled ones included), and at the computed points the staged sweep's values
    # to round-off (only the make-up of the kernels' chunks differs: measured 2e-11, the
    # bound 1e-9 leaves room for other BLAS builds). A resumed run reuses the per-N files.
    from flapwing.mjcf.diagrams.adaptive_mesh import AdaptiveMesh
    from flapwing.mjcf.diagrams.sweep import ChainShortcuts

    strokes, ratios = np.linspace(60.0, 180.0, 17), np.linspace(0.5, 2.5, 17)
    ladder = (4, 8, 16)
    shortcuts = ChainShortcuts(adaptive=AdaptiveMesh(4, 1, (4, 2)))
    every = compute_chain_diagram(baseline(), 120.0, ladder, tmp_path / "all", strokes, ratios)
    adaptive = compute_chain_diagram(
        baseline(), 120.0, ladder, tmp_path / "adaptive", strokes, ratios, shortcuts=shortcuts
    )
    computed = adaptive.arrays["computed"]
    assert 0 < computed.sum() < computed.size
    assert every.unstable.any() and not every.unstable.all()
    np.testing.assert_array_equal(adaptive.unstable, every.unstable)
    np.testing.assert_allclose(
        adaptive.max_multiplier[computed], every.max_multiplier[computed], rtol=1e-9
    )
    assert np.isnan(adaptive.max_multiplier[~computed]).all()
    assert not adaptive.arrays["resolved"][~computed].any()
    assert adaptive.metadata["computed_fraction"] == pytest.approx(computed.mean())
    left = sorted(p.name for p in (tmp_path / "adaptive").iterdir())
    assert not [name for name in left if "partial" in name]  # checkpoints removed
    again = compute_chain_diagram(
        baseline(), 120.0, ladder, tmp_path / "adaptive", strokes, ratios, shortcuts=shortcuts
    )
    np.testing.assert_array_equal(again.unstable, adaptive.unstable)
    assert again.metadata["elapsed_seconds"] == adaptive.metadata["elapsed_seconds"]


def test_adaptive_mesh_resumes_an_interrupted_level_bit_identically(tmp_path):
    # interrupted at the 7th block of the chain's stages (level 0 has at most six: the rule
    # and the refinement at three N), the level's checkpoints and the modal oracle's file
    # keep the work: the rerun computes only the blocks not yet done, and the diagram is the
    # uninterrupted one to the bit
    from flapwing.mjcf.diagrams.adaptive_mesh import AdaptiveMesh
    from flapwing.mjcf.diagrams.sweep import ChainShortcuts
    from flapwing.modal.diagram import run_locally

    strokes, ratios = np.linspace(60.0, 180.0, 17), np.linspace(0.5, 2.5, 17)
    shortcuts = ChainShortcuts(adaptive=AdaptiveMesh(4, 1, (4, 2)))
    inputs = (baseline(), 120.0, (4, 8, 16))
    chain_blocks = {"whole": 0, "interrupted": 0, "resumed": 0}

    def counting(name, stop_at=None):
        def runner(blocks, task):
            for block, result in run_locally(blocks, task):
                yield block, result
                if hasattr(task, "refine"):  # the chain's stages, not the modal oracle
                    chain_blocks[name] += 1
                    if chain_blocks[name] == stop_at:
                        raise KeyboardInterrupt

        return runner

    whole = compute_chain_diagram(
        *inputs, tmp_path / "whole", strokes, ratios, runner=counting("whole"),
        shortcuts=shortcuts,
    )  # fmt: skip
    out = tmp_path / "resumed"
    with pytest.raises(KeyboardInterrupt):
        compute_chain_diagram(
            *inputs, out, strokes, ratios, runner=counting("interrupted", 7), shortcuts=shortcuts
        )
    assert list(out.glob("chain_N*.level1.partial.npz"))
    assert (out / "modal_oracle.npz").exists()
    resumed = compute_chain_diagram(
        *inputs, out, strokes, ratios, runner=counting("resumed"), shortcuts=shortcuts
    )
    assert chain_blocks["resumed"] == chain_blocks["whole"] - 7
    _assert_same_chain_diagram(resumed, whole)
    for name in ("computed", "unstable"):
        np.testing.assert_array_equal(resumed.arrays[name], whole.arrays[name])
    assert not list(out.glob("*.partial.npz"))


@pytest.mark.concurrency
def test_adaptive_chain_diagram_survives_a_killed_worker_bit_identically(tmp_path):
    # the adaptive mesh's levels (mjcf/diagrams/adaptive.py) on the same cluster, a worker
    # killed during level 0: every level's blocks still arrive once each, and the diagram
    # (filled verdicts included) is the local adaptive one bit for bit
    from flapwing.mjcf.diagrams.adaptive_mesh import AdaptiveMesh
    from flapwing.mjcf.diagrams.sweep import ChainShortcuts

    strokes, ratios = np.linspace(100.0, 180.0, 9), np.linspace(0.1, 1.4, 9)
    shortcuts = ChainShortcuts(adaptive=AdaptiveMesh(4, 1, (4, 2)))
    local = compute_chain_diagram(
        baseline(), 120.0, (4, 8, 16), tmp_path / "local", strokes, ratios, shortcuts=shortcuts
    )
    remote, lost, calls = _with_a_killed_worker(tmp_path / "cluster", strokes, ratios, shortcuts)
    assert lost  # the killed worker held a block
    assert all(len(arrived) == len(set(arrived)) for arrived in calls)  # every block once
    assert 0 < local.arrays["computed"].sum() < local.arrays["computed"].size
    _assert_same_chain_diagram(remote, local)
    for name in ("computed", "unstable"):
        np.testing.assert_array_equal(remote.arrays[name], local.arrays[name])
