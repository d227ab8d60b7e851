"""When a computed max|mu| is a number of the wing, and when only its verdict is.

One rule for every output, diagrams and single points alike: a value is *resolved* when it
is a converged property of the wing and its model, and *not resolved*, with a
machine-readable reason, when only the verdict of Eq. (43) can be trusted. The reasons:

* ``growth_above_limit``: max|mu| > RESOLVED_MAX_MULTIPLIER (below). There the number keeps
  growing with the mode count of the modal model and with N of the chain; the instability is
  real, its size is not a property of the wing.
* ``refinement_not_converged``: the a posteriori step refinement (modal.solvers.adiabatic for
  diagrams, modal.floquet and mjcf.linear.continuous for single points) reached its step cap before
  two successive values agreed to its tolerance.
* ``below_basis_reach``: the reduced chain's basis leaves out modes within reach of the drive
  (mjcf.linear.reduced.BASIS_REACH).
* ``rollout_not_converged``: the restarted rollouts' uncertainty is above their tolerance
  (mjcf.linear.subspace): a neutral spectrum (a stable point) or two largest multipliers too close.

Diagrams carry a boolean array ``resolved`` (modal.diagram, mjcf/diagrams/ladder.py);
single points a ``resolved`` flag and ``unresolved_reasons`` in their JSON record and a note on
their one-line summary.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Above this max|mu| is not a resolved number in any model: the like-with-like beam at
# Phi = 150 deg, Theta = 120 deg still changes 1.6, 1.2, 0.4 % per mode step from 12+10 to
# 24+20 at s = 0.6 (max|mu| ~ 460) and 13, 8, 2 % at s = 0.5 (~4e5), and at Theta = 0,
# Phi = 154.5 deg, s = 0.033 it grows without bound (2e6, 2e15, 9e17, 8e21, 5e25 from 8+4 to
# 24+20), as the whole chain does with N (docs/derivations/where_the_paper_is_wrong.md, section 2).
# The spot checks assert the truncation target below it and compare verdicts above; every
# diagram and single point marks the values above it as not resolved.
RESOLVED_MAX_MULTIPLIER = 100.0
# Bounds the refined growth sigma = ln max|mu| relative to the adiabatic step rule's,
# |sigma / sigma_rule - 1|, over every point with a rule value of at least 100 (Eq. 36) or 1.25
# (the reduced chain); the skips below take sigma within (1 -+ e) sigma_rule. Measured
# |sigma_rule / sigma - 1| at most 0.048, 0.090 (0.059 where the refinement met its tolerance)
# and 0.066 for the chain at N = 20, 40, 80 (docs/derivations/chain_diagrams.md, section 2), and
# 0.055 for Eq. (36) over sixteen 121 x 121 diagrams (docs/derivations/floquet_method.md, section
# 5):
# so |sigma / sigma_rule - 1| <= 0.090 / (1 - 0.090) = 0.099
RULE_GROWTH_ERROR = 0.1
# A rule value above CERTAINLY_UNRESOLVED has sigma above (1 + RULE_GROWTH_MARGIN) times
# ln RESOLVED_MAX_MULTIPLIER; refined, off by at most RULE_GROWTH_ERROR of it, it is still
# above ln RESOLVED_MAX_MULTIPLIER as (1 + 0.25)(1 - 0.1) = 1.125 > 1: not resolved and
# unstable whatever the refinement gives, so a diagram does not refine it
RULE_GROWTH_MARGIN = 0.25
CERTAINLY_UNRESOLVED = RESOLVED_MAX_MULTIPLIER ** (1.0 + RULE_GROWTH_MARGIN)

GROWTH_ABOVE_LIMIT = "growth_above_limit"
REFINEMENT_NOT_CONVERGED = "refinement_not_converged"
BELOW_BASIS_REACH = "below_basis_reach"
ROLLOUT_NOT_CONVERGED = "rollout_not_converged"
REASONS = {
    GROWTH_ABOVE_LIMIT: f"max|mu| above {RESOLVED_MAX_MULTIPLIER:g} grows with the mode count "
    "and with N: the instability holds, the number is not the wing's",
    REFINEMENT_NOT_CONVERGED: "the step refinement reached its cap before two successive "
    "values agreed to its tolerance",
    BELOW_BASIS_REACH: "the reduced chain leaves out modes within reach of the drive at this s",
    ROLLOUT_NOT_CONVERGED: "the restarted rollouts did not converge (a neutral spectrum, or "
    "the two largest multipliers too close): see the uncertainty",
}


@dataclass(frozen=True)
class Resolution:
    """Whether a single point's max|mu| is resolved, and if not, why.

    Attributes
    ----------
    reasons : tuple of str
        Keys of :data:`REASONS`; empty when the value is resolved.
    """

    reasons: tuple[str, ...] = ()

    @property
    def resolved(self) -> bool:
        """No reason against the value."""
        return not self.reasons

    def to_dict(self) -> dict:
        """``{"resolved": bool, "unresolved_reasons": [code, ...]}`` for a JSON record."""
        return {"resolved": self.resolved, "unresolved_reasons": list(self.reasons)}

    def note(self) -> str:
        """The one-line summary's note: empty when resolved, else the reasons spelled out."""
        if self.resolved:
            return ""
        return "; NOT RESOLVED: " + "; ".join(f"{code} ({REASONS[code]})" for code in self.reasons)


def point_resolution(max_multiplier: float, *reasons: str) -> Resolution:
    """The resolution of one value: growth above the limit, plus the estimator's own reasons.

    Parameters
    ----------
    max_multiplier : float
        max|mu| over one flap period.
    *reasons : str
        Further keys of :data:`REASONS` the computation found (e.g. an unconverged
        refinement).

    Returns
    -------
    Resolution
    """
    found = [GROWTH_ABOVE_LIMIT] if max_multiplier > RESOLVED_MAX_MULTIPLIER else []
    found += [reason for reason in reasons if reason not in found]
    unknown = [reason for reason in found if reason not in REASONS]
    if unknown:
        raise ValueError(f"unknown resolution reason {unknown[0]!r}")
    return Resolution(tuple(found))


def resolved_values(max_multiplier, steps=None) -> np.ndarray:
    """The diagrams' mask: max|mu| at most the limit and, given steps, the refinement converged.

    Parameters
    ----------
    max_multiplier : array_like
        max|mu| over one flap period.
    steps : array_like, optional
        The sweep's step counts, negated where the refinement stopped unconverged
        (modal.solvers.adiabatic).

    Returns
    -------
    ndarray of bool
    """
    resolved = np.asarray(max_multiplier) <= RESOLVED_MAX_MULTIPLIER
    if steps is not None:
        resolved &= np.asarray(steps) >= 0
    return resolved
