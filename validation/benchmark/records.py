"""The benchmarks' results as typed records (serialised by modal.results.to_json).

The modal benchmark (validation/benchmark/modal.py) gives a :class:`ModalBenchmark` of one
:class:`BenchmarkCase` per mode set: the whole diagram processes (:class:`DiagramProcesses`
of :class:`ProcessTiming`), the splitting method (:class:`SplittingTiming`), the plain
solve_ivp loop (:class:`SolveIvpTiming`) and the verdicts against DOP853
(:class:`Dop853Verdicts` of :class:`VerdictComparison`). The chain diagram benchmark
(validation/benchmark/chain_diagram.py) gives a :class:`ChainDiagramBenchmark` of
:class:`TimedDiagram` compared by :class:`ReferenceComparison`.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ProcessTiming:
    """One whole ``flapwing`` process (validation/benchmark/processes.py).

    Attributes
    ----------
    seconds : float
        Wall time.
    cpu_seconds : float
        User and system time of it and its children.
    peak_rss_mb : float
        Peak resident memory of the process tree.
    load_before, load_after : list of float
        The machine's 1-, 5- and 15-minute load averages.
    """

    seconds: float
    cpu_seconds: float
    peak_rss_mb: float
    load_before: list[float]
    load_after: list[float]


@dataclass(frozen=True)
class DiagramTiming(ProcessTiming):
    """A ``flapwing diagram`` process and its own sweep time.

    Attributes
    ----------
    sweep_seconds : float
        The sweep's time as the diagram recorded it (without start-up and compilation).
    """

    sweep_seconds: float


@dataclass(frozen=True)
class DiagramProcesses:
    """The adiabatic method as whole processes, cold and warm numba cache.

    Attributes
    ----------
    command : str
        The command, its output folder written DIR.
    cold, warm : DiagramTiming
    unstable_fraction : float
        Of the diagram's mesh.
    mean_steps_per_period_of_K : float
        The adiabatic rule's mean step count.
    diagram : str
        The diagram's .npz, relative to the output folder.
    """

    command: str
    cold: DiagramTiming
    warm: DiagramTiming
    unstable_fraction: float
    mean_steps_per_period_of_K: float
    diagram: str


@dataclass(frozen=True)
class VerdictComparison:
    """Verdicts (Eq. 43) and max|mu| of one method against a reference at the same points.

    Attributes
    ----------
    points : int
    unstable : int
        Unstable by the reference.
    mismatches : int
        Points whose verdicts differ.
    max_relative_error_unstable : float or None
        The largest relative error of max|mu| at reference-unstable points.
    max_excess_stable : float or None
        The largest max|mu| - 1 at reference-stable points (round-off for a symplectic
        method).
    """

    points: int
    unstable: int
    mismatches: int
    max_relative_error_unstable: float | None
    max_excess_stable: float | None

    @property
    def agree(self) -> int:
        """Points whose verdicts agree."""
        return self.points - self.mismatches


@dataclass(frozen=True)
class SplittingTiming:
    """The splitting method on the whole mesh or on sampled columns.

    Attributes
    ----------
    scope : str
        ``whole mesh`` or ``sampled columns``.
    columns, points : int
        Timed.
    seconds, seconds_per_point : float
    mesh_seconds : float
        The whole mesh's time (scaled by the column count when sampled).
    extrapolated : bool
        Whether ``mesh_seconds`` is scaled.
    load_before, load_after : list of float
    against_adiabatic : VerdictComparison
        The adiabatic diagram against it at the timed points.
    """

    scope: str
    columns: int
    points: int
    seconds: float
    seconds_per_point: float
    mesh_seconds: float
    extrapolated: bool
    load_before: list[float]
    load_after: list[float]
    against_adiabatic: VerdictComparison


@dataclass(frozen=True)
class SolveIvpTiming:
    """A plain solve_ivp per point on a random sample, in one process, scaled to the mesh.

    Attributes
    ----------
    points : int
    rtol : float
    seconds, seconds_per_point, mesh_seconds : float
    processes : int
    load_before, load_after : list of float
    """

    points: int
    rtol: float
    seconds: float
    seconds_per_point: float
    mesh_seconds: float
    processes: int
    load_before: list[float]
    load_after: list[float]


@dataclass(frozen=True)
class ReferenceTiming:
    """The DOP853 references of one mode set.

    Attributes
    ----------
    computed : int
        Computed in this run.
    reused : int
        Taken from an earlier run's file.
    wall_seconds : float
    mean_seconds_per_point : float or None
        Per point and process (None when none was computed).
    processes : int
        0 when none was computed.
    load_before, load_after : list of float
    """

    computed: int
    reused: int
    wall_seconds: float
    mean_seconds_per_point: float | None
    processes: int
    load_before: list[float]
    load_after: list[float]


@dataclass(frozen=True)
class MethodVerdicts:
    """The adiabatic diagram and the splitting method against DOP853 on one class of points.

    Attributes
    ----------
    adiabatic, splitting : VerdictComparison
    """

    adiabatic: VerdictComparison
    splitting: VerdictComparison


@dataclass(frozen=True)
class Dop853Verdicts:
    """The verdicts against DOP853 at rtol = atol = 1e-12.

    Attributes
    ----------
    references : ReferenceTiming
    thin_tongue_points_in_diagram : int
    classes : dict of str to MethodVerdicts
        ``random``, ``thin tongue``, ``thin-tongue neighbours``.
    """

    references: ReferenceTiming
    thin_tongue_points_in_diagram: int
    classes: dict[str, MethodVerdicts]


@dataclass(frozen=True)
class BenchmarkCase:
    """Every part of the modal benchmark for one mode set.

    Attributes
    ----------
    modes : list of int
        N_w, N_gamma.
    size : int
        N_w + N_gamma.
    adiabatic : DiagramProcesses
    splitting : SplittingTiming
    solve_ivp : SolveIvpTiming
    dop853 : Dop853Verdicts
    """

    modes: list[int]
    size: int
    adiabatic: DiagramProcesses
    splitting: SplittingTiming
    solve_ivp: SolveIvpTiming
    dop853: Dop853Verdicts


@dataclass(frozen=True)
class ModalBenchmark:
    """The modal benchmark (benchmark.json).

    Attributes
    ----------
    machine : dict
        cpus, python, platform.
    theta_deg : float
    wing : str
    grid, points : int
    epsilon : float
        Eq. (43)'s threshold.
    plan : dict
        The BenchmarkPlan as run.
    load_at_start : list of float
    provenance : dict
    cases : list of BenchmarkCase
        The finished ones.
    total_seconds : float or None
        None while cases are still running.
    """

    machine: dict
    theta_deg: float
    wing: str
    grid: int
    points: int
    epsilon: float
    plan: dict
    load_at_start: list[float]
    provenance: dict
    cases: list[BenchmarkCase]
    total_seconds: float | None = None


@dataclass(frozen=True)
class ReferenceComparison:
    """An adaptive chain diagram's verdicts and values at the full reference's points.

    Attributes
    ----------
    points : int
    mismatches : int
    near_boundaries, away_from_boundaries : int
        Of the mismatches, by the reference's boundaries.
    points_away_from_boundaries : int
    mismatched_points : list of list
        Up to LISTED_MISMATCHES of [Phi, s, reference unstable, computed here].
    resolved_compared : int
        Points resolved in both.
    resolved_max_relative_difference : float or None
        None if none.
    """

    points: int
    mismatches: int
    near_boundaries: int
    away_from_boundaries: int
    points_away_from_boundaries: int
    mismatched_points: list[list]
    resolved_compared: int
    resolved_max_relative_difference: float | None

    @property
    def agree(self) -> int:
        """Points whose verdicts agree."""
        return self.points - self.mismatches


@dataclass(frozen=True)
class TimedDiagram(ProcessTiming):
    """One whole chain diagram process.

    Attributes
    ----------
    grid : int
    command : str
        The command, its output folder written DIR.
    resumed : bool
        The folder held an interrupted run's checkpoints: not a whole run's time.
    computed_fraction : float
        Of the mesh (1 at every point).
    unstable_fraction : float
    elapsed_seconds : float
        The diagram's own recorded time.
    against_reference : ReferenceComparison or None
        None for the reference itself.
    """

    grid: int
    command: str
    resumed: bool
    computed_fraction: float
    unstable_fraction: float
    elapsed_seconds: float
    against_reference: ReferenceComparison | None = None


@dataclass(frozen=True)
class ChainDiagramBenchmark:
    """The chain diagram benchmark (benchmark_chain.json).

    Attributes
    ----------
    theta_deg : float
    segments : list of int
    adaptive_stride, adaptive_margin : int
    oracle_modes : list of int
    reference : TimedDiagram or None
        The full-mesh reference when timed here.
    reused_reference : str or None
        Its folder when reused (then ``reference`` is None).
    reference_elapsed_seconds : float
        The reference diagram's own recorded time.
    adaptive : list of TimedDiagram
    provenance : dict
    """

    theta_deg: float
    segments: list[int]
    adaptive_stride: int
    adaptive_margin: int
    oracle_modes: list[int]
    reference: TimedDiagram | None
    reused_reference: str | None
    reference_elapsed_seconds: float
    adaptive: list[TimedDiagram]
    provenance: dict
