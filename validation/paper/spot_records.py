"""The spot checks' results as typed records (validation/paper/spot_checks.py computes them).

A :class:`SpotPoint` is one checked point at one N (the reduced diagram's max|mu| against the
whole chain's); a :class:`SpotSummary` counts and bounds the errors of one N's points, all and
at the resolved ones (:class:`SpotErrors`); a :class:`SteppedCheck` is one point of MuJoCo's
time-stepped map against the continuous map; :class:`SpotChecks` holds them for one Theta.
They serialise with :func:`dataclasses.asdict` (modal.results.to_json) into the paper check's
report.json and the air study's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TRUNCATION_TOLERANCE = 1e-3  # relative, on max|mu| (the reduction's target)


def relative_difference(value: float, reference: float) -> float:
    """|value - reference| / reference.

    Parameters
    ----------
    value, reference : float
        ``reference`` is positive (a max|mu|).

    Returns
    -------
    float
    """
    return abs(value - reference) / reference


@dataclass(frozen=True)
class SpotPoint:
    """The reduced diagram against the whole chain at one point and N.

    Attributes
    ----------
    phi_deg, s : float
        The point.
    segments : int
        N.
    reduced_diagram : float
        max|mu| of the reduced chain diagram (the sweep kernel's value).
    whole_chain : float
        max|mu| of the whole chain's continuous-time map, Magnus steps refined.
    reduced_magnus : float
        max|mu| of the reduced system at the whole chain's Magnus steps.
    relative_error : float
        |reduced_diagram - whole_chain| / whole_chain.
    truncation_error : float
        |reduced_magnus - whole_chain| / whole_chain: the reduction alone.
    growth_error : float
        The difference of ln max|mu| over ln max|mu| of the whole chain (at least epsilon).
    reduced_unstable, whole_unstable : bool
        Eq. (43)'s verdicts.
    near_boundary : bool
        Within one cell of a boundary of that N's diagram.
    resolved : bool
        The chain diagram marks the point resolved (a converged number).
    magnus_steps : int
        The whole chain's Magnus steps.
    magnus_error : float
        Their order-4 Richardson estimate, relative.
    magnus_converged : bool
        ``magnus_error`` is below the Magnus tolerance.
    seconds : float
        The whole chain's wall time.
    """

    phi_deg: float
    s: float
    segments: int
    reduced_diagram: float
    whole_chain: float
    reduced_magnus: float
    relative_error: float
    truncation_error: float
    growth_error: float
    reduced_unstable: bool
    whole_unstable: bool
    near_boundary: bool
    resolved: bool
    magnus_steps: int
    magnus_error: float
    magnus_converged: bool
    seconds: float

    @classmethod
    def compared(cls, point: tuple, reduced: float, record: dict, epsilon: float) -> SpotPoint:
        """Compare the reduced diagram's value with the whole chain's record.

        Parameters
        ----------
        point : tuple
            (Phi, s, N, near_boundary, resolved).
        reduced : float
            The reduced diagram's max|mu|.
        record : dict
            The whole chain's stored value (spot_checks.unreduced_point).
        epsilon : float
            Eq. (43)'s threshold.

        Returns
        -------
        SpotPoint
        """
        phi, s, n, near, resolved = point
        whole = record["max_multiplier"]
        return cls(
            phi_deg=phi,
            s=s,
            segments=n,
            reduced_diagram=reduced,
            whole_chain=whole,
            reduced_magnus=record["reduced_magnus"],
            relative_error=relative_difference(reduced, whole),
            truncation_error=relative_difference(record["reduced_magnus"], whole),
            growth_error=abs(math.log(reduced) - math.log(whole)) / max(math.log(whole), epsilon),
            reduced_unstable=bool(reduced > 1.0 + epsilon),
            whole_unstable=bool(whole > 1.0 + epsilon),
            near_boundary=near,
            resolved=resolved,
            magnus_steps=record["magnus_steps"],
            magnus_error=record["magnus_error"],
            magnus_converged=record["magnus_converged"],
            seconds=record["seconds"],
        )

    @property
    def verdicts_agree(self) -> bool:
        """Whether the reduced and the whole chain's verdicts agree."""
        return self.reduced_unstable == self.whole_unstable


@dataclass(frozen=True)
class SpotErrors:
    """The errors of a set of :class:`SpotPoint` (None where the set is empty).

    Attributes
    ----------
    points : int
    max_relative_error, median_relative_error, max_truncation_error, max_growth_error : float
        Of the points' errors.
    over_tolerance : int
        Points whose relative error exceeds TRUNCATION_TOLERANCE.
    """

    points: int
    max_relative_error: float | None
    median_relative_error: float | None
    max_truncation_error: float | None
    max_growth_error: float | None
    over_tolerance: int

    @classmethod
    def of(cls, points: list[SpotPoint]) -> SpotErrors:
        """The errors of ``points`` (a list of SpotPoint)."""
        if not points:
            return cls(0, None, None, None, None, 0)
        relative = [p.relative_error for p in points]
        return cls(
            points=len(points),
            max_relative_error=max(relative),
            median_relative_error=float(np.median(relative)),
            max_truncation_error=max(p.truncation_error for p in points),
            max_growth_error=max(p.growth_error for p in points),
            over_tolerance=sum(e > TRUNCATION_TOLERANCE for e in relative),
        )


@dataclass(frozen=True)
class SpotSummary:
    """The spot checks of one N.

    Attributes
    ----------
    errors : SpotErrors
        Of every point.
    resolved : SpotErrors
        Of the points the chain diagram marks resolved (mjcf.diagrams.ladder.resolved_points),
        where max|mu| is a converged number and its relative error a meaningful measure.
    verdicts_agree : int
        Points where the reduced and the whole chain's verdicts agree.
    near_boundary, near_boundary_agree : int
        Points within one cell of a boundary, and those of them that agree.
    unconverged_magnus : int
        Points whose whole-chain Magnus estimate did not reach the tolerance.
    """

    errors: SpotErrors
    resolved: SpotErrors
    verdicts_agree: int
    near_boundary: int
    near_boundary_agree: int
    unconverged_magnus: int

    @classmethod
    def of(cls, points: list[SpotPoint]) -> SpotSummary:
        """The summary of one N's ``points`` (a list of SpotPoint)."""
        near = [p for p in points if p.near_boundary]
        return cls(
            errors=SpotErrors.of(points),
            resolved=SpotErrors.of([p for p in points if p.resolved]),
            verdicts_agree=sum(p.verdicts_agree for p in points),
            near_boundary=len(near),
            near_boundary_agree=sum(p.verdicts_agree for p in near),
            unconverged_magnus=sum(not p.magnus_converged for p in points),
        )

    @property
    def points(self) -> int:
        """How many points were checked."""
        return self.errors.points


@dataclass(frozen=True)
class SteppedCheck:
    """MuJoCo's time-stepped map at one point of the first N, against the continuous map.

    Attributes
    ----------
    phi_deg, s : float
    segments : int
    h_omega_max : list of float
        The steps (chain_points.STEP_LADDER).
    stepped : list of float
        max|mu| of the time-stepped map at each step.
    stepped_limit : float
        Their Richardson limit in h.
    order, order_observed : float
        The order used and whether it was observed (modal.solvers.extrapolation.richardson).
    continuous : float
        max|mu| of the continuous-time map.
    stepped_limit_error : float
        |stepped_limit - continuous| / continuous.
    reduced_diagram : float
        The reduced diagram's max|mu|.
    rollout_growth, rollout_uncertainty : float
        The restarted rollouts' growth per period and its uncertainty.
    stepped_growth : float
        ln max|mu| of the time-stepped map at the largest step (the rollouts' step).
    """

    phi_deg: float
    s: float
    segments: int
    h_omega_max: list[float]
    stepped: list[float]
    stepped_limit: float
    order: float
    order_observed: bool
    continuous: float
    stepped_limit_error: float
    reduced_diagram: float
    rollout_growth: float
    rollout_uncertainty: float
    stepped_growth: float


@dataclass(frozen=True)
class SpotChecks:
    """The spot checks of one Theta.

    Attributes
    ----------
    points : list of SpotPoint
        Every checked point at every N.
    by_segments : dict of int to SpotSummary
    stepped : list of SteppedCheck
        Empty in a fluid.
    """

    points: list[SpotPoint]
    by_segments: dict[int, SpotSummary]
    stepped: list[SteppedCheck]
