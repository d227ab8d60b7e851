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
    """One MjData per mujoco.rollout thread: all cores, or FLAPWING_ROLLOUT_THREADS (sweep workers set 1)."""
    import os

    threads = threads or int(os.environ.get("FLAPWING_ROLLOUT_THREADS", 0)) or os.cpu_count() or 1
    return [mujoco.MjData(model) for _ in range(threads)]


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


def _energy_factor(chain: ChainModel) -> np.ndarray:
    """L with L L^T = blockdiag(K, M) of the elastic state (q, v): the energy norm."""
    import scipy.linalg

    elastic = chain.elastic_dofs
    stiffness = chain.model.jnt_stiffness[chain.model.dof_jntid[elastic]]
    mass = mass_matrix(chain.model)[np.ix_(elastic, elastic)]
    return scipy.linalg.block_diag(np.diag(np.sqrt(stiffness)), np.linalg.cholesky(mass))


def _start_directions(chain: ChainModel, count: int) -> np.ndarray:
    """First bending and torsion shapes, then fixed pseudo-random elastic states (columns)."""
    size = 2 * chain.elastic_dofs.size
    directions = np.random.default_rng(20261213).standard_normal((size, count))
    directions[:, 0] = np.concatenate([first_bending_shape(chain, 1.0), np.zeros(size // 2)])
    if count > 1:
        directions[:, 1] = np.concatenate([first_torsion_shape(chain, 1.0), np.zeros(size // 2)])
    return directions


def rollout_growth(motion: PrescribedMotion, periods: int = 24, amplitude: float = 1e-7, directions: int = 4,
                   tolerance: float = 1e-7) -> MujocoFloquet:
    """Dominant multipliers from batched one-period rollouts with restarts (subspace iteration).

    ``directions`` small perturbations (the first bending and torsion shapes, then fixed
    pseudo-random elastic states) run through one flap period together (mujoco.rollout);
    their stroboscopic end states are orthonormalised in the energy norm
    sqrt(q^T K q + v^T M v), scaled back to ``amplitude`` and run again. After k periods they
    span Q^k of the start, so the Rayleigh-Ritz values of the projected map converge to the
    largest multipliers at the rate |mu_(p+1) / mu_i|^k, whatever the gap between the first
    two (a single-run slope fit of the norm is biased when they are close: feathering,
    N = 10, has 5.84 and 4.35, and such a fit missed by 1 % with a 3e-4 standard error).
    Every run stays at ``amplitude``, far inside the linear range, so no growth limit is
    needed. Stops when max|mu| changes by less than ``tolerance`` (relative) in one period,
    or after ``periods``. The uncertainty reported on the growth is the larger of that last
    change and the relative residual ||Q y - mu y|| / |mu| of the dominant Ritz pair (energy
    norm): tiny once an unstable mode dominates, large where the spectrum is neutral (a
    stable point, where Rayleigh-Ritz values sit inside the unit circle and do not converge).
    It does not include the finite-amplitude bias, O(amplitude x max|mu|) ~ 1e-6 relative
    (feathering, N = 20: 5e-6 on the growth against the finite-difference monodromy).
    """
    chain = motion.chain
    elastic = chain.elastic_dofs
    qpos_slice, qvel_slice = state_slices(chain.model)
    factor = _energy_factor(chain)
    basis, _ = np.linalg.qr(factor.T @ _start_directions(chain, directions))   # energy-orthonormal, as L^T e
    history = []
    for _ in range(periods):
        start = np.linalg.solve(factor.T, basis) * amplitude
        half = elastic.size
        states = np.array([motion.initial_state(column[:half], column[half:]) for column in start.T])
        final = run_rollouts(motion, states, periods=1)[:, -1]
        images = factor.T @ np.concatenate([final[:, qpos_slice][:, elastic], final[:, qvel_slice][:, elastic]], axis=1).T
        projected = basis.T @ images / amplitude
        ritz, vectors = np.linalg.eig(projected)
        dominant = int(np.argmax(np.abs(ritz)))
        history.append(float(abs(ritz[dominant])))
        residual = np.linalg.norm(images / amplitude @ vectors[:, dominant] - ritz[dominant] * (basis @ vectors[:, dominant]))
        basis, _ = np.linalg.qr(images)
        if len(history) > 2 and abs(history[-1] / history[-2] - 1.0) < tolerance:
            break
    change = abs(history[-1] / history[-2] - 1.0) if len(history) > 1 else float("inf")
    relative_residual = residual / (history[-1] * np.linalg.norm(vectors[:, dominant]))
    return MujocoFloquet(ritz[np.argsort(-np.abs(ritz))], "rollout", chain.layout.segments, motion.timestep,
                         {"growth_per_period": math.log(history[-1]), "growth_uncertainty": max(change, relative_residual),
                          "ritz_residual": relative_residual, "periods_run": len(history), "directions": directions,
                          "amplitude": amplitude, "max_multiplier_history": np.array(history)})
