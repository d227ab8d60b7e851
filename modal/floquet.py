"""Floquet analysis of Eq. (36): monodromy, multipliers, verdict (Eqs. 41-43).

z* = A(tau) z with z = (q, q*) is integrated over one period with the symplectic
splitting of ``splitting.py``. Two exact reductions keep that structure (SPEC 1.5):

* the paper's damping 2 zeta I is removed by q = e^(-zeta tau) u, u** + (K - zeta^2 I) u = 0,
  so mu_q = e^(-zeta T) mu_u;
* half-wave symmetric kinematics make K(tau) pi-periodic, so Q_2pi = Q_pi^2 and only
  half a flap period is integrated.

The step count of each point is set by a bound on its fastest frequency and on the
bandwidth of the kinematics, so cheap and expensive points cost what they need.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from functools import cached_property, lru_cache

import numpy as np
import scipy.linalg

from . import kernels
from .damping import MatrixDamping, ModalDamping
from .errors import ParameterError
from .matrices import ModalSystem, modal_system
from .results import write_json_atomic
from .splitting import schedule
from .wing import WingDefinition

INSTABILITY_EPSILON = 1e-5  # Eq. (43)


def _finite_number(name, value, low, high, high_open=False):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) or not math.isfinite(value):
        raise ParameterError(name, value, "must be a finite number")
    if value < low or value > high or (high_open and value == high):
        bracket = ")" if high_open else "]"
        raise ParameterError(name, value, f"must lie in [{low:g}, {high:g}{bracket}")
    return float(value)


@dataclass(frozen=True)
class FlightCondition:
    """One point of the stability diagram: Phi and Theta in degrees (peak to peak), s."""

    flap_stroke_deg: float
    cantilever_frequency_ratio: float
    feather_stroke_deg: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "flap_stroke_deg", _finite_number("flap_stroke_deg (Phi)", self.flap_stroke_deg, 0.0, 360.0, True))
        object.__setattr__(self, "feather_stroke_deg", _finite_number("feather_stroke_deg (Theta)", self.feather_stroke_deg, 0.0, 360.0, True))
        object.__setattr__(self, "cantilever_frequency_ratio",
                           _finite_number("cantilever_frequency_ratio (omega_w1/omega)", self.cantilever_frequency_ratio, 0.0, 1e6))

    @property
    def flap_stroke(self) -> float:
        return math.radians(self.flap_stroke_deg)

    @property
    def feather_stroke(self) -> float:
        return math.radians(self.feather_stroke_deg)


@dataclass(frozen=True)
class SolverSettings:
    """Step control: steps per cycle of the fastest frequency, and a floor per period."""

    steps_per_cycle: float = 5.0
    minimum_steps: int = 4
    epsilon: float = INSTABILITY_EPSILON

    def __post_init__(self):
        _finite_number("steps_per_cycle", self.steps_per_cycle, 2.0, 1e4)
        if isinstance(self.minimum_steps, bool) or not isinstance(self.minimum_steps, int) or self.minimum_steps < 1:
            raise ParameterError("minimum_steps", self.minimum_steps, "must be an integer >= 1")
        _finite_number("epsilon", self.epsilon, 0.0, 1.0)


def _quantise(steps: np.ndarray) -> np.ndarray:
    """Round step counts up to at most 8 values per octave, so few tables are needed."""
    steps = np.maximum(np.asarray(steps, dtype=np.int64), 1)
    grain = np.maximum(1, 2 ** np.maximum(0, np.floor(np.log2(steps)).astype(np.int64) - 3))
    return ((steps + grain - 1) // grain) * grain


class PeriodicStiffness:
    """K(tau) of Eq. (36) for one wing and one feathering stroke, in tabulated form.

    In mass-normalised coordinates K(tau) = s^2 S_w + C0(tau) + Phi C1(tau) + Phi^2 C2(tau):
      C0 = -Theta^2 theta*^2 K_theta*2                         (- zeta^2 I, see module doc)
      C1 = -phi** cos(theta) K_phi**c + Theta phi* theta* sin(theta) K_phi*theta*s
      C2 = phi*^2 K_phi*2 - phi*^2 sin^2(theta) I/4 + phi*^2 cos^2(theta) K_phi*2c2
    with theta = (Theta/2) theta-hat + pi/2 (Eq. 29), so sin(theta) = cos(Theta theta-hat/2).
    """

    def __init__(self, wing: WingDefinition, feather_stroke_deg: float, max_flap_stroke_deg: float = 180.0):
        self.wing = wing
        self.system: ModalSystem = modal_system(wing)
        self.feather_stroke = math.radians(feather_stroke_deg)
        self.period = wing.kinematics.period(math.radians(max_flap_stroke_deg), self.feather_stroke)
        sym = self.system.symmetric
        self.strain = sym(self.system.strain)
        self.terms = {name: sym(level) for name, level in self.system.inertial.items()}
        self.terms["flap_rate2_sin2"] = 0.25 * np.eye(self.system.size)  # exactly: L^-1 (M/4) L^-T
        damping = wing.damping
        self.zeta = damping.zeta if isinstance(damping, ModalDamping) else 0.0
        self.damping_matrix = sym(damping.as_array()) if isinstance(damping, MatrixDamping) else None
        self._tables: dict[tuple[int, bool], tuple] = {}

    # --- the coefficient functions of Eq. (36) ---------------------------------------
    def coefficient_terms(self, tau: np.ndarray):
        """Unweighted C0, C1, C2 at the times tau, each of shape (len(tau), n, n)."""
        kin = self.wing.kinematics
        flap_rate, flap_acc = kin.flap_rate(tau), kin.flap_acceleration(tau)
        half_feather = 0.5 * self.feather_stroke * kin.feather_shape(tau)
        sin_theta, cos_theta = np.cos(half_feather), -np.sin(half_feather)
        feather_rate = kin.feather_rate(tau)
        t = self.terms
        outer = np.multiply.outer
        c0 = outer(-self.feather_stroke**2 * feather_rate**2, t["feather_rate2"]) - self.zeta**2 * np.eye(self.system.size)
        c1 = outer(-flap_acc * cos_theta, t["flap_acceleration_cos"]) + outer(
            self.feather_stroke * flap_rate * feather_rate * sin_theta, t["flap_feather_sin"])
        c2 = (outer(flap_rate**2, t["flap_rate2"]) + outer(-(flap_rate * sin_theta) ** 2, t["flap_rate2_sin2"])
              + outer((flap_rate * cos_theta) ** 2, t["flap_rate2_cos2"]))
        return c0, c1, c2

    def stiffness(self, tau: float, flap_stroke: float, ratio: float) -> np.ndarray:
        """K(tau) of Eq. (36) in the paper's coordinates q = (q_gamma, q_w), undamped."""
        c0, c1, c2 = (c[0] for c in self.coefficient_terms(np.array([tau])))
        c0 = c0 + self.zeta**2 * np.eye(self.system.size)
        sym = ratio**2 * self.strain + c0 + flap_stroke * c1 + flap_stroke**2 * c2
        lower = self.system.cholesky
        return scipy.linalg.solve_triangular(lower.T, sym @ lower.T, lower=False)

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
        spectrum = sum(np.abs(np.fft.rfft(c.reshape(samples, -1), axis=0)) ** 2 for c in self.coefficient_terms(tau)).sum(axis=1)
        cumulative = np.cumsum(spectrum[1:])
        if cumulative.size == 0 or cumulative[-1] <= 0.0:
            return 0
        return int(np.searchsorted(cumulative, (1.0 - 1e-8) * cumulative[-1]) + 1)

    def frequency_bound(self, s2: np.ndarray, phi: np.ndarray) -> np.ndarray:
        """sqrt of a bound on the spectral radius of K(tau) over the period."""
        strain_top, (n0, n1, n2) = self._norm_bounds
        return np.sqrt(s2 * strain_top + n0 + phi * n1 + phi**2 * n2 + self._damping_norm())

    def _damping_norm(self) -> float:
        if self.damping_matrix is None:
            return 0.0
        return float(np.linalg.norm(self.damping_matrix, 2)) ** 2

    def steps_for(self, s2: np.ndarray, phi: np.ndarray, settings: SolverSettings) -> np.ndarray:
        cycles = self.frequency_bound(s2, phi) * self.period / (2.0 * math.pi)
        drive = self.kinematic_bandwidth
        needed = np.ceil(settings.steps_per_cycle * np.maximum(cycles, drive))
        return _quantise(np.maximum(needed, settings.minimum_steps))

    # --- tables for the kernels ---------------------------------------------------
    def tables(self, steps: int, half_period: bool = False):
        """Kernel arguments for ``steps`` steps over the period (or its first half)."""
        key = (int(steps), half_period)
        if key not in self._tables:
            self._tables[key] = self.interval_tables(0.0, self.period / 2.0 if half_period else self.period, key[0])
        return self._tables[key]

    def interval_tables(self, start: float, length: float, steps: int):
        """Kernel arguments for ``steps`` steps over [start, start + length]."""
        plan = schedule(int(steps), float(length))
        c0, c1, c2 = self.coefficient_terms(start + plan.kick_times)
        w = plan.kick_weights[:, None, None]
        integral, decay = self._damped_drifts(plan.drifts)
        return (self.strain, plan.kick_weights, w * c0, w * c1, w * c2, plan.drifts,
                self.damping_matrix is not None, integral, decay)

    def _damped_drifts(self, drifts: np.ndarray):
        n = self.system.size
        if self.damping_matrix is None:
            dummy = np.zeros((1, n, n))
            return dummy, dummy
        generator = np.block([[np.zeros((n, n)), np.eye(n)], [np.zeros((n, n)), -self.damping_matrix]])
        exact = {d: scipy.linalg.expm(d * generator) for d in np.unique(drifts)}
        integral = np.array([exact[d][:n, n:] for d in drifts])
        decay = np.array([exact[d][n:, n:] for d in drifts])
        return integral, decay

    def to_flap_period(self, multiplier_modulus: np.ndarray) -> np.ndarray:
        """|mu| over the integrated period -> |mu| over 2 pi, undoing the zeta transform."""
        repeats = 2.0 * math.pi / self.period
        return multiplier_modulus**repeats * math.exp(-2.0 * math.pi * self.zeta)


