"""Spot checks of the reduced chain diagrams against the whole chain, as resumable work items.

A chain diagram (mjcf/diagrams/ladder.py) holds at each mesh point the max|mu| of the
chain reduced onto its lowest modes and static corrections (mjcf/linear/reduced.py), integrated
by the fast sweep kernel. Here, on a random sample of the mesh (s > 0: a chain needs
stiffness; on an adaptive mesh, of its computed points), the same chain is run unreduced:

* the continuous-time map of the whole chain: mjcf.linear.continuous.identify and
  modal.beam.frame_form.magnus_monodromy, the ``continuous`` estimator's map, with its Magnus
  steps doubled from 128 until the order-4 Richardson estimate |mu_h - mu_2h| / 15 is below
  MAGNUS_TOLERANCE relative (at most MAX_MAGNUS_STEPS); the reduced system is integrated
  with the same steps, so their difference is the truncation alone;
* MuJoCo's time-stepped map at the three steps of chain_points.STEP_LADDER (extrapolated
  in h; first order under feathering, docs/derivations/lag_kinematics.md) and the restarted
  rollouts, at a few points of the first N.

In a fluid (mjcf.diagrams.air) the whole chain is its continuous-time map in the fluid
(mjcf.air.continuous: structure and added mass identified, drag and lift tabulated at the Magnus
nodes), the Magnus steps doubled to the same tolerance, and the reduced one its diagram column
(mjcf.air.reduced) at those steps; MuJoCo's time-stepped map and the rollouts are not run.

The first N checks the first ``count`` points of one seeded permutation of the mesh; the
larger N (whose whole chains cost 10x and 70x more) check subsets of it chosen to be
informative: unstable points of resolved growth and stable points, alternately, in sample
order (:func:`informative_points`), and at the second N also ``deep`` points of unresolved
growth; the time-stepped map and the rollouts run at the first of those. Every value is a work
item of validation/runs/sweep.py whose key ends with a digest of what decides it (wing, Theta, the
reduction, the Magnus rule), so a rerun computes only what is missing, locally or on Dask.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from flapwing.mjcf.air.continuous import CirculatoryProbe, air_period_map, identify_air
from flapwing.mjcf.air.reduced import air_chain_basis, air_column
from flapwing.mjcf.chain.fluid import ChainFluid
from flapwing.mjcf.chain.model import BEND_TWIST, build_chain
from flapwing.mjcf.diagrams.ladder import resolved_points
from flapwing.mjcf.estimators import estimator_rules
from flapwing.mjcf.linear.continuous import identify, refined_magnus
from flapwing.mjcf.linear.reduced import (
    RETAINED_MODES,
    RITZ_TOLERANCE,
    WHOLE_CHAIN_FRACTION,
    modes_from_system,
)
from flapwing.modal.beam.frame_form import DEFAULT_MAGNUS_STEPS, magnus_monodromy
from flapwing.modal.definition.conditions import INSTABILITY_EPSILON, FlightCondition
from flapwing.modal.definition.wing import WingDefinition
from flapwing.modal.solvers.extrapolation import richardson
from flapwing.modal.solvers.resolution import RESOLVED_MAX_MULTIPLIER
from flapwing.validation.crosscheck.chain_points import STEP_LADDER, chain_multiplier, rollout_fit
from flapwing.validation.paper.spot_records import (
    SpotChecks,
    SpotPoint,
    SpotSummary,
    SteppedCheck,
    relative_difference,
)
from flapwing.validation.runs.sweep import WorkItem, key_digest, stored_value

# The reference must be well inside the 1e-3 truncation target: a hundredth of it.
MAGNUS_TOLERANCE = 1e-5
# 1024 left the deepest N = 20 points (max|mu| ~ 1e100..1e160) at 2e-5..9e-5; 4096 steps cost
# 2.4 s there (about a minute for the one deep point at N = 40; resolved points stop by 512)
MAX_MAGNUS_STEPS = 4096
# Deep points for the second N are taken up to this first-N max|mu|: the whole chain grows
# faster with N (at Phi = 154.5 deg, s = 1/30, Theta = 120 deg 1e145 at N = 20, beyond 1e308 at
# N = 40, where its one-period map overflows float64)
DEEP_CEILING = 1e50
DEFAULT_SEED = 20260612
STEPPED_FALLBACK_ORDER = 1.0  # MuJoCo's map converges at first order in h under feathering


def _max_modulus(matrix: np.ndarray) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(matrix))))


def unreduced_point(
    wing: WingDefinition,
    flap_stroke_deg: float,
    ratio: float,
    feather_stroke_deg: float,
    segments: int,
    fluid: ChainFluid | None = None,
) -> dict:
    """max|mu| of the whole chain in continuous time, and of its reduction, at one point.

    Parameters
    ----------
    wing : WingDefinition
        The chain's wing (undamped).
    flap_stroke_deg, ratio, feather_stroke_deg : float
        Phi (deg), s > 0 and Theta (deg).
    segments : int
        N.
    fluid : ChainFluid, optional
        The medium (module docstring); default vacuum.

    Returns
    -------
    dict
        ``max_multiplier`` (whole chain), ``reduced_magnus`` (the reduced system, same
        Magnus steps), ``reduced_size``, ``magnus_steps``, ``magnus_error`` (relative
        Richardson estimate), ``magnus_converged`` (below MAGNUS_TOLERANCE) and
        ``seconds``.
    """
    if fluid is not None:
        return _unreduced_point_in_fluid(
            wing, flap_stroke_deg, ratio, feather_stroke_deg, segments, fluid
        )
    started = time.perf_counter()
    chain = build_chain(wing, segments, ratio)
    system = identify(chain)
    reduced = modes_from_system(system, segments, chain.layout.hinge_order).reduced(
        RETAINED_MODES, RITZ_TOLERANCE
    )
    condition = FlightCondition(flap_stroke_deg, ratio, feather_stroke_deg)
    kinematics = wing.kinematics
    monodromy, steps, error = refined_magnus(
        system,
        condition,
        kinematics,
        DEFAULT_MAGNUS_STEPS,
        MAGNUS_TOLERANCE,
        MAX_MAGNUS_STEPS,
        credit=15.0,
    )
    value = _max_modulus(monodromy)
    reduced_value = _max_modulus(magnus_monodromy(reduced, condition, kinematics, steps))
    return {
        "max_multiplier": value,
        "reduced_magnus": reduced_value,
        "reduced_size": int(reduced.mass.shape[0]),
        "magnus_steps": steps,
        "magnus_error": error,
        "magnus_converged": bool(error <= MAGNUS_TOLERANCE),
        "seconds": time.perf_counter() - started,
    }


def _unreduced_point_in_fluid(wing, flap_stroke_deg, ratio, feather_stroke_deg, segments, fluid):
    """:func:`unreduced_point` in a fluid (module docstring)."""
    started = time.perf_counter()
    chain = build_chain(wing, segments, ratio, fluid=fluid)
    linearisation, probe = identify_air(chain), CirculatoryProbe(chain)
    condition = FlightCondition(flap_stroke_deg, ratio, feather_stroke_deg)
    kinematics = wing.kinematics

    def whole(steps):
        return _max_modulus(
            air_period_map(chain, probe, linearisation, condition, kinematics, steps)
        )

    steps = DEFAULT_MAGNUS_STEPS
    coarse = whole(steps // 2)
    while True:
        value = whole(steps)
        error = abs(value - coarse) / 15.0 / value
        if error <= MAGNUS_TOLERANCE or 2 * steps > MAX_MAGNUS_STEPS:
            break
        steps, coarse = 2 * steps, value
    basis = _air_basis(wing, segments, fluid)
    column = air_column(
        basis,
        CirculatoryProbe(basis.chain),
        flap_stroke_deg,
        feather_stroke_deg,
        kinematics,
        steps,
    )
    return {
        "max_multiplier": value,
        "reduced_magnus": column.max_multiplier(ratio),
        "reduced_size": int(basis.basis.shape[1]),
        "magnus_steps": steps,
        "magnus_error": error,
        "magnus_converged": bool(error <= MAGNUS_TOLERANCE),
        "seconds": time.perf_counter() - started,
    }


@lru_cache(maxsize=4)
def _air_basis(wing: WingDefinition, segments: int, fluid: ChainFluid):
    """The diagram's basis in a fluid (mjcf.air.reduced), once per process and N."""
    return air_chain_basis(wing, segments, fluid)


