"""Dominant multipliers of the chain from restarted rollouts (subspace iteration).

A few small perturbations (the first bending and torsion shapes, then fixed pseudo-random
elastic states) run through one flap period together (``mujoco.rollout``); their
stroboscopic end states are orthonormalised in the energy norm sqrt(q^T K q + v^T M v),
scaled back to ``amplitude`` and run again. After k periods they span Q^k of the start,
so the Rayleigh-Ritz values of the projected map converge to the largest multipliers at
the rate |mu_(p+1) / mu_i|^k, whatever the gap between the first two (a single-run slope
fit of the norm is biased when they are close: feathering, N = 10, has 5.84 and 4.35, and
such a fit missed by 1 % with a 3e-4 standard error). Every run stays at ``amplitude``,
far inside the linear range.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
from flapwing.modal.solvers.resolution import RESOLVED_MAX_MULTIPLIER, ROLLOUT_NOT_CONVERGED

from ..chain.calibration import joint_stiffness, mass_matrix
from ..chain.model import ChainModel
from ..chain.motion import PrescribedMotion, state_slices
from ..chain.rollouts import run_rollouts
from .results import MujocoFloquet

START_SEED = 20261213  # fixed: the estimator is deterministic
# A run whose Ritz residual falls by less than 10 % over 4 periods converges no faster than
# 0.974 per period (the ratio of the two largest multipliers): 24 periods would leave it at
# 0.5 anyway. A neutral spectrum (s = 10 or 100, N = 10) holds its residual at 0.35..0.59.
STALL_PERIODS, STALL_FACTOR = 4, 0.9
# Above this uncertainty (of ln max|mu|, i.e. relative on max|mu|) the value is not resolved:
# the chain diagrams' truncation target
ROLLOUT_TOLERANCE = 1e-3


def _lowest_mode(chain: ChainModel, dofs: np.ndarray) -> np.ndarray:
    mass = mass_matrix(chain.model)[np.ix_(dofs, dofs)]
    _, vectors = scipy.linalg.eigh(np.diag(joint_stiffness(chain.model, dofs)), mass)
    return vectors[:, 0]


def first_bending_shape(chain: ChainModel, amplitude: float) -> np.ndarray:
    """Elastic qpos of the first nonrotating bending mode with tip deflection ``amplitude``.

    Parameters
    ----------
    chain : ChainModel
    amplitude : float
        The tip deflection w/R (small-angle sum of hinge angle times lever arm).

    Returns
    -------
    ndarray, shape (2N,)
        Bending hinge angles in the first N entries, zero torsion.
    """
    angles = _lowest_mode(chain, chain.bending_dofs)
    # small angles: the tip deflection is the sum of hinge angle times the lever arm to the tip
    arms = 1.0 - chain.layout.spring_stations()
    shape = np.zeros(chain.elastic_dofs.size)
    shape[: angles.size] = amplitude * angles / float(angles @ arms)
    return shape


def first_torsion_shape(chain: ChainModel, amplitude: float) -> np.ndarray:
    """Elastic qpos of the first nonrotating torsion mode with tip twist ``amplitude``.

    Parameters
    ----------
    chain : ChainModel
    amplitude : float
        The tip twist, in radians (the sum of the torsion hinge angles).

    Returns
    -------
    ndarray, shape (2N,)
        Torsion hinge angles in the last N entries, zero bending.
    """
    twists = _lowest_mode(chain, chain.torsion_dofs)
    shape = np.zeros(chain.elastic_dofs.size)
    shape[twists.size :] = amplitude * twists / twists.sum()  # tip twist = sum of hinge twists
    return shape


def _energy_factor(chain: ChainModel) -> np.ndarray:
    """L with L L^T = blockdiag(K, M) of the elastic state (q, v): the energy norm."""
    elastic = chain.elastic_dofs
    mass = mass_matrix(chain.model)[np.ix_(elastic, elastic)]
    stiffness = joint_stiffness(chain.model, elastic)
    return scipy.linalg.block_diag(np.diag(np.sqrt(stiffness)), np.linalg.cholesky(mass))


def _start_directions(chain: ChainModel, count: int) -> np.ndarray:
    """First bending and torsion shapes, then fixed pseudo-random elastic states (columns)."""
    size = 2 * chain.elastic_dofs.size
    directions = np.random.default_rng(START_SEED).standard_normal((size, count))
    directions[:, 0] = np.concatenate([first_bending_shape(chain, 1.0), np.zeros(size // 2)])
    if count > 1:
        directions[:, 1] = np.concatenate([first_torsion_shape(chain, 1.0), np.zeros(size // 2)])
    return directions


def rollout_growth(
    motion: PrescribedMotion,
    periods: int = 24,
    amplitude: float = 1e-7,
    directions: int = 4,
    tolerance: float = 1e-7,
) -> MujocoFloquet:
    """Dominant multipliers from batched one-period rollouts with restarts (module docstring).

    Three guards keep the value and its uncertainty honest:

    * the end state of a period is about amplitude x max|mu|, beyond MuJoCo's linear range at
      strong growth (Phi = 150 deg, s = 0.85, Theta = 359 deg, N = 10: 3.18e5 at 1e-7 against
      2.894e5 from the linearised map, which 1e-11 reproduces to 2e-5). So each period starts
      at amplitude x min(1, RESOLVED_MAX_MULTIPLIER / the last max|mu|): points up to
      max|mu| = 100 run as before, stronger growth keeps the end state of max|mu| = 100;
    * the finite-amplitude bias is measured: the last period is repeated from the same basis
      at a tenth of its amplitude, and 10/9 of the change of ln max|mu| enters the
      uncertainty (not where the residual alone is above ROLLOUT_TOLERANCE: then
      ``amplitude_bias`` is None);
    * where the Ritz residual stops falling (by less than STALL_FACTOR over STALL_PERIODS
      periods: a neutral spectrum, i.e. a stable point, or two largest multipliers within a
      few per cent) more periods cannot help, and the run stops there instead of running all
      ``periods`` (95 s at s = 100, N = 10, for a Ritz value of 0.94 +- 0.35).

    Parameters
    ----------
    motion : PrescribedMotion
    periods : int
        At most this many restarts (one flap period each).
    amplitude : float
        Size of every perturbation in the energy norm (before the scaling above).
    directions : int
        Subspace dimension.
    tolerance : float
        Stop when max|mu| changes by less than this (relative) in one period.

    Returns
    -------
    MujocoFloquet
        The Ritz values; ``extra`` has ``growth_per_period`` and its uncertainty, the
        largest of the last change, the relative residual ||Q y - mu y|| / |mu| of the
        dominant Ritz pair (energy norm: tiny once an unstable mode dominates, large where
        the Ritz values do not converge) and the measured amplitude bias. An uncertainty
        above ROLLOUT_TOLERANCE marks the value ``rollout_not_converged``
        (modal.solvers.resolution). The uncertainty is that of MuJoCo's map at its step; the step's
        own error (first order in h) is what ``--method continuous`` removes.
    """
    chain = motion.chain
    factor = _energy_factor(chain)
    basis, _ = np.linalg.qr(factor.T @ _start_directions(chain, directions))
    history, residuals, size = [], [], amplitude
    for _ in range(periods):
        images = _one_period(motion, factor, basis, size)
        ritz, dominant, residual = _ritz(basis, images, size)
        history.append(float(abs(ritz[dominant])))
        residuals.append(residual)
        if _converged(history, tolerance) or _stalled(residuals):
            break
        basis, _ = np.linalg.qr(images)
        size = amplitude * min(1.0, RESOLVED_MAX_MULTIPLIER / history[-1])
    bias = _amplitude_bias(motion, factor, basis, size, history[-1], residuals[-1])
    change = abs(history[-1] / history[-2] - 1.0) if len(history) > 1 else float("inf")
    uncertainty = max(change, residuals[-1], bias or 0.0)
    return MujocoFloquet(
        ritz[np.argsort(-np.abs(ritz))],
        "rollout",
        chain.layout.segments,
        motion.timestep,
        {
            "growth_per_period": math.log(history[-1]),
            "growth_uncertainty": uncertainty,
            "ritz_residual": residuals[-1],
            "amplitude_bias": bias,
            "periods_run": len(history),
            "directions": directions,
            "amplitude": amplitude,
            "last_amplitude": size,
            "max_multiplier_history": np.array(history),
        },
        () if uncertainty <= ROLLOUT_TOLERANCE else (ROLLOUT_NOT_CONVERGED,),
    )


def _one_period(motion: PrescribedMotion, factor, basis: np.ndarray, amplitude: float):
    """The end states (energy coordinates) of the basis columns at ``amplitude`` after one
    flap period, by one batched rollout."""
    chain = motion.chain
    elastic = chain.elastic_dofs
    qpos, qvel = state_slices(chain.model)
    half = elastic.size
    start = np.linalg.solve(factor.T, basis) * amplitude
    states = np.array([motion.initial_state(column[:half], column[half:]) for column in start.T])
    final = run_rollouts(motion, states, periods=1)[:, -1]
    end = np.concatenate([final[:, qpos][:, elastic], final[:, qvel][:, elastic]], axis=1).T
    return factor.T @ end


def _ritz(basis: np.ndarray, images: np.ndarray, amplitude: float):
    """Ritz values of the projected map, the dominant index and its relative residual."""
    ritz, vectors = np.linalg.eig(basis.T @ images / amplitude)
    dominant = int(np.argmax(np.abs(ritz)))
    vector = vectors[:, dominant]
    residual = np.linalg.norm(images / amplitude @ vector - ritz[dominant] * (basis @ vector))
    return ritz, dominant, float(residual / (abs(ritz[dominant]) * np.linalg.norm(vector)))


def _amplitude_bias(motion, factor, basis, amplitude, value: float, residual: float):
    """10/9 |ln max|mu|(amplitude / 10) - ln max|mu|(amplitude)| from the same basis: the
    first-order finite-amplitude bias; None (not run) where the residual alone already
    exceeds ROLLOUT_TOLERANCE."""
    if residual > ROLLOUT_TOLERANCE:
        return None
    smaller = amplitude / 10.0
    ritz, index, _ = _ritz(basis, _one_period(motion, factor, basis, smaller), smaller)
    return abs(math.log(abs(ritz[index]) / value)) * 10.0 / 9.0


def _converged(history: list, tolerance: float) -> bool:
    return len(history) > 2 and abs(history[-1] / history[-2] - 1.0) < tolerance


def _stalled(residuals: list) -> bool:
    return (
        len(residuals) > STALL_PERIODS
        and residuals[-1] > STALL_FACTOR * residuals[-1 - STALL_PERIODS]
    )
