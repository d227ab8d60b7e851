"""Growth rates of the MuJoCo chain: linearised monodromy and fitted rollouts (SPEC 2.3)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np
from mujoco import rollout

from .chain import ChainModel
from .calibration import block_frequencies, mass_matrix
from .motion import PrescribedMotion, state_slices

CONTROL_SPEC = mujoco.mjtState.mjSTATE_QFRC_APPLIED.value


class SimulationDiverged(RuntimeError):
    """A rollout produced NaN/inf or MuJoCo warnings: no growth rate is returned."""


def _datas(model, threads: int | None = None):
    import os

    return [mujoco.MjData(model) for _ in range(threads or os.cpu_count() or 1)]


def run_rollouts(motion: PrescribedMotion, initial_states: np.ndarray, periods: int, homogenised: bool = True,
                 record_every: int | None = None, chunk_steps: int = 1024) -> np.ndarray:
    """States (batch, records, nstate) every ``record_every`` steps (default: each period end).

    The rollout advances in chunks, each continuing from the last state of the one before,
    so memory holds only the recorded samples: a whole-period batch at N = 40 would be ~6 GB.
    Raises SimulationDiverged on non-finite states or MuJoCo acceleration warnings.
    """
    model = motion.chain.model
    per_period = motion.steps_per_period
    record_every = record_every or per_period
    forces = motion.one_period_forces(homogenised)
    datas = _datas(model)
    current = np.array(np.atleast_2d(initial_states), dtype=float)
    total = periods * per_period
    records = []
    step = 0
    while step < total:
        length = min(chunk_steps, total - step, record_every - step % record_every)
        indices = (step + np.arange(length)) % per_period
        states, _ = rollout.rollout(model, datas, current, forces[indices][None], control_spec=CONTROL_SPEC)
        current = states[:, -1]
        step += length
        if not np.all(np.isfinite(current)):
            raise SimulationDiverged(f"rollout produced non-finite states (N = {motion.chain.layout.segments}, "
                                     f"h = {motion.timestep:.3g}): the simulation diverged")
        if step % record_every == 0:
            records.append(current.copy())
    for data in datas:
        bad = data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number
        if bad:
            raise SimulationDiverged(f"MuJoCo reported {bad} bad accelerations (mjWARN_BADQACC)")
    return np.stack(records, axis=1)


@dataclass
class MujocoFloquet:
    """Multipliers of the chain's one-period map about the rigid trajectory."""

    multipliers: np.ndarray
    method: str
    segments: int
    timestep: float
    extra: dict = field(default_factory=dict)

    @property
    def max_multiplier(self) -> float:
        return float(np.max(np.abs(self.multipliers)))

    @property
    def growth_per_period(self) -> float:
        return math.log(self.max_multiplier)


def linearized_monodromy(motion: PrescribedMotion, delta: float = 1e-6) -> MujocoFloquet:
    """Central differences of whole-period homogenised rollouts, batched through mujoco.rollout.

    Each elastic position and velocity is perturbed by +-delta; the final elastic states give
    the columns of the 4N x 4N monodromy. The drive rows are left out: with the armature the
    drive does not respond to the wing, so the full map is block-triangular and its elastic
    block carries every elastic multiplier.
    """
    chain = motion.chain
    elastic = chain.elastic_dofs
    size = 2 * elastic.size
    base = motion.initial_state()
    qpos_slice, qvel_slice = state_slices(chain.model)
    initial = np.repeat(base[None], 2 * size, axis=0)
    for column in range(size):
        target = (qpos_slice.start if column < elastic.size else qvel_slice.start) + elastic[column % elastic.size]
        initial[2 * column, target] += delta
        initial[2 * column + 1, target] -= delta
    final = run_rollouts(motion, initial, periods=1)[:, -1]
    final_elastic = np.concatenate([final[:, qpos_slice][:, elastic], final[:, qvel_slice][:, elastic]], axis=1)
    monodromy = ((final_elastic[0::2] - final_elastic[1::2]) / (2.0 * delta)).T
    return MujocoFloquet(np.linalg.eigvals(monodromy), "linearized", chain.layout.segments, motion.timestep,
                         {"monodromy": monodromy, "delta": delta})


