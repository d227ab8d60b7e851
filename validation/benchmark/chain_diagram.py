"""``flapwing benchmark --part chain``: chain diagrams up to the paper's 601 x 601, checked.

Every diagram is a whole ``flapwing diagram --model chain`` process at Theta = 120 deg,
N = 20/40/80 (wall and CPU time, peak RSS, the load around it). The reference is the staged
sweep of every point of the 121 x 121 mesh (docs/derivations/chain_diagrams.md, section 1),
computed in the same run or reused from an earlier one. Each adaptive diagram
(section 4) is compared with it point by point on the reference's mesh, which the finer
meshes contain (601 = 5 x 120 + 1, 241 = 2 x 120 + 1): the verdict at every point, split
into points near a boundary of the reference (modal.diagram.near_boundary) and away from
them, and the resolved values at the points both resolve.
"""

from __future__ import annotations

from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
from flapwing.mjcf.diagrams.adaptive_mesh import AdaptiveMesh
from flapwing.mjcf.diagrams.ladder import SEGMENT_LADDER
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.diagram import StabilityDiagram, near_boundary, paper_axes
from flapwing.modal.provenance import markdown_footer, provenance
from flapwing.modal.results import write_json_atomic, write_text_atomic
from flapwing.validation.benchmark.processes import run_process
from flapwing.validation.benchmark.records import (
    ChainDiagramBenchmark,
    ReferenceComparison,
    TimedDiagram,
)

THETA = 120.0
REFERENCE_GRID = 121
SEGMENTS = list(SEGMENT_LADDER)  # flapwing diagram --model chain's default ladder
LISTED_MISMATCHES = 50  # the report lists at most this many mismatched points


def diagram_arguments(grid: int, folder: Path, adaptive: int | None = None) -> list[str]:
    """The ``flapwing diagram --model chain`` arguments of one timed diagram.

    Parameters
    ----------
    grid : int
        Mesh points per side.
    folder : Path
        The diagram's output folder.
    adaptive : int, optional
        The ``--adaptive`` coarse spacing; default: every point.

    Returns
    -------
    list of str
    """
    arguments = ["diagram", "--model", "chain", "--grid", str(grid), "--theta", f"{THETA:g}"]
    if adaptive is not None:
        arguments += ["--adaptive", str(adaptive)]
    return [*arguments, "--out", str(folder), "--quiet"]


def timed_diagram(grid: int, folder: Path, adaptive: int | None, progress=None) -> TimedDiagram:
    """One whole diagram process: its command (output folder as DIR) and timing.

    Parameters
    ----------
    grid, folder, adaptive
        As for :func:`diagram_arguments`.
    progress : callable, optional
        progress(message) before the process starts.

    Returns
    -------
    TimedDiagram
        Not yet compared with a reference.
    """
    arguments = diagram_arguments(grid, folder, adaptive)
    if progress is not None:
        progress(f"benchmark --part chain: flapwing {' '.join(arguments[:-3])}")
    # a folder left by an interrupted benchmark is resumed: its time is not a whole run's
    resumed = Path(folder).exists()
    timing = run_process(arguments)
    diagram = StabilityDiagram.load(Path(folder) / "diagram.npz")
    return TimedDiagram(
        **asdict(timing),
        grid=grid,
        command="flapwing " + " ".join(arguments[:-3] + ["--out", "DIR"]),
        resumed=resumed,
        computed_fraction=diagram.metadata.get("computed_fraction", 1.0),
        unstable_fraction=float(diagram.unstable.mean()),
        elapsed_seconds=diagram.metadata["elapsed_seconds"],
    )


def _on_mesh(axis: np.ndarray, reference_axis: np.ndarray, name: str) -> np.ndarray:
    """The indices of ``axis`` at the reference's values (they must all be there)."""
    # the nearest mesh point (a finer mesh's values may differ from the reference's by ulps)
    indices = np.rint(np.interp(reference_axis, axis, np.arange(axis.size))).astype(int)
    if not np.allclose(axis[indices], reference_axis, rtol=0.0, atol=1e-9):
        raise ParameterError(name, axis.size, "the mesh does not contain the reference's mesh")
    return indices


