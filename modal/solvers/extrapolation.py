"""Richardson extrapolation in N with the observed order (the chain's convergence in N)."""

from __future__ import annotations

import math
from typing import NamedTuple

ORDER_RANGE = (0.3, 4.0)  # an observed order outside this is not taken as asymptotic
CONVERGED = 1e-9  # relative change of the last step below which N is converged: no order to observe


def observed_order(values) -> float | None:
    """log2 of the ratio of successive differences of the last three values (N doubling).

    Parameters
    ----------
    values : sequence of float
        Values at N, 2N, 4N, ... (or at a step halving each time).

    Returns
    -------
    float or None
        None with fewer than three values or when the last two differences are zero or
        of opposite sign (not monotone).
    """
    if len(values) < 3:
        return None
    first, second = values[-3] - values[-2], values[-2] - values[-1]
    if first == 0.0 or second == 0.0 or first * second < 0.0:
        return None  # not monotone: no order
    return math.log2(first / second)


class Extrapolation(NamedTuple):
    """A Richardson limit in N and the order it used (unpacks as (limit, order, observed)).

    Attributes
    ----------
    limit : float
        values[-1] + (values[-1] - values[-2]) / (2^order - 1).
    order : float or None
        The order used (None: converged in N).
    observed : bool
        Whether the order was observed (or the values converged), not the fallback.
    """

    limit: float
    order: float | None
    observed: bool


def richardson(values, fallback_order: float) -> Extrapolation:
    """The limit of values at N doubling each time, with the order used and whether observed.

    The observed order is used when it lies in ORDER_RANGE; otherwise (two values, or
    values not yet asymptotic) the case's measured order ``fallback_order`` is. Values
    already converged to CONVERGED give (last value, None, True).

    Parameters
    ----------
    values : sequence of float
        At least two values, at N doubling each time.
    fallback_order : float
        The order used when none is observed.

    Returns
    -------
    Extrapolation
    """
    if abs(values[-1] - values[-2]) <= CONVERGED * abs(values[-1]):
        return Extrapolation(values[-1], None, True)
    order = observed_order(values)
    observed = order is not None and ORDER_RANGE[0] <= order <= ORDER_RANGE[1]
    used = order if observed else fallback_order
    return Extrapolation(values[-1] + (values[-1] - values[-2]) / (2.0**used - 1.0), used, observed)
