"""``flapwing benchmark --part chain``'s comparison with the full 121 x 121 chain diagram.

The timed diagrams take minutes (docs/results/benchmark_chain.md), so the comparison itself
is tested here on synthetic diagrams whose differences are placed by hand: every count the
report gives must be the number placed, and a mesh that does not hold the reference's, or a
reference of another kind, is refused (exit 2, one line).
"""

import numpy as np
import pytest
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.diagram import StabilityDiagram
from flapwing.validation.benchmark.chain_diagram import compare_with_reference, load_reference
from flapwing.validation.cli import main


def _diagram(grid, verdict, values=None, **arrays):
    axes = np.linspace(0.0, 180.0, grid), np.linspace(0.0, 4.0, grid)
    values = np.where(verdict, 2.0, 1.0) if values is None else values
    arrays.setdefault("resolved", np.ones((grid, grid), dtype=bool))
    metadata = {"feather_stroke_deg": 120.0, "epsilon": 1e-5, "elapsed_seconds": 1.0}
    arrays.setdefault("segments", np.array([20, 40, 80]))
    return StabilityDiagram(*axes, values, np.zeros((grid, grid), int), metadata, arrays)


def test_the_comparison_counts_what_differs_where_it_differs():
    reference = _diagram(121, np.indices((121, 121))[1] > 60)  # one boundary at Phi = 90 deg
    fine = np.indices((601, 601))[1] > 300  # the same boundary on the 601 mesh
    fine[250, 100] = True  # away from it: the reference's point (row 50, column 20)
    fine[100, 305] = False  # next to it: the reference's point (row 20, column 61)
    values = np.where(fine, 2.0, 1.0)
    values[300, 500] = 2.0 * (1 + 3e-7)  # a resolved value 3e-7 off, at (60, 100)
    computed = np.ones(fine.shape, dtype=bool)
    computed[250, 100] = False
    resolved = computed.copy()  # a filled point has no value
    resolved[100, 305] = False  # nor, say, one beyond the resolved range
    diagram = _diagram(601, fine, values, computed=computed, unstable=fine, resolved=resolved)
    compared = compare_with_reference(diagram, reference)
    assert compared.points == 121 * 121
    assert compared.mismatches == 2
    assert (compared.near_boundaries, compared.away_from_boundaries) == (1, 1)
    assert compared.points_away_from_boundaries == 121 * 121 - 2 * 121
    # [Phi, s, the reference's verdict, computed here]: rows 50 and 20 are s = 5/3 and 2/3,
    # columns 20 and 61 Phi = 30 and 91.5 deg
    listed = sorted(compared.mismatched_points)
    assert listed == [
        [30.0, pytest.approx(5 / 3), False, False],
        [91.5, pytest.approx(2 / 3), True, True],
    ]
    assert compared.resolved_compared == 121 * 121 - 2
    assert compared.resolved_max_relative_difference == pytest.approx(3e-7, rel=1e-6)


def test_a_mesh_without_the_reference_points_is_refused():
    reference = _diagram(121, np.zeros((121, 121), dtype=bool))
    with pytest.raises(ParameterError, match="does not contain"):
        compare_with_reference(_diagram(300, np.zeros((300, 300), dtype=bool)), reference)


def test_only_a_full_mesh_chain_reference_is_accepted(tmp_path, capsys):
    computed = np.ones((121, 121), dtype=bool)
    _diagram(121, np.zeros((121, 121), dtype=bool), computed=computed).save(tmp_path / "diagram")
    with pytest.raises(ParameterError, match="every point"):
        load_reference(tmp_path)
    assert main(["benchmark", "--part", "chain", "--reference", str(tmp_path),
                 "--out", str(tmp_path / "out")]) == 2  # fmt: skip
    assert capsys.readouterr().err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_the_table_gives_each_diagram_its_own_numbers():
    # The Markdown of benchmark_chain.md from typed records placed by hand: a reused reference
    # shows only its own computing time; an adaptive diagram its wall and CPU time, memory,
    # computed share, agreement, the mismatches near the reference's boundaries and the
    # largest resolved difference; the commands are listed.
    from flapwing.validation.benchmark.chain_diagram import markdown_table
    from flapwing.validation.benchmark.records import (
        ChainDiagramBenchmark,
        ReferenceComparison,
        TimedDiagram,
    )

    against = ReferenceComparison(121 * 121, 3, 2, 1, 14000, [], 12000, 4e-7)
    adaptive = TimedDiagram(
        seconds=1500.0, cpu_seconds=2900.0, peak_rss_mb=812.0, load_before=[2.0] * 3,
        load_after=[2.0] * 3, grid=601, command="flapwing diagram --grid 601 --out DIR",
        resumed=False, computed_fraction=0.125, unstable_fraction=0.4, elapsed_seconds=1490.0,
        against_reference=against,
    )  # fmt: skip
    report = ChainDiagramBenchmark(120.0, [20, 40, 80], 8, 2, [4, 2], None, "ref", 5400.0,
                                   [adaptive], {})  # fmt: skip
    table = markdown_table(report)
    assert "reused: its own 90.0 min of computing" in table
    row = next(line for line in table.splitlines() if line.startswith("| 601 × 601"))
    assert row == (
        "| 601 × 601, adaptive | 25.0 min | 48.3 min | 812 MB | 12.5 % | 14,638/14,641 | "
        "2 of 3 differing | 4.0e-07 (12,000) |"
    )
    assert table.rstrip().endswith("    flapwing diagram --grid 601 --out DIR")