def compare_with_reference(
    diagram: StabilityDiagram, reference: StabilityDiagram
) -> ReferenceComparison:
    """Verdicts and resolved values of ``diagram`` at the reference's mesh points.

    Parameters
    ----------
    diagram : StabilityDiagram
        A chain diagram whose mesh contains the reference's.
    reference : StabilityDiagram
        The full-mesh chain diagram.

    Returns
    -------
    ReferenceComparison
    """
    rows = _on_mesh(diagram.ratios, reference.ratios, "grid")
    columns = _on_mesh(diagram.flap_strokes_deg, reference.flap_strokes_deg, "grid")
    mesh = np.ix_(rows, columns)
    unstable, truth = diagram.unstable[mesh], reference.unstable
    computed = diagram.arrays.get("computed", np.ones(diagram.unstable.shape, dtype=bool))[mesh]
    mismatched = unstable != truth
    near = near_boundary(truth)
    both = diagram.arrays["resolved"][mesh] & reference.arrays["resolved"]
    difference = np.abs(diagram.max_multiplier[mesh][both] / reference.max_multiplier[both] - 1)
    listed = [
        [float(reference.flap_strokes_deg[c]), float(reference.ratios[r]), bool(truth[r, c]),
         bool(computed[r, c])]
        for r, c in np.argwhere(mismatched)[:LISTED_MISMATCHES]
    ]  # fmt: skip
    return ReferenceComparison(
        points=int(truth.size),
        mismatches=int(mismatched.sum()),
        near_boundaries=int((mismatched & near).sum()),
        away_from_boundaries=int((mismatched & ~near).sum()),
        points_away_from_boundaries=int((~near).sum()),
        mismatched_points=listed,
        resolved_compared=int(both.sum()),
        resolved_max_relative_difference=float(difference.max()) if difference.size else None,
    )


def load_reference(folder: Path) -> StabilityDiagram:
    """A full-mesh 121 x 121 chain diagram at Theta = 120 deg, or ParameterError."""
    path = Path(folder) / "diagram.npz"
    if not path.exists():
        raise ParameterError("--reference", str(folder), "holds no diagram.npz")
    reference = StabilityDiagram.load(path)
    strokes, ratios = paper_axes(REFERENCE_GRID)
    if (
        "segments" not in reference.arrays
        or list(reference.arrays["segments"]) != SEGMENTS
        or "computed" in reference.arrays
        or reference.ratios.shape != ratios.shape
        or not np.allclose(reference.ratios, ratios, rtol=0.0, atol=1e-12)
        or reference.flap_strokes_deg.shape != strokes.shape
        or not np.allclose(reference.flap_strokes_deg, strokes, rtol=0.0, atol=1e-12)
        or reference.metadata.get("feather_stroke_deg") != THETA
    ):
        raise ParameterError(
            "--reference",
            str(folder),
            f"must hold a chain diagram of every point of the paper's {REFERENCE_GRID} x "
            f"{REFERENCE_GRID} mesh at Theta = {THETA:g} deg, N = {SEGMENTS}",
        )
    return reference


