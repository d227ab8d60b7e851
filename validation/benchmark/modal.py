"""``flapwing benchmark``: the diagram methods timed in one run, verdicts against DOP853.

For each mode set (default 2 + 1, 8 + 4 and 12 + 10: Table 2 wing, Theta = 120 deg, the
G x G paper mesh, G = 601), in one run on this machine:

1. two whole ``flapwing diagram --grid G --theta 120 --modes NW,NG`` processes, which use the
   default adiabatic method (docs/derivations/floquet_method.md): cold (an empty numba cache) and
   warm (the cache the cold one wrote): wall time, and peak resident memory of the process tree
   (``os.wait4``). The diagram is kept in OUT/diagrams/NW_NG/ and is used below;
2. the splitting method (the previous kernel: steps following the fastest mode,
   modal.floquet's "splitting") in this process on all cores: on the whole mesh for up to
   WHOLE_MESH_SPLITTING modes, else on a seeded stratified sample of whole s-columns (one
   random Phi column in each of K equal bands of the Phi axis; the mesh's cost is a sum
   over its columns), extrapolated as measured time x G / K; its verdicts against the
   diagram's at the same points;
3. a plain per-point ``scipy.integrate.solve_ivp`` loop (DOP853, rtol 1e-10, full 2 pi, no
   symmetry; modal.solvers.reference) on a seeded random sample, one process, extrapolated;
4. the diagram's verdicts (Eq. 43) and max|mu| against DOP853 at rtol = atol = 1e-12 at
   seeded random mesh points, at thin-tongue points of the diagram (unstable, both
   s-neighbours on the mesh stable; a seeded subset) and at those neighbours; the splitting
   method at the same points. The references integrate the period T of K(tau) (pi here,
   Q_2pi = Q_T^2) on all cores; each is written to OUT/references_NW_NG.json as it
   finishes, so an interrupted run resumes them.

The load average is recorded before and after every timed part: timings taken while other
work runs on the machine are not the method's.
"""

from __future__ import annotations

import math
import os
import platform
import signal
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, replace
from multiprocessing import get_context
from pathlib import Path

import numpy as np
from flapwing.modal.definition.conditions import (
    INSTABILITY_EPSILON,
    FlightCondition,
    SolverSettings,
)
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.wing import baseline
from flapwing.modal.diagram import StabilityDiagram
from flapwing.modal.floquet import max_multipliers
from flapwing.modal.provenance import markdown_footer, provenance
from flapwing.modal.results import write_json_atomic, write_text_atomic
from flapwing.modal.solvers.reference import reference_max_multiplier, reference_monodromy
from flapwing.modal.solvers.stiffness import PeriodicStiffness
from flapwing.validation.benchmark.chain import run_mujoco_benchmark
from flapwing.validation.benchmark.processes import load_average, run_process
from flapwing.validation.benchmark.records import (
    BenchmarkCase,
    DiagramProcesses,
    DiagramTiming,
    Dop853Verdicts,
    MethodVerdicts,
    ModalBenchmark,
    ReferenceTiming,
    SolveIvpTiming,
    SplittingTiming,
    VerdictComparison,
)
from flapwing.validation.benchmark.report import markdown_report

THETA = 120.0  # deg, the feathering stroke of the benchmark (README, Performance)
DEFAULT_MODES = ((2, 1), (8, 4), (12, 10))
WHOLE_MESH_SPLITTING = 3  # modes: up to this the splitting runs the whole mesh (~4 s at 601)
REFERENCE_RTOL = 1e-12  # DOP853 rtol = atol of the verdict reference
IVP_RTOL = 1e-10  # the plain solve_ivp loop
SEEDS = {"random": 1, "tongue": 2, "ivp": 3, "columns": 4}  # one stream per purpose
REFERENCE_FORMAT = 1

__all__ = [
    "BenchmarkPlan",
    "QUICK",
    "run_benchmark",
    "run_mujoco_benchmark",
    "thin_tongue_points",
    "stratified_columns",
    "compare_verdicts",
]


