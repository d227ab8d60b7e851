"""The inputs of one Floquet analysis: the flight condition and the step control.

A point of the paper's stability diagrams is (Phi, s) at a fixed feathering stroke Theta:
phi = (Phi/2) phi-hat(tau), theta = (Theta/2) theta-hat(tau) + pi/2 (Eqs. 28-29),
s = omega_w1/omega. Every value is checked by :mod:`flapwing.modal.definition.quantities`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import quantities as qty
from .errors import ParameterError

# Phi (deg), s: the first bending tongue at Theta = 0, the reference point of the
# cross-checks, the convergence tables and the chain benchmark
REFERENCE_POINT = (180.0, 0.873)
FLOQUET_METHODS = ("adiabatic", "splitting")
INSTABILITY_EPSILON = 1e-5  # Eq. (43): unstable when max|mu| > 1 + epsilon


@dataclass(frozen=True)
class FlightCondition:
    """One point of a stability diagram.

    Parameters
    ----------
    flap_stroke_deg : float
        Phi, the flap stroke peak to peak, in degrees (Eq. 28), in [0, 360).
    cantilever_frequency_ratio : float
        s = omega_w1/omega, the first nonrotating bending frequency over the flap frequency,
        in [0, 1000].
    feather_stroke_deg : float, optional
        Theta, the feathering stroke peak to peak, in degrees (Eq. 29), in [0, 360).
        Default 0.

    Raises
    ------
    ParameterError
        If a value is out of range (modal/definition/quantities.py).
    """

    flap_stroke_deg: float
    cantilever_frequency_ratio: float
    feather_stroke_deg: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "flap_stroke_deg", qty.FLAP_STROKE(self.flap_stroke_deg))
        object.__setattr__(self, "feather_stroke_deg", qty.FEATHER_STROKE(self.feather_stroke_deg))
        object.__setattr__(
            self, "cantilever_frequency_ratio", qty.FREQUENCY_RATIO(self.cantilever_frequency_ratio)
        )

    @property
    def flap_stroke(self) -> float:
        """Phi in radians."""
        return math.radians(self.flap_stroke_deg)

    @property
    def feather_stroke(self) -> float:
        """Theta in radians."""
        return math.radians(self.feather_stroke_deg)


def require_condition(condition, field: str = "condition") -> FlightCondition:
    """``condition`` itself if it is a :class:`FlightCondition`, else a one-line ParameterError.

    Parameters
    ----------
    condition : object
    field : str, optional
        The argument's name in the message.

    Returns
    -------
    FlightCondition

    Raises
    ------
    ParameterError
        If ``condition`` is anything else, e.g. a tuple (write ``FlightCondition(*values)``).
    """
    if not isinstance(condition, FlightCondition):
        raise ParameterError(
            field,
            condition,
            "must be a FlightCondition(flap_stroke_deg, cantilever_frequency_ratio, "
            "feather_stroke_deg=0); for a tuple write FlightCondition(*values)",
        )
    return condition


@dataclass(frozen=True)
class SolverSettings:
    """The Floquet method of many-point sweeps, its step control, and the verdict threshold.

    Parameters
    ----------
    method : {"adiabatic", "splitting"}
        How ``modal.floquet.max_multipliers`` integrates (modal.floquet.METHODS): the
        adiabatic elimination of the fast modes with exact-drift splitting (default; its step
        count follows the drive, modal.solvers.adiabatic), or the symplectic splitting at
        ``steps_per_cycle`` steps per cycle of the fastest mode (modal.solvers.kernels). Single
        points (``floquet``) always use the splitting, which gives the whole monodromy.
    steps_per_cycle : float
        Splitting: steps per cycle of the frequency that sets the step, in [2, 1e4] (default 5).
    minimum_steps : int
        Splitting: floor on the steps per integrated period, >= 1 (default 4).
    epsilon : float
        The verdict threshold of Eq. (43), in [0, 1] (default 1e-5).

    Raises
    ------
    ParameterError
        If a value is out of range.
    """

    method: str = "adiabatic"
    steps_per_cycle: float = 5.0
    minimum_steps: int = 4
    epsilon: float = INSTABILITY_EPSILON

    def __post_init__(self):
        if self.method not in FLOQUET_METHODS:
            raise ParameterError(
                "method", self.method, f"must be one of {', '.join(FLOQUET_METHODS)}"
            )
        qty.Quantity("steps per cycle", 2.0, 1e4)(self.steps_per_cycle, "steps_per_cycle")
        if (
            isinstance(self.minimum_steps, bool)
            or not isinstance(self.minimum_steps, int)
            or self.minimum_steps < 1
        ):
            raise ParameterError("minimum_steps", self.minimum_steps, "must be an integer >= 1")
        qty.Quantity("verdict threshold epsilon", 0.0, 1.0)(self.epsilon, "epsilon")
