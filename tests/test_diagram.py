"""Diagram sweeps: files, resume after interruption, atomicity."""

import json

import numpy as np
import pytest
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.wing import baseline
from flapwing.modal.diagram import (
    StabilityDiagram,
    checkpoint_rows,
    compute_diagram,
    paper_axes,
)
from flapwing.modal.floquet import floquet


@pytest.mark.concurrency
def test_small_diagram_values_match_single_points(tmp_path):
    wing = baseline()
    strokes, ratios = np.linspace(0, 180, 7), np.linspace(0.2, 2.0, 5)
    diagram = compute_diagram(wing, 120.0, strokes, ratios)
    for row, ratio in enumerate(ratios):
        for column, stroke in enumerate(strokes):
            expected = floquet(wing, FlightCondition(stroke, ratio, 120.0)).max_multiplier
            assert diagram.max_multiplier[row, column] == pytest.approx(expected, rel=1e-7)
    path = diagram.save(tmp_path / "d.npz")
    loaded = StabilityDiagram.load(path)
    assert np.array_equal(loaded.max_multiplier, diagram.max_multiplier)
    assert loaded.metadata["feather_stroke_deg"] == 120.0
    assert loaded.metadata["wing"] == wing.describe()
    sidecar = json.loads((tmp_path / "d.json").read_text())
    assert sidecar["solver"]["integrated_period"] == pytest.approx(np.pi)


@pytest.mark.concurrency
def test_interrupted_sweep_resumes_without_recomputing(tmp_path):
    wing = baseline(bending_modes=1, torsion_modes=1)
    strokes, ratios = paper_axes(21)
    checkpoint = tmp_path / "partial.npz"
    calls = []

    def interrupt_after_two_blocks(done, _total):
        calls.append(done)
        if len(calls) == 3:  # the first call reports the resumed rows (none), then one per block
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        compute_diagram(
            wing,
            60.0,
            strokes,
            ratios,
            checkpoint=checkpoint,
            progress=interrupt_after_two_blocks,
            points_per_block=21 * 4,
        )
    assert checkpoint_rows(checkpoint) == 8  # two blocks of four rows survived

    resumed_progress = []
    resumed = compute_diagram(
        wing,
        60.0,
        strokes,
        ratios,
        checkpoint=checkpoint,
        progress=lambda d, _t: resumed_progress.append(d),
        points_per_block=21 * 4,
    )
    assert resumed_progress[0] == 8 and resumed_progress[-1] == 21  # started from the finished rows
    fresh = compute_diagram(wing, 60.0, strokes, ratios)
    assert np.array_equal(resumed.max_multiplier, fresh.max_multiplier)


def _interrupted(checkpoint, theta=0.0, grid=11, blocks=1):
    """Run a single-mode diagram and interrupt it after ``blocks`` blocks of two rows."""
    calls = []

    def interrupt(done, _total):
        calls.append(done)
        if len(calls) == blocks + 1:
            raise KeyboardInterrupt

    strokes, ratios = paper_axes(grid)
    with pytest.raises(KeyboardInterrupt):
        compute_diagram(
            baseline(bending_modes=1, torsion_modes=0),
            theta,
            strokes,
            ratios,
            checkpoint=checkpoint,
            progress=interrupt,
            points_per_block=2 * grid,
        )


def test_checkpoint_of_other_inputs_is_refused_and_kept(tmp_path):
    checkpoint = tmp_path / "partial.npz"
    _interrupted(checkpoint, theta=0.0)
    saved = checkpoint.read_bytes()
    strokes, ratios = paper_axes(11)
    wing = baseline(bending_modes=1, torsion_modes=0)
    with pytest.raises(ParameterError, match="other settings") as info:
        compute_diagram(wing, 90.0, strokes, ratios, checkpoint=checkpoint)
    assert "Theta = 0.0 deg" in str(info.value)  # says which settings it holds
    assert checkpoint.read_bytes() == saved  # never overwritten or deleted
    finished = compute_diagram(wing, 0.0, strokes, ratios, checkpoint=checkpoint)
    assert finished.metadata["resumed_rows"] == 2
    assert np.array_equal(
        finished.max_multiplier, compute_diagram(wing, 0.0, strokes, ratios).max_multiplier
    )


def test_unreadable_checkpoint_is_refused_and_kept(tmp_path):
    checkpoint = tmp_path / "partial.npz"
    checkpoint.write_bytes(b"half a file")
    strokes, ratios = paper_axes(5)
    with pytest.raises(ParameterError, match="cannot be read.*move or delete"):
        compute_diagram(
            baseline(bending_modes=1, torsion_modes=0), 0.0, strokes, ratios, checkpoint=checkpoint
        )
    assert checkpoint.read_bytes() == b"half a file"


