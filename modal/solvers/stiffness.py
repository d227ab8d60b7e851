"""K(tau) of Eq. (36) for one wing and one feathering stroke, tabulated for the kernels.

In mass-normalised coordinates y = L^T q (mass = L L^T) every term of Eq. (36) is a
symmetric matrix, and

    K(tau) = s^2 S_w + C0(tau) + Phi C1(tau) + Phi^2 C2(tau),
    C0 = -Theta^2 theta-hat*^2 K_theta*2                       (- zeta^2 I, see floquet.py)
    C1 = -phi-hat** cos(theta) K_phi**c + Theta phi-hat* theta-hat* sin(theta) K_phi*theta*s
    C2 = phi-hat*^2 K_phi*2 - phi-hat*^2 sin^2(theta) I/4 + phi-hat*^2 cos^2(theta) K_phi*2c2

with theta = (Theta/2) theta-hat + pi/2 (Eq. 29), so sin(theta) = cos(Theta theta-hat/2).
The step count of each point follows from a bound on its fastest frequency and on the
bandwidth of the kinematics (``steps_for``).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from functools import cached_property
from typing import NamedTuple

import numpy as np
import scipy.linalg

from ..beam.matrices import ModalSystem, modal_system
from ..definition import quantities as qty
from ..definition.conditions import SolverSettings
from ..definition.damping import MatrixDamping, ModalDamping
from ..definition.kinematics import Kinematics
from ..definition.wing import WingDefinition
from .resolution import CERTAINLY_UNRESOLVED
from .splitting import schedule


class KernelTables(NamedTuple):
    """Everything a compiled kernel needs for one schedule (modal/solvers/kernels.py).

    The stiffness at kick k is kick_weights[k] s^2 strain + c0[k] + Phi c1[k] + Phi^2 c2[k]
    (kick weights folded into c0, c1, c2); drift k advances y by drifts[k] p, or, with
    a damping matrix, by drift_integral[k] p while p -> drift_decay[k] p.
    """

    strain: np.ndarray  # (n, n)
    kick_weights: np.ndarray  # (kicks,)
    c0: np.ndarray  # (kicks, n, n)
    c1: np.ndarray
    c2: np.ndarray
    drifts: np.ndarray  # (kicks - 1,)
    damped: bool
    drift_integral: np.ndarray  # (kicks - 1, n, n), or (1, n, n) unused
    drift_decay: np.ndarray

    @property
    def kicks(self) -> int:
        """Kicks of the schedule: 11 per step plus one (modal.solvers.splitting)."""
        return self.kick_weights.shape[0]


KICKS_PER_STEP = 11  # SRKN_11^b, first same as last (modal.solvers.splitting)
# Kernel tables are n x n per kick: at 24 + 24 modes and s = 4 (18,432 steps) one schedule is
# 11 GB, so single points and large step counts stream them in pieces of this size, and
# what is kept for reuse stays below TABLE_CACHE_BYTES.
TABLE_PIECE_BYTES = 64 * 2**20
TABLE_CACHE_BYTES = 256 * 2**20
MAX_STEPS = 200_000  # integration steps per period of one point (s = 1000 at 2+1 modes: 31,000)


def _quantise(steps: np.ndarray) -> np.ndarray:
    """Round step counts up to at most 8 values per octave, so few tables are needed."""
    steps = np.maximum(np.asarray(steps, dtype=np.int64), 1)
    grain = np.maximum(1, 2 ** np.maximum(0, np.floor(np.log2(steps)).astype(np.int64) - 3))
    return ((steps + grain - 1) // grain) * grain


class TabulatedStiffness:
    """K(tau) = s^2 strain + C0 + Phi C1 + Phi^2 C2 of one wing or chain, for the kernels.

    A subclass sets ``kinematics``, ``feather_stroke`` (rad), ``period``, ``size``,
    ``strain`` (symmetric, mass-normalised), ``zeta`` (the removed 2 zeta I) and
    ``damping_matrix`` (None or symmetric), and implements ``coefficient_terms``; the step
    control, the symmetries and the kernel tables are common.
    """

    kinematics: Kinematics
    feather_stroke: float
    period: float
    size: int
    strain: np.ndarray
    zeta: float = 0.0
    damping_matrix: np.ndarray | None = None
    # max|mu| (over 2 pi) from which the adiabatic method refines a point a posteriori
    # (modal.solvers.adiabatic): its a-priori step rule was fitted on Eq. (36) and verified up to
    # max|mu| = 94 (8 + 4 modes, Theta = 120 deg: refining every point above 1.25 moved none
    # by more than 5.4e-6); deeper points are refined, in a diagram up to refine_below
    refine_above: float = 100.0
    # relative change of max|mu| between two refinement steps at which a point is accepted:
    # the rule's own target (modal.solvers.adiabatic)
    refine_tolerance: float = 1e-5
    # max|mu| (over 2 pi) above which a diagram's point is certainly not resolved and
    # certainly unstable whatever its refinement gives (modal.solvers.resolution): its digits are
    # not
    # reported, so it is not refined
    refine_below: float = CERTAINLY_UNRESOLVED

    def coefficient_terms(self, tau: np.ndarray):
        """Unweighted C0, C1, C2 at the times tau, each of shape (len(tau), n, n)."""
        raise NotImplementedError

    @property
    def _tables(self) -> dict:
        return self.__dict__.setdefault("_table_cache", {})

    def __getstate__(self):
        # sent to cluster workers per block: the tables are rebuilt there, not shipped
        return {k: v for k, v in self.__dict__.items() if k != "_table_cache"}

    @cached_property
    def reversible(self) -> bool:
        """K(tau) even (e.g. Theta = 0, harmonic): half a period gives the monodromy.

        Time reversal z(tau) -> diag(I, -I) z(-tau) maps solutions to solutions only
        without velocity damping other than the exactly removed 2 zeta I.
        """
        if self.damping_matrix is not None:
            return False
        tau = np.linspace(0.0, self.period, 67)[1:-1]
        forward, backward = self.coefficient_terms(tau), self.coefficient_terms(-tau)
        scale = max(1.0, max(float(np.abs(c).max()) for c in forward))
        return all(np.abs(f - b).max() <= 1e-13 * scale for f, b in zip(forward, backward))

    # --- step control -------------------------------------------------------------
    @cached_property
    def _norm_bounds(self):
        tau = np.linspace(0.0, self.period, 257)
        norms = [np.linalg.norm(c, ord=2, axis=(1, 2)).max() for c in self.coefficient_terms(tau)]
        strain_top = float(np.linalg.eigvalsh(self.strain).max())
        return strain_top, norms

    @cached_property
    def kinematic_bandwidth(self) -> int:
        """Harmonic (of the period) below which all but 1e-8 of the coefficients' energy lies.

        Sets the step floor: 5 steps per cycle of this harmonic kept the multiplier error
        <= 5e-9 against DOP853 at Theta = 120, 150 deg and s < 1.2 (where the floor binds).
        """
        samples = 512
        tau = self.period * np.arange(samples) / samples
        spectrum = sum(
            np.abs(np.fft.rfft(c.reshape(samples, -1), axis=0)) ** 2
            for c in self.coefficient_terms(tau)
        ).sum(axis=1)
        cumulative = np.cumsum(spectrum[1:])
        if cumulative.size == 0 or cumulative[-1] <= 0.0:
            return 0
        return int(np.searchsorted(cumulative, (1.0 - 1e-8) * cumulative[-1]) + 1)

    def frequency_bound(self, s2: np.ndarray, phi: np.ndarray) -> np.ndarray:
        """sqrt of a bound on the spectral radius of K(tau) over the period.

        The triangle inequality on K = s^2 S + C0 + Phi C1 + Phi^2 C2 (module docstring):
        s^2 times the largest eigenvalue of S plus the largest 2-norms of C0, C1 and C2 over
        257 samples of the period, times Phi^0, Phi^1 and Phi^2, and, with a damping
        matrix, its squared 2-norm.

        Parameters
        ----------
        s2 : ndarray
            s^2 = (omega_w1/omega)^2 of each point.
        phi : ndarray
            Phi (rad) of each point, same shape.

        Returns
        -------
        ndarray
            A bound on the fastest angular frequency (per unit tau) of each point.
        """
        strain_top, (n0, n1, n2) = self._norm_bounds
        return np.sqrt(s2 * strain_top + n0 + phi * n1 + phi**2 * n2 + self._damping_norm())

    def _damping_norm(self) -> float:
        if self.damping_matrix is None:
            return 0.0
        return float(np.linalg.norm(self.damping_matrix, 2)) ** 2

    def steps_for(self, s2: np.ndarray, phi: np.ndarray, settings: SolverSettings) -> np.ndarray:
        """Steps over the period for each point: ``steps_per_cycle`` per fastest cycle.

        The fastest cycle is that of :meth:`frequency_bound` or of the
        :attr:`kinematic_bandwidth` harmonic, whichever is faster; the count is at least
        ``settings.minimum_steps`` and rounded up to at most 8 values per octave, so that
        a diagram needs few tables.

        Parameters
        ----------
        s2 : ndarray
            s^2 of each point.
        phi : ndarray
            Phi (rad) of each point, same shape.
        settings : SolverSettings
            Its ``steps_per_cycle`` and ``minimum_steps``.

        Returns
        -------
        ndarray of int64
            Steps over :attr:`period` for each point.
        """
        cycles = self.frequency_bound(s2, phi) * self.period / (2.0 * math.pi)
        drive = self.kinematic_bandwidth
        needed = np.ceil(settings.steps_per_cycle * np.maximum(cycles, drive))
        return _quantise(np.maximum(needed, settings.minimum_steps))

    # --- tables for the kernels ---------------------------------------------------
    def table_bytes(self, steps: int) -> int:
        """Bytes of the kernel tables of ``steps`` steps (c0, c1, c2 and any damped drifts).

        Parameters
        ----------
        steps : int

        Returns
        -------
        int
            11 steps + 1 kicks of 3 (5 with a damping matrix) n x n float64 tables.
        """
        per_kick = 5 if self.damping_matrix is not None else 3
        return (KICKS_PER_STEP * int(steps) + 1) * per_kick * 8 * self.size**2

    def tables(self, steps: int, half_period: bool = False) -> KernelTables:
        """Kernel tables for ``steps`` steps over the period (or its first half).

        Kept for reuse while all kept tables stay within TABLE_CACHE_BYTES; callers with
        more than TABLE_PIECE_BYTES of tables use :meth:`table_pieces` instead.

        Parameters
        ----------
        steps : int
            Steps of the splitting over the covered interval.
        half_period : bool
            Cover [0, period / 2] (a reversible K(tau)) instead of [0, period].

        Returns
        -------
        KernelTables
        """
        key = (int(steps), half_period)
        cache = self._tables
        if key not in cache:
            length = self.period / 2.0 if half_period else self.period
            tables = self.interval_tables(0.0, length, key[0])
            held = sum(self.table_bytes(k[0]) for k in cache)
            if held + self.table_bytes(key[0]) > TABLE_CACHE_BYTES:
                cache.clear()
            cache[key] = tables
            return tables
        return cache[key]

    def table_pieces(self, steps: int, half_period: bool = False) -> Iterator[KernelTables]:
        """The tables of ``steps`` steps as consecutive pieces of <= TABLE_PIECE_BYTES each.

        Propagating through the pieces in order is the same scheme as through the whole
        schedule: the merged last-and-first kick of two steps is applied as its two halves.
        One piece (the whole schedule, cached) when it fits.

        Parameters
        ----------
        steps : int
            Steps over the covered interval.
        half_period : bool
            Cover [0, period / 2] instead of [0, period].

        Yields
        ------
        KernelTables
            Consecutive pieces of whole steps, in time order.
        """
        if self.table_bytes(steps) <= TABLE_PIECE_BYTES:
            yield self.tables(steps, half_period)
            return
        length = self.period / 2.0 if half_period else self.period
        step = length / steps
        per_piece = max(1, TABLE_PIECE_BYTES // self.table_bytes(1))
        for first in range(0, steps, per_piece):
            count = min(per_piece, steps - first)
            yield self.interval_tables(first * step, count * step, count)

    def interval_tables(self, start: float, length: float, steps: int) -> KernelTables:
        """Kernel tables for ``steps`` steps over [start, start + length].

        The kick weights b h are folded into c0, c1 and c2 (not into the strain term, which
        the kernels weight themselves); with a damping matrix C the drifts' exact flows
        expm(d [[0, I], [0, -C]]) are tabulated too.

        Parameters
        ----------
        start : float
            tau of the first kick.
        length : float
            The interval covered, in units of tau.
        steps : int
            Steps of the splitting over it.

        Returns
        -------
        KernelTables
        """
        plan = schedule(int(steps), float(length))
        c0, c1, c2 = self.coefficient_terms(start + plan.kick_times)
        w = plan.kick_weights[:, None, None]
        integral, decay = self._damped_drifts(plan.drifts)
        return KernelTables(
            self.strain,
            plan.kick_weights,
            w * c0,
            w * c1,
            w * c2,
            plan.drifts,
            self.damping_matrix is not None,
            integral,
            decay,
        )

    def _damped_drifts(self, drifts: np.ndarray):
        n = self.size
        if self.damping_matrix is None:
            dummy = np.zeros((1, n, n))
            return dummy, dummy
        generator = np.block(
            [[np.zeros((n, n)), np.eye(n)], [np.zeros((n, n)), -self.damping_matrix]]
        )
        exact = {d: scipy.linalg.expm(d * generator) for d in np.unique(drifts)}
        integral = np.array([exact[d][:n, n:] for d in drifts])
        decay = np.array([exact[d][n:, n:] for d in drifts])
        return integral, decay

    def to_flap_period(self, multiplier_modulus: np.ndarray) -> np.ndarray:
        """|mu| over the integrated period -> |mu| over 2 pi, undoing the zeta transform.

        |mu| over 2 pi is |mu|^(2 pi / period) times e^(-2 pi zeta): the monodromy is the
        period map to that power, and q = e^(-zeta tau) u (docs/derivations/model.md, 4).

        Parameters
        ----------
        multiplier_modulus : ndarray
            max|mu| over :attr:`period` of the reduced problem (the kernels' result).

        Returns
        -------
        ndarray
            max|mu| over one flap period (Eq. 42).
        """
        repeats = 2.0 * math.pi / self.period
        return multiplier_modulus**repeats * math.exp(-2.0 * math.pi * self.zeta)


class PeriodicStiffness(TabulatedStiffness):
    """K(tau) of Eq. (36) for one wing and one feathering stroke (module docstring).

    Parameters
    ----------
    wing : WingDefinition
    feather_stroke_deg : float
        Theta, deg.
    max_flap_stroke_deg : float
        The largest Phi that will be asked for (it decides whether Phi = 0 alone is used,
        which changes the period for non-half-wave flapping).
    """

    def __init__(
        self, wing: WingDefinition, feather_stroke_deg: float, max_flap_stroke_deg: float = 180.0
    ):
        self.wing = wing
        self.kinematics = wing.kinematics
        self.system: ModalSystem = modal_system(wing)
        self.size = self.system.size
        self.feather_stroke = math.radians(
            qty.FEATHER_STROKE(feather_stroke_deg, "feather_stroke_deg")
        )
        self.period = wing.kinematics.period(math.radians(max_flap_stroke_deg), self.feather_stroke)
        sym = self.system.symmetric
        self.strain = sym(self.system.strain)
        self.terms = {name: sym(level) for name, level in self.system.inertial.items()}
        # exactly: L^-1 (M/4) L^-T
        self.terms["flap_rate2_sin2"] = 0.25 * np.eye(self.size)
        damping = wing.damping
        self.zeta = damping.zeta if isinstance(damping, ModalDamping) else 0.0
        self.damping_matrix = (
            sym(damping.as_array()) if isinstance(damping, MatrixDamping) else None
        )

    def coefficient_terms(self, tau: np.ndarray):
        """Unweighted C0, C1, C2 of Eq. (36) at the times tau, each (len(tau), n, n)."""
        kin = self.kinematics
        flap_rate, flap_acc = kin.flap_rate(tau), kin.flap_acceleration(tau)
        half_feather = 0.5 * self.feather_stroke * kin.feather_shape(tau)
        sin_theta, cos_theta = np.cos(half_feather), -np.sin(half_feather)
        feather_rate = kin.feather_rate(tau)
        t = self.terms
        outer = np.multiply.outer
        c0 = outer(
            -(self.feather_stroke**2) * feather_rate**2, t["feather_rate2"]
        ) - self.zeta**2 * np.eye(self.size)
        c1 = outer(-flap_acc * cos_theta, t["flap_acceleration_cos"]) + outer(
            self.feather_stroke * flap_rate * feather_rate * sin_theta, t["flap_feather_sin"]
        )
        c2 = (
            outer(flap_rate**2, t["flap_rate2"])
            + outer(-((flap_rate * sin_theta) ** 2), t["flap_rate2_sin2"])
            + outer((flap_rate * cos_theta) ** 2, t["flap_rate2_cos2"])
        )
        return c0, c1, c2

    def stiffness(self, tau: float, flap_stroke: float, ratio: float) -> np.ndarray:
        """K(tau) of Eq. (36) in the paper's coordinates q = (q_gamma, q_w), undamped.

        The mass-normalised sum L^-1 S L^-T is mapped back to L^-T (L^-1 S L^-T) L^T =
        M^-1 S, the form printed in Eq. (36); the zeta shift is not included.

        Parameters
        ----------
        tau : float
            Nondimensional time omega t.
        flap_stroke : float
            Phi, rad.
        ratio : float
            s = omega_w1/omega.

        Returns
        -------
        ndarray (n, n)
            Not symmetric in general.
        """
        c0, c1, c2 = (c[0] for c in self.coefficient_terms(np.array([tau])))
        c0 = c0 + self.zeta**2 * np.eye(self.size)
        sym = ratio**2 * self.strain + c0 + flap_stroke * c1 + flap_stroke**2 * c2
        lower = self.system.cholesky
        return scipy.linalg.solve_triangular(lower.T, sym @ lower.T, lower=False)

    def require_affordable(self, s2: float, phi: float, settings: SolverSettings) -> None:
        """Refuse a point whose step count would exceed MAX_STEPS (an unreasonable run).

        Parameters
        ----------
        s2 : float
            s^2 of the point.
        phi : float
            Phi, rad.
        settings : SolverSettings
            The step control (:meth:`steps_for`).

        Raises
        ------
        ParameterError
            Naming s, when the point would need more than MAX_STEPS steps per period.
        """
        steps = int(self.steps_for(np.array([s2]), np.array([phi]), settings)[0])
        modes = f"{self.wing.bending_modes}+{self.wing.torsion_modes} modes"
        qty.require_budget(
            "s (cantilever_frequency_ratio)",
            round(math.sqrt(s2), 6),
            steps,
            MAX_STEPS,
            f"integration steps per period at {modes}",
        )