@dataclass(frozen=True)
class BenchmarkPlan:
    """What one ``flapwing benchmark`` run measures (module docstring).

    Attributes
    ----------
    grid : int
        Mesh points per side G.
    mode_sets : tuple of (int, int)
        (N_w, N_gamma) of each case.
    random_points : int
        Random mesh points with a DOP853 reference, per mode set.
    tongue_points : int
        Thin-tongue points with a DOP853 reference (and their two s-neighbours each).
    ivp_points : int
        Points of the timed solve_ivp loop.
    splitting_columns : int
        Phi columns K timed with the splitting method above WHOLE_MESH_SPLITTING modes.
    reuse_references : Path or None
        A read-only folder of earlier references, used instead of computing those points
        again (:func:`reuse_file`): an earlier run's ``references_NW_NG.json`` (its
        fingerprint must match), or ``refs_NW_NG.json`` in the flat format (keys "Phi,s"
        with %.10g, values {"max_mu": max|mu| over 2 pi}, DOP853 at 1e-12, Table 2 wing at
        Theta = 120 deg).
    quiet : bool
        No progress bars or stage lines.
    """

    grid: int = 601
    mode_sets: tuple = DEFAULT_MODES
    random_points: int = 200
    tongue_points: int = 100
    ivp_points: int = 20
    splitting_columns: int = 8
    reuse_references: Path | None = None
    quiet: bool = False


# --quick: a smoke run of every part (about half a minute, most of it numba compilation)
QUICK = dict(
    grid=41,
    mode_sets=((2, 1),),
    random_points=12,
    tongue_points=4,
    ivp_points=2,
    splitting_columns=2,
)


def _rng(purpose: str, modes) -> np.random.Generator:
    return np.random.default_rng((SEEDS[purpose], *modes))


def _stage(plan: BenchmarkPlan, message: str) -> None:
    if not plan.quiet:
        print(message, file=sys.stderr, flush=True)


def _bar(plan: BenchmarkPlan, total: int, description: str, unit: str):
    from tqdm import tqdm

    return tqdm(total=total, desc=description, unit=unit, file=sys.stderr, disable=plan.quiet)


# --- 1. whole processes --------------------------------------------------------------------
def time_diagram_processes(plan: BenchmarkPlan, modes, folder: Path) -> DiagramProcesses:
    """Cold and warm whole ``flapwing diagram`` processes of the adiabatic method.

    Parameters
    ----------
    plan : BenchmarkPlan
    modes : (int, int)
    folder : Path
        Where the diagram is written (the warm run's overwrites the cold run's).

    Returns
    -------
    DiagramProcesses
        The timings and the warm run's diagram (its path relative to ``folder``'s
        grandparent, the output folder).
    """
    arguments = [
        "diagram",
        "--grid",
        str(plan.grid),
        "--theta",
        f"{THETA:g}",
        "--modes",
        f"{modes[0]},{modes[1]}",
        "--out",
        str(folder),
        "--quiet",
    ]
    timings = {}
    with tempfile.TemporaryDirectory(prefix="flapwing-numba-") as cache:
        environment = {**os.environ, "NUMBA_CACHE_DIR": cache}
        for label in ("cold", "warm"):
            _stage(plan, f"benchmark {modes[0]}+{modes[1]}: flapwing diagram, {label} cache")
            timing = run_process(arguments, environment)
            metadata = StabilityDiagram.load(folder / "diagram.npz").metadata
            timings[label] = DiagramTiming(
                **asdict(timing), sweep_seconds=metadata["elapsed_seconds"]
            )
    diagram = StabilityDiagram.load(folder / "diagram.npz")
    return DiagramProcesses(
        command="flapwing " + " ".join(arguments[:-3] + ["--out", "DIR"]),
        **timings,
        unstable_fraction=float(diagram.unstable.mean()),
        mean_steps_per_period_of_K=float(np.abs(diagram.steps).mean()),
        diagram=str((folder / "diagram.npz").relative_to(folder.parent.parent)),
    )