def test_cli_interrupt_other_settings_and_resume(tmp_path, monkeypatch, capsys):
    # the whole sequence through main(): Ctrl-C after two blocks keeps them (exit 130); a run
    # with other settings into the same folder is refused and keeps them (exit 2); the same
    # settings resume them and give the diagram of an uninterrupted run, bit for bit
    from flapwing.modal import diagram as diagram_module
    from flapwing.validation.cli import main

    out = tmp_path / "d"

    def arguments(theta="60", folder=out):
        return [
            "diagram",
            "--grid",
            "301",
            "--modes",
            "1,0",
            "--theta",
            theta,
            "--quiet",
            "--out",
            str(folder),
        ]

    original, calls = diagram_module.block_values, []

    def interrupted_block_values(*args):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return original(*args)

    monkeypatch.setattr(diagram_module, "block_values", interrupted_block_values)
    assert main(arguments()) == 130
    capsys.readouterr()
    assert diagram_module.checkpoint_rows(out / "diagram.partial.npz") == 2 * 27  # 8192 // 301 rows
    monkeypatch.setattr(diagram_module, "block_values", original)
    saved = (out / "diagram.partial.npz").read_bytes()
    assert main(arguments(theta="120")) == 2
    assert "diagram.partial.npz" in capsys.readouterr().err
    assert (out / "diagram.partial.npz").read_bytes() == saved
    assert main(arguments()) == 0
    assert "54 rows resumed" in capsys.readouterr().out
    resumed = StabilityDiagram.load(out / "diagram.npz")
    assert resumed.metadata["resumed_rows"] == 54 and not (out / "diagram.partial.npz").exists()
    assert main(arguments(folder=tmp_path / "fresh")) == 0
    fresh = StabilityDiagram.load(tmp_path / "fresh" / "diagram.npz")
    assert np.array_equal(resumed.max_multiplier, fresh.max_multiplier)
    assert np.array_equal(resumed.steps, fresh.steps)


def test_no_partial_file_is_left_when_a_write_fails(tmp_path, monkeypatch):
    from flapwing.modal import results

    def broken(stream, **_arrays):
        stream.write(b"half")
        raise OSError("disk full")

    monkeypatch.setattr(results.np, "savez_compressed", broken)
    with pytest.raises(OSError):
        results.write_npz_atomic(tmp_path / "x.npz", a=np.zeros(3))
    assert list(tmp_path.iterdir()) == []


def test_axes_validation():
    with pytest.raises(ParameterError, match="grid"):
        paper_axes(1)
    with pytest.raises(ParameterError, match="ratios"):
        compute_diagram(baseline(), 0.0, np.linspace(0, 180, 3), np.array([0.5, np.nan]))


@pytest.mark.concurrency
def test_cluster_diagram_is_bit_identical_and_resumes_on_a_local_cluster(tmp_path):
    # the blocks of a diagram on a real Dask LocalCluster (two worker processes): the result
    # equals the local run bit for bit; interrupted after two blocks, the checkpoint keeps
    # them and a rerun on the cluster computes only the missing blocks
    from dask.distributed import LocalCluster
    from flapwing.validation.runs.cluster import dask_runner

    wing = baseline()
    strokes, ratios = paper_axes(41)
    local = compute_diagram(wing, 120.0, strokes, ratios, points_per_block=41 * 5)
    checkpoint, calls = tmp_path / "partial.npz", []

    def interrupt(done, _total):
        calls.append(done)
        if len(calls) == 3:
            raise KeyboardInterrupt

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        runner = dask_runner(cluster.scheduler_address)
        with pytest.raises(KeyboardInterrupt):
            compute_diagram(
                wing,
                120.0,
                strokes,
                ratios,
                checkpoint=checkpoint,
                progress=interrupt,
                points_per_block=41 * 5,
                runner=runner,
            )
        kept = checkpoint_rows(checkpoint)
        assert kept >= 10 and kept % 5 == 0
        resumed = compute_diagram(
            wing,
            120.0,
            strokes,
            ratios,
            checkpoint=checkpoint,
            points_per_block=41 * 5,
            runner=runner,
        )
    assert resumed.metadata["resumed_rows"] == kept
    assert np.array_equal(resumed.max_multiplier, local.max_multiplier)
    assert np.array_equal(resumed.steps, local.steps)