def max_multipliers(stiffness: PeriodicStiffness, flap_strokes_deg, ratios, settings: SolverSettings = SolverSettings(),
                    ) -> tuple[np.ndarray, np.ndarray]:
    """max |mu| over one flap period (2 pi) at each point, and the step count used."""
    phi = np.radians(np.asarray(flap_strokes_deg, dtype=float)).ravel()
    s2 = (np.asarray(ratios, dtype=float) ** 2).ravel()
    reversible = stiffness.reversible
    steps = stiffness.steps_for(s2, phi, settings)
    if reversible:  # the schedule covers half the period: half the steps, same step size
        steps = np.maximum(1, (steps + 1) // 2)
    result = np.empty(phi.size)
    jobs = []
    for count in np.unique(steps):
        chosen = np.flatnonzero(steps == count)
        tables = stiffness.tables(int(count), reversible)
        for start in range(0, chosen.size, _CHUNK):
            jobs.append((tables, chosen[start:start + _CHUNK]))

    def run(job):
        tables, chosen = job
        result[chosen] = kernels.max_multiplier_batch(tables, s2[chosen], phi[chosen], reversible)

    # the most expensive chunks first, so that no thread is left alone with one at the end
    jobs.sort(key=lambda job: -job[0][1].size)
    list(_pool().map(run, jobs))
    return stiffness.to_flap_period(result), steps


_CHUNK = 2048  # points per kernel call: big enough to amortise the call, small enough to balance


@lru_cache(maxsize=1)
def _pool() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=os.cpu_count() or 1, thread_name_prefix="flapwing-floquet")


