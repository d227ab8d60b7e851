"""The multipliers of the chain's one-period map, from any estimator (mjcf.estimators)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from flapwing.modal.solvers.multipliers import MultiplierSummary, multiplier_pairs


@dataclass
class MujocoFloquet(MultiplierSummary):
    """Multipliers of the chain's one-period map about the rigid trajectory.

    Attributes
    ----------
    multipliers : ndarray of complex
        All 4N (continuous, linearized) or the dominant Ritz values (rollout).
    method : str
        The estimator's name (mjcf.estimators.ESTIMATORS).
    segments : int
    timestep : float
        MuJoCo's step, 0 for the continuous-time map.
    extra : dict
        Estimator-specific values (arrays such as the monodromy included).
    unresolved_reasons : tuple of str
        What the estimator found against its value (modal.solvers.resolution), beside the growth
        limit that ``resolution`` checks.
    """

    multipliers: np.ndarray
    method: str
    segments: int
    timestep: float
    extra: dict = field(default_factory=dict)
    unresolved_reasons: tuple = ()

    @property
    def growth_per_period(self) -> float:
        """ln max|mu|, or the rollout estimator's own fitted growth."""
        if "growth_per_period" in self.extra:
            return float(self.extra["growth_per_period"])
        return super().growth_per_period

    def to_dict(self, arrays: bool = False) -> dict:
        """JSON record; ``arrays`` adds the estimator's arrays (e.g. the monodromy).

        Parameters
        ----------
        arrays : bool, optional
            Include the array entries of ``extra`` as nested lists (default False: left
            out).

        Returns
        -------
        dict
            ``extra`` merged with the method, N, h, max|mu|, the growth, the verdict,
            ``resolved`` and ``unresolved_reasons`` (modal.solvers.resolution) and the multipliers
            as [re, im] pairs.
        """
        extra = {
            k: (v.tolist() if isinstance(v, np.ndarray) else v)
            for k, v in self.extra.items()
            if arrays or not isinstance(v, np.ndarray)
        }
        return {
            **extra,
            "method": self.method,
            "segments": self.segments,
            "timestep": self.timestep,
            "max_multiplier": self.max_multiplier,
            "growth_per_period": self.growth_per_period,
            "stable": self.stable,
            **self.resolution.to_dict(),
            "multipliers": multiplier_pairs(self.multipliers),
        }
