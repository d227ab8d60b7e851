"""Floquet multipliers and the verdict of Eq. (43), for the modal model and the chain alike."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..definition.conditions import INSTABILITY_EPSILON, FlightCondition
from .resolution import Resolution, point_resolution


def is_unstable(max_multiplier, epsilon: float = INSTABILITY_EPSILON):
    """Eq. (43): max|mu| over one flap period > 1 + epsilon (scalars or arrays).

    Parameters
    ----------
    max_multiplier : float or array_like
        max|mu| over one flap period (2 pi).
    epsilon : float, optional
        The threshold (default 1e-5).

    Returns
    -------
    bool or ndarray of bool
        A bool for a scalar input, else an array of its shape.
    """
    verdict = np.asarray(max_multiplier) > 1.0 + epsilon
    return bool(verdict) if verdict.ndim == 0 else verdict


class MultiplierSummary:
    """max|mu|, the growth and the verdict of anything holding ``multipliers`` over 2 pi.

    A mixin of the result dataclasses (``FloquetResult``, mjcf's ``MujocoFloquet``).

    Attributes
    ----------
    multipliers : ndarray of complex
        Floquet multipliers over one flap period.
    epsilon : float
        The verdict threshold of Eq. (43) (default 1e-5).
    unresolved_reasons : tuple of str
        What the computation itself found against its value (modal.solvers.resolution), beside the
        growth limit that :attr:`resolution` checks.
    """

    multipliers: np.ndarray
    epsilon: float = INSTABILITY_EPSILON
    unresolved_reasons: tuple = ()

    @property
    def max_multiplier(self) -> float:
        """max|mu| over one flap period (Eq. 42)."""
        return float(np.max(np.abs(self.multipliers)))

    @property
    def growth_per_period(self) -> float:
        """sigma = ln max|mu| per flap period; divide by 2 pi for per unit tau."""
        return math.log(self.max_multiplier)

    @property
    def stable(self) -> bool:
        """Eq. (43): max|mu| <= 1 + epsilon."""
        return not is_unstable(self.max_multiplier, self.epsilon)

    @property
    def resolution(self) -> Resolution:
        """Whether max|mu| is a resolved number of the wing (modal.solvers.resolution)."""
        return point_resolution(self.max_multiplier, *self.unresolved_reasons)


def multiplier_pairs(multipliers) -> list[list[float]]:
    """Complex multipliers as [re, im] pairs (JSON has no complex numbers).

    Parameters
    ----------
    multipliers : iterable of complex

    Returns
    -------
    list of [float, float]
    """
    return [[float(m.real), float(m.imag)] for m in multipliers]


@dataclass
class FloquetResult(MultiplierSummary):
    """Floquet multipliers of one point of the modal model (Eqs. 41-43), over 2 pi.

    Attributes
    ----------
    condition : FlightCondition
    wing : dict
        ``WingDefinition.describe()`` of the wing analysed.
    monodromy : ndarray, shape (2n, 2n)
        Q over one flap period in the paper's state z = (q, q*).
    multipliers : ndarray of complex
        eig Q.
    steps : int
        Integration steps used over the integrated period.
    integrated_period : float
        pi or 2 pi: the period of K(tau) that was integrated.
    epsilon : float
        The verdict threshold of Eq. (43) (default 1e-5).
    extra : dict
        Further JSON values merged into :meth:`to_dict` (default empty).
    unresolved_reasons : tuple of str
        E.g. an unconverged step refinement (modal.solvers.resolution).
    """

    condition: FlightCondition
    wing: dict
    monodromy: np.ndarray
    multipliers: np.ndarray
    steps: int
    integrated_period: float
    epsilon: float = INSTABILITY_EPSILON
    extra: dict = field(default_factory=dict)
    unresolved_reasons: tuple = ()

    def to_dict(self) -> dict:
        """The JSON record of ``flapwing floquet --json`` (strict JSON: every value finite).

        ``determinant`` is det Q where it is a finite, non-underflowed double, else null;
        ``log10_abs_determinant`` is log10 |det Q| from the LU factors (null only for an
        exactly singular Q), so it never overflows. Exactly, det Q = exp(-4 pi zeta n) for
        the paper's damping (1 undamped, docs/derivations/model.md); far beyond the resolved range
        the small multipliers, and so det Q, are round-off of the large ones.
        """
        with np.errstate(over="ignore", under="ignore"):
            determinant = float(np.linalg.det(self.monodromy))
        log_abs = float(np.linalg.slogdet(self.monodromy)[1])
        # an overflow is inf, an underflow 0 of a non-singular Q: neither is det Q
        representable = math.isfinite(determinant) and (determinant != 0.0 or log_abs == -math.inf)
        return {
            "inputs": {**asdict(self.condition), "wing": self.wing, "epsilon": self.epsilon},
            "max_multiplier": self.max_multiplier,
            "growth_per_period": self.growth_per_period,
            "growth_per_unit_tau": self.growth_per_period / (2.0 * math.pi),
            "stable": self.stable,
            **self.resolution.to_dict(),
            "multipliers": multiplier_pairs(self.multipliers),
            "determinant": determinant if representable else None,
            "log10_abs_determinant": log_abs / math.log(10.0) if math.isfinite(log_abs) else None,
            "steps": self.steps,
            "integrated_period": self.integrated_period,
            **self.extra,
        }
