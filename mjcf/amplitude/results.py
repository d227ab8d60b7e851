"""The results of a finite-amplitude run: one start's outcome, and a point's (mjcf.amplitude.point).

The point's outcome is the worse of its starts' (OUTCOME_ORDER); its JSON record carries the
governing start's values under the names docs/derivations/finite_amplitude.md gives, each
start's, the critical multiplier and the inputs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.medium import VACUUM

from .energy import EnergyBalance
from .envelope import ResponsePeriod, multiplier_kind
from .floquet_start import CriticalStart

if TYPE_CHECKING:  # the settings module imports this one
    from .point import AmplitudeSettings

OUTCOME_ORDER = ("decays", "saturates", "unsettled", "diverges")  # the worse one governs


@dataclass
class StartResult:
    """The outcome of one start (one sign of the critical direction).

    Attributes
    ----------
    sign : int
    outcome : str
        "decays", "saturates", "unsettled" or "diverges".
    linear_growth_per_period : float or None
        Fitted while the tip deflection is below 1 % of span (mjcf.amplitude.envelope).
    tip_deflection_amplitude : float
        Fraction of span: the envelope's maximum (the first beat's, undamped), the limit
        cycle's (damped), the largest before breaking (diverges).
    twist_amplitude_deg : float
        The tip twist's, likewise.
    response : ResponsePeriod or None
        The response's strongest line (None with fewer than 4 periods run).
    departure_tip_deflection : float or None
        Where the growth departs by 10 % from the Floquet rate.
    periods_run : int
    where : str or None
        Where it diverged.
    energy : EnergyBalance or None
        Over the last ENERGY_PERIODS periods of a saturating start.
    envelope, twist_envelope : ndarray
        Per period, of the deviation from the reference orbit (tip over R, twist in rad).
    """

    sign: int
    outcome: str
    linear_growth_per_period: float | None
    tip_deflection_amplitude: float
    twist_amplitude_deg: float
    response: ResponsePeriod | None
    departure_tip_deflection: float | None
    periods_run: int
    where: str | None = None
    energy: EnergyBalance | None = None
    envelope: np.ndarray = field(default_factory=lambda: np.zeros(0))
    twist_envelope: np.ndarray = field(default_factory=lambda: np.zeros(0))


@dataclass
class AmplitudeResult:
    """A finite-amplitude point: its critical multiplier and the outcome of each start.

    Attributes
    ----------
    condition : FlightCondition
    segments : int
    settings : AmplitudeSettings
    critical : CriticalStart
    starts : list of StartResult
    steps_per_period : int
    timestep : float
    model : dict
        The chain's metadata.
    forced_response : dict or None
        A forced run's unperturbed track: ``tip_deflection_amplitude``,
        ``twist_amplitude_deg``, ``linear_tip_deflection_amplitude`` (the linear forced
        orbit's), ``orbit_deviation`` (the largest departure of the tip from the linear
        orbit over the linear orbit's amplitude), ``outcome`` ("bounded" or "diverges").
    """

    condition: FlightCondition
    segments: int
    settings: AmplitudeSettings
    critical: CriticalStart
    starts: list
    steps_per_period: int
    timestep: float
    model: dict
    forced_response: dict | None = None

    @property
    def governing(self) -> StartResult:
        """The start with the worse outcome (decays < saturates < unsettled < diverges);
        of equal outcomes, the larger amplitude."""
        return max(
            self.starts,
            key=lambda r: (OUTCOME_ORDER.index(r.outcome), r.tip_deflection_amplitude),
        )

    @property
    def outcome(self) -> str:
        """The governing start's outcome."""
        return self.governing.outcome

    def to_dict(self) -> dict:
        """Strict-JSON record: the governing start's values, each start, the inputs.

        Returns
        -------
        dict
        """
        top = self.governing
        return {
            **_start_fields(top),
            "floquet_growth_per_period": self.critical.growth_per_period,
            "critical_multiplier": [self.critical.multiplier.real, self.critical.multiplier.imag],
            "critical_multiplier_response": multiplier_kind(self.critical.multiplier),
            "max_multiplier": self.critical.max_multiplier,
            "floquet_magnus_steps": self.critical.magnus_steps,
            **self.critical.resolution.to_dict(),
            "starts": [{"sign": r.sign, **_start_fields(r)} for r in self.starts],
            "forced_response": self.forced_response,
            "segments": self.segments,
            "steps_per_period": self.steps_per_period,
            "timestep": self.timestep,
            "inputs": {
                "flap_stroke_deg": self.condition.flap_stroke_deg,
                "cantilever_frequency_ratio": self.condition.cantilever_frequency_ratio,
                "feather_stroke_deg": self.condition.feather_stroke_deg,
                "start_tip_deflection": self.settings.start_tip,
                "periods": self.settings.periods,
                "homogenised": self.settings.homogenised,
                "joint_damping_zeta_w1": self.settings.joint_damping,
                "breaking_angle_deg": self.settings.breaking_angle_deg,
                # the chain's fluid (density ratio and loads), else the vacuum
                "medium": self.model.get("fluid") or VACUUM.describe(),
                "h_omega_max": self.settings.h_omega_max,
            },
        }


def _start_fields(result: StartResult) -> dict:
    response = result.response
    return {
        "outcome": result.outcome,
        "linear_growth_per_period": result.linear_growth_per_period,
        "tip_deflection_amplitude": result.tip_deflection_amplitude,
        "twist_amplitude_deg": result.twist_amplitude_deg,
        "response_period_flaps": None if response is None else response.period_flaps,
        "response_kind": None if response is None else response.kind,
        "response_frequency_per_flap": None if response is None else response.frequency,
        "departure_tip_deflection": result.departure_tip_deflection,
        "periods_run": result.periods_run,
        "where": result.where,
        "energy": None if result.energy is None else result.energy.to_dict(),
        "envelope": result.envelope.tolist(),
        "twist_envelope_rad": result.twist_envelope.tolist(),
    }
