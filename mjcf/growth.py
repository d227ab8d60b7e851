"""Growth rates of the MuJoCo chain: linearised monodromy and fitted rollouts (SPEC 2.3)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np
from mujoco import rollout

from flapwing.modal.floquet import MultiplierSummary

from .chain import ChainModel
from .calibration import mass_matrix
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
class MujocoFloquet(MultiplierSummary):
    """Multipliers of the chain's one-period map about the rigid trajectory."""

    multipliers: np.ndarray
    method: str
    segments: int
    timestep: float
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        scalars = {k: v for k, v in self.extra.items() if not isinstance(v, np.ndarray)}
        return {"method": self.method, "segments": self.segments, "timestep": self.timestep,
                "max_multiplier": self.max_multiplier, "growth_per_period": self.extra.get("growth_per_period",
                                                                                         self.growth_per_period),
                "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers], **scalars}

    def save(self, path) -> None:
        from flapwing.modal.results import write_json_atomic

        write_json_atomic(path, {**self.to_dict(), **{k: v for k, v in self.extra.items() if isinstance(v, np.ndarray)}})


def linearized_monodromy(motion: PrescribedMotion, delta: float | None = None, scheme: str = "central") -> MujocoFloquet:
    """Finite differences of whole-period homogenised rollouts, batched through mujoco.rollout.

    Each elastic position and velocity is perturbed by delta; the final elastic states give
    the columns of the 4N x 4N monodromy. The drive rows are left out: with the armature the
    drive does not respond to the wing, so the full map is block-triangular and its elastic
    block carries every elastic multiplier.

    scheme "central": +-delta (8N rollouts, error O(delta^2), delta = 1e-6);
    "forward": +delta only (4N rollouts). The homogenised map sends the rigid state to itself
    exactly, so no base rollout is needed; measured at N = 10, delta = 1e-7: entries within
    4e-7 and max|mu| within 1e-7 of central differences.
    """
    if scheme not in ("central", "forward"):
        raise ValueError(f"scheme = {scheme!r}: must be 'central' or 'forward'")
    delta = delta or (1e-6 if scheme == "central" else 1e-7)
    chain = motion.chain
    elastic = chain.elastic_dofs
    size = 2 * elastic.size
    base = motion.initial_state()
    qpos_slice, qvel_slice = state_slices(chain.model)
    signs = (1.0, -1.0) if scheme == "central" else (1.0,)
    initial = np.repeat(base[None], len(signs) * size, axis=0)
    for column in range(size):
        target = (qpos_slice.start if column < elastic.size else qvel_slice.start) + elastic[column % elastic.size]
        for offset, sign in enumerate(signs):
            initial[len(signs) * column + offset, target] += sign * delta
    final = run_rollouts(motion, initial, periods=1)[:, -1]
    final_elastic = np.concatenate([final[:, qpos_slice][:, elastic], final[:, qvel_slice][:, elastic]], axis=1)
    if scheme == "central":
        monodromy = ((final_elastic[0::2] - final_elastic[1::2]) / (2.0 * delta)).T
    else:
        monodromy = (final_elastic / delta).T  # the rigid state maps to elastic zero exactly
    return MujocoFloquet(np.linalg.eigvals(monodromy), "linearized", chain.layout.segments, motion.timestep,
                         {"monodromy": monodromy, "delta": delta, "scheme": scheme, "rollouts": initial.shape[0]})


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


def rollout_growth(motion: PrescribedMotion, periods: int = 24, amplitude: float = 1e-7, skip: int | None = None,
                   max_growth: float = 1e5, stage: int = 3) -> MujocoFloquet:
    """Growth per period fitted to stroboscopic samples of homogenised rollouts.

    Two runs in one batch, from a first-bending-mode tip deflection and a first-torsion-mode
    tip twist of size ``amplitude``; the norm is sqrt(q^T K q + v^T M v) of the elastic state,
    sampled once per flap period. The runs advance ``stage`` periods at a time and stop once
    the norm has grown by ``max_growth`` (1e-7 x 1e5 stays far inside the linear range), so a
    strongly unstable point is fitted before it leaves the linear regime. The fit uses the
    second half of the samples, once the dominant Floquet mode has outgrown the neutral ones
    (bending-lag, N = 10: 24 periods give 0.332186 +- 1.2e-6 against the linearised 0.332176;
    12 periods with a third skipped were biased by +5e-3). The larger fitted slope is
    reported with its standard error.
    """
    chain = motion.chain
    elastic = chain.elastic_dofs
    initial_q = np.array([first_bending_shape(chain, amplitude), first_torsion_shape(chain, amplitude)])
    current = np.array([motion.initial_state(q) for q in initial_q])
    qpos_slice, qvel_slice = state_slices(chain.model)
    stiffness = chain.model.jnt_stiffness[chain.model.dof_jntid[elastic]]
    mass = mass_matrix(chain.model)[np.ix_(elastic, elastic)]
    norms = [np.sqrt(np.einsum("bi,i,bi->b", initial_q, stiffness, initial_q))]
    done = 0
    while done < periods and np.max(norms[-1] / norms[0]) < max_growth:
        samples = run_rollouts(motion, current, min(stage, periods - done))
        current = samples[:, -1]
        positions = samples[:, :, qpos_slice][:, :, elastic]
        velocities = samples[:, :, qvel_slice][:, :, elastic]
        energy = (np.einsum("bki,i,bki->bk", positions, stiffness, positions)
                  + np.einsum("bki,ij,bkj->bk", velocities, mass, velocities))
        norms += list(np.sqrt(energy).T)
        done += samples.shape[1]
    norms = np.array(norms).T
    usable = int(np.max(np.flatnonzero(np.all(norms <= max_growth * norms[:, :1], axis=0)))) + 1
    norms = norms[:, :usable]
    skip = min(usable // 2, max(usable - 3, 0)) if skip is None else skip
    fits = [fit_growth(run, skip) for run in norms]
    best = int(np.argmax([slope for slope, _ in fits]))
    slope, error = fits[best]
    return MujocoFloquet(np.array([math.exp(max(slope, 0.0))]), "rollout", chain.layout.segments, motion.timestep,
                         {"growth_per_period": slope, "growth_standard_error": error, "norms": norms,
                          "dominant_start": ("bending", "torsion")[best], "periods_fitted": usable - 1,
                          "amplitude": amplitude})