@dataclass(frozen=True)
class SpotPlan:
    """How many spot checks of each kind, per Theta.

    Attributes
    ----------
    counts : tuple of int
        Points checked at each N of the ladder (non-increasing: nested subsets; after the
        first N, :func:`informative_points` of the first N's sample).
    stepped : int
        Of the informative points, those also run through MuJoCo's time-stepped map and
        rollouts at the first N.
    seed : int
        Of the sample's permutation.
    deep : int
        Points of unresolved growth (RESOLVED_MAX_MULTIPLIER < max|mu| <= DEEP_CEILING at the
        first N) also checked at the second N, in sample order: there the truncation is
        measured, not controlled (a whole chain of N = 40 takes about a minute to 4096 Magnus
        steps).
    """

    counts: tuple = (100, 10, 2)
    stepped: int = 2
    seed: int = DEFAULT_SEED
    deep: int = 1


def sample_points(
    ratios: np.ndarray, strokes: np.ndarray, count: int, seed: int, computed=None
) -> list:
    """``count`` mesh points (row, column), s > 0, in a seeded random order.

    Parameters
    ----------
    ratios, strokes : ndarray
        The mesh rows (s) and columns (Phi).
    count : int
        At most the number of points with s > 0 (and computed); fewer are returned when
        fewer are there.
    seed : int
    computed : ndarray of bool, optional
        The points that have values (an adaptive chain mesh, mjcf/diagrams/adaptive.py): the
        others are passed over, keeping the permutation's order; default every point.

    Returns
    -------
    list of (int, int)
        The first ``count`` of one permutation, so smaller counts are prefixes.
    """
    rows = np.nonzero(np.asarray(ratios) > 0.0)[0]
    flat = np.random.default_rng(seed).permutation(rows.size * len(strokes))
    chosen_rows, chosen_columns = rows[flat // len(strokes)], flat % len(strokes)
    if computed is not None:
        kept = np.asarray(computed, dtype=bool)[chosen_rows, chosen_columns]
        chosen_rows, chosen_columns = chosen_rows[kept], chosen_columns[kept]
    return [(int(r), int(c)) for r, c in zip(chosen_rows[:count], chosen_columns[:count])]


def digest(
    wing: WingDefinition,
    feather_stroke_deg: float,
    fluid: ChainFluid | None = None,
    estimators: bool = False,
) -> str:
    """Ten hex digits of everything a spot value depends on besides the point and N.

    Parameters
    ----------
    wing : WingDefinition
    feather_stroke_deg : float
        Theta, deg.
    fluid : ChainFluid, optional
        The medium (vacuum when None: the vacuum digest is unchanged).
    estimators : bool, optional
        Include the MuJoCo estimators' rules (mjcf.estimators.estimator_rules): the keys of
        the time-stepped and rollout values, which those rules decide.
    """
    decided_by = {
        "wing": json.loads(json.dumps(wing.describe(), default=float)),
        "theta": float(feather_stroke_deg),
        "reduction": [RETAINED_MODES, RITZ_TOLERANCE, WHOLE_CHAIN_FRACTION],
        "magnus": [DEFAULT_MAGNUS_STEPS, MAGNUS_TOLERANCE, MAX_MAGNUS_STEPS],
    }
    if fluid is not None:
        decided_by["fluid"] = json.loads(json.dumps(fluid.describe(), default=float))
    if estimators:
        decided_by["estimators"] = estimator_rules()
    return key_digest(decided_by)


def spot_key(kind: str, theta: float, phi: float, ratio: float, segments: int, tag: str) -> str:
    """The store key of one spot value, e.g. ``spot/Theta120/Phi150/s0.85/N20/continuous#...``.

    Parameters
    ----------
    kind : str
        ``continuous``, ``stepped-h<h omega_max>`` or ``rollout``.
    theta, phi, ratio : float
        Theta, Phi (deg) and s.
    segments : int
        N.
    tag : str
        :func:`digest`.
    """
    return f"spot/Theta{theta:g}/Phi{phi:.10g}/s{ratio:.10g}/N{segments}/{kind}#{tag}"


def informative_points(sample: list, values: np.ndarray, epsilon: float, count: int) -> list:
    """Alternately unstable (max|mu| <= 100) and stable points of a sample, in its order.

    Parameters
    ----------
    sample : list of (int, int)
        In sample order.
    values : ndarray
        The first N's reduced max|mu| on the mesh.
    epsilon : float
        Eq. (43)'s threshold.
    count : int

    Returns
    -------
    list of (int, int)
        Taken in sample order, unstable first, so smaller counts are prefixes; the bound
        keeps MuJoCo's finite differences of whole-period rollouts linear and the values
        resolved (RESOLVED_MAX_MULTIPLIER).
    """
    unstable = [p for p in sample if 1.0 + epsilon < values[p] <= RESOLVED_MAX_MULTIPLIER]
    stable = [p for p in sample if values[p] <= 1.0 + epsilon]
    chosen = []
    for pair in zip(unstable, stable):
        chosen.extend(pair)
    chosen += [p for p in unstable + stable if p not in chosen]
    return chosen[:count]


def _computed(first_values) -> np.ndarray:
    """The points with values: NaN marks a filled point of an adaptive chain mesh."""
    return ~np.isnan(np.asarray(first_values, dtype=float))


def checked_points(strokes: np.ndarray, ratios: np.ndarray, plan: SpotPlan, first_values) -> list:
    """The points checked at each N of the ladder (module docstring).

    Parameters
    ----------
    strokes, ratios : ndarray
        The mesh.
    plan : SpotPlan
    first_values : ndarray
        The first N's reduced max|mu| on the mesh (NaN at the filled points of an adaptive
        mesh, which are not checked).

    Returns
    -------
    list of list of (int, int)
        One list per count of ``plan.counts``.
    """
    if not plan.counts:
        return []
    sample = sample_points(ratios, strokes, plan.counts[0], plan.seed, _computed(first_values))
    chosen = [sample] + [
        informative_points(sample, first_values, INSTABILITY_EPSILON, count)
        for count in plan.counts[1:]
    ]
    if len(chosen) > 1:
        deep = [p for p in sample if RESOLVED_MAX_MULTIPLIER < first_values[p] <= DEEP_CEILING]
        chosen[1] = chosen[1] + deep[: plan.deep]
    return chosen


def time_stepped_points(
    strokes: np.ndarray, ratios: np.ndarray, plan: SpotPlan, first_values
) -> list:
    """The points run through MuJoCo's time-stepped map and the rollouts.

    Parameters
    ----------
    strokes, ratios : ndarray
    plan : SpotPlan
    first_values : ndarray
        The first N's reduced max|mu| on the mesh (NaN at the filled points of an adaptive
        mesh, which are not checked).

    Returns
    -------
    list of (int, int)
    """
    count = plan.counts[0] if plan.counts else 0
    sample = sample_points(ratios, strokes, count, plan.seed, _computed(first_values))
    return informative_points(sample, first_values, INSTABILITY_EPSILON, plan.stepped)


def spot_items(
    wing: WingDefinition,
    theta: float,
    strokes: np.ndarray,
    ratios: np.ndarray,
    segments: tuple,
    plan: SpotPlan,
    first_values: np.ndarray,
    fluid: ChainFluid | None = None,
) -> list[WorkItem]:
    """The work items of one Theta's spot checks.

    Parameters
    ----------
    wing : WingDefinition
        The chain's wing (undamped).
    theta : float
        Theta, deg.
    strokes, ratios : ndarray
        The mesh.
    segments : tuple of int
        The N ladder; ``plan.counts[k]`` points at ``segments[k]``.
    plan : SpotPlan
    first_values : ndarray
        The reduced max|mu| at segments[0] on the mesh (to choose the stepped points).
    fluid : ChainFluid, optional
        The medium; in a fluid no time-stepped or rollout items (module docstring).

    Returns
    -------
    list of WorkItem
    """
    tag, stepped_tag = digest(wing, theta, fluid), digest(wing, theta, estimators=True)
    medium = {} if fluid is None else {"fluid": fluid}
    items = []
    for points, n in zip(checked_points(strokes, ratios, plan, first_values), segments):
        for row, column in points:
            point = _point(wing, strokes[column], ratios[row], theta, n)
            items.append(
                WorkItem(
                    spot_key("continuous", theta, *_place(point), n, tag),
                    unreduced_point,
                    keywords=point | medium,
                )
            )
    if fluid is not None:
        return items
    first = segments[0]
    for row, column in time_stepped_points(strokes, ratios, plan, first_values):
        point = _point(wing, strokes[column], ratios[row], theta, first) | {"zeta": 0.0}
        for h in STEP_LADDER:
            items.append(
                WorkItem(
                    spot_key(f"stepped-h{h:g}", theta, *_place(point), first, stepped_tag),
                    chain_multiplier,
                    keywords=point | {"hinge_order": BEND_TWIST, "h_omega_max": h},
                )
            )
        items.append(
            WorkItem(
                spot_key("rollout", theta, *_place(point), first, stepped_tag),
                rollout_fit,
                keywords=point,
            )
        )
    return items


def _point(wing, stroke, ratio, theta: float, segments: int) -> dict:
    """The keyword arguments that place a spot check: the chain's wing, condition and N."""
    return {
        "wing": wing,
        "flap_stroke_deg": float(stroke),
        "ratio": float(ratio),
        "feather_stroke_deg": theta,
        "segments": segments,
    }


def _place(point: dict) -> tuple[float, float]:
    """(Phi, s) of a spot check's keywords (its store key's place)."""
    return point["flap_stroke_deg"], point["ratio"]


def compare(
    results: dict,
    wing: WingDefinition,
    theta: float,
    diagrams: dict,
    plan: SpotPlan,
    epsilon: float = INSTABILITY_EPSILON,
    fluid: ChainFluid | None = None,
) -> SpotChecks:
    """The spot checks of one Theta against the reduced diagrams.

    Parameters
    ----------
    results : dict
        The sweep's records by key.
    wing : WingDefinition
    theta : float
    diagrams : dict of int to StabilityDiagram
        The reduced chain diagram per N (chain_N{N}.npz).
    plan : SpotPlan
    epsilon : float, optional
        Eq. (43)'s threshold.
    fluid : ChainFluid, optional
        The medium of the diagrams (``stepped`` is then empty).

    Returns
    -------
    SpotChecks
        Every checked point and N (at the filled points of an adaptive mesh, near a boundary
        of the ladder's verdict), per N their summary, and the time-stepped points.
    """
    from flapwing.modal.diagram import near_boundary

    tag, stepped_tag = digest(wing, theta, fluid), digest(wing, theta, estimators=True)
    segments = sorted(diagrams)
    any_diagram = diagrams[segments[0]]
    strokes, ratios = any_diagram.flap_strokes_deg, any_diagram.ratios
    first_values = diagrams[segments[0]].max_multiplier
    resolved = resolved_points([diagrams[n] for n in segments])  # as the chain diagram's
    points, by_segments = [], {}
    for checked, n in zip(checked_points(strokes, ratios, plan, first_values), segments):
        diagram = diagrams[n]
        near = near_boundary(_segment_verdicts(diagram))
        rows = []
        for row, column in checked:
            phi, s = float(strokes[column]), float(ratios[row])
            record = stored_value(results, spot_key("continuous", theta, phi, s, n, tag))
            reduced = float(diagram.max_multiplier[row, column])
            point = (phi, s, n, bool(near[row, column]), bool(resolved[row, column]))
            rows.append(SpotPoint.compared(point, reduced, record, epsilon))
        points += rows
        by_segments[n] = SpotSummary.of(rows)
    stepped = []
    first = segments[0]
    for row, column in [] if fluid else time_stepped_points(strokes, ratios, plan, first_values):
        phi, s = float(strokes[column]), float(ratios[row])
        reduced = float(diagrams[first].max_multiplier[row, column])
        stepped.append(_stepped_entry(results, (theta, phi, s, first), (tag, stepped_tag), reduced))
    return SpotChecks(points=points, by_segments=by_segments, stepped=stepped)


def _stepped_entry(results: dict, point: tuple, tags: tuple, reduced: float) -> SteppedCheck:
    """One time-stepped point of :func:`compare`: ``point`` is (Theta, Phi, s, N)."""
    theta, phi, s, first = point
    tag, stepped_tag = tags
    values = [
        stored_value(results, spot_key(f"stepped-h{h:g}", theta, phi, s, first, stepped_tag))
        for h in STEP_LADDER
    ]
    limit, order, observed = richardson(values, STEPPED_FALLBACK_ORDER)
    continuous = stored_value(results, spot_key("continuous", theta, phi, s, first, tag))
    rollout = stored_value(results, spot_key("rollout", theta, phi, s, first, stepped_tag))
    return SteppedCheck(
        phi_deg=phi,
        s=s,
        segments=first,
        h_omega_max=list(STEP_LADDER),
        stepped=values,
        stepped_limit=limit,
        order=order,
        order_observed=observed,
        continuous=continuous["max_multiplier"],
        stepped_limit_error=relative_difference(limit, continuous["max_multiplier"]),
        reduced_diagram=reduced,
        rollout_growth=rollout["growth_per_period"],
        rollout_uncertainty=rollout["uncertainty"],
        stepped_growth=math.log(values[0]),
    )


def _segment_verdicts(diagram) -> np.ndarray:
    """A per-N diagram's verdicts; at a filled point of an adaptive mesh, the ladder's."""
    if "computed" not in diagram.arrays:
        return diagram.unstable
    return np.where(diagram.arrays["computed"], diagram.unstable, diagram.arrays["ladder_unstable"])