def first_bending_shape(chain: ChainModel, amplitude: float) -> np.ndarray:
    """Elastic qpos of the chain's first nonrotating bending mode with tip deflection ``amplitude``."""
    import scipy.linalg

    bend = chain.bending_dofs
    mass = mass_matrix(chain.model)[np.ix_(bend, bend)]
    stiffness = np.diag(chain.model.jnt_stiffness[chain.model.dof_jntid[bend]])
    _, vectors = scipy.linalg.eigh(stiffness, mass)
    angles = vectors[:, 0]
    # small angles: the tip deflection is the sum of hinge angle times the lever arm to the tip
    arms = 1.0 - chain.layout.spring_stations()
    shape = np.zeros(chain.elastic_dofs.size)
    shape[: bend.size] = amplitude * angles / float(angles @ arms)
    return shape


def first_torsion_shape(chain: ChainModel, amplitude: float) -> np.ndarray:
    import scipy.linalg

    twist = chain.torsion_dofs
    mass = mass_matrix(chain.model)[np.ix_(twist, twist)]
    stiffness = np.diag(chain.model.jnt_stiffness[chain.model.dof_jntid[twist]])
    _, vectors = scipy.linalg.eigh(stiffness, mass)
    shape = np.zeros(chain.elastic_dofs.size)
    shape[twist.size:] = amplitude * vectors[:, 0] / vectors[:, 0].sum()  # tip twist = sum of hinge twists
    return shape


def fit_growth(stroboscopic_norms: np.ndarray, skip: int) -> tuple[float, float]:
    """Least-squares slope of ln(norm) per period after ``skip`` periods, and its standard error."""
    periods = np.arange(stroboscopic_norms.size)[skip:]
    logs = np.log(stroboscopic_norms[skip:])
    design = np.column_stack([np.ones_like(periods, dtype=float), periods])
    coefficients, residual, *_ = np.linalg.lstsq(design, logs, rcond=None)
    dof = max(periods.size - 2, 1)
    variance = float(residual[0]) / dof if residual.size else 0.0
    slope_error = math.sqrt(variance / float(((periods - periods.mean()) ** 2).sum()))
    return float(coefficients[1]), slope_error


def rollout_growth(motion: PrescribedMotion, periods: int = 12, amplitude: float = 1e-4, skip: int | None = None
                   ) -> MujocoFloquet:
    """Growth per period fitted to stroboscopic samples of homogenised rollouts.

    Two runs in one batch, from a first-bending-mode tip deflection and a first-torsion-mode
    tip twist of size ``amplitude``; the norm is sqrt(q^T K q + v^T M v) of the elastic state,
    sampled once per flap period. The larger fitted slope is reported with its standard error.
    """
    chain = motion.chain
    elastic = chain.elastic_dofs
    starts = np.array([motion.initial_state(first_bending_shape(chain, amplitude)),
                       motion.initial_state(first_torsion_shape(chain, amplitude))])
    samples = run_rollouts(motion, starts, periods)
    qpos_slice, qvel_slice = state_slices(chain.model)
    positions = samples[:, :, qpos_slice][:, :, elastic]
    velocities = samples[:, :, qvel_slice][:, :, elastic]
    stiffness = chain.model.jnt_stiffness[chain.model.dof_jntid[elastic]]
    mass = mass_matrix(chain.model)[np.ix_(elastic, elastic)]
    initial_q = np.array([first_bending_shape(chain, amplitude), first_torsion_shape(chain, amplitude)])
    energy0 = np.einsum("bi,i,bi->b", initial_q, stiffness, initial_q)
    energy = np.einsum("bki,i,bki->bk", positions, stiffness, positions) + np.einsum("bki,ij,bkj->bk", velocities, mass, velocities)
    norms = np.sqrt(np.concatenate([energy0[:, None], energy], axis=1))
    skip = periods // 3 if skip is None else skip
    fits = [fit_growth(run, skip) for run in norms]
    best = int(np.argmax([slope for slope, _ in fits]))
    slope, error = fits[best]
    return MujocoFloquet(np.array([math.exp(max(slope, 0.0))]), "rollout", chain.layout.segments, motion.timestep,
                         {"growth_per_period": slope, "growth_standard_error": error, "norms": norms,
                          "dominant_start": ("bending", "torsion")[best], "periods": periods, "amplitude": amplitude})