class MultiplierSummary:
    """max|mu| and the growth per flap period of anything holding ``multipliers`` over 2 pi."""

    multipliers: np.ndarray

    @property
    def max_multiplier(self) -> float:
        return float(np.max(np.abs(self.multipliers)))

    @property
    def growth_per_period(self) -> float:
        """sigma = ln max|mu| per flap period; divide by 2 pi for per unit tau."""
        return math.log(self.max_multiplier)


@dataclass
class FloquetResult(MultiplierSummary):
    """Floquet multipliers of one point (Eqs. 42-43), over one flap period 2 pi."""

    condition: FlightCondition
    wing: dict
    monodromy: np.ndarray         # Q over 2 pi in the paper's state z = (q, q*)
    multipliers: np.ndarray       # eig Q, complex
    steps: int
    integrated_period: float
    epsilon: float = INSTABILITY_EPSILON
    extra: dict = field(default_factory=dict)

    @property
    def stable(self) -> bool:
        return self.max_multiplier <= 1.0 + self.epsilon

    def to_dict(self) -> dict:
        return {
            "inputs": {**asdict(self.condition), "wing": self.wing, "epsilon": self.epsilon},
            "max_multiplier": self.max_multiplier,
            "growth_per_period": self.growth_per_period,
            "growth_per_unit_tau": self.growth_per_period / (2.0 * math.pi),
            "stable": self.stable,
            "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
            "determinant": float(np.linalg.det(self.monodromy)),
            "steps": self.steps,
            "integrated_period": self.integrated_period,
            **self.extra,
        }

    def save(self, path) -> None:
        write_json_atomic(path, self.to_dict())


def floquet(wing: WingDefinition, condition: FlightCondition, settings: SolverSettings = SolverSettings(),
            steps: int | None = None) -> FloquetResult:
    """Monodromy and multipliers of the point ``condition`` (Eqs. 41-43)."""
    stiffness = PeriodicStiffness(wing, condition.feather_stroke_deg, condition.flap_stroke_deg)
    phi, s2 = condition.flap_stroke, condition.cantilever_frequency_ratio**2
    if steps is None:
        steps = int(stiffness.steps_for(np.array([s2]), np.array([phi]), settings)[0])
    monodromy_u = kernels.fundamental_matrix(stiffness.tables(steps), s2, phi)
    repeats = int(round(2.0 * math.pi / stiffness.period))
    monodromy_u = np.linalg.matrix_power(monodromy_u, repeats)
    monodromy = _to_paper_state(stiffness, monodromy_u)
    return FloquetResult(condition, wing.describe(), monodromy, np.linalg.eigvals(monodromy), steps,
                         stiffness.period, settings.epsilon)


def _to_paper_state(stiffness: PeriodicStiffness, monodromy_u: np.ndarray) -> np.ndarray:
    """Q in z = (q, q*) from Q in (u, u*): q = e^(-zeta tau) L^-T u (periodic change of basis)."""
    n = stiffness.system.size
    inverse_transpose = scipy.linalg.solve_triangular(stiffness.system.cholesky.T, np.eye(n), lower=False)
    zeta = stiffness.zeta
    basis = np.block([[inverse_transpose, np.zeros((n, n))], [-zeta * inverse_transpose, inverse_transpose]])
    return math.exp(-2.0 * math.pi * zeta) * basis @ monodromy_u @ np.linalg.inv(basis)
