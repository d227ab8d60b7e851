"""Floquet analysis of Eq. (36): monodromy, multipliers, verdict (Eqs. 41-43).

z* = A(tau) z with z = (q, q*) is integrated over one period of K(tau) with the
symplectic splitting of ``splitting.py`` (tables from ``stiffness.py``, compiled
kernels in ``kernels.py``). Two exact reductions keep the structure:

* the paper's damping 2 zeta I is removed by q = e^(-zeta tau) u, so that
  u** + (K - zeta^2 I) u = 0 and mu_q = e^(-zeta T) mu_u (docs/derivations/model.md);
* half-wave symmetric kinematics make K(tau) pi-periodic, so Q_2pi = Q_pi^2 and only
  half a flap period is integrated; at Theta = 0 K(tau) is also even, and a quarter
  period gives the monodromy (kernels._lane_max_modulus).

Diagrams call :func:`max_multipliers` (many points, a thread pool over compiled batches);
single points call :func:`floquet`, which returns the monodromy and every multiplier.
"""

from __future__ import annotations

import math
import os
import threading
import weakref
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from functools import lru_cache

import numpy as np
import scipy.linalg
from threadpoolctl import threadpool_limits

from .air.floquet import (
    RECHECK_BAND,
    AirFloquetMethod,
    air_fundamental_matrix,
    air_max_multipliers,
)
from .air.stiffness import AirCondition, AirStiffness
from .definition.conditions import FlightCondition, SolverSettings, require_condition
from .definition.errors import SimulationDiverged
from .definition.wing import WingDefinition, require_wing
from .solvers import adiabatic_kernels, kernels
from .solvers.adiabatic import (
    AdiabaticMethod,
    adiabatic_max_multipliers,
    flattened_points,
    refine_deep,
    rule_values,
)
from .solvers.multipliers import FloquetResult
from .solvers.resolution import REFINEMENT_NOT_CONVERGED
from .solvers.stiffness import (
    MAX_STEPS,
    TABLE_CACHE_BYTES,
    TABLE_PIECE_BYTES,
    PeriodicStiffness,
    TabulatedStiffness,
)

_CHUNK = 2048  # points per kernel call: big enough to amortise the call, small enough to balance


def max_multipliers(
    stiffness: TabulatedStiffness,
    flap_strokes_deg,
    ratios,
    settings: SolverSettings = SolverSettings(),
) -> tuple[np.ndarray, np.ndarray]:
    """max|mu| over one flap period (2 pi) at many points, and the step count of each.

    Parameters
    ----------
    stiffness : TabulatedStiffness
        K(tau) of a wing (PeriodicStiffness, Eq. 36) or a reduced chain at one Theta.
    flap_strokes_deg, ratios : array_like
        Phi (deg) and s of each point, same shape.
    settings : SolverSettings
        ``settings.method`` picks the integration (METHODS); a damping matrix always takes
        the splitting.

    Returns
    -------
    max_multiplier, steps : ndarray
        Flattened: max|mu| per point (Eq. 42) and the steps over the integrated period,
        negated where the adiabatic refinement stopped unconverged (modal.solvers.adiabatic).
    """
    if isinstance(stiffness, AirStiffness):  # in air (docs/derivations/air.md section 4)
        with threadpool_limits(limits=1, user_api="blas"):
            return air_max_multipliers(_air_method(stiffness), flap_strokes_deg, ratios, _run_jobs)
    method = settings.method if stiffness.damping_matrix is None else "splitting"
    # one BLAS thread throughout, the set-up of the drive terms included: a threaded SVD
    # rounds differently, which moved a reduced chain's diagram by 1.5e-9 between this
    # process and a Dask worker (whose BLAS has one thread); the sweep is bit-identical so
    with threadpool_limits(limits=1, user_api="blas"):
        values, steps = METHODS[method](stiffness, flap_strokes_deg, ratios, settings)
    return stiffness.to_flap_period(values), steps