def run_chain_diagram_benchmark(
    grids, stride: int, out: Path, reference_folder: Path | None = None, progress=None
) -> ChainDiagramBenchmark:
    """Time the adaptive chain diagrams of ``grids`` and compare each with the reference.

    Parameters
    ----------
    grids : sequence of int
        Mesh sizes of the adaptive diagrams, each containing the 121 x 121 mesh.
    stride : int
        Their ``--adaptive`` coarse spacing.
    out : Path
        benchmark_chain.json, benchmark_chain.md and a folder per diagram.
    reference_folder : Path, optional
        An earlier full-mesh 121 x 121 diagram's folder; default: computed (and timed) here.
    progress : callable, optional
        progress(message) before each process.

    Returns
    -------
    ChainDiagramBenchmark
        The report written to benchmark_chain.json.
    """
    timed_reference = None
    if reference_folder is None:
        reference_folder = out / f"reference_{REFERENCE_GRID}"
        timed_reference = timed_diagram(REFERENCE_GRID, reference_folder, None, progress)
    reference = load_reference(reference_folder)
    adaptive = []
    for grid in grids:
        folder = out / f"adaptive_{grid}"
        timed = timed_diagram(grid, folder, stride, progress)
        diagram = StabilityDiagram.load(folder / "diagram.npz")
        adaptive.append(
            replace(timed, against_reference=compare_with_reference(diagram, reference))
        )
    report = ChainDiagramBenchmark(
        theta_deg=THETA,
        segments=list(SEGMENTS),
        adaptive_stride=stride,
        adaptive_margin=AdaptiveMesh(stride).margin,
        oracle_modes=list(AdaptiveMesh(stride).oracle_modes),
        reference=timed_reference,
        reused_reference=None if timed_reference else str(reference_folder),
        reference_elapsed_seconds=reference.metadata["elapsed_seconds"],
        adaptive=adaptive,
        provenance=provenance(),
    )
    write_json_atomic(out / "benchmark_chain.json", report)
    write_text_atomic(out / "benchmark_chain.md", markdown_table(report) + markdown_footer())
    return report


def _minutes(seconds: float, resumed: bool = False) -> str:
    shown = f"{seconds / 60:.1f} min" if seconds >= 100 else f"{seconds:.0f} s"
    return f"{shown} (resumed)" if resumed else shown


def markdown_table(report: ChainDiagramBenchmark) -> str:
    """The report as a Markdown table (docs/results/benchmark_chain.md)."""
    reference = report.reference
    lines = [
        f"# Chain diagrams, Θ = {report.theta_deg:g}°, N = 20/40/80, adaptive stride "
        f"{report.adaptive_stride}, margin {report.adaptive_margin}, oracle "
        f"{' + '.join(map(str, report.oracle_modes))} modes",
        "",
        "| diagram | wall | CPU | peak RSS | points computed | verdicts as the 121 × 121 "
        "reference | of which near its boundaries | resolved values, largest difference |",
        "|---|---|---|---|---|---|---|---|",
    ]
    if reference is None:
        lines.append(
            f"| {REFERENCE_GRID} × {REFERENCE_GRID}, every point (the reference, reused: its "
            f"own {_minutes(report.reference_elapsed_seconds)} of computing) | – | – | – | "
            "100 % | – | – | – |"
        )
    else:
        lines.append(
            f"| {REFERENCE_GRID} × {REFERENCE_GRID}, every point (the reference) | "
            f"{_minutes(reference.seconds, reference.resumed)} | "
            f"{_minutes(reference.cpu_seconds, reference.resumed)} | "
            f"{reference.peak_rss_mb:.0f} MB | 100 % | – | – | – |"
        )
    for entry in report.adaptive:
        against = entry.against_reference
        worst = against.resolved_max_relative_difference
        lines.append(
            f"| {entry.grid} × {entry.grid}, adaptive | {_minutes(entry.seconds, entry.resumed)} "
            f"| {_minutes(entry.cpu_seconds, entry.resumed)} | {entry.peak_rss_mb:.0f} MB | "
            f"{entry.computed_fraction * 100:.1f} % | {against.agree:,}/{against.points:,} | "
            f"{against.near_boundaries} of {against.mismatches} differing | "
            f"{'–' if worst is None else f'{worst:.1e}'} ({against.resolved_compared:,}) |"
        )
    lines += ["", "Commands (each a whole process):", ""]
    commands = [reference.command if reference else None] + [e.command for e in report.adaptive]
    lines += [f"    {command}" for command in commands if command]
    return "\n".join(lines) + "\n"
