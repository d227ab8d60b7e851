"""Batched rollouts of the driven chain through ``mujoco.rollout``, with divergence detection.

A diverged rollout must never return a number. MuJoCo's own signals are not enough:
``mujoco.rollout`` resets each batch item's MjData, so the per-data warning counters read
zero afterwards, and with auto-reset disabled a blown-up state can freeze at a finite
value (3.8e11 measured) instead of becoming NaN. So every chunk of steps is checked per
item and per step, independently of threads:

* every state finite, every elastic hinge angle within +-pi (beyond, the wing has folded
  over and no linear or physical result is left), every velocity below MAX_SPEED;
* no MuJoCo warning arrived during the chunk (mjcf.chain.messages counts them globally).

The first failure raises :class:`SimulationDiverged` naming N, h, the time and the cause.
"""

from __future__ import annotations

import math
import os

import mujoco
import numpy as np
from flapwing.modal.definition.errors import SimulationDiverged
from mujoco import rollout

from . import messages
from .motion import PrescribedMotion, state_slices

CONTROL_FIELDS = mujoco.mjtState.mjSTATE_QFRC_APPLIED.value
MAX_HINGE_ANGLE = math.pi
MAX_SPEED = 1e8  # rad per unit tau; MuJoCo flags 1e10 as "huge"
CHUNK_STEPS = 256  # steps per rollout call: the per-step states of a chunk are held

__all__ = ["SimulationDiverged", "run_rollouts", "rollout_datas"]


def rollout_datas(model: mujoco.MjModel, threads: int | None = None) -> list[mujoco.MjData]:
    """One MjData per rollout thread: all cores, or FLAPWING_ROLLOUT_THREADS (sweep workers: 1).

    Parameters
    ----------
    model : mujoco.MjModel
    threads : int, optional
        How many; default FLAPWING_ROLLOUT_THREADS if set, else the CPU count.

    Returns
    -------
    list of mujoco.MjData
    """
    threads = threads or int(os.environ.get("FLAPWING_ROLLOUT_THREADS", 0)) or os.cpu_count() or 1
    return [mujoco.MjData(model) for _ in range(threads)]


def _first_bad_step(states: np.ndarray, qpos: slice, qvel: slice, elastic: np.ndarray):
    """(item, step, reason) of the first bad state of a chunk (batch, steps, nstate), or None."""
    positions = states[:, :, qpos][:, :, elastic]
    velocities = states[:, :, qvel]
    finite = np.isfinite(states).all(axis=2)
    bad = ~finite | (np.abs(np.nan_to_num(positions, nan=np.inf)) > MAX_HINGE_ANGLE).any(axis=2)
    bad |= (np.abs(np.nan_to_num(velocities, nan=np.inf)) > MAX_SPEED).any(axis=2)
    if not bad.any():
        return None
    steps = np.where(bad.any(axis=1), bad.argmax(axis=1), states.shape[1])
    item = int(np.argmin(steps))
    step = int(steps[item])
    if not finite[item, step]:
        reason = "non-finite state"
    elif np.abs(positions[item, step]).max() > MAX_HINGE_ANGLE:
        reason = f"elastic hinge angle {np.abs(positions[item, step]).max():.3g} rad beyond +-pi"
    else:
        reason = f"speed {np.abs(velocities[item, step]).max():.3g} beyond {MAX_SPEED:g}"
    return item, step, reason


def run_rollouts(
    motion: PrescribedMotion,
    initial_states: np.ndarray,
    periods: int,
    homogenised: bool = True,
    record_every: int | None = None,
    chunk_steps: int = CHUNK_STEPS,
    forces: np.ndarray | None = None,
) -> np.ndarray:
    """States (batch, records, nstate) every ``record_every`` steps (default: each period end).

    The rollout advances in chunks, each continuing from the last state of the one before,
    so memory holds only one chunk and the recorded samples (module docstring for the
    divergence checks).

    Parameters
    ----------
    motion : PrescribedMotion
        The chain, its step and the drive.
    initial_states : ndarray, shape (batch, nstate) or (nstate,)
        FULLPHYSICS states at t = 0 (``PrescribedMotion.initial_state``).
    periods : int
        Flap periods to run.
    homogenised : bool, optional
        Apply the full inverse-dynamics force (default) or the drive part only
        (``PrescribedMotion.one_period_forces``).
    record_every : int, optional
        Steps between records; default one flap period.
    chunk_steps : int, optional
        Steps per ``mujoco.rollout`` call (default 256).
    forces : ndarray, shape (steps_per_period, nv), optional
        ``motion.one_period_forces(homogenised)``, when the caller already has it (a run
        continued in blocks of periods computes it once).

    Returns
    -------
    ndarray, shape (batch, records, nstate)
        The state after every ``record_every`` steps (the initial state is not included).

    Raises
    ------
    SimulationDiverged
        At the first bad state or MuJoCo warning.
    """
    record_every = record_every or motion.steps_per_period
    forces = motion.one_period_forces(homogenised) if forces is None else forces
    current = np.array(np.atleast_2d(initial_states), dtype=float)
    total = periods * motion.steps_per_period
    return _advance(motion, current, forces, total, record_every, chunk_steps)


def _advance(motion, current, forces, total: int, record_every: int, chunk_steps: int):
    """The chunked rollout loop of :func:`run_rollouts`: ``total`` steps from ``current``."""
    model = motion.chain.model
    per_period = motion.steps_per_period
    datas = rollout_datas(model)
    qpos, qvel = state_slices(model)
    records = []
    step = 0
    while step < total:
        length = min(chunk_steps, total - step, record_every - step % record_every)
        indices = (step + np.arange(length)) % per_period
        mark = messages.warning_count()
        states, _ = rollout.rollout(
            model, datas, current, forces[indices][None], control_spec=CONTROL_FIELDS
        )
        _check_chunk(motion, states, qpos, qvel, step, messages.warnings_since(mark))
        current = states[:, -1]
        step += length
        if step % record_every == 0:
            records.append(current.copy())
    return np.stack(records, axis=1)


def _check_chunk(motion: PrescribedMotion, states, qpos, qvel, first_step: int, warnings) -> None:
    found = _first_bad_step(states, qpos, qvel, motion.chain.elastic_dofs)
    if found is None and not warnings:
        return
    chain, h = motion.chain, motion.timestep
    if found is None:
        where, cause = f"in steps {first_step}..{first_step + states.shape[1]}", "MuJoCo warning"
    else:
        item, offset, cause = found
        time = (first_step + offset + 1) * h
        where = f"at t = {time:.4g} (flap period {time / (2.0 * math.pi):.2f}), rollout {item}"
    detail = f"; MuJoCo: {warnings[0]}" if warnings else ""
    raise SimulationDiverged(
        f"the MuJoCo chain diverged {where} with N = {chain.layout.segments}, "
        f"h = {h:.3g}: {cause}{detail}"
    )