def _splitting(stiffness: TabulatedStiffness, flap_strokes_deg, ratios, settings: SolverSettings):
    """The symplectic splitting at steps per cycle of the fastest mode (modal.solvers.kernels)."""
    phi = np.radians(np.asarray(flap_strokes_deg, dtype=float)).ravel()
    s2 = (np.asarray(ratios, dtype=float) ** 2).ravel()
    reversible = stiffness.reversible
    steps = stiffness.steps_for(s2, phi, settings)
    if reversible:  # the schedule covers half the period: half the steps, same step size
        steps = np.maximum(1, (steps + 1) // 2)
    result = np.empty(phi.size)

    def run(job):
        count, chosen = job
        if stiffness.table_bytes(count) > TABLE_PIECE_BYTES:
            pieces = stiffness.table_pieces(count, reversible)
            result[chosen] = kernels.max_multiplier_pieces(
                pieces, s2[chosen], phi[chosen], reversible
            )
        else:
            tables = stiffness.tables(count, reversible)
            result[chosen] = kernels.max_multiplier_batch(
                tables, s2[chosen], phi[chosen], reversible
            )

    for wave in _waves(stiffness, steps):
        for count in wave:  # built here, not in the threads
            if stiffness.table_bytes(count) <= TABLE_PIECE_BYTES:
                stiffness.tables(count, reversible)
        jobs = []
        for count in wave:
            chosen = np.flatnonzero(steps == count)
            chunk = (
                _CHUNK
                if stiffness.table_bytes(count) <= TABLE_PIECE_BYTES
                else _streamed_chunk(stiffness.size)
            )
            jobs += [
                (count, chosen[start : start + chunk]) for start in range(0, chosen.size, chunk)
            ]
        # the most expensive chunks first, so that no thread is left alone with one at the end
        jobs.sort(key=lambda job: -job[0] * job[1].size)
        _run_jobs(run, jobs)
    return result, steps


def _waves(stiffness: TabulatedStiffness, steps: np.ndarray) -> list[list[int]]:
    """The step counts in groups whose tables fit the table cache together, largest first.

    A count whose tables exceed a piece is streamed (``table_pieces``) and goes alone.
    """
    waves, held = [[]], 0
    for count in sorted({int(n) for n in np.unique(steps)}, reverse=True):
        size = stiffness.table_bytes(count)
        size = TABLE_PIECE_BYTES if size > TABLE_PIECE_BYTES else size
        if waves[-1] and held + size > TABLE_CACHE_BYTES // 2:
            waves.append([])
            held = 0
        waves[-1].append(count)
        held += size
    return waves


def _streamed_chunk(size: int) -> int:
    """Points per job when the tables are streamed: their states, 32 n^2 bytes each, <= 32 MB."""
    lanes = kernels.LANES
    return lanes * max(1, (32 * 2**20) // (32 * size**2 * lanes))


def _adiabatic(stiffness: TabulatedStiffness, flap_strokes_deg, ratios, _settings):
    """The adiabatic elimination of the fast modes, exact-drift splitting (modal.solvers.adiabatic)."""
    return adiabatic_max_multipliers(
        _adiabatic_method(stiffness), flap_strokes_deg, ratios, _evaluate_in_pool
    )


def _adiabatic_method(stiffness: TabulatedStiffness) -> AdiabaticMethod:
    method = _ADIABATIC.get(stiffness)
    if method is None:
        method = _ADIABATIC[stiffness] = AdiabaticMethod(stiffness)
    return method


def rule_multipliers(
    stiffness: TabulatedStiffness, flap_strokes_deg, ratios, predict_refusals: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """The adiabatic method's first stage alone: max|mu| over T by its rule, no refinement.

    :func:`max_multipliers` is this followed by :func:`refined_multipliers` at every point;
    the two stages apart let a caller refine only the points whose value it will report
    (mjcf/diagrams/sweep.py).

    Parameters
    ----------
    stiffness : TabulatedStiffness
        Without a damping matrix.
    flap_strokes_deg, ratios : array_like
        Phi (deg) and s of each point, same shape.
    predict_refusals : bool
        Start each point at the step count its refused eliminations would be bumped to
        (modal.solvers.adiabatic.AdiabaticMethod.unrefused_steps).

    Returns
    -------
    values, steps : ndarray
        Flattened: max|mu| over the integrated period T (not yet 2 pi:
        ``stiffness.to_flap_period``) and the steps over T.
    """
    phi, s2 = flattened_points(flap_strokes_deg, ratios)
    with threadpool_limits(limits=1, user_api="blas"):  # as max_multipliers: Dask bit-identity
        return rule_values(
            _adiabatic_method(stiffness), phi, s2, _evaluate_in_pool, predict_refusals
        )


def refined_multipliers(
    stiffness: TabulatedStiffness, flap_strokes_deg, ratios, values, steps, where
) -> tuple[np.ndarray, np.ndarray]:
    """The adiabatic method's a posteriori refinement at the points ``where`` only.

    Parameters
    ----------
    stiffness : TabulatedStiffness
    flap_strokes_deg, ratios : array_like
        Phi (deg) and s of each point, same shape.
    values, steps : ndarray
        :func:`rule_multipliers`' result at those points (over T; not modified).
    where : ndarray of bool
        The points that may be refined (of those from ``stiffness.refine_above`` to its
        ``refine_below``).

    Returns
    -------
    values, steps : ndarray
        Flattened, over T: refined where ``where`` (modal.solvers.adiabatic.refine_deep), else the
        input.
    """
    phi, s2 = flattened_points(flap_strokes_deg, ratios)
    values = np.array(values, dtype=float).ravel()
    steps = np.array(steps, dtype=np.int64).ravel()
    with threadpool_limits(limits=1, user_api="blas"):
        refine_deep(
            _adiabatic_method(stiffness),
            values,
            steps,
            phi,
            s2,
            _evaluate_in_pool,
            np.asarray(where, dtype=bool).ravel(),
        )
    return values, steps


def _evaluate_in_pool(method: AdiabaticMethod, steps, phi, s2, indices) -> np.ndarray:
    """The points ``indices`` at their step counts, in chunks on the thread pool."""
    result = np.empty(indices.size)
    jobs = []
    for count in np.unique(steps[indices]):
        chosen = np.flatnonzero(steps[indices] == count)
        method.schedule(int(count))  # built here, not in the threads
        # a few hundred refined points at many steps must not run on one thread alone; a
        # fixed spread, not the host's cores, so that the chunks (whose batched set-up rounds
        # differently for one point) are the same on every machine
        share = adiabatic_kernels.LANES * max(
            1, -(-chosen.size // (_SPREAD * adiabatic_kernels.LANES))
        )
        chunk = min(_ADIABATIC_CHUNK, method.chunk_points, share)
        jobs += [
            (int(count), chosen[start : start + chunk]) for start in range(0, chosen.size, chunk)
        ]

    def run(job):
        count, where = job
        points = indices[where]
        result[where] = method.evaluate(count, phi[points], s2[points])

    jobs.sort(key=lambda job: -job[0] * job[1].size)
    _run_jobs(run, jobs)
    return result


def _air_method(stiffness: AirStiffness) -> AirFloquetMethod:
    """One AirFloquetMethod (its column tables) per AirStiffness, as for the adiabatic one."""
    method = _ADIABATIC.get(stiffness)
    if method is None:
        method = _ADIABATIC[stiffness] = AirFloquetMethod(stiffness)
    return method


METHODS = {"adiabatic": _adiabatic, "splitting": _splitting}
# one AdiabaticMethod (drive terms, schedules) per stiffness, alive as long as the stiffness
_ADIABATIC: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_ADIABATIC_CHUNK = 1024  # points per kernel call of the adiabatic method
_SPREAD = 8  # chunks per step count, in whole lanes, once it has 8 x LANES points or more


def _run_jobs(run, jobs) -> None:
    """run(job) for every job on the thread pool, each thread with one BLAS thread.

    The pool already uses every core; a multi-threaded BLAS inside each thread
    oversubscribes them, and on small matrices that was 40 times slower on a loaded
    machine (numpy eigh of 48 x 48 matrices: 12.8 ms against 0.3 ms).
    """
    with threadpool_limits(limits=1, user_api="blas"):
        if getattr(_CALLER, "serial", False):
            for job in jobs:
                run(job)
        else:
            list(_pool().map(run, jobs))


_CALLER = threading.local()


@contextmanager
def serial_kernels():
    """Run the kernels of this thread's calls in the thread itself, without the pool.

    For a process that already runs one computation per core, e.g. a Dask worker thread
    (validation/runs/cluster.py): the pool would put two threads on each of its cores. The
    jobs and their chunks are the same either way, so the values are the same to the bit.

    Yields
    ------
    None
    """
    previous = getattr(_CALLER, "serial", False)
    _CALLER.serial = True
    try:
        yield
    finally:
        _CALLER.serial = previous


@lru_cache(maxsize=1)
def _pool() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(
        max_workers=os.cpu_count() or 1, thread_name_prefix="flapwing-floquet"
    )


def floquet(
    wing: WingDefinition,
    condition: FlightCondition,
    settings: SolverSettings = SolverSettings(),
    steps: int | None = None,
    air: AirCondition | None = None,
) -> FloquetResult:
    """Monodromy and multipliers of one point (Eqs. 41-43), refined where strongly unstable.

    The step count follows the a-priori rule of the splitting (``settings``). Its error in
    max|mu| grows with the growth (an error of the exponent is a relative error of max|mu|),
    so at max|mu| >= the stiffness's ``refine_above`` (100, as in diagrams: modal.solvers.adiabatic)
    the steps are doubled until two successive values of max|mu| agree to its
    ``refine_tolerance`` (1e-5 relative), at most up to MAX_STEPS; the finer is kept, also
    above ``refine_below``, where a diagram keeps the rule's value (one point is cheap, and
    its number is printed, marked not resolved). A point that reaches the cap unconverged
    is marked ``refinement_not_converged`` (modal.solvers.resolution). ``extra["step_refinement"]``
    records what was done.

    Parameters
    ----------
    wing : WingDefinition
    condition : FlightCondition
    settings : SolverSettings, optional
    steps : int, optional
        Steps over the integrated period; default from ``settings``, refined as above. Given
        explicitly, exactly these steps are used (per-point control, no refinement).

    air : AirCondition, optional
        The air around the wing (docs/derivations/air.md); default None, vacuum (the paper's model).
        A density ratio of 0 is vacuum too: the same code and result, to the bit.

    Returns
    -------
    FloquetResult
        With the monodromy over 2 pi in the paper's state (q, q*).

    Raises
    ------
    ParameterError
        If the rule's steps exceed MAX_STEPS.
    SimulationDiverged
        If the one-period map overflows float64.
    """
    wing, condition = require_wing(wing), require_condition(condition)
    if air is not None and not air.is_vacuum:
        return _floquet_in_air(wing, condition, settings, steps, air)
    stiffness = PeriodicStiffness(wing, condition.feather_stroke_deg, condition.flap_stroke_deg)
    phi, s2 = condition.flap_stroke, condition.cantilever_frequency_ratio**2
    refine = steps is None
    if refine:
        stiffness.require_affordable(s2, phi, settings)
        steps = int(stiffness.steps_for(np.array([s2]), np.array([phi]), settings)[0])
    monodromy_u = _monodromy_u(stiffness, steps, condition)
    reasons, record = (), {}
    if refine:
        monodromy_u, steps, record = _refined(stiffness, monodromy_u, steps, condition)
        reasons = () if record["converged"] else (REFINEMENT_NOT_CONVERGED,)
    monodromy = _to_paper_state(stiffness, monodromy_u)
    return FloquetResult(
        condition,
        wing.describe(),
        monodromy,
        np.linalg.eigvals(monodromy),
        steps,
        stiffness.period,
        settings.epsilon,
        {"step_refinement": record} if record else {},
        reasons,
    )


def _monodromy_u(stiffness: PeriodicStiffness, steps: int, condition: FlightCondition):
    """Q over 2 pi in (u, u*) at ``steps`` over the integrated period; overflow diverges."""
    phi, s2 = condition.flap_stroke, condition.cantilever_frequency_ratio**2
    monodromy_u = kernels.fundamental_matrix(stiffness.table_pieces(steps), s2, phi)
    repeats = int(round(2.0 * math.pi / stiffness.period))
    with np.errstate(over="ignore", invalid="ignore"):
        monodromy_u = np.linalg.matrix_power(monodromy_u, repeats)
    if not np.all(np.isfinite(monodromy_u)):
        raise SimulationDiverged(
            f"the modal one-period map at Phi = {condition.flap_stroke_deg:g} deg, "
            f"s = {condition.cantilever_frequency_ratio:g}, "
            f"Theta = {condition.feather_stroke_deg:g} deg, {stiffness.system.size} modes "
            "overflowed float64: max|mu| over one flap period is beyond ~1e308"
        )
    return monodromy_u


def _refined(stiffness: PeriodicStiffness, monodromy_u, steps: int, condition: FlightCondition):
    """(monodromy, steps, record): doubled steps until max|mu| converges (see :func:`floquet`).

    max|mu| of (u, u*) and of the paper's state differ by the constant e^(-2 pi zeta), so
    relative changes are the same in both.
    """
    damping = math.exp(-2.0 * math.pi * stiffness.zeta)
    value = damping * _max_modulus(monodromy_u)
    record = {
        "above": stiffness.refine_above,
        "tolerance": stiffness.refine_tolerance,
        "rule_steps": steps,
        "relative_change": None,
        "converged": True,
    }
    if value < stiffness.refine_above:
        return monodromy_u, steps, record
    while True:
        if 2 * steps > MAX_STEPS:
            record["converged"] = False
            break
        finer = _monodromy_u(stiffness, 2 * steps, condition)
        finer_value = damping * _max_modulus(finer)
        change = abs(finer_value - value) / finer_value
        monodromy_u, steps, value = finer, 2 * steps, finer_value
        record["relative_change"] = change
        if change <= stiffness.refine_tolerance:
            break
    return monodromy_u, steps, record


def _max_modulus(matrix: np.ndarray) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(matrix))))


def _to_paper_state(stiffness: PeriodicStiffness, monodromy_u: np.ndarray) -> np.ndarray:
    """Q in z = (q, q*) from Q in (u, u*): q = e^(-zeta tau) L^-T u (periodic change of basis)."""
    n = stiffness.system.size
    inverse_transpose = scipy.linalg.solve_triangular(
        stiffness.system.cholesky.T, np.eye(n), lower=False
    )
    zeta = stiffness.zeta
    zero = np.zeros((n, n))
    basis = np.block([[inverse_transpose, zero], [-zeta * inverse_transpose, inverse_transpose]])
    return math.exp(-2.0 * math.pi * zeta) * basis @ monodromy_u @ np.linalg.inv(basis)


def _floquet_in_air(wing, condition, settings, steps, air: AirCondition) -> FloquetResult:
    """One point in air (docs/derivations/air.md section 4): the retained modes integrated, the rest
    by their averaged decay (modal.air.floquet.air_fundamental_matrix)."""
    stiffness = AirStiffness(
        wing,
        condition.feather_stroke_deg,
        air.density_ratio,
        air.model,
        condition.flap_stroke_deg,
    )
    method = AirFloquetMethod(stiffness)
    if steps is None:
        steps = int(method.steps_for([condition.flap_stroke_deg])[0])
    repeats = int(round(2.0 * math.pi / stiffness.period))
    with threadpool_limits(limits=1, user_api="blas"):
        monodromy, steps, retained = air_fundamental_matrix(
            method, condition.flap_stroke, condition.cantilever_frequency_ratio, steps
        )
        # near |mu| = 1 the verdict matters: twice the steps, as in diagrams (air_floquet)
        largest = float(np.max(np.abs(np.linalg.eigvals(monodromy)))) ** repeats
        if abs(largest - 1.0) < RECHECK_BAND:
            monodromy, steps, retained = air_fundamental_matrix(
                method, condition.flap_stroke, condition.cantilever_frequency_ratio, 2 * steps
            )
    monodromy = np.linalg.matrix_power(monodromy, repeats)
    return FloquetResult(
        condition,
        wing.describe(),
        monodromy,
        np.linalg.eigvals(monodromy),
        steps,
        stiffness.period,
        settings.epsilon,
        extra={"air": air.describe(), "retained_modes": retained},
    )
