"""Floquet multipliers in air: y** + C(tau) y* + K(tau) y = 0, steps independent of the fast modes.

The vacuum method of modal.solvers.adiabatic, extended to periodic damping and non-symmetric
stiffness (docs/derivations/air.md section 4). Per point, in the eigenbasis of the symmetric mean
stiffness Kbar = s^2 S_omega + sym mean(K - s^2 S_omega) = V diag(lam) V^T:

* B(tau) = V^T (K(tau) - Kbar) V and C(tau) = V^T C V at the kick times of the SRKN_11^b
  schedule (modal.solvers.splitting), from the column's tables (everything but s^2 S_omega is shared
  by a column of constant Phi, docs/derivations/air.md section 1.2);
* the modes above the cutoff omega_e = (2 pi / T)(N - m) follow the retained ones quasi-
  statically, x_f = -D^-1 (B_fr x_r + C_fr x_r*), D = Lam_f + B_ff, which leaves the retained
  system x** + (lam_r + K_e(tau)) x + C_e(tau) x* = 0 with

      K_e = B_rr - B_rf D^-1 B_fr,   C_e = C_rr - B_rf D^-1 C_fr - C_rf D^-1 B_fr

  (the vacuum method's elimination when C = 0), evaluated at every kick (the loads are not
  smooth at stroke reversal, so the vacuum method's trigonometric fit of E(tau) would not
  converge);
* exact drifts of x** + lam x = 0 (modal.solvers.adiabatic_setup.exact_flows) and exact damped
  kicks, the flow of p* = -K_e x - C_e p over the kick's weight b with x held:
  p <- p - b phi_1(-b C_e) (K_e x + C_e p), phi_1(z) = (e^z - 1)/z by its series to round-off.

The kicks are no longer shears, so the map is not symplectic, but det of each kick is
exp(-b tr C_e) exactly and the drifts have det 1: det Q = exp(-sum_k b_k tr C_e(tau_k)), the
discrete Liouville formula, to round-off. With damping in the kicks SRKN_11^b is of fourth
order (measured, docs/derivations/air.md section 4). Propagation is batched numpy over the
points of a column with equal retained size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..solvers.adiabatic import (
    KAPPA,
    RULE_EXPONENT,
    RULE_FLOOR,
    RULE_SCALE,
    SIGNIFICANT_HARMONIC,
    _candidate,
)
from ..solvers.adiabatic_setup import exact_flows
from ..solvers.splitting import schedule
from .stiffness import AirStiffness, mass_normalised_state

MEAN_SAMPLES = 512  # per period, for the mean stiffness (only the split K = Kbar + B uses it)
DRIVE_SAMPLES = 256  # per period, for the drive's harmonics
COMPRESSION = 1e-13  # singular values kept in the column's kick-time matrices, relative
SETUP_BYTES = 64 * 2**20  # per batched set-up: its (points, kicks, n, n) tables
SETUP_COPIES = 6  # such tables alive at once (projected drive and damping, their products)
SERIES_TOLERANCE = 1e-16  # the truncated phi_1 series, relative (below round-off of e^(-bC))
STEP_FACTOR = 1.0  # steps per pi over the vacuum rule's (docs/derivations/air.md section 4)
MAX_STEPS = 2048  # over the period, when the refusal test keeps asking for more
MAX_COLUMNS = 1024  # column tables kept (about 0.1 MB each at 12 + 10 modes)


@dataclass(frozen=True)
class ColumnTables:
    """Everything shared by the points of one column (constant Phi) at one step count.

    The kick-time matrices are held compressed: K(tau_k) - s^2 S_omega - mean =
    sum_r rest_weights[k, r] rest_basis[r] (an SVD cut at COMPRESSION of the largest), and
    likewise C(tau_k), so that a point projects r matrices, not one per kick.

    Attributes
    ----------
    steps : int
    kick_weights, kick_times : ndarray (K,)
    gaps : ndarray (K - 1,) of int
        Each drift's index into ``lengths``.
    lengths : ndarray (U,)
    rest_weights, rest_basis : ndarray (K, r), (r, n, n)
    damping_weights, damping_basis : ndarray (K, r_c), (r_c, n, n)
    mean : ndarray (n, n)
        The symmetric mean of K - s^2 S_omega over the period.
    """

    steps: int
    kick_weights: np.ndarray
    kick_times: np.ndarray
    gaps: np.ndarray
    lengths: np.ndarray
    rest_weights: np.ndarray
    rest_basis: np.ndarray
    damping_weights: np.ndarray
    damping_basis: np.ndarray
    mean: np.ndarray


def _compressed(tables: np.ndarray):
    """(weights (K, r), basis (r, n, n)) with sum_r weights[k, r] basis[r] = tables[k]."""
    kicks, n, _ = tables.shape
    left, singular, right = np.linalg.svd(tables.reshape(kicks, -1), full_matrices=False)
    if singular.size == 0 or singular[0] == 0.0:
        return np.zeros((kicks, 0)), np.zeros((0, n, n))
    rank = int(np.sum(singular > COMPRESSION * singular[0]))
    return left[:, :rank] * singular[:rank], right[:rank].reshape(rank, n, n)


@dataclass(frozen=True)
class RetainedMonodromy:
    """The retained system's monodromy at one point, in the eigenbasis of Kbar.

    Attributes
    ----------
    matrix : ndarray (2 n_r, 2 n_r)
        Over the integrated period T, state (x, x*).
    vectors : ndarray (n, n)
        V, the eigenvectors of Kbar (normalised coordinates).
    lam : ndarray (n,)
        Its eigenvalues, ascending; the first n_r are retained.
    retained : int
        n_r.
    trace_integral : float
        sum_k b_k tr C_e(tau_k), the discrete integral of the retained trace.
    eliminated_damping : ndarray (n - n_r,)
        int_0^T (V^T C V)_jj of each eliminated mode (by the kicks' quadrature); its
        multipliers are exp(-int/2) to first order (averaging: docs/derivations/air.md section 4).
    """

    matrix: np.ndarray
    vectors: np.ndarray
    lam: np.ndarray
    retained: int
    trace_integral: float
    eliminated_damping: np.ndarray


class AirFloquetMethod:
    """The method for one AirStiffness (module docstring).

    Parameters
    ----------
    stiffness : AirStiffness
    """

    def __init__(self, stiffness: AirStiffness):
        self.stiffness = stiffness
        self._columns: dict[tuple[float, int], ColumnTables] = {}

    @cached_property
    def drive_harmonic(self) -> int:
        """The structure's highest drive harmonic of at least SIGNIFICANT_HARMONIC (of 2 pi/T).

        As modal.solvers.adiabatic's, from the spectra of the inertial terms of Eq. (36) at Phi =
        pi.
        """
        period = self.stiffness.period
        tau = period * np.arange(DRIVE_SAMPLES) / DRIVE_SAMPLES
        c0, c1, c2 = self.stiffness.coefficient_terms(tau)
        drive = (c0 + math.pi * c1 + math.pi**2 * c2).reshape(DRIVE_SAMPLES, -1)
        amplitude = np.abs(np.fft.rfft(drive, axis=0))[1:].max(axis=1)
        if amplitude.size == 0 or amplitude.max() == 0.0:
            return 1
        return int(np.flatnonzero(amplitude >= SIGNIFICANT_HARMONIC * amplitude.max()).max()) + 1

    def steps_for(self, flap_strokes_deg) -> np.ndarray:
        """Steps over the period T: the vacuum rule (modal.solvers.adiabatic) times STEP_FACTOR."""
        period = self.stiffness.period
        scale = period / math.pi
        per_pi = np.maximum(
            RULE_FLOOR,
            np.ceil(
                RULE_SCALE * (np.asarray(flap_strokes_deg, dtype=float) / 180.0) ** RULE_EXPONENT
            ),
        )
        floor = (2 * self.drive_harmonic + 3) * scale
        return np.array(
            [_candidate(max(STEP_FACTOR * n * scale, floor)) for n in np.atleast_1d(per_pi)],
            dtype=np.int64,
        )

    def cutoff(self, steps: int) -> float:
        """omega_e of a step count over T (as the vacuum method)."""
        return 2.0 * math.pi / self.stiffness.period * (steps - self.drive_harmonic)

    def column(self, flap_stroke: float, steps: int) -> ColumnTables:
        """The tables of the column Phi at ``steps`` steps over T (cached).

        Parameters
        ----------
        flap_stroke : float
            Phi, rad.
        steps : int
            N over T.

        Returns
        -------
        ColumnTables
        """
        key = (float(flap_stroke), int(steps))
        if key not in self._columns:
            if len(self._columns) >= MAX_COLUMNS:
                self._columns.clear()
            self._columns[key] = self._build_column(flap_stroke, int(steps))
        return self._columns[key]

    def _build_column(self, flap_stroke: float, steps: int) -> ColumnTables:
        stiffness = self.stiffness
        period = stiffness.period
        plan = schedule(steps, period)
        lengths, gaps = np.unique(np.round(plan.drifts, 15), return_inverse=True)
        samples = period * np.arange(MEAN_SAMPLES) / MEAN_SAMPLES
        mean = stiffness.rest_stiffness(flap_stroke, samples).mean(axis=0)
        mean = 0.5 * (mean + mean.T)
        rest = stiffness.rest_stiffness(flap_stroke, plan.kick_times) - mean
        rest_weights, rest_basis = _compressed(rest)
        damping_weights, damping_basis = _compressed(
            stiffness.damping(flap_stroke, plan.kick_times)
        )
        return ColumnTables(
            steps=steps,
            kick_weights=np.asarray(plan.kick_weights),
            kick_times=np.asarray(plan.kick_times),
            gaps=gaps.astype(np.int64),
            lengths=lengths.astype(float),
            rest_weights=rest_weights,
            rest_basis=rest_basis,
            damping_weights=damping_weights,
            damping_basis=damping_basis,
            mean=mean,
        )

    # --- evaluation ------------------------------------------------------------------
    def evaluate(self, flap_stroke: float, s2: np.ndarray, steps: int) -> np.ndarray:
        """max|mu| over T of the points s^2 of one column (-1: an eliminated mode refused).

        Parameters
        ----------
        flap_stroke : float
            Phi, rad.
        s2 : ndarray
            s^2 of each point.
        steps : int
            N over T.

        Returns
        -------
        ndarray
        """
        table = self.column(flap_stroke, steps)
        s2 = np.atleast_1d(np.asarray(s2, dtype=float))
        return np.array(
            [
                -1.0 if result is None else _max_modulus(result)
                for result in self._monodromies(table, s2)
            ]
        )

    def monodromy(self, flap_stroke: float, s2: float, steps: int) -> RetainedMonodromy | None:
        """The retained monodromy of one point (None if an eliminated mode is refused).

        Parameters
        ----------
        flap_stroke : float
            Phi, rad.
        s2 : float
        steps : int

        Returns
        -------
        RetainedMonodromy or None
        """
        return self._monodromies(self.column(flap_stroke, steps), np.array([s2]))[0]

    def _monodromies(self, table: ColumnTables, s2: np.ndarray) -> list:
        """The retained monodromies of the points s^2 of a column, grouped by retained size
        and set up in slices of at most SETUP_BYTES."""
        stiffness = self.stiffness
        kbar = s2[:, None, None] * stiffness.strain + table.mean
        lam, vectors = np.linalg.eigh(kbar)
        sizes = np.sum(lam <= self.cutoff(table.steps) ** 2, axis=1)
        n = stiffness.size
        per_point = 8 * table.kick_weights.size * n * n * SETUP_COPIES
        chunk = max(1, SETUP_BYTES // per_point)
        results: list = [None] * s2.size
        for nr in np.unique(sizes):
            group = np.flatnonzero(sizes == nr)
            for start in range(0, group.size, chunk):
                part = group[start : start + chunk]
                for where, result in zip(part, self._group(table, lam[part], vectors[part], nr)):
                    results[where] = result
        return results

    def _group(self, table: ColumnTables, lam, vectors, nr: int) -> list:
        """The retained monodromies of points of one retained size (list, None if refused)."""
        n = lam.shape[1]
        drive = _projected(table.rest_weights, table.rest_basis, vectors)  # (P, K, n, n)
        damping = _projected(table.damping_weights, table.damping_basis, vectors)
        refused = np.zeros(lam.shape[0], dtype=bool)
        if nr < n:
            largest = np.abs(drive[:, :, nr:, :]).max(axis=1)  # (P, n_f, n)
            refused = np.any(lam[:, nr:] < KAPPA * largest.sum(axis=2), axis=1)
        # each eliminated mode's damping integrated over T by the kick quadrature
        eliminated_damping = np.einsum(
            "k,pkj->pj", table.kick_weights, np.diagonal(damping, axis1=2, axis2=3)[:, :, nr:]
        )
        if nr == 0:
            return [
                None
                if refused[i]
                else RetainedMonodromy(
                    np.zeros((0, 0)), vectors[i], lam[i], 0, 0.0, eliminated_damping[i]
                )
                for i in range(lam.shape[0])
            ]
        k_e, c_e = _eliminate(drive, damping, lam, nr)
        trace = np.einsum("k,pkii->p", table.kick_weights, c_e)
        flows = exact_flows(lam[:, :nr], table.lengths)  # (P, U, 3, nr)
        matrices = _propagate(table, k_e, c_e, flows)
        return [
            None
            if refused[i]
            else RetainedMonodromy(
                matrices[i], vectors[i], lam[i], nr, float(trace[i]), eliminated_damping[i]
            )
            for i in range(lam.shape[0])
        ]


def _projected(weights: np.ndarray, basis: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """V^T A(tau_k) V for every point and kick, (P, K, n, n), from the compressed A."""
    points, n, _ = vectors.shape
    if basis.shape[0] == 0:
        return np.zeros((points, weights.shape[0], n, n))
    terms = np.swapaxes(vectors, 1, 2)[:, None] @ basis[None] @ vectors[:, None]  # (P, r, n, n)
    stacked = np.moveaxis(terms, 1, 0).reshape(basis.shape[0], -1)  # (r, P n^2)
    return np.moveaxis((weights @ stacked).reshape(-1, points, n, n), 0, 1)


def _eliminate(drive, damping, lam, nr: int):
    """K_e, C_e at every kick (module docstring): (P, K, nr, nr) each."""
    n = lam.shape[1]
    b_rr, c_rr = drive[:, :, :nr, :nr], damping[:, :, :nr, :nr]
    if nr == n:
        return b_rr, c_rr
    fast = drive[:, :, nr:, nr:] + lam[:, None, nr:, None] * np.eye(n - nr)
    right = np.concatenate([drive[:, :, nr:, :nr], damping[:, :, nr:, :nr]], axis=3)
    solved = np.linalg.solve(fast, right)  # D^-1 [B_fr, C_fr]
    y_b, y_c = solved[..., :nr], solved[..., nr:]
    b_rf, c_rf = drive[:, :, :nr, nr:], damping[:, :, :nr, nr:]
    return b_rr - b_rf @ y_b, c_rr - b_rf @ y_c - c_rf @ y_b


def _series_terms(weights: np.ndarray, c_e: np.ndarray) -> int:
    """Terms of the phi_1 series so that the last one kept is below SERIES_TOLERANCE."""
    size = float(np.max(np.abs(weights))) * float(
        np.linalg.norm(c_e, axis=(-2, -1)).max(initial=0.0)
    )
    terms, term = 1, 1.0
    while term > SERIES_TOLERANCE and terms < 60:
        terms += 1
        term *= size / terms
    return terms


def _kick_matrices(weights: np.ndarray, k_e: np.ndarray, c_e: np.ndarray):
    """The exact damped kicks p <- H p - G x: H = e^(-b C_e), G = b phi_1(-b C_e) K_e.

    phi_1(z) = sum_j z^j/(j + 1)! by Horner's rule; (P, K, nr, nr) each.
    """
    nr = k_e.shape[-1]
    b = weights[None, :, None, None]
    scaled = -b * c_e
    identity = np.eye(nr)
    terms = _series_terms(weights, c_e)
    series = identity + scaled / terms
    for j in range(terms - 1, 1, -1):
        series = identity + (scaled @ series) / j
    bphi = b * series
    return identity - bphi @ c_e, bphi @ k_e


def _propagate(table: ColumnTables, k_e, c_e, flows) -> np.ndarray:
    """The fundamental matrices over the schedule, (P, 2 nr, 2 nr), from the identity."""
    points, _, nr, _ = k_e.shape
    decay, push = _kick_matrices(table.kick_weights, k_e, c_e)
    x = np.zeros((points, nr, 2 * nr))
    p = np.zeros((points, nr, 2 * nr))
    x[:, :, :nr] = np.eye(nr)
    p[:, :, nr:] = np.eye(nr)
    cos, sin, lx = (np.ascontiguousarray(flows[:, :, i, :, None]) for i in range(3))
    kicks = table.kick_weights.size
    for k in range(kicks):
        p = decay[:, k] @ p - push[:, k] @ x
        if k < kicks - 1:
            u = table.gaps[k]
            x, p = cos[:, u] * x + sin[:, u] * p, lx[:, u] * x + cos[:, u] * p
    return np.concatenate([x, p], axis=1)


def _max_modulus(result: RetainedMonodromy) -> float:
    """max|mu| over T: the retained system's, and the eliminated modes' averaged decay."""
    eliminated = np.exp(-0.5 * result.eliminated_damping)
    top = float(eliminated.max(initial=0.0))
    if result.retained:
        top = max(top, float(np.max(np.abs(np.linalg.eigvals(result.matrix)))))
    return top


RECHECK_BAND = 0.02  # |max|mu| - 1| below which a point is recomputed with twice the steps


def air_max_multipliers(method: AirFloquetMethod, flap_strokes_deg, ratios, run_jobs):
    """max|mu| over 2 pi and the steps over T at many points of one AirStiffness.

    Points are grouped by column (Phi); a point whose eliminated modes are refused gets the
    next step count; a point within RECHECK_BAND of |mu| = 1 is recomputed with twice the
    steps and the finer value kept (docs/derivations/air.md section 4).

    Parameters
    ----------
    method : AirFloquetMethod
    flap_strokes_deg, ratios : array_like
        Phi (deg) and s of each point, same shape.
    run_jobs : callable
        run_jobs(run, jobs) calls run(job) for every job (modal.floquet's thread pool).

    Returns
    -------
    values, steps : ndarray
        Flattened max|mu| over one flap period, and the steps over T of each point.
    """
    phi = np.radians(np.asarray(flap_strokes_deg, dtype=float)).ravel()
    s2 = (np.asarray(ratios, dtype=float) ** 2).ravel()
    steps = method.steps_for(np.degrees(phi))
    values = _evaluate_columns(method, phi, s2, steps, np.arange(phi.size), run_jobs)
    while np.any(values < 0.0):
        refused = np.flatnonzero(values < 0.0)
        if np.any(steps[refused] >= MAX_STEPS):
            raise RuntimeError("the elimination of the fast modes was refused up to MAX_STEPS")
        steps[refused] = [_candidate(n + 1) for n in steps[refused]]
        values[refused] = _evaluate_columns(method, phi, s2, steps, refused, run_jobs)
    repeats = 2.0 * math.pi / method.stiffness.period
    near = np.flatnonzero(np.abs(values**repeats - 1.0) < RECHECK_BAND)
    if near.size:
        finer = steps.copy()
        finer[near] *= 2
        again = _evaluate_columns(method, phi, s2, finer, near, run_jobs)
        kept = again > 0.0
        values[near[kept]], steps[near[kept]] = again[kept], finer[near[kept]]
    return values**repeats, steps


def _evaluate_columns(method, phi, s2, steps, indices, run_jobs) -> np.ndarray:
    """max|mu| over T at the points ``indices``, one job per (Phi, steps) column."""
    result = np.empty(indices.size)
    keys = np.stack([phi[indices], steps[indices].astype(float)], axis=1)
    columns, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = np.ravel(inverse)

    def run(job):
        flap, count, where = job
        result[where] = method.evaluate(flap, s2[indices[where]], count)

    jobs = [
        (float(flap), int(count), np.flatnonzero(inverse == c))
        for c, (flap, count) in enumerate(columns)
    ]
    for flap, count, _ in jobs:  # the column tables are built here, not in the threads
        method.column(flap, count)
    jobs.sort(key=lambda job: -job[1] * job[2].size)
    run_jobs(run, jobs)
    return result


def air_fundamental_matrix(method: AirFloquetMethod, flap_stroke: float, ratio: float, steps: int):
    """The monodromy over T of one point in the paper's state (q, q*), and its retained size.

    The retained modes' block is integrated (module docstring); each eliminated mode enters
    as its free oscillation sqrt(lam_j) over T, damped by its averaged decay
    exp(-int C_jj / 2) (first-order averaging, docs/derivations/air.md section 4).

    Parameters
    ----------
    method : AirFloquetMethod
    flap_stroke : float
        Phi, rad.
    ratio : float
        s.
    steps : int
        N over T; raised to the next candidate while an eliminated mode is refused.

    Returns
    -------
    monodromy : ndarray (2n, 2n)
    steps : int
        The steps used.
    retained : int
    """
    while (result := method.monodromy(flap_stroke, ratio**2, steps)) is None:
        if steps >= MAX_STEPS:
            raise RuntimeError("the elimination of the fast modes was refused up to MAX_STEPS")
        steps = _candidate(steps + 1)
    stiffness = method.stiffness
    n, nr, period = stiffness.size, result.retained, stiffness.period
    full = np.zeros((2 * n, 2 * n))
    index = np.r_[np.arange(nr), n + np.arange(nr)]
    full[np.ix_(index, index)] = result.matrix
    for j, integral in zip(range(nr, n), result.eliminated_damping):
        omega = math.sqrt(max(result.lam[j], 0.0))
        phase = omega * period
        decay = math.exp(-0.5 * integral)
        sine = math.sin(phase) / omega if omega > 0.0 else period
        full[j, j], full[j, n + j] = decay * math.cos(phase), decay * sine
        full[n + j, j], full[n + j, n + j] = (
            -decay * omega * math.sin(phase),
            decay * math.cos(phase),
        )
    basis = mass_normalised_state(stiffness) @ np.kron(np.eye(2), result.vectors)
    return basis @ full @ np.linalg.inv(basis), steps, nr


def air_solver_metadata() -> dict:
    """The method in air and its settings, for diagram metadata (part of a fingerprint)."""
    return {
        "method": "SRKN_11^b with exact drifts and exact damped kicks, fast modes eliminated "
        "(modal.air.floquet), order 4",
        "step_factor": STEP_FACTOR,
        "recheck_band": RECHECK_BAND,
        "series_tolerance": SERIES_TOLERANCE,
        "compression": COMPRESSION,
    }
