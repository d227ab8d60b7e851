"""``flapwing benchmark --quick`` end to end: files, JSON structure, sane numbers, resume.

Timings are not checked (the machine is shared); the numbers that are checked are the
method's: on the 41 x 41 quick mesh at 2 + 1 modes the adiabatic diagram must agree with the
splitting method everywhere and with DOP853 at every sampled point, within the adiabatic
method's measured error (docs/derivations/floquet_method.md: below 1e-5 relative per Phi band, 2e-5
allowed as in tests/test_adiabatic.py) and on the unit circle to round-off at stable points.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

RULE_TOLERANCE = 2e-5  # relative on max|mu| (tests/test_adiabatic.py)
ROUND_OFF = 1e-12


def _strict(text: str):
    def refuse(constant):
        raise ValueError(f"not strict JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "b"
    child = subprocess.run(
        [sys.executable, "-m", "flapwing.validation.cli", "benchmark", "--quick", "--quiet"]
        + ["--out", str(out)],
        capture_output=True,
        text=True,
    )
    assert child.returncode == 0, child.stderr
    return out, child.stdout


def test_quick_benchmark_writes_the_tables_and_strict_json(quick):
    out, stdout = quick
    assert stdout == (out / "benchmark.md").read_text()
    assert stdout.startswith("# Benchmark: stability diagrams\n\n41 × 41 diagrams, Θ = 120°")
    assert "| 2 + 1 |" in stdout
    report = _strict((out / "benchmark.json").read_text())
    assert report["grid"] == 41 and report["points"] == 41 * 41
    assert [case["modes"] for case in report["cases"]] == [[2, 1]]
    assert (out / "diagrams" / "2_1" / "diagram.npz").exists()
    references = _strict((out / "references_2_1.json").read_text())
    assert references["fingerprint"]["rtol"] == 1e-12 and references["values"]


def test_quick_benchmark_numbers_are_sane(quick):
    case = _strict((quick[0] / "benchmark.json").read_text())["cases"][0]
    for run in ("cold", "warm"):
        timing = case["adiabatic"][run]
        assert 0 < timing["sweep_seconds"] < timing["seconds"]
        assert 100 < timing["peak_rss_mb"] < 4000  # a Python process with numpy, numba, scipy
        assert len(timing["load_before"]) == 3
    split = case["splitting"]
    assert split["scope"] == "whole mesh" and split["points"] == 41 * 41
    assert split["mesh_seconds"] == pytest.approx(split["seconds"])  # not extrapolated
    assert split["against_adiabatic"]["mismatches"] == 0
    assert split["against_adiabatic"]["max_relative_error_unstable"] < RULE_TOLERANCE
    ivp = case["solve_ivp"]
    assert ivp["points"] == 2 and ivp["mesh_seconds"] == pytest.approx(
        ivp["seconds_per_point"] * 41 * 41
    )
    dop853 = case["dop853"]
    classes = dop853["classes"]
    assert classes["random"]["adiabatic"]["points"] == 12
    thin = classes["thin tongue"]["adiabatic"]["points"]
    assert thin == min(4, dop853["thin_tongue_points_in_diagram"]) and thin > 0
    assert classes["thin-tongue neighbours"]["adiabatic"]["points"] == 2 * thin
    for name, both in classes.items():
        for method in ("adiabatic", "splitting"):
            result = both[method]
            assert result["mismatches"] == 0, (name, method, result)
            if result["max_relative_error_unstable"] is not None:
                assert result["max_relative_error_unstable"] < RULE_TOLERANCE
            if result["max_excess_stable"] is not None:
                assert result["max_excess_stable"] < ROUND_OFF
    # the thin points are the diagram's: unstable there; DOP853 agrees (no mismatch above)
    assert classes["thin tongue"]["adiabatic"]["unstable"] == thin
    assert classes["thin-tongue neighbours"]["adiabatic"]["unstable"] == 0


def test_references_resume_from_the_output_folder(quick):
    # the same plan again: every reference is found in OUT/references_2_1.json
    from dataclasses import asdict, replace

    from flapwing.modal.definition.wing import baseline
    from flapwing.modal.diagram import StabilityDiagram
    from flapwing.modal.solvers.stiffness import PeriodicStiffness
    from flapwing.validation.benchmark.modal import QUICK, BenchmarkPlan, verdicts_against_dop853

    out = quick[0]
    plan = replace(BenchmarkPlan(), **QUICK, quiet=True)
    diagram = StabilityDiagram.load(out / "diagrams" / "2_1" / "diagram.npz")
    stiffness = PeriodicStiffness(baseline(), 120.0)
    again = asdict(verdicts_against_dop853(plan, stiffness, diagram, (2, 1), out))
    first = _strict((out / "benchmark.json").read_text())["cases"][0]["dop853"]
    assert again["references"]["computed"] == 0 and first["references"]["computed"] > 0
    assert again["classes"] == first["classes"]


def test_thin_tongue_points_and_stratified_columns():
    from flapwing.validation.benchmark.modal import stratified_columns, thin_tongue_points

    unstable = np.zeros((6, 3), dtype=bool)
    unstable[2, 0] = True  # thin: rows 1 and 3 stable
    unstable[3:5, 1] = True  # two rows thick: not thin
    unstable[0, 2] = True  # on the edge: no lower neighbour, not counted
    assert thin_tongue_points(unstable).tolist() == [[2, 0]]
    columns = stratified_columns(601, 8, np.random.default_rng(0))
    bands = np.array_split(np.arange(601), 8)
    assert len(columns) == 8 and all(c in band for c, band in zip(columns, bands))


def test_references_are_reused_from_an_earlier_output_folder(quick, tmp_path):
    # --reuse-references OUT of an earlier run: its references_2_1.json (what the benchmark
    # writes) is found and every reference is reused, none computed (before, only
    # refs_NW_NG.json was looked for, and "0 reused")
    from dataclasses import asdict, replace

    from flapwing.modal.definition.wing import baseline
    from flapwing.modal.diagram import StabilityDiagram
    from flapwing.modal.solvers.stiffness import PeriodicStiffness
    from flapwing.validation.benchmark.modal import QUICK, BenchmarkPlan, verdicts_against_dop853

    out = quick[0]
    plan = replace(BenchmarkPlan(), **QUICK, quiet=True, reuse_references=out)
    diagram = StabilityDiagram.load(out / "diagrams" / "2_1" / "diagram.npz")
    again = asdict(
        verdicts_against_dop853(
            plan, PeriodicStiffness(baseline(), 120.0), diagram, (2, 1), tmp_path
        )
    )
    first = _strict((out / "benchmark.json").read_text())["cases"][0]["dop853"]
    assert again["references"]["computed"] == 0
    assert again["references"]["reused"] == first["references"]["computed"] > 0
    assert again["classes"] == first["classes"]


def test_mujoco_benchmark_times_both_maps_and_agrees_with_itself(tmp_path):
    # The MuJoCo part's records at small N (the real run is N = 20, 40, 80: minutes). The two
    # linearised maps of the same chain must agree to MuJoCo's step error: both are set at
    # h omega_max = 1.5 (mjcf/chain/timestep.py), so h omega_1 grows as N falls; the difference
    # is 5e-7 relative at N = 20 (docs/results/benchmark_mujoco.json) and 1.6e-4 measured at
    # N = 4, and 1e-3 bounds it with room. The Python loop and mujoco.rollout run the same
    # rollouts, so both times are positive and the speed-up is their ratio.
    from flapwing.validation.benchmark.chain import run_mujoco_benchmark

    out = tmp_path / "benchmark_mujoco.json"
    report = run_mujoco_benchmark(
        segments=(4,), batch=2, loop_sample=1, out=out, continuous_only=(6,)
    )
    assert [case.segments for case in report.cases] == [4, 6]
    small, continuous_only = report.cases
    assert small.nv == 2 * 4 + 2 and continuous_only.nv == 2 * 6 + 2  # two hinges a segment
    stepped = small.stepped.max_multiplier
    assert abs(stepped - small.continuous.max_multiplier) <= 1e-3 * stepped
    assert small.stepped.rollouts == 32
    rollouts = small.rollouts
    assert rollouts.python_loop_seconds > 0 and rollouts.mujoco_rollout_seconds > 0
    assert rollouts.speedup == rollouts.python_loop_seconds / rollouts.mujoco_rollout_seconds
    assert continuous_only.stepped is None and continuous_only.rollouts is None
    stored = _strict(out.read_text())
    assert stored["benchmark"]["cases"][1]["continuous"]["magnus_steps"] >= 128
    assert "mujoco" in stored["provenance"]["software"]
