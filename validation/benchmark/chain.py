"""``flapwing benchmark --part mujoco``: the chain's monodromy and rollout costs, same run.

The results are typed records: per N a :class:`ChainCost` (the continuous-time map's
:class:`ContinuousMapCost`, and at the smaller N MuJoCo's time-stepped map's
:class:`SteppedMapCost` and the rollouts' :class:`RolloutCost`), all in a
:class:`MujocoBenchmark`, serialised by modal.results.to_json.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from flapwing.modal.definition.conditions import REFERENCE_POINT, FlightCondition
from flapwing.modal.definition.wing import baseline
from flapwing.modal.provenance import provenance
from flapwing.modal.results import write_json_atomic


@dataclass(frozen=True)
class ContinuousMapCost:
    """The continuous-time map of one chain (mj_inverse derivatives and Magnus).

    Attributes
    ----------
    seconds : float
        Wall time of identification and integration.
    identify_seconds : float
        Of which the identification.
    max_multiplier : float
    magnus_relative_error : float
        The Magnus steps' own relative error estimate.
    magnus_steps : int
    """

    seconds: float
    identify_seconds: float
    max_multiplier: float
    magnus_relative_error: float
    magnus_steps: int


@dataclass(frozen=True)
class SteppedMapCost:
    """MuJoCo's time-stepped map by central differences of whole-period rollouts.

    Attributes
    ----------
    seconds : float
    rollouts : int
        One-period rollouts it took (8 N: two per degree of freedom and sign).
    steps_per_period : int
    timestep : float
        MuJoCo's step, s.
    max_multiplier : float
    """

    seconds: float
    rollouts: int
    steps_per_period: int
    timestep: float
    max_multiplier: float


@dataclass(frozen=True)
class RolloutCost:
    """A batch of one-period rollouts: a Python loop of mj_step against mujoco.rollout.

    Attributes
    ----------
    batch : int
        Rollouts in the batch.
    loop_sample : int
        Rollouts the Python loop actually ran (its time is scaled to ``batch``).
    python_loop_seconds : float
    mujoco_rollout_seconds : float
        mujoco.rollout on all cores.
    speedup : float
        python_loop_seconds / mujoco_rollout_seconds.
    """

    batch: int
    loop_sample: int
    python_loop_seconds: float
    mujoco_rollout_seconds: float
    speedup: float


@dataclass(frozen=True)
class ChainCost:
    """The costs of one chain of N segments.

    Attributes
    ----------
    segments : int
    nv : int
        MuJoCo's degrees of freedom.
    continuous : ContinuousMapCost
    stepped : SteppedMapCost or None
        None at a ``continuous_only`` N.
    rollouts : RolloutCost or None
        Likewise.
    load_average_after : list of float
        os.getloadavg() after this N.
    """

    segments: int
    nv: int
    continuous: ContinuousMapCost
    stepped: SteppedMapCost | None
    rollouts: RolloutCost | None
    load_average_after: list[float]


@dataclass(frozen=True)
class MujocoBenchmark:
    """The whole MuJoCo benchmark.

    Attributes
    ----------
    cpus : int
    load_average_at_start : list of float
    condition : str
        The point and kinematics every N is run at.
    cases : list of ChainCost
    """

    cpus: int
    load_average_at_start: list[float]
    condition: str
    cases: list[ChainCost]


def _continuous_cost(chain, condition, kinematics) -> ContinuousMapCost:
    from flapwing.mjcf.linear.continuous import continuous_monodromy

    started = time.perf_counter()
    continuous = continuous_monodromy(chain, condition, kinematics)
    return ContinuousMapCost(
        seconds=time.perf_counter() - started,
        identify_seconds=continuous.extra["identify_seconds"],
        max_multiplier=continuous.max_multiplier,
        magnus_relative_error=continuous.extra["magnus_relative_error"],
        magnus_steps=continuous.extra["magnus_steps"],
    )


def _stepped_cost(motion) -> SteppedMapCost:
    from flapwing.mjcf.linear.stepped import linearized_monodromy

    started = time.perf_counter()
    result = linearized_monodromy(motion)
    return SteppedMapCost(
        seconds=time.perf_counter() - started,
        rollouts=8 * motion.chain.layout.segments,
        steps_per_period=motion.steps_per_period,
        timestep=motion.timestep,
        max_multiplier=result.max_multiplier,
    )


def _rollout_cost(motion, batch: int, loop_sample: int) -> RolloutCost:
    import mujoco
    from flapwing.mjcf.chain.rollouts import run_rollouts

    model, forces, start = motion.chain.model, motion.one_period_forces(), motion.initial_state()
    data = mujoco.MjData(model)
    started = time.perf_counter()
    for _ in range(loop_sample):
        mujoco.mj_setState(model, data, start, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        for k in range(motion.steps_per_period):
            data.qfrc_applied[:] = forces[k]
            mujoco.mj_step(model, data)
    loop_seconds = (time.perf_counter() - started) * batch / loop_sample
    started = time.perf_counter()
    run_rollouts(motion, np.repeat(start[None], batch, axis=0), periods=1)
    rollout_seconds = time.perf_counter() - started
    return RolloutCost(
        batch, loop_sample, loop_seconds, rollout_seconds, loop_seconds / rollout_seconds
    )


def run_mujoco_benchmark(
    segments=(20, 40),
    batch: int = 64,
    loop_sample: int = 2,
    out: Path | None = None,
    continuous_only=(80,),
    progress=None,
) -> MujocoBenchmark:
    """Cost of one linearised monodromy and of 64 one-period rollouts (Python loop, mujoco.rollout).

    Two monodromies per N: MuJoCo's time-stepped map by central differences of whole-period
    rollouts, and the continuous-time map (mj_inverse derivatives + Magnus, 128 + 64 steps).
    At the ``continuous_only`` N the time-stepped map (~16x the N = 40 cost) is not run.

    The Python loop (mj_step per step, qfrc_applied set per step) is timed on ``loop_sample``
    rollouts and scaled to ``batch``; mujoco.rollout runs the whole batch on all cores.

    Parameters
    ----------
    segments : tuple of int
        Chain segment counts N with both maps and the rollouts timed.
    batch : int
        Rollouts of the batch (mujoco.rollout) and of the scaled Python loop.
    loop_sample : int
        Rollouts actually run by the Python loop.
    out : Path, optional
        The JSON report (atomic).
    continuous_only : tuple of int
        N with only the continuous-time map.
    progress : callable, optional
        ``progress(message)`` before each part.

    Returns
    -------
    MujocoBenchmark
        The report (also written to ``out``).
    """
    from flapwing.mjcf.chain.model import build_chain
    from flapwing.mjcf.chain.motion import PrescribedMotion

    condition = FlightCondition(*REFERENCE_POINT)
    wing = baseline(cg_offset=0.0, centroid_offset=0.0)
    progress = progress or (lambda _message: None)
    load_at_start = list(os.getloadavg())
    cases = []
    for count in (*segments, *continuous_only):
        stepped = count not in continuous_only
        parts = "time-stepped and continuous-time maps, rollouts" if stepped else "continuous map"
        progress(f"MuJoCo N = {count}: {parts}")
        chain = build_chain(wing, count, condition.cantilever_frequency_ratio)
        motion = PrescribedMotion(chain, condition, wing.kinematics) if stepped else None
        cases.append(
            ChainCost(
                segments=count,
                nv=chain.model.nv,
                stepped=_stepped_cost(motion) if stepped else None,
                continuous=_continuous_cost(chain, condition, wing.kinematics),
                rollouts=_rollout_cost(motion, batch, loop_sample) if stepped else None,
                load_average_after=list(os.getloadavg()),
            )
        )
    report = MujocoBenchmark(
        cpus=os.cpu_count(),
        load_average_at_start=load_at_start,
        condition="bending-lag, Phi = 180, s = 0.873, Theta = 0",
        cases=cases,
    )
    if out is not None:
        write_json_atomic(out, {"benchmark": report, "provenance": provenance()})
    return report