# --- 2. the splitting method -----------------------------------------------------------------
def stratified_columns(grid: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """One random column index in each of ``count`` equal bands of 0..grid-1.

    Parameters
    ----------
    grid : int
        Columns of the mesh.
    count : int
        Bands (sampled columns), at most ``grid``.
    rng : numpy.random.Generator

    Returns
    -------
    ndarray of int
        Ascending column indices; an unbiased sample of the mean column cost whose variance
        is that within the bands only (the cost varies smoothly with Phi).
    """
    return np.array([rng.choice(band) for band in np.array_split(np.arange(grid), count)])


def time_splitting(
    plan: BenchmarkPlan, stiffness, diagram: StabilityDiagram, modes
) -> SplittingTiming:
    """The splitting method on the whole mesh or on sampled columns (module docstring).

    Parameters
    ----------
    plan : BenchmarkPlan
    stiffness : PeriodicStiffness
    diagram : StabilityDiagram
        The adiabatic diagram, compared at the same points.
    modes : (int, int)

    Returns
    -------
    SplittingTiming
    """
    grid = plan.grid
    whole = sum(modes) <= WHOLE_MESH_SPLITTING or plan.splitting_columns >= grid
    columns = (
        np.arange(grid)
        if whole
        else stratified_columns(grid, plan.splitting_columns, _rng("columns", modes))
    )
    strokes, ratios = np.meshgrid(diagram.flap_strokes_deg[columns], diagram.ratios)
    settings = SolverSettings(method="splitting")
    max_multipliers(stiffness, strokes[:2, :2], ratios[:2, :2], settings)  # compile, untimed
    _stage(plan, f"benchmark {modes[0]}+{modes[1]}: splitting method on {columns.size} columns")
    load_before = load_average()
    started = time.perf_counter()
    values, _ = max_multipliers(stiffness, strokes, ratios, settings)
    seconds = time.perf_counter() - started
    adiabatic = diagram.max_multiplier[:, columns].ravel()
    return SplittingTiming(
        scope="whole mesh" if whole else "sampled columns",
        columns=int(columns.size),
        points=int(values.size),
        seconds=seconds,
        seconds_per_point=seconds / values.size,
        mesh_seconds=seconds * grid / columns.size,
        extrapolated=not whole,
        load_before=load_before,
        load_after=load_average(),
        against_adiabatic=compare_verdicts(adiabatic, values),
    )


# --- 3. the plain solve_ivp loop ---------------------------------------------------------------
def time_solve_ivp(
    plan: BenchmarkPlan, stiffness, diagram: StabilityDiagram, modes
) -> SolveIvpTiming:
    """A plain solve_ivp per point (DOP853, rtol 1e-10, 2 pi) on a random sample, extrapolated.

    Parameters
    ----------
    plan : BenchmarkPlan
    stiffness : PeriodicStiffness
    diagram : StabilityDiagram
        Supplies the mesh.
    modes : (int, int)

    Returns
    -------
    SolveIvpTiming
    """
    grid = plan.grid
    flat = _rng("ivp", modes).choice(grid * grid, size=min(plan.ivp_points, grid * grid))
    rows, columns = np.divmod(flat, grid)
    bar = _bar(plan, flat.size, f"benchmark {modes[0]}+{modes[1]}: solve_ivp loop", "pt")
    load_before = load_average()
    started = time.perf_counter()
    for row, column in zip(rows, columns):
        condition = FlightCondition(diagram.flap_strokes_deg[column], diagram.ratios[row], THETA)
        reference_max_multiplier(stiffness, condition, rtol=IVP_RTOL)
        bar.update()
    seconds = time.perf_counter() - started
    bar.close()
    return SolveIvpTiming(
        points=int(flat.size),
        rtol=IVP_RTOL,
        seconds=seconds,
        seconds_per_point=seconds / flat.size,
        mesh_seconds=seconds / flat.size * grid * grid,
        processes=1,
        load_before=load_before,
        load_after=load_average(),
    )


# --- 4. verdicts against DOP853 ------------------------------------------------------------------
def thin_tongue_points(unstable: np.ndarray) -> np.ndarray:
    """(row, column) of unstable mesh points whose two s-neighbours are stable.

    Parameters
    ----------
    unstable : ndarray of bool, (rows = s, columns = Phi)

    Returns
    -------
    ndarray of int, (K, 2)
        Interior rows only (both neighbours exist).
    """
    inner = unstable[1:-1] & ~unstable[:-2] & ~unstable[2:]
    rows, columns = np.nonzero(inner)
    return np.column_stack([rows + 1, columns])


def reference_points(plan: BenchmarkPlan, diagram: StabilityDiagram, modes) -> dict:
    """The mesh points of each class: random, thin tongue, their s-neighbours.

    Parameters
    ----------
    plan : BenchmarkPlan
    diagram : StabilityDiagram
    modes : (int, int)

    Returns
    -------
    dict
        Class -> ndarray (K, 2) of (row, column); also ``thin_in_diagram``, the count.
    """
    rows, columns = diagram.max_multiplier.shape
    flat = _rng("random", modes).choice(
        rows * columns, size=min(plan.random_points, rows * columns), replace=False
    )
    thin = thin_tongue_points(diagram.unstable)
    if len(thin) > plan.tongue_points:
        chosen = _rng("tongue", modes).choice(len(thin), size=plan.tongue_points, replace=False)
        thin_chosen = thin[np.sort(chosen)]
    else:
        thin_chosen = thin
    neighbours = np.concatenate([thin_chosen - [1, 0], thin_chosen + [1, 0]])
    return {
        "random": np.column_stack(np.divmod(flat, columns)),
        "thin tongue": thin_chosen,
        "thin-tongue neighbours": neighbours,
        "thin_in_diagram": len(thin),
    }


def _key(phi: float, ratio: float) -> str:
    """As the flat reference files' keys (so that they can be reused)."""
    return f"{phi:.10g},{ratio:.10g}"


def reuse_file(folder: Path | None, modes) -> Path | None:
    """The file of ``folder`` whose references of ``modes`` are reused, or None.

    Parameters
    ----------
    folder : Path or None
        --reuse-references.
    modes : (int, int)

    Returns
    -------
    Path or None
        ``references_NW_NG.json`` (what this benchmark writes) if present, else
        ``refs_NW_NG.json`` (the flat format) if present, else None.
    """
    if folder is None:
        return None
    for name in (f"references_{modes[0]}_{modes[1]}.json", f"refs_{modes[0]}_{modes[1]}.json"):
        if (folder / name).is_file():
            return folder / name
    return None


class ReferenceCache:
    """DOP853 references of one mode set, written after every point (resumable).

    Parameters
    ----------
    path : Path
        OUT/references_NW_NG.json.
    fingerprint : dict
        Wing, Theta and tolerance; a file of another fingerprint is refused, not replaced.
    reuse : Path or None
        A read-only file of earlier references (:func:`reuse_file`), if any.
    """

    def __init__(self, path: Path, fingerprint: dict, reuse: Path | None):
        import json

        self.path, self.fingerprint = path, fingerprint
        self.values: dict = {}
        if path.exists():
            stored = json.loads(path.read_text())
            if stored.get("fingerprint") != fingerprint:
                raise ParameterError(
                    "--out",
                    str(path),
                    "holds DOP853 references of other settings; move it away or choose "
                    "another --out",
                )
            self.values = stored["values"]
        self.reused: dict = {}
        if reuse is not None:
            self.reused = _reused_values(reuse, fingerprint)

    def get(self, key: str):
        """max|mu| over 2 pi at a key, from this run's file or the reused one (None if absent)."""
        entry = self.values.get(key) or self.reused.get(key)
        return None if entry is None else entry["max_mu"]

    def add(self, key: str, entry: dict) -> None:
        """Store one reference and rewrite the file atomically.

        Parameters
        ----------
        key : str
            "Phi,s" (%.10g each).
        entry : dict
            {"max_mu": max|mu| over 2 pi, "seconds": its DOP853 time}.
        """
        self.values[key] = entry
        write_json_atomic(
            self.path,
            {"format": REFERENCE_FORMAT, "fingerprint": self.fingerprint, "values": self.values},
        )


def _reused_values(path: Path, fingerprint: dict) -> dict:
    """The references of a reused file: this benchmark's own format (fingerprint checked) or
    the flat one."""
    import json

    stored = json.loads(path.read_text())
    if "values" in stored and "fingerprint" in stored:
        if stored["fingerprint"] != fingerprint:
            raise ParameterError(
                "--reuse-references",
                str(path),
                "holds DOP853 references of other settings (wing, Theta or tolerance)",
            )
        stored = stored["values"]
    return {key: {"max_mu": float(entry["max_mu"])} for key, entry in stored.items()}


_WORKER_STIFFNESS: dict = {}
_WORKER_LIMITS: list = []


def _worker_start() -> None:
    """A reference worker: Ctrl-C is the parent's to handle; one BLAS thread per process."""
    from threadpoolctl import threadpool_limits

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _WORKER_LIMITS.append(threadpool_limits(1))  # kept: the limit lasts while it lives


def _reference(modes: tuple, phi: float, ratio: float) -> dict:
    """DOP853 at rtol = atol = 1e-12 over the period of K; max|mu| over 2 pi."""
    stiffness = _WORKER_STIFFNESS.get(modes)
    if stiffness is None:
        wing = baseline(bending_modes=modes[0], torsion_modes=modes[1])
        stiffness = _WORKER_STIFFNESS[modes] = PeriodicStiffness(wing, THETA)
    started = time.perf_counter()
    monodromy = reference_monodromy(
        stiffness, FlightCondition(phi, ratio, THETA), rtol=REFERENCE_RTOL, period=stiffness.period
    )
    moduli = np.abs(np.linalg.eigvals(monodromy)) ** round(2.0 * math.pi / stiffness.period)
    return {"max_mu": float(moduli.max()), "seconds": time.perf_counter() - started}


def compute_references(
    plan: BenchmarkPlan, cache: ReferenceCache, points, modes
) -> ReferenceTiming:
    """Every missing reference on all cores, each stored as it finishes.

    Parameters
    ----------
    plan : BenchmarkPlan
    cache : ReferenceCache
    points : list of (float, float)
        (Phi deg, s).
    modes : (int, int)

    Returns
    -------
    ReferenceTiming
    """
    missing = {_key(p, s): (p, s) for p, s in points if cache.get(_key(p, s)) is None}
    reused = sum(_key(*p) in cache.reused and _key(*p) not in cache.values for p in set(points))
    load_before, mean, workers = load_average(), None, 0
    started = time.perf_counter()
    if missing:
        workers = max(1, min(os.cpu_count() or 1, len(missing)))
        bar = _bar(plan, len(missing), f"benchmark {modes[0]}+{modes[1]}: DOP853 1e-12", "pt")
        # spawn, not fork: this process runs numba and thread pools
        with ProcessPoolExecutor(workers, get_context("spawn"), initializer=_worker_start) as pool:
            jobs = {pool.submit(_reference, tuple(modes), *at): key for key, at in missing.items()}
            try:
                for job in as_completed(jobs):
                    cache.add(jobs[job], job.result())
                    bar.update()
            except BaseException:
                pool.shutdown(wait=False, cancel_futures=True)
                raise
            finally:
                bar.close()
        mean = float(np.mean([cache.values[key]["seconds"] for key in missing]))
    return ReferenceTiming(
        computed=len(missing),
        reused=reused,
        wall_seconds=time.perf_counter() - started,
        mean_seconds_per_point=mean,
        processes=workers,
        load_before=load_before,
        load_after=load_average(),
    )


def compare_verdicts(values, reference, epsilon: float = INSTABILITY_EPSILON) -> VerdictComparison:
    """Verdicts (Eq. 43) and max|mu| of ``values`` against ``reference`` at the same points.

    Parameters
    ----------
    values, reference : array_like
        max|mu| over 2 pi.
    epsilon : float, optional
        The verdict threshold (default 1e-5).

    Returns
    -------
    VerdictComparison
    """
    values, reference = np.ravel(values), np.ravel(reference)
    unstable = reference > 1.0 + epsilon
    error = np.abs(values - reference)[unstable] / reference[unstable]
    return VerdictComparison(
        points=int(values.size),
        unstable=int(unstable.sum()),
        mismatches=int(((values > 1.0 + epsilon) != unstable).sum()),
        max_relative_error_unstable=float(error.max()) if error.size else None,
        max_excess_stable=float((values[~unstable] - 1.0).max()) if (~unstable).any() else None,
    )


def verdicts_against_dop853(
    plan: BenchmarkPlan, stiffness, diagram: StabilityDiagram, modes, out: Path
) -> Dop853Verdicts:
    """The diagram's and the splitting method's verdicts against DOP853 (module docstring).

    Parameters
    ----------
    plan : BenchmarkPlan
    stiffness : PeriodicStiffness
    diagram : StabilityDiagram
        The adiabatic diagram.
    modes : (int, int)
    out : Path
        The output folder (the reference file).

    Returns
    -------
    Dop853Verdicts
    """
    classes = reference_points(plan, diagram, modes)
    thin_count = classes.pop("thin_in_diagram")
    strokes, ratios = diagram.flap_strokes_deg, diagram.ratios
    wing = baseline(bending_modes=modes[0], torsion_modes=modes[1])
    reuse = plan.reuse_references
    cache = ReferenceCache(
        out / f"references_{modes[0]}_{modes[1]}.json",
        {"wing": wing.describe(), "theta_deg": THETA, "rtol": REFERENCE_RTOL},
        reuse_file(reuse, modes),
    )
    points = [(strokes[c], ratios[r]) for where in classes.values() for r, c in where]
    timing = compute_references(plan, cache, points, modes)
    settings = SolverSettings(method="splitting")
    verdicts = {}
    for name, where in classes.items():
        rows, columns = where[:, 0], where[:, 1]
        reference = [cache.get(_key(strokes[c], ratios[r])) for r, c in zip(rows, columns)]
        splitting, _ = max_multipliers(stiffness, strokes[columns], ratios[rows], settings)
        verdicts[name] = MethodVerdicts(
            adiabatic=compare_verdicts(diagram.max_multiplier[rows, columns], reference),
            splitting=compare_verdicts(splitting, reference),
        )
    return Dop853Verdicts(
        references=timing, thin_tongue_points_in_diagram=thin_count, classes=verdicts
    )


# --- the run -----------------------------------------------------------------------------------
def benchmark_case(plan: BenchmarkPlan, modes, out: Path) -> BenchmarkCase:
    """Every part for one mode set (module docstring).

    Parameters
    ----------
    plan : BenchmarkPlan
    modes : (int, int)
    out : Path
        The output folder.

    Returns
    -------
    BenchmarkCase
    """
    folder = out / "diagrams" / f"{modes[0]}_{modes[1]}"
    processes = time_diagram_processes(plan, modes, folder)
    diagram = StabilityDiagram.load(out / processes.diagram)
    stiffness = PeriodicStiffness(baseline(bending_modes=modes[0], torsion_modes=modes[1]), THETA)
    return BenchmarkCase(
        modes=list(modes),
        size=int(sum(modes)),
        adiabatic=processes,
        splitting=time_splitting(plan, stiffness, diagram, modes),
        solve_ivp=time_solve_ivp(plan, stiffness, diagram, modes),
        dop853=verdicts_against_dop853(plan, stiffness, diagram, modes, out),
    )


def run_benchmark(plan: BenchmarkPlan, out: Path) -> ModalBenchmark:
    """Run the modal benchmark into ``out``: benchmark.json and benchmark.md.

    Parameters
    ----------
    plan : BenchmarkPlan
    out : Path
        The output folder (created; it also holds the diagrams and the references).

    Returns
    -------
    ModalBenchmark
        The report (as written to benchmark.json).
    """
    report = ModalBenchmark(
        machine={
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
            "platform": platform.platform(),
        },
        theta_deg=THETA,
        wing="Table 2 baseline",
        grid=plan.grid,
        points=plan.grid * plan.grid,
        epsilon=INSTABILITY_EPSILON,
        plan={
            **asdict(replace(plan, reuse_references=None)),
            "reuse_references": str(plan.reuse_references) if plan.reuse_references else None,
        },
        load_at_start=load_average(),
        provenance=provenance(),
        cases=[],
    )
    started = time.perf_counter()
    for modes in plan.mode_sets:
        report.cases.append(benchmark_case(plan, modes, out))
        write_json_atomic(out / "benchmark.json", report)  # the finished cases so far
    report = replace(report, total_seconds=time.perf_counter() - started)
    write_json_atomic(out / "benchmark.json", report)
    write_text_atomic(out / "benchmark.md", markdown_report(report) + markdown_footer())
    return report
