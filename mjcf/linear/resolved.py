"""Which points of a chain diagram need no refinement: their value is not reported anyway.

A chain diagram (mjcf/diagrams/ladder.py) reports max|mu| as a number only where it is resolved
(modal.solvers.resolution: at most RESOLVED_MAX_MULTIPLIER, the refinement converged) at every N and
s lies above every N's basis reach (mjcf.linear.reduced.BASIS_REACH); elsewhere it reports the
verdict. The staged sweep (mjcf/diagrams/sweep.py) decides from the adiabatic method's
unrefined rule values which points are certainly not resolved and certainly unstable, with
the rule's error bound of modal.solvers.resolution and the extrapolation's factor set here
(docs/derivations/chain_diagrams.md).
"""

from __future__ import annotations

import numpy as np
from flapwing.modal.definition.conditions import INSTABILITY_EPSILON
from flapwing.modal.solvers.extrapolation import ORDER_RANGE
from flapwing.modal.solvers.resolution import CERTAINLY_UNRESOLVED, RULE_GROWTH_ERROR

# The largest factor of the last step in a limit in N: 1 / (2^p - 1) at the least order
# modal.solvers.extrapolation accepts (ORDER_RANGE[0] = 0.3); the fallback order 1 gives 1
EXTRAPOLATION_FACTOR = 1.0 / (2.0 ** ORDER_RANGE[0] - 1.0)


def skipped_points(rule_values, ratios, basis_minimum_ratios, unstable_above) -> np.ndarray:
    """Points whose refinement would change no reported number and no verdict.

    A point is skipped when (docs/derivations/chain_diagrams.md, section 1)

    * it is certainly not resolved: some N's rule value exceeds CERTAINLY_UNRESOLVED, or its
      s lies below some N's basis reach;
    * at every N it is unstable with margin: the rule value is at least ``unstable_above``,
      so its growth, refined, is at least (1 - RULE_GROWTH_ERROR) ln ``unstable_above``;
    * its limit in N is unstable for every refined growth the error allows: with
      sigma_N within RULE_GROWTH_ERROR of the rule's, the least limit
      sigma_last - EXTRAPOLATION_FACTOR max(0, sigma_previous - sigma_last) (any accepted
      order, the fallback included) exceeds ln(1 + INSTABILITY_EPSILON) (Eq. 43).

    Parameters
    ----------
    rule_values : ndarray, shape (len(segments), rows, columns)
        The rule's max|mu| over the flap period, N ascending.
    ratios : ndarray, shape (rows,)
    basis_minimum_ratios : sequence of float
        Each N's basis reach in s (mjcf.diagrams.ladder.chain_segment).
    unstable_above : float
        The least max|mu| that counts as unstable with margin (the stiffness's
        ``refine_above``: below it no N is refined anyway).

    Returns
    -------
    ndarray of bool, shape (rows, columns)
    """
    rule_values = np.asarray(rule_values, dtype=float)
    unresolved = (rule_values > CERTAINLY_UNRESOLVED).any(axis=0)
    for minimum in basis_minimum_ratios:
        unresolved |= (np.asarray(ratios) < minimum)[:, None]
    margin = (rule_values >= unstable_above).all(axis=0)
    growth = np.log(np.maximum(rule_values, 1.0))
    low, high = (1.0 - RULE_GROWTH_ERROR) * growth, (1.0 + RULE_GROWTH_ERROR) * growth
    step = np.maximum(high[-2] - low[-1], 0.0) if len(growth) > 1 else 0.0
    least_limit = low[-1] - EXTRAPOLATION_FACTOR * step
    return unresolved & margin & (least_limit > np.log1p(INSTABILITY_EPSILON))
