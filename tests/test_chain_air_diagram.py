"""Chain diagrams in a fluid (mjcf.diagrams.air): the column maps, the ladder, the command.

The per-N diagram must hold at every point the reduced chain's map of mjcf.air.reduced (at
COLUMN_STEPS Magnus steps, twice that within RECHECK_BAND of |mu| = 1), the chain diagram
mjcf.diagrams.ladder's extrapolation of those values, and vacuum must stay the vacuum diagram.
"""

import json

import numpy as np
import pytest
from flapwing.mjcf.air.continuous import CirculatoryProbe
from flapwing.mjcf.air.reduced import air_chain_basis, air_column
from flapwing.mjcf.chain.fluid import ChainFluid
from flapwing.mjcf.diagrams.air import COLUMN_STEPS, compute_air_chain_diagram
from flapwing.mjcf.diagrams.ladder import extrapolate
from flapwing.modal.air.floquet import RECHECK_BAND
from flapwing.modal.definition.wing import baseline
from flapwing.validation.cli import main
from flapwing.validation.paper import spot_checks

AIR = ChainFluid(3.917757)  # Table 2 at its physical size in sea-level air
LADDER = (3, 6, 12)


@pytest.fixture(scope="module")
def ladder(tmp_path_factory):
    out = tmp_path_factory.mktemp("air-chain")
    strokes, ratios = np.array([40.0, 120.0, 170.0]), np.array([0.4, 0.9, 1.6, 3.0])
    diagram = compute_air_chain_diagram(baseline(), AIR, 120.0, LADDER, out, strokes, ratios)
    return out, strokes, ratios, diagram


def test_every_point_is_its_column_map(ladder):
    # independently rebuilt bases and columns: the same numbers to the bit, the steps doubled
    # exactly where the coarse value lies within the band around |mu| = 1
    _, strokes, ratios, diagram = ladder
    by_segments = diagram.arrays["max_multiplier_by_segments"]
    for k, segments in enumerate(LADDER):
        basis = air_chain_basis(baseline(), segments, AIR)
        probe = CirculatoryProbe(basis.chain)
        for j, phi in enumerate(strokes):
            coarse = air_column(basis, probe, phi, 120.0, baseline().kinematics, COLUMN_STEPS)
            fine = air_column(basis, probe, phi, 120.0, baseline().kinematics, 2 * COLUMN_STEPS)
            for i, s in enumerate(ratios):
                value = coarse.max_multiplier(s)
                if abs(value - 1.0) < RECHECK_BAND:
                    value = fine.max_multiplier(s)
                assert by_segments[k, i, j] == value


def test_the_ladder_is_extrapolated_and_stable_points_are_not_resolved(ladder):
    # mjcf.diagrams.ladder's extrapolation of ln max|mu| bounded at 0: a stable point's decay is a
    # mode of the segments' scale that grows towards 1 with N, so its limit is 1 and it is
    # never resolved; the mesh holds both verdicts (the low-s points are unstable)
    out, _, _, diagram = ladder
    by_segments = diagram.arrays["max_multiplier_by_segments"]
    limit, _ = extrapolate(by_segments)
    np.testing.assert_array_equal(diagram.max_multiplier, limit)
    stable = (by_segments <= 1.0 + diagram.epsilon).all(axis=0)
    assert stable.any() and (~stable).any()
    assert not diagram.arrays["resolved"][stable].any()
    np.testing.assert_array_equal(diagram.max_multiplier[stable], 1.0)
    assert (by_segments[:, stable] < 1.0).all()  # in air they decay at every N
    for segments in LADDER:
        record = json.loads((out / f"chain_N{segments}.json").read_text())
        assert record["fluid"]["density_ratio"] == AIR.density_ratio
        assert record["stable_values_resolved"] is False


def test_finished_per_n_files_are_reused(ladder):
    out, strokes, ratios, diagram = ladder
    stamps = {n: (out / f"chain_N{n}.npz").stat().st_mtime_ns for n in LADDER}
    again = compute_air_chain_diagram(baseline(), AIR, 120.0, LADDER, out, strokes, ratios)
    np.testing.assert_array_equal(again.max_multiplier, diagram.max_multiplier)
    assert {n: (out / f"chain_N{n}.npz").stat().st_mtime_ns for n in LADDER} == stamps


def test_command_in_vacuum_is_the_vacuum_chain_diagram_to_the_bit(tmp_path, capsys):
    # --medium vacuum takes the vacuum chain's code: the same file, bit for bit, as no medium
    # the command's ladders start at N = 10 (validation.cli.options.LADDER_MINIMUM_SEGMENTS)
    arguments = ["diagram", "--model", "chain", "--segments", "10,20,40", "--grid", "3"]
    assert main(arguments + ["--quiet", "--out", str(tmp_path / "plain")]) == 0
    assert main(arguments + ["--quiet", "--medium", "vacuum", "--out", str(tmp_path / "v")]) == 0
    plain = np.load(tmp_path / "plain" / "diagram.npz")
    vacuum = np.load(tmp_path / "v" / "diagram.npz")
    for name in ("max_multiplier", "max_multiplier_by_segments", "resolved"):
        assert plain[name].tobytes() == vacuum[name].tobytes()
    assert "fluid" not in json.loads((tmp_path / "v" / "chain_N10.json").read_text())
    capsys.readouterr()


def test_command_in_air_records_the_medium(tmp_path, capsys):
    arguments = ["diagram", "--model", "chain", "--segments", "10,20,40", "--grid", "3"]
    assert main(arguments + ["--medium", "air", "--quiet", "--out", str(tmp_path)]) == 0
    record = json.loads((tmp_path / "diagram.json").read_text())
    assert record["medium"]["name"] == "air"
    assert record["medium"]["density_ratio"] == pytest.approx(3.917757, rel=1e-6)
    assert record["fluid"]["plate_law"]["rotational_damping"] is True
    assert "unstable" in capsys.readouterr().out


def test_spot_checks_in_a_fluid_run_the_whole_chain_in_its_fluid():
    # validation/paper/spot_checks.py in air: at N = 6 the diagram's basis is the whole chain
    # (mjcf.linear.reduced.WHOLE_CHAIN_FRACTION), so the reduced column and the unreduced map agree
    # to round-off at equal Magnus steps (measured 1e-12; 1e-9 allowed), and the whole map's
    # steps were doubled until its Richardson estimate met MAGNUS_TOLERANCE
    record = spot_checks.unreduced_point(baseline(), 150.0, 0.85, 120.0, 6, AIR)
    assert record["reduced_size"] == 12
    assert record["reduced_magnus"] == pytest.approx(record["max_multiplier"], rel=1e-9)
    assert record["magnus_converged"]
    strokes, ratios = np.array([60.0, 150.0]), np.array([0.5, 1.0])
    plan = spot_checks.SpotPlan((2, 1), stepped=1, seed=1)
    values = np.full((2, 2), 2.0)
    air = spot_checks.spot_items(baseline(), 120.0, strokes, ratios, (6, 12), plan, values, AIR)
    vacuum = spot_checks.spot_items(baseline(), 120.0, strokes, ratios, (6, 12), plan, values)
    assert [item.key.split("/")[-1].split("#")[0] for item in air] == ["continuous"] * 3
    assert not {item.key for item in air} & {item.key for item in vacuum}
    assert any("stepped" in item.key for item in vacuum)
