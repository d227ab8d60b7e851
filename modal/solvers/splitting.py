"""The symplectic splitting scheme: Blanes & Moan's SRKN_11^b, 6th order.

S. Blanes, P.C. Moan, "Practical symplectic partitioned Runge-Kutta and Runge-Kutta-
Nystrom methods", J. Comput. Appl. Math. 142 (2002), Table 3. For y** = -K(tau) y it
alternates kicks p -= b h K(tau) y and drifts y += a h p, tau += a h (tau rides in the
drift, so the extended Hamiltonian stays of Nystrom type: docs/derivations/model.md section 4). Each
kick and
each drift is a symplectic shear, so the one-period map is symplectic to round-off
whatever the step: stable undamped multipliers stay on the unit circle.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

ORDER = 6
_KICK_HALF = (
    0.0414649985182624,
    0.198128671918067,
    -0.0400061921041533,
    0.0752539843015807,
    -0.0115113874206879,
)
_DRIFT_HALF = (
    0.123229775946271,
    0.290553797799558,
    -0.127049212625417,
    -0.246331761062075,
    0.357208872795928,
)
# The middle coefficients make kicks and drifts each sum to one step.
_KICK = _KICK_HALF + (0.5 - sum(_KICK_HALF),) * 2 + _KICK_HALF[::-1]
_DRIFT = _DRIFT_HALF + (1.0 - 2.0 * sum(_DRIFT_HALF),) + _DRIFT_HALF[::-1]


@dataclass(frozen=True)
class Schedule:
    """Kick weights and times and drift lengths over [0, period] in ``steps`` steps.

    The last kick of a step and the first of the next act at the same tau and are merged
    ("first same as last"), so there are 11 steps + 1 kicks and 11 steps drifts.
    Built (and cached) by :func:`schedule`; the arrays are read-only.

    Attributes
    ----------
    steps : int
        Steps of the 6th-order scheme over the period.
    period : float
        The interval [0, period] in units of tau.
    kick_weights : ndarray, shape (11 steps + 1,)
        b h of each kick.
    kick_times : ndarray, shape (11 steps + 1,)
        tau of each kick, from 0 to ``period`` exactly.
    drifts : ndarray, shape (11 steps,)
        a h of each drift.
    """

    steps: int
    period: float
    kick_weights: np.ndarray
    kick_times: np.ndarray
    drifts: np.ndarray


@lru_cache(maxsize=512)
def schedule(steps: int, period: float) -> Schedule:
    """The SRKN_11^b kick and drift schedule over [0, period] in ``steps`` equal steps.

    Parameters
    ----------
    steps : int
        Number of steps, >= 1; h = period / steps.
    period : float
        The interval to cover, in units of tau (pi or 2 pi for a flap period's K).

    Returns
    -------
    Schedule
        Cached for the last 512 (steps, period) pairs.
    """
    h = period / steps
    kicks_per_step = len(_KICK)
    weights = np.zeros(steps * (kicks_per_step - 1) + 1)
    drifts = np.tile(np.asarray(_DRIFT) * h, steps)
    for step in range(steps):
        start = step * (kicks_per_step - 1)
        weights[start : start + kicks_per_step] += np.asarray(_KICK) * h
    times = np.concatenate([[0.0], np.cumsum(drifts)])
    times[-1] = period  # exact end point despite summation round-off
    weights.setflags(write=False)
    drifts.setflags(write=False)
    times.setflags(write=False)
    return Schedule(steps, period, weights, times, drifts)
