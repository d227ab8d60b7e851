"""Floquet multipliers whose step count does not follow the fastest mode.

The method (measured, and compared with four other families of methods, in
docs/derivations/floquet_method.md): per point, K(tau) = Kbar + B(tau) with Kbar the mean over the
period and B(tau) = sum_r w_r(Phi) g_r(tau) M_r (modal.beam.drive_terms). In the eigenbasis of Kbar
the modes above a cutoff omega_e are fast and far from any resonance with the drive, whose
harmonics that matter are few: they follow it quasi-statically, and are eliminated by the
exact static correction at every kick,

    K_eff(tau) = B_rr(tau) - B_rf(tau) (Lam_f + B_ff(tau))^-1 B_fr(tau),

sampled at ELIMINATION_SAMPLES times and carried as a trigonometric series. The retained
system x** + diag(lam_r) x + K_eff(tau) x = 0 is integrated by the project's Blanes-Moan SRKN_11^b
splitting (modal.solvers.splitting) with exact drifts of x** + lam x = 0 and kicks with K_eff only,
so every stage is symplectic and stable undamped multipliers stay on |mu| = 1 to round-off.

Step control per point, a priori: N steps per pi follow the drive amplitude and the
kinematics' bandwidth, not omega_max (``steps_for``); the cutoff is omega_e = (2 pi / T)(N - m)
with m the drive's highest significant harmonic, so every retained pair sum stays below the
first strong step alias 4 pi N / T (a kick sequence samples B at the step and resonates where
omega_i + omega_j reaches it, a spurious tongue; docs/derivations/floquet_method.md, section 4). A
point whose eliminated modes are not stiff against the drive (lam_f < KAPPA sum_j max|B_fj|) gets
the next step count. Weakly unstable results (1e-5 < mu - 1 < RECHECK_BAND) are recomputed
with RECHECK_SHIFT more steps per pi and the smaller value kept: that removes the weak
remaining alias of the first kind, whose position moves with N while a true tongue's does not.
The rule's error in max|mu| grows with the growth itself: an error d sigma of the exponent
sigma = ln max|mu| is a relative error d sigma of max|mu|, and d sigma grows with sigma. The
whole chain at N = 20, s = 1/30, Theta = 150 deg has max|mu| = 3.3e160, which 32 steps per pi
give 4.2 times too large. So every point with max|mu| (over 2 pi) at or above the stiffness's
``refine_above`` (100 for Eq. 36, where the rule was verified; 1.25 for the reduced chain) is
refined a posteriori: its steps are doubled until
two successive values differ by at most the stiffness's ``refine_tolerance`` (1e-5 for Eq. 36,
the rule's own target; 1e-4 for the chain, a tenth of its truncation target), relative, and
the finer is kept. A point above the stiffness's ``refine_below`` (for Eq. 36
modal.solvers.resolution.CERTAINLY_UNRESOLVED, 316: its refined value is certainly above 100, so not
resolved, and unstable; none for the chain, whose staged sweep decides) is not refined: its
digits would not be reported. No Richardson credit is taken: with the cutoff tied to N the
elimination error does not fall at a fixed order (at Phi = 165 deg, s = 0.467, Theta = 120 deg, N =
40 the
changes from 96 to 768 steps were 5.0e-5, 7.4e-5, 4.2e-5 while the errors were 1.2e-4, 4.3e-5,
1.6e-6). A point that would need more than MAX_REFINED_STEPS keeps its finest value and its
steps are stored negated (docs/derivations/floquet_method.md, section 5).

The exact reductions of modal.floquet carry over: the paper's 2 zeta I as the shift
-zeta^2 I in Kbar, pi-periodicity, and at an even K(tau) (Theta = 0) half a period with the
n_r x n_r reversible eigenproblem. A damping matrix is not handled (modal.floquet uses the
splitting method there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..beam.drive_terms import DriveTerms, drive_terms
from ..definition.errors import ParameterError
from . import adiabatic_kernels as kernels
from .adiabatic_setup import REFUSED, setup_points, softest_refused
from .splitting import schedule

# steps per pi (scaled by T / pi for a 2 pi period); even, so half periods are whole steps
STEP_CANDIDATES = (12, 16, 20, 24, 28, 32, 40, 48, 56, 64, 80, 96, 128, 160, 192, 256)
# N(Phi) = max(12, 32 (Phi / 180 deg)^0.63): fitted so that max|mu| stays within 1e-5
# (relative) of the splitting solver per band of Phi on 86 full 601-point columns (8 + 4 modes,
# Theta = 120 deg); the error at fixed N grows like Phi^6..8 (B ~ Phi^2).
RULE_SCALE, RULE_EXPONENT, RULE_FLOOR = 32.0, 0.63, 12
STEPS_PER_DRIVE_HARMONIC = 5  # as the splitting's step floor (modal.solvers.stiffness)
SIGNIFICANT_HARMONIC = 1e-4  # relative amplitude of a drive harmonic that still counts
KAPPA = 3.0
ELIMINATION_SAMPLES = 14  # E(tau) fitted by 13 trigonometric functions (harmonics 0..6)
RECHECK_BAND, RECHECK_SHIFT = 0.25, 8
MAX_REFINED_STEPS = 4096  # over T: 2^7 x the rule's 32 at Phi = 180 deg
SETUP_BYTES = 64 * 2**20  # at most, per set-up: the per-point matrices (chunk_points)


def _candidate(steps: float) -> int:
    for value in STEP_CANDIDATES:
        if value >= steps:
            return value
    return int(2 * math.ceil(steps / 2))


@dataclass(frozen=True)
class Schedule:
    """Kernel tables for N steps over the integrated interval (the period or its half).

    Attributes
    ----------
    steps : int
        N over the period T.
    rows : ndarray (kicks, R + B)
        The zero-mean g_r at the kick times, then the functions of E's fit there.
    weights : ndarray (kicks,)
        The kick weights (SRKN_11^b, first same as last merged).
    gaps, lengths : ndarray
        Each drift's index into the distinct drift lengths.
    samples : ndarray (Q, R)
        g_r at the elimination's sample times.
    fit : ndarray (B, Q)
        The rows of the trigonometric fit of E(tau) to its samples.
    """

    steps: int
    rows: np.ndarray  # (kicks, R + B): the zero-mean g_r, then E's fit basis, at the kicks
    weights: np.ndarray  # (kicks,)
    gaps: np.ndarray  # (kicks - 1,) index into lengths
    lengths: np.ndarray  # the distinct drift lengths
    samples: np.ndarray  # (Q, R) g_r at the elimination's sample times
    fit: np.ndarray  # (B, Q) rows of the trigonometric fit of E


class AdiabaticMethod:
    """The method for one tabulated stiffness (module docstring).

    Parameters
    ----------
    stiffness : modal.solvers.stiffness.TabulatedStiffness
        Without a damping matrix.
    reversible : bool, optional
        Integrate half the period with the reversible eigenproblem; default the
        stiffness's own ``reversible`` (an even K(tau)). False forces the whole period, the
        path that the reversible one must reproduce (tests/test_adiabatic.py).
    """

    def __init__(self, stiffness, reversible: bool | None = None):
        if stiffness.damping_matrix is not None:
            raise ParameterError(
                "damping",
                "matrix",
                "the adiabatic method needs no damping "
                "matrix (modal.floquet uses the splitting method then)",
            )
        self.stiffness = stiffness
        self.terms: DriveTerms = drive_terms(stiffness)
        self.largest = np.ascontiguousarray(self.terms.largest_functions())
        self.reversible = stiffness.reversible if reversible is None else bool(reversible)
        if self.reversible and not stiffness.reversible:
            raise ParameterError("reversible", True, "needs an even K(tau) (e.g. Theta = 0)")
        self._schedules: dict[int, Schedule] = {}

    @property
    def setup_bytes_per_point(self) -> int:
        """Bytes of one point's set-up tables (coefficient matrices and drift flows), at most."""
        size = self.terms.strain.shape[0]
        # W_a, the coefficients (W_a and E's fit) and E's two blocks at the samples
        matrices = 3 * self.terms.matrices.shape[0] + ELIMINATION_SAMPLES + 2 * ELIMINATION_SAMPLES
        return 8 * size * (matrices * size + 3 * 6 + 2)  # SRKN_11^b has 6 distinct drifts

    # --- step control --------------------------------------------------------------
    @cached_property
    def drive_harmonic(self) -> int:
        """The highest harmonic of 2 pi / T with at least SIGNIFICANT_HARMONIC of the largest."""
        amplitude = np.abs(self.terms.fourier[:, 1:]).max(axis=0)
        if amplitude.size == 0 or amplitude.max() == 0.0:
            return 1
        return int(np.flatnonzero(amplitude >= SIGNIFICANT_HARMONIC * amplitude.max()).max()) + 1

    def steps_for(self, flap_strokes_deg: np.ndarray) -> np.ndarray:
        """Steps over the period T at each point (module docstring)."""
        per_pi = np.maximum(
            RULE_FLOOR,
            np.ceil(RULE_SCALE * (np.asarray(flap_strokes_deg) / 180.0) ** RULE_EXPONENT),
        )
        scale = self.terms.period / math.pi
        floor = STEPS_PER_DRIVE_HARMONIC * self.stiffness.kinematic_bandwidth
        # the cutoff must stay above the drive's own harmonics: N - m >= m + 3
        floor = max(floor, (2 * self.drive_harmonic + 3) * scale)
        return np.array([_candidate(max(n * scale, floor)) for n in per_pi], dtype=np.int64)

    def unrefused_steps(self, steps: np.ndarray, phi: np.ndarray, s2: np.ndarray) -> np.ndarray:
        """The first step count, from ``steps`` up the candidates, that refuses no elimination.

        The refusal test does not depend on the step count, only which modes the cutoff
        eliminates does (modal.solvers.adiabatic_setup.softest_refused), so the count the bumps of
        :func:`rule_values` would climb to, one evaluation per candidate, is known before any
        evaluation: the first candidate whose cutoff retains every mode that fails the test.

        Parameters
        ----------
        steps : ndarray of int
            The rule's counts (:meth:`steps_for`).
        phi, s2 : ndarray
            Phi (rad) and s^2 per point.

        Returns
        -------
        ndarray of int
            At least ``steps``, from the same candidates (STEP_CANDIDATES, then even counts).
        """
        softest = np.empty(phi.size)
        chunk = self.chunk_points
        for start in range(0, phi.size, chunk):
            part = slice(start, start + chunk)
            softest[part] = softest_refused(self.terms, self.largest, KAPPA, phi[part], s2[part])
        steps = np.array(steps, dtype=np.int64)
        scale = self.terms.period / (2.0 * math.pi)
        for count in np.unique(steps):
            short = np.flatnonzero((steps == count) & (softest > self.cutoff(int(count)) ** 2))
            for point in short:
                # cutoff(n) = (2 pi / T)(n - m): start just below the least such n and climb
                # the candidates as the bumps would, so rounding cannot skip one
                least = self.drive_harmonic + math.sqrt(softest[point]) * scale
                needed = _candidate(max(int(count) + 1, math.floor(least) - 1))
                while self.cutoff(needed) ** 2 < softest[point]:
                    needed = _candidate(needed + 1)
                steps[point] = needed
        return steps

    def cutoff(self, steps: int) -> float:
        """omega_e of a step count over the period T."""
        return 2.0 * math.pi / self.terms.period * (steps - self.drive_harmonic)

    # --- tables --------------------------------------------------------------------
    def schedule(self, steps: int) -> Schedule:
        """Kernel tables for ``steps`` steps over T (over T/2, steps/2, if reversible)."""
        if steps not in self._schedules:
            self._schedules[steps] = self._build(steps)
        return self._schedules[steps]

    def _build(self, steps: int) -> Schedule:
        period = self.terms.period
        length, count = (period / 2.0, steps // 2) if self.reversible else (period, steps)
        plan = schedule(int(count), float(length))
        lengths, gaps = np.unique(np.round(plan.drifts, 15), return_inverse=True)
        tq = period * np.arange(ELIMINATION_SAMPLES) / ELIMINATION_SAMPLES
        frequency = 2.0 * math.pi / period
        rows, basis = [np.full(tq.size, 1.0 / tq.size)], [np.ones_like(plan.kick_times)]
        for m in range(1, (ELIMINATION_SAMPLES - 1) // 2 + 1):
            rows += [
                2.0 / tq.size * np.cos(m * frequency * tq),
                2.0 / tq.size * np.sin(m * frequency * tq),
            ]
            basis += [
                np.cos(m * frequency * plan.kick_times),
                np.sin(m * frequency * plan.kick_times),
            ]
        kick_rows = np.hstack([self.terms.functions(plan.kick_times), np.array(basis).T])
        return Schedule(
            int(steps),
            np.ascontiguousarray(kick_rows),
            np.ascontiguousarray(plan.kick_weights),
            gaps.astype(np.int64),
            lengths.astype(float),
            np.ascontiguousarray(self.terms.functions(tq)),
            np.ascontiguousarray(np.array(rows)),
        )

    # --- evaluation ----------------------------------------------------------------
    def _setup(self, table: Schedule, phi, s2, cutoff):
        """Per-point retained terms, drift flows, retained sizes and term counts."""
        omega_e = self.cutoff(table.steps) if cutoff is None else float(cutoff)
        setup = setup_points(
            self.terms,
            self.largest,
            KAPPA,
            table.samples,
            table.fit,
            np.asarray(phi, dtype=float),
            np.asarray(s2, dtype=float),
            omega_e,
            table.lengths,
        )
        return setup.coefficients, setup.flows, setup.sizes, setup.terms

    def fundamental_matrix(
        self, steps: int, phi: float, s2: float, cutoff: float | None = None
    ) -> np.ndarray:
        """The retained system's fundamental matrix over the integrated interval, one point.

        For checks (symplecticity, all multipliers); diagrams use :meth:`evaluate`.

        Parameters
        ----------
        steps : int
            N over T.
        phi, s2 : float
            Phi (rad) and s^2.
        cutoff : float, optional
            omega_e; default ``cutoff(steps)``.

        Returns
        -------
        ndarray (2 n_r, 2 n_r)
            In the eigenbasis of Kbar, state (x, x*) of the retained modes, from 0 to T (to
            T/2 if ``reversible``). The eliminated modes have |mu| = 1 by construction.

        Raises
        ------
        ParameterError
            If an eliminated mode is not stiff against the drive at this step count, or every
            mode is eliminated (there is no retained system).
        """
        table = self.schedule(int(steps))
        coefficients, flows, sizes, counts = self._setup(
            table, np.array([phi]), np.array([s2]), cutoff
        )
        nr, count = int(sizes[0]), int(counts[0])
        if nr <= 0:
            why = "every mode is eliminated" if nr == 0 else "an eliminated mode is too soft"
            raise ParameterError("steps", steps, f"no retained system at this point: {why}")
        return kernels.fundamental_point(
            table.rows,
            count,
            table.weights,
            table.gaps,
            np.ascontiguousarray(coefficients[0, :count, :nr, :nr]),
            np.ascontiguousarray(flows[0, :, :, :nr]),
            nr,
        )

    @property
    def chunk_points(self) -> int:
        """Points per set-up, so that its tables stay within SETUP_BYTES."""
        return max(kernels.LANES, SETUP_BYTES // self.setup_bytes_per_point)

    def evaluate(
        self, steps: int, phi: np.ndarray, s2: np.ndarray, cutoff: float | None = None
    ) -> np.ndarray:
        """max|mu| over T at points of one step count (-1 where elimination was refused, 1 where
        every mode is eliminated).

        Parameters
        ----------
        steps : int
            N over T, one of the step counts of ``steps_for``.
        phi, s2 : ndarray
            Phi (rad) and s^2 of each point.
        cutoff : float, optional
            omega_e; default ``cutoff(steps)`` (the rule). A fixed value separates the
            integration error from the elimination's (docs/derivations/floquet_method.md, section
            6).

        Returns
        -------
        ndarray
            max|mu| over T per point, set up in slices of ``chunk_points``.
        """
        table = self.schedule(int(steps))
        phi, s2 = np.asarray(phi, dtype=float), np.asarray(s2, dtype=float)
        out = np.empty(phi.size)
        chunk = self.chunk_points
        for start in range(0, phi.size, chunk):
            part = slice(start, start + chunk)
            out[part] = self._evaluate_chunk(table, phi[part], s2[part], cutoff)
        return out

    def _evaluate_chunk(self, table: Schedule, phi, s2, cutoff) -> np.ndarray:
        coefficients, flows, sizes, counts = self._setup(table, phi, s2, cutoff)
        # no retained mode (a stiff wing, s above ~30): every mode follows the drive
        # quasi-statically, its multipliers on the unit circle
        out = np.where(sizes == REFUSED, -1.0, np.where(sizes == 0, 1.0, np.nan))
        for nr, count in {(int(a), int(b)) for a, b in zip(sizes, counts) if a > 0}:
            group = np.flatnonzero((sizes == nr) & (counts == count))
            mine = coefficients[group, :count, :nr, :nr]
            drift = flows[group, :, :, :nr]
            if nr >= kernels.BLAS_SIZE:
                for where, point in enumerate(group):
                    out[point] = kernels.propagate_point(
                        table.rows,
                        count,
                        table.weights,
                        table.gaps,
                        np.ascontiguousarray(mine[where]),
                        np.ascontiguousarray(drift[where]),
                        nr,
                        self.reversible,
                    )
                continue
            values = np.empty(group.size)
            kernels.propagate_group(
                table.rows,
                count,
                table.weights,
                table.gaps,
                np.ascontiguousarray(np.moveaxis(mine, 0, -1)),
                np.ascontiguousarray(np.moveaxis(drift, 0, -1)),
                nr,
                self.reversible,
                values,
            )
            out[group] = values
        return out


def adiabatic_max_multipliers(method: AdiabaticMethod, flap_strokes_deg, ratios, run_chunks):
    """max|mu| over the integrated period and steps at every point: rule, bumps, re-checks.

    Parameters
    ----------
    method : AdiabaticMethod
    flap_strokes_deg, ratios : ndarray
        Flattened points.
    run_chunks : callable
        run_chunks(method, steps, phi, s2, indices) evaluates the points ``indices`` at their
        step counts (modal.floquet spreads them over its thread pool).

    Returns
    -------
    values, steps : ndarray
        max|mu| over T (not yet 2 pi) and the steps over T of each point, negated where the
        refinement reached MAX_REFINED_STEPS without meeting the stiffness's refine_tolerance.
    """
    phi, s2 = flattened_points(flap_strokes_deg, ratios)
    values, steps = rule_values(method, phi, s2, run_chunks)
    refine_deep(method, values, steps, phi, s2, run_chunks)
    return values, steps


def flattened_points(flap_strokes_deg, ratios) -> tuple[np.ndarray, np.ndarray]:
    """Phi (rad) and s^2 of points given as Phi (deg) and s, flattened.

    Parameters
    ----------
    flap_strokes_deg, ratios : array_like
        Same shape.

    Returns
    -------
    phi, s2 : ndarray
    """
    phi = np.radians(np.asarray(flap_strokes_deg, dtype=float)).ravel()
    s2 = (np.asarray(ratios, dtype=float) ** 2).ravel()
    return phi, s2


def rule_values(method: AdiabaticMethod, phi, s2, run_chunks, predict_refusals: bool = False):
    """max|mu| over T by the a-priori rule, refused eliminations bumped, weak points re-checked.

    Parameters
    ----------
    method : AdiabaticMethod
    phi, s2 : ndarray
        Phi (rad) and s^2 per point (:func:`flattened_points`).
    run_chunks : callable
        As for :func:`adiabatic_max_multipliers`.
    predict_refusals : bool
        Start every point at the step count the bumps would reach
        (:meth:`AdiabaticMethod.unrefused_steps`) instead of climbing the candidates one
        evaluation at a time; the bumps stay as the safety net.

    Returns
    -------
    values, steps : ndarray
        max|mu| over T and the steps over T, before any a posteriori refinement.
    """
    steps = method.steps_for(np.degrees(phi))
    if predict_refusals:
        steps = method.unrefused_steps(steps, phi, s2)
    values = run_chunks(method, steps, phi, s2, np.arange(phi.size))
    while np.any(values < 0):  # an eliminated mode too soft for the drive: more steps
        refused = np.flatnonzero(values < 0)
        steps[refused] = [_candidate(n + 1) for n in steps[refused]]
        values[refused] = run_chunks(method, steps, phi, s2, refused)
    flap_period = method.stiffness.to_flap_period(np.maximum(values, 0.0))
    weak = np.flatnonzero((flap_period > 1.0 + 1e-5) & (flap_period < 1.0 + RECHECK_BAND))
    if weak.size:
        shifted = steps.copy()
        shifted[weak] += int(RECHECK_SHIFT * method.terms.period / math.pi)
        again = run_chunks(method, shifted, phi, s2, weak)
        values[weak] = np.where(again > 0, np.minimum(values[weak], again), values[weak])
    return values, steps


def refine_deep(method: AdiabaticMethod, values, steps, phi, s2, run_chunks, where=None) -> None:
    """Double the steps of strongly unstable points until max|mu| converges (in place).

    A point whose doubled steps would pass MAX_REFINED_STEPS, or whose finer run fails (a
    refusal, which more steps should not cause, or a non-finite value), keeps its last value
    and has its steps negated.

    Parameters
    ----------
    method : AdiabaticMethod
    values, steps : ndarray
        :func:`rule_values`' result, updated in place.
    phi, s2 : ndarray
        The points.
    run_chunks : callable
        As for :func:`adiabatic_max_multipliers`.
    where : ndarray of bool, optional
        Refine only these of the points from the stiffness's ``refine_above`` to its
        ``refine_below`` (default all of them).
    """
    to_flap_period = method.stiffness.to_flap_period
    flap_period = to_flap_period(values)
    # above refine_below the verdict and "not resolved" hold whatever the refinement gives
    deep = (flap_period >= method.stiffness.refine_above) & (
        flap_period <= method.stiffness.refine_below
    )
    deep = np.flatnonzero(deep if where is None else deep & where)
    while deep.size:
        capped = 2 * steps[deep] > MAX_REFINED_STEPS
        steps[deep[capped]] *= -1
        deep = deep[~capped]
        if not deep.size:
            return
        doubled = steps.copy()
        doubled[deep] *= 2
        again = run_chunks(method, doubled, phi, s2, deep)
        failed = ~np.isfinite(again) | (again < 0)
        steps[deep[failed]] *= -1
        kept = ~failed
        finer, coarser = to_flap_period(again[kept]), to_flap_period(values[deep[kept]])
        change = np.abs(finer - coarser) / finer
        values[deep[kept]], steps[deep[kept]] = again[kept], doubled[deep[kept]]
        deep = deep[kept][change > method.stiffness.refine_tolerance]
