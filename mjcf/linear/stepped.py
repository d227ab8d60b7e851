"""MuJoCo's time-stepped one-period map, linearised by finite differences of rollouts.

Each elastic position and velocity is perturbed by delta; the final elastic states of
whole-period homogenised rollouts (batched through ``mujoco.rollout``) give the columns of
the 4N x 4N monodromy. The drive rows are left out: with the armature the drive does not
respond to the wing, so the full map is block-triangular and its elastic block carries
every elastic multiplier. It converges to the continuous-time map (mjcf.linear.continuous) at
second order in h for bending, at first order with feathering rates or joint damping
(tests/test_mjcf_continuous.py).
"""

from __future__ import annotations

import numpy as np
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.solvers.resolution import RESOLVED_MAX_MULTIPLIER

from ..chain.motion import PrescribedMotion, state_slices
from ..chain.rollouts import run_rollouts
from .results import MujocoFloquet

SCHEMES = ("central", "forward")
# a first estimate of max|mu| from a nonlinear map can be low (1.75e5 for 2.9e5), so the
# rescaled delta is checked again, with this slack on the end state, at most MAX_RESCALES times
END_STATE_SLACK, MAX_RESCALES = 1.5, 3


def linearized_monodromy(
    motion: PrescribedMotion, delta: float | None = None, scheme: str = "central"
) -> MujocoFloquet:
    """Finite-difference monodromy of MuJoCo's map over one flap period.

    A perturbation delta grows to about delta max|mu| in one period, where MuJoCo's map is
    no longer linear: at Phi = 150 deg, s = 0.85, Theta = 359 deg (max|mu| = 2.9e5, N = 10)
    central differences at delta = 1e-6 gave 1.75e5 and 1e-7 2.87e5, while 1e-8, 1e-9 and
    1e-10 agree to 5e-5 (the error falls as (delta max|mu|)^2). So, unless ``delta`` is
    given, a map with delta max|mu| above RESOLVED_MAX_MULTIPLIER times the default delta is
    recomputed with delta = default x RESOLVED_MAX_MULTIPLIER / max|mu|: the end states stay
    as small as at max|mu| = 100, and points up to there keep the defaults verified below.

    Parameters
    ----------
    motion : PrescribedMotion
        The chain, the flight condition and the kinematics; the chain's step is used.
    delta : float, optional
        Perturbation size, used as given (default 1e-6 central, 1e-7 forward, scaled as
        above).
    scheme : {"central", "forward"}
        central: +-delta, 8N rollouts, error O(delta^2); forward: +delta only, 4N rollouts
        (the homogenised map sends the rigid state to itself exactly, so no base rollout
        is needed; measured at N = 10, delta = 1e-7: max|mu| within 1e-7 of central).

    Returns
    -------
    MujocoFloquet
        ``extra`` holds the monodromy, the delta used, the scheme and the number of
        rollouts.
    """
    if scheme not in SCHEMES:
        raise ParameterError("scheme", scheme, f"must be one of {', '.join(SCHEMES)}")
    default = 1e-6 if scheme == "central" else 1e-7
    used = delta or default
    monodromy, rollouts = _finite_differences(motion, used, scheme)
    for _ in range(MAX_RESCALES if delta is None else 0):
        growth = float(np.max(np.abs(np.linalg.eigvals(monodromy))))
        if used * growth <= END_STATE_SLACK * default * RESOLVED_MAX_MULTIPLIER:
            break
        used = default * RESOLVED_MAX_MULTIPLIER / growth
        monodromy, more = _finite_differences(motion, used, scheme)
        rollouts += more
    return MujocoFloquet(
        np.linalg.eigvals(monodromy),
        "linearized",
        motion.chain.layout.segments,
        motion.timestep,
        {"monodromy": monodromy, "delta": used, "scheme": scheme, "rollouts": rollouts},
    )


def _finite_differences(
    motion: PrescribedMotion, delta: float, scheme: str
) -> tuple[np.ndarray, int]:
    """The elastic monodromy from perturbed whole-period rollouts, and their number."""
    chain = motion.chain
    elastic = chain.elastic_dofs
    size = 2 * elastic.size
    qpos, qvel = state_slices(chain.model)
    signs = (1.0, -1.0) if scheme == "central" else (1.0,)
    initial = np.repeat(motion.initial_state()[None], len(signs) * size, axis=0)
    for column in range(size):
        start = qpos.start if column < elastic.size else qvel.start
        target = start + elastic[column % elastic.size]
        for offset, sign in enumerate(signs):
            initial[len(signs) * column + offset, target] += sign * delta
    final = run_rollouts(motion, initial, periods=1)[:, -1]
    final_elastic = np.concatenate([final[:, qpos][:, elastic], final[:, qvel][:, elastic]], axis=1)
    if scheme == "central":
        monodromy = ((final_elastic[0::2] - final_elastic[1::2]) / (2.0 * delta)).T
    else:
        monodromy = (final_elastic / delta).T  # the rigid state maps to elastic zero exactly
    return monodromy, initial.shape[0]
