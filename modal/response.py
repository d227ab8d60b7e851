"""Time responses of Eq. (36) from a tip perturbation (Figs. 9, 10, 13).

The response is exact to the splitting error: the fundamental matrix Phi(tau_j) is built
at M sample times over one period T of K(tau), and z(k T + tau_j) = Phi(tau_j) Q^k z(0).
Tip values: w-hat(1) = chi_w(1) . q_w, gamma-hat(1) = chi_gamma(1) . q_gamma (Eqs. 17-18).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import scipy.linalg

from .air.reference import air_fundamentals
from .air.stiffness import AirCondition, AirStiffness
from .definition import quantities as qty
from .definition.conditions import FlightCondition, SolverSettings
from .definition.errors import ParameterError
from .definition.wing import WingDefinition
from .provenance import provenance
from .results import to_json, write_json_atomic, write_npz_atomic
from .solvers import kernels
from .solvers.resolution import point_resolution
from .solvers.stiffness import PeriodicStiffness


@dataclass
class TimeResponse:
    """Tip bending w-hat and torsion gamma-hat against tau, with the modal states.

    Attributes
    ----------
    tau : ndarray, shape (m,)
        Sample times tau = omega t, from 0 to the number of flap periods times 2 pi.
    tip_bending : ndarray, shape (m,)
        w-hat(1) = w/R at the tip.
    tip_torsion : ndarray, shape (m,)
        gamma-hat(1) at the tip, in radians.
    modal : ndarray, shape (m, n)
        q = (q_gamma, q_w) at each sample.
    flap_rate : ndarray, shape (m,)
        phi-hat*(tau): its sign marks down- and upstrokes.
    metadata : dict
        The inputs and the step counts (JSON-serialisable).
    """

    tau: np.ndarray
    tip_bending: np.ndarray
    tip_torsion: np.ndarray
    modal: np.ndarray  # (len(tau), n): q = (q_gamma, q_w)
    flap_rate: np.ndarray  # phi-hat*(tau): its sign marks down- and upstrokes
    metadata: dict = field(default_factory=dict)

    def stroke_bands(self) -> list[tuple[float, float, str]]:
        """(start, end, "down" | "up") intervals: downstroke while phi-hat decreases.

        Returns
        -------
        list of (float, float, str)
            Consecutive half-strokes covering ``tau``, ends in units of tau; a sample at a
            turning point (phi-hat* = 0) belongs to the half-stroke it starts.
        """
        rate = self.flap_rate.copy()
        turning = np.abs(rate) <= 1e-12 * max(np.abs(rate).max(), 1e-300)
        for index in np.flatnonzero(turning)[::-1]:  # a turning point starts the next half-stroke,
            rate[index] = (
                rate[index + 1] if index + 1 < rate.size else rate[index - 1]
            )  # the last ends its own
        down = rate < 0.0
        edges = np.flatnonzero(np.diff(down.astype(np.int8))) + 1
        starts = np.concatenate([[0], edges])
        ends = np.concatenate([edges, [self.tau.size - 1]])
        return [
            (float(self.tau[a]), float(self.tau[b]), "down" if down[a] else "up")
            for a, b in zip(starts, ends)
        ]

    def save(self, path) -> Path:
        """Write the arrays to ``<path>.npz`` and the metadata to ``<path>.json``, atomically.

        Parameters
        ----------
        path : str or Path
            The file name; its suffix is replaced by ``.npz``.

        Returns
        -------
        Path
            The ``.npz`` file written.
        """
        path = Path(path).with_suffix(".npz")
        write_npz_atomic(
            path,
            tau=self.tau,
            tip_bending=self.tip_bending,
            tip_torsion=self.tip_torsion,
            modal=self.modal,
            flap_rate=self.flap_rate,
            metadata_json=np.array(to_json(self.metadata)),
        )
        write_json_atomic(path.with_suffix(".json"), {**self.metadata, "provenance": provenance()})
        return path


def initial_state(stiffness: PeriodicStiffness, perturb: str, amplitude: float) -> np.ndarray:
    """z(0) = (q, q*) with one first mode set so the tip has ``amplitude``; q* = 0.

    Parameters
    ----------
    stiffness : PeriodicStiffness
        Supplies the modal system (mode counts, tip values of the modes).
    perturb : {"bending", "torsion"}
        Which first mode is set: w-hat(1) = amplitude, or gamma-hat(1) = amplitude.
    amplitude : float
        The tip deflection w/R, or the tip twist in radians.

    Returns
    -------
    ndarray, shape (2n,)

    Raises
    ------
    ParameterError
        If ``perturb`` is neither, or the wing has no mode of that family.
    """
    system = stiffness.system
    n_g = system.tip_torsion.size
    q = np.zeros(system.size)
    if perturb == "bending":
        if system.tip_bending.size == 0:
            raise ParameterError("perturb", perturb, "needs at least one bending mode")
        q[n_g] = amplitude / system.tip_bending[0]
    elif perturb == "torsion":
        if n_g == 0:
            raise ParameterError("perturb", perturb, "needs at least one torsion mode")
        q[0] = amplitude / system.tip_torsion[0]
    else:
        raise ParameterError("perturb", perturb, "must be 'bending' or 'torsion'")
    return np.concatenate([q, np.zeros(system.size)])


def _sampled_fundamentals(stiffness, s2: float, phi: float, samples: int, sub_steps: int):
    """Fundamental matrices Phi(t_j) at ``samples`` equal intervals of the period of K."""
    size = 2 * stiffness.system.size
    fundamentals = np.empty((samples + 1, size, size))
    fundamentals[0] = np.eye(size)
    width = stiffness.period / samples
    for j in range(samples):
        tables = stiffness.interval_tables(j * width, width, sub_steps)
        fundamentals[j + 1] = kernels.fundamental_matrix([tables], s2, phi) @ fundamentals[j]
    return fundamentals


def _propagated(fundamentals: np.ndarray, z0: np.ndarray, period: float, periods: float):
    """Sample times and states over ``periods`` flap periods: Phi(t_j) Q^k z0 (Floquet)."""
    samples, monodromy = fundamentals.shape[0] - 1, fundamentals[-1]
    width = period / samples
    total = int(math.ceil(periods * 2.0 * math.pi / period - 1e-12))
    states, taus = [], []
    current = z0
    for k in range(total):
        states.append(np.einsum("jab,b->ja", fundamentals[:-1], current))
        taus.append(k * period + width * np.arange(samples))
        current = monodromy @ current
    states.append(current[None, :])
    taus.append(np.array([total * period]))
    tau = np.concatenate(taus)
    keep = tau <= periods * 2.0 * math.pi + 1e-9
    return tau[keep], np.concatenate(states)[keep]


def tip_response(
    wing: WingDefinition,
    condition: FlightCondition,
    perturb: str = "bending",
    amplitude: float = 0.01,
    periods: float = 10.0,
    samples_per_period: int | None = None,
    settings: SolverSettings = SolverSettings(),
    air: AirCondition | None = None,
) -> TimeResponse:
    """Propagate an initial tip deflection (w-hat or gamma-hat = amplitude) over ``periods``.

    Parameters
    ----------
    wing : WingDefinition
    condition : FlightCondition
    perturb : {"bending", "torsion"}, optional
        The first mode that is perturbed (default bending); see :func:`initial_state`.
    amplitude : float, optional
        Initial tip value, w/R or radians, in [-1, 1] and non-zero (default 0.01).
    periods : float, optional
        Flap periods (2 pi each) to cover, in (0, 1e4] (default 10).
    samples_per_period : int, optional
        Samples per integrated period of K(tau) (pi or 2 pi); default
        max(200, 8 x the solver's steps).
    settings : SolverSettings, optional
        Step control of the splitting integrator.
    air : AirCondition, optional
        The air around the wing (docs/derivations/air.md): the homogeneous linearised system in air,
        its fundamental matrices by DOP853 (modal.air.reference, rtol 1e-10); default None,
        vacuum, unchanged.

    Returns
    -------
    TimeResponse

    Raises
    ------
    ParameterError
        If an input is out of range, or the response would overflow double precision
        within ``periods``.
    """
    periods = qty.RESPONSE_PERIODS(periods, "periods")
    amplitude = qty.tip_amplitude(amplitude, "amplitude")
    if air is not None and not air.is_vacuum:
        return _response_in_air(wing, condition, perturb, amplitude, periods, air)
    stiffness = PeriodicStiffness(wing, condition.feather_stroke_deg, condition.flap_stroke_deg)
    phi, s2 = condition.flap_stroke, condition.cantilever_frequency_ratio**2
    period = stiffness.period
    steps = int(stiffness.steps_for(np.array([s2]), np.array([phi]), settings)[0])
    if samples_per_period is not None:
        qty.Quantity("samples per period", 4, 100_000, integer=True)(
            samples_per_period, "samples_per_period"
        )
    samples = samples_per_period or max(200, 8 * steps)
    sub_steps = max(1, math.ceil(steps / samples))
    n = stiffness.system.size
    fundamentals = _sampled_fundamentals(stiffness, s2, phi, samples, sub_steps)
    monodromy = fundamentals[-1]
    _require_representable(monodromy, amplitude, periods, period)
    largest = float(np.max(np.abs(np.linalg.eigvals(monodromy))))

    to_u, from_u = _coordinate_change(stiffness)
    z0 = to_u @ initial_state(stiffness, perturb, amplitude)
    tau, u_states = _propagated(fundamentals, z0, period, periods)
    z = np.exp(-stiffness.zeta * tau)[:, None] * (u_states @ from_u.T)
    q = z[:, :n]
    tip_bending, tip_torsion = stiffness.system.tip_displacements(q)
    metadata = {
        "inputs": {
            **asdict(condition),
            "wing": wing.describe(),
            "perturb": perturb,
            "amplitude": amplitude,
            "periods": periods,
        },
        "steps_per_period": steps,
        "samples_per_period": samples,
        # max|mu| over one flap period of the propagator that made the response (Eq. 42)
        "max_multiplier": float(stiffness.to_flap_period(np.array(largest))),
        "downstroke": "phi-hat decreasing (phi-hat* < 0)",
    }
    metadata.update(point_resolution(metadata["max_multiplier"]).to_dict())
    return TimeResponse(tau, tip_bending, tip_torsion, q, wing.kinematics.flap_rate(tau), metadata)


LARGEST_VALUE = 1e300  # a response beyond this is not representable in double precision


def _require_representable(
    monodromy: np.ndarray, amplitude: float, periods: float, period: float
) -> None:
    """Refuse a response that would overflow double precision within ``periods``."""
    growth = float(np.max(np.abs(np.linalg.eigvals(monodromy)))) ** (2.0 * math.pi / period)
    if growth <= 1.0:
        return
    transient = np.linalg.cond(monodromy)  # growth before the dominant mode takes over
    allowed = (math.log(LARGEST_VALUE) - math.log(abs(amplitude) * transient)) / math.log(growth)
    if periods > allowed:
        raise ParameterError(
            "periods",
            periods,
            f"the response grows by max|mu| = {growth:.4g} "
            f"per flap period and would overflow double precision: at most "
            f"{math.floor(allowed)} periods are allowed",
        )


def _coordinate_change(stiffness: PeriodicStiffness):
    """(q, q*) -> (u, u*) at tau = 0 and its inverse, u = L^T q e^(zeta tau)."""
    n = stiffness.system.size
    lower_t = stiffness.system.cholesky.T
    zeta = stiffness.zeta
    to_u = np.block([[lower_t, np.zeros((n, n))], [zeta * lower_t, lower_t]])
    inverse_t = scipy.linalg.solve_triangular(lower_t, np.eye(n), lower=False)
    from_u = np.block([[inverse_t, np.zeros((n, n))], [-zeta * inverse_t, inverse_t]])
    return to_u, from_u


AIR_SAMPLES = 400  # samples per integrated period of a response in air
AIR_TOLERANCE = 1e-10  # DOP853 rtol = atol of its fundamental matrices


def _response_in_air(wing, condition, perturb, amplitude, periods, air) -> TimeResponse:
    """The tip response of the homogeneous system in air (tip_response with ``air``)."""
    stiffness = AirStiffness(
        wing, condition.feather_stroke_deg, air.density_ratio, air.model, condition.flap_stroke_deg
    )
    period, n = stiffness.period, stiffness.size
    fundamentals = air_fundamentals(stiffness, condition, AIR_SAMPLES, AIR_TOLERANCE)
    monodromy = fundamentals[-1]
    _require_representable(monodromy, amplitude, periods, period)
    current = initial_state(stiffness, perturb, amplitude)
    total = int(math.ceil(periods * 2.0 * math.pi / period - 1e-12))
    width = period / AIR_SAMPLES
    states, taus = [], []
    for k in range(total):
        states.append(np.einsum("jab,b->ja", fundamentals[:-1], current))
        taus.append(k * period + width * np.arange(AIR_SAMPLES))
        current = monodromy @ current
    states.append(current[None, :])
    taus.append(np.array([total * period]))
    tau = np.concatenate(taus)
    keep = tau <= periods * 2.0 * math.pi + 1e-9
    tau, z = tau[keep], np.concatenate(states)[keep]
    q = z[:, :n]
    tip_bending, tip_torsion = stiffness.system.tip_displacements(q)
    largest = float(np.max(np.abs(np.linalg.eigvals(monodromy)))) ** (2.0 * math.pi / period)
    metadata = {
        "inputs": {
            **asdict(condition),
            "wing": wing.describe(),
            "perturb": perturb,
            "amplitude": amplitude,
            "periods": periods,
            "air": air.describe(),
        },
        "samples_per_period": AIR_SAMPLES,
        "integrator": f"DOP853 rtol = atol = {AIR_TOLERANCE:g} (modal.air.reference)",
        "max_multiplier": largest,
        "downstroke": "phi-hat decreasing (phi-hat* < 0)",
    }
    return TimeResponse(tau, tip_bending, tip_torsion, q, wing.kinematics.flap_rate(tau), metadata)
