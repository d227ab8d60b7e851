"""``flapwing benchmark --part mujoco``: the chain's monodromy and rollout costs, same run."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
from flapwing.modal.definition.conditions import REFERENCE_POINT, FlightCondition
from flapwing.modal.definition.wing import baseline
from flapwing.modal.provenance import provenance
from flapwing.modal.results import write_json_atomic


def run_mujoco_benchmark(
    segments=(20, 40),
    batch: int = 64,
    loop_sample: int = 2,
    out: Path | None = None,
    continuous_only=(80,),
    progress=None,
) -> dict:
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
    dict
        The report (also written to ``out``).
    """
    import mujoco
    from flapwing.mjcf.chain.model import build_chain
    from flapwing.mjcf.chain.motion import PrescribedMotion
    from flapwing.mjcf.chain.rollouts import run_rollouts
    from flapwing.mjcf.linear.continuous import continuous_monodromy
    from flapwing.mjcf.linear.stepped import linearized_monodromy

    condition = FlightCondition(*REFERENCE_POINT)
    wing = baseline(cg_offset=0.0, centroid_offset=0.0)
    report = {
        "machine": {"cpus": os.cpu_count(), "load_average_at_start": list(os.getloadavg())},
        "condition": "bending-lag, Phi = 180, s = 0.873, Theta = 0",
        "cases": [],
    }
    progress = progress or (lambda _message: None)
    for count in segments:
        progress(f"MuJoCo N = {count}: time-stepped and continuous-time maps, rollouts")
        chain = build_chain(wing, count, condition.cantilever_frequency_ratio)
        motion = PrescribedMotion(chain, condition, wing.kinematics)
        forces = motion.one_period_forces()
        start = motion.initial_state()
        started = time.perf_counter()
        result = linearized_monodromy(motion)
        monodromy_seconds = time.perf_counter() - started
        started = time.perf_counter()
        continuous = continuous_monodromy(chain, condition, wing.kinematics)
        continuous_seconds = time.perf_counter() - started

        data = mujoco.MjData(chain.model)
        started = time.perf_counter()
        for _ in range(loop_sample):
            mujoco.mj_setState(chain.model, data, start, mujoco.mjtState.mjSTATE_FULLPHYSICS)
            for k in range(motion.steps_per_period):
                data.qfrc_applied[:] = forces[k]
                mujoco.mj_step(chain.model, data)
        loop_seconds = (time.perf_counter() - started) * batch / loop_sample
        started = time.perf_counter()
        run_rollouts(motion, np.repeat(start[None], batch, axis=0), periods=1)
        rollout_seconds = time.perf_counter() - started
        report["cases"].append(
            {
                "segments": count,
                "nv": chain.model.nv,
                "steps_per_period": motion.steps_per_period,
                "timestep": motion.timestep,
                "linearized_monodromy_seconds": monodromy_seconds,
                "linearized_rollouts": 8 * count,
                "max_multiplier": result.max_multiplier,
                "continuous_monodromy_seconds": continuous_seconds,
                "continuous_max_multiplier": continuous.max_multiplier,
                "continuous_magnus_relative_error": continuous.extra["magnus_relative_error"],
                "continuous_magnus_steps": continuous.extra["magnus_steps"],
                f"python_loop_{batch}_rollouts_seconds": loop_seconds,
                f"mujoco_rollout_{batch}_rollouts_seconds": rollout_seconds,
                "rollout_speedup": loop_seconds / rollout_seconds,
                "load_average_after": list(os.getloadavg()),
            }
        )
    for count in continuous_only:
        progress(f"MuJoCo N = {count}: continuous-time map")
        chain = build_chain(wing, count, condition.cantilever_frequency_ratio)
        started = time.perf_counter()
        continuous = continuous_monodromy(chain, condition, wing.kinematics)
        report["cases"].append(
            {
                "segments": count,
                "nv": chain.model.nv,
                "continuous_monodromy_seconds": time.perf_counter() - started,
                "continuous_max_multiplier": continuous.max_multiplier,
                "continuous_magnus_relative_error": continuous.extra["magnus_relative_error"],
                "continuous_identify_seconds": continuous.extra["identify_seconds"],
                "load_average_after": list(os.getloadavg()),
            }
        )
    if out is not None:
        write_json_atomic(out, {**report, "provenance": provenance()})
    return report
