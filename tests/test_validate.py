"""The validation sweep: resumable store, Dask on a real LocalCluster, TOML cases, exit status."""

import subprocess
import sys

import pytest
from flapwing.modal.definition.errors import ParameterError
from flapwing.validation.crosscheck.cases import load_cases, named_cases
from flapwing.validation.crosscheck.chain_points import chain_multiplier, work_items
from flapwing.validation.runs.sweep import ResultStore, WorkItem, run_sweep


def _square(x):
    return x * x


def _fails_once_then_works(flag_path):
    import os

    if not os.path.exists(flag_path):
        open(flag_path, "w").close()
        raise RuntimeError("transient failure")
    return 42


@pytest.mark.concurrency
def test_resume_never_recomputes_finished_items(tmp_path):
    store = ResultStore(tmp_path / "points.jsonl")
    items = [WorkItem(f"x{i}", _square, (i,)) for i in range(6)]
    run_sweep(items[:3], store, workers=2)
    progress = []
    results = run_sweep(
        items, store, workers=2, progress=lambda done, _total: progress.append(done)
    )
    assert progress[0] == 3 and progress[-1] == 6  # three were already finished
    assert [results[f"x{i}"]["value"] for i in range(6)] == [i * i for i in range(6)]
    assert len((tmp_path / "points.jsonl").read_text().splitlines()) == 6  # each item stored once


def test_a_line_cut_by_a_crash_is_recomputed(tmp_path):
    store = ResultStore(tmp_path / "points.jsonl")
    run_sweep([WorkItem("a", _square, (3,))], store, workers=1)
    with open(store.path, "a") as stream:
        stream.write('{"key": "b", "val')  # interrupted mid-write
    results = run_sweep(
        [WorkItem("a", _square, (3,)), WorkItem("b", _square, (4,))], store, workers=1
    )
    assert results["b"]["value"] == 16


def test_failures_are_retried_and_recorded(tmp_path):
    store = ResultStore(tmp_path / "points.jsonl")
    items = [
        WorkItem("flaky", _fails_once_then_works, (str(tmp_path / "flag"),)),
        WorkItem("broken", _square, ("not a number",)),
    ]
    results = run_sweep(items, store, workers=1, retries=1)
    assert results["flaky"]["value"] == 42 and results["flaky"]["attempts"] == 2
    assert "TypeError" in results["broken"]["error"]


def _slow_square(x):
    import time

    time.sleep(0.2)
    return x * x


@pytest.mark.concurrency
def test_interrupted_sweep_keeps_what_finished_and_resumes(tmp_path):
    # Ctrl-C (here from the progress callback) after two items: they are in the store, the
    # rest is computed by the rerun, and every item is stored exactly once
    store = ResultStore(tmp_path / "points.jsonl")
    items = [WorkItem(f"x{i}", _slow_square, (i,)) for i in range(8)]

    def interrupt(done, _total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(items, store, workers=1, progress=interrupt)
    kept = store.load()
    assert len(kept) >= 2 and all(kept[k]["value"] == int(k[1:]) ** 2 for k in kept)
    progress = []
    results = run_sweep(
        items, store, workers=2, progress=lambda done, _total: progress.append(done)
    )
    assert progress[0] == len(kept)
    assert [results[f"x{i}"]["value"] for i in range(8)] == [i * i for i in range(8)]
    assert len(store.path.read_text().splitlines()) == 8


def test_other_settings_never_reuse_stored_chain_values():
    # the same case name with another chain wing (a user case edited between runs): every key
    # carries a digest of the inputs, so no stored value of the old wing is picked up
    from dataclasses import replace

    from flapwing.modal.definition.wing import baseline

    case = named_cases()["bending-lag"]
    edited = replace(case, chain_wing=baseline(cg_offset=0.0, centroid_offset=0.0, chord=0.2))
    old, new = work_items([case], (4, 8)), work_items([edited], (4, 8))
    assert [i.key.split("#")[0] for i in old] == [i.key.split("#")[0] for i in new]
    assert not {i.key for i in old} & {i.key for i in new}


@pytest.mark.concurrency
def test_dask_localcluster_path_runs_real_chain_points(tmp_path):
    from dask.distributed import LocalCluster

    case = named_cases()["bending-lag"]
    items = work_items([case], segments=(4, 6))
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        results = run_sweep(
            items, ResultStore(tmp_path / "points.jsonl"), scheduler=cluster.scheduler_address
        )
    local = chain_multiplier(case.chain_wing, 180.0, 0.873, 0.0, 4, 0.0)
    assert results[items[0].key]["value"] == pytest.approx(
        local, rel=1e-12
    )  # same numbers on the cluster
    # N = 4, 6 (continuous time), MuJoCo's time-stepped map at N = 4 for three steps, and the
    # rollout fit
    assert len(results) == len(items) == 6 and all("value" in r for r in results.values())


def test_user_cases_from_toml(tmp_path):
    path = tmp_path / "cases.toml"
    path.write_text("""
[[case]]
name = "stiff-lag"
points = [[180.0, 0.873]]
tolerance = 1e-9
chain = { wing = { cg_offset = 0.0, centroid_offset = 0.0 } }
modal = { wing = { cg_offset = 0.0, centroid_offset = 0.0 }, modes = { bending = 6, torsion = 0 } }
""")
    cases = load_cases(path)
    assert cases["stiff-lag"].reference.wing.bending_modes == 6
    bad = tmp_path / "bad.toml"
    bad.write_text("[[case]]\nname = 'x'\npoints = [[90, 1]]\nspeed = 3\n")
    with pytest.raises(ParameterError, match="unknown key"):
        load_cases(bad)
    # an impossible tolerance makes `flapwing validate` exit 4: the report is written, a
    # tolerance was missed (neither a bug, 1, nor bad input, 2)
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "flapwing.validation.cli",
            "validate",
            "--cases-file",
            str(path),
            "--case",
            "stiff-lag",
            "--quick",
            "--quiet",
            "--out",
            str(tmp_path / "out"),
        ],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 4, run.stderr
    assert "DISAGREES" in (tmp_path / "out" / "report.md").read_text()
    assert "FAILED (0 of 1 asserted cases)" in run.stdout
