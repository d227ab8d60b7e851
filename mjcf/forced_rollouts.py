"""The chain's periodic forced response: nonlinear rollouts under the drive alone, in a fluid.

A forced run applies only the drive part of the homogenising force (mjcf.chain.motion): the
inertial loading of the prescribed motion and MuJoCo's fluid forces, with the added mass
taken implicitly (mjcf.air.stepping), then deflect the wing through the full nonlinear
dynamics of the chain. The periodic response is the fixed point x = P(x) of the one-period
map P of the elastic state (hinge angles and rates at t = 0), found by Newton's iteration
started with the Jacobian of MuJoCo's time-stepped map about the rigid motion
(mjcf.air.stepping.air_linearized_monodromy, 4N rollouts) and corrected by Broyden's rank-one
updates as the orbit's nonlinearity moves it: one rollout of a period per iteration. The
fixed point exists whatever the stability; whether it attracts is the multipliers' verdict.
Where Newton's iteration stalls or leaves the range the chain can follow and the orbit
attracts (every multiplier inside 1), plain iteration x <- P(x) from rest finds it.

Tip values from the exact geometry of the last segment: the deflection w is the tip point's
offset along the feather frame's normal k, over R; the twist is the sum of the torsion hinges'
angles.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.errors import SimulationDiverged
from flapwing.modal.definition.wing import WingDefinition

from .air.stepping import AirStepper, _check_state, air_linearized_monodromy, homogenising_forces
from .chain import messages
from .chain.fluid import ChainFluid
from .chain.model import ChainModel, build_chain
from .chain.motion import PrescribedMotion
from .estimators import stepping_chain

NEWTON_ITERATIONS = 16
# on |P(x) - x| relative to the orbit's size: the drag's |v| makes P only piecewise smooth, and
# Broyden's iteration stalls near 1e-9 (measured 5.8e-9 at N = 6 after 12 iterations); 1e-7
# of the orbit is far below the percent-level differences the comparison resolves
NEWTON_TOLERANCE = 1e-7
FIXED_POINT_PERIODS = 400  # the plain iteration's cap (max|mu| = 0.96 reaches 1e-7)


@dataclass(frozen=True)
class ChainForcedResponse:
    """One flap period of the chain's periodic forced response (module docstring).

    Attributes
    ----------
    tau : ndarray, shape (steps,)
        The step times over [0, 2 pi).
    tip_bending : ndarray
        w/R at the tip, exact geometry.
    tip_torsion : ndarray
        The tip twist (sum of the torsion hinges' angles), rad.
    max_multiplier : float
        max|mu| of MuJoCo's time-stepped map about the rigid motion (the orbit attracts
        when it is < 1).
    residual : float
        |P(x) - x| / |x| at the fixed point.
    iterations : int
        Newton iterations taken.
    segments : int
    """

    tau: np.ndarray
    tip_bending: np.ndarray
    tip_torsion: np.ndarray
    max_multiplier: float
    residual: float
    iterations: int
    segments: int


def _tip(chain: ChainModel, data: mujoco.MjData) -> tuple[float, float]:
    """(w/R, twist) of the tip from the positions in ``data`` (module docstring)."""
    model = chain.model
    last = model.body(f"seg_{chain.layout.segments:02d}").id
    frame = model.body("feather_frame").id
    length = chain.layout.body_lengths()[-1]
    tip = data.xpos[last] + data.xmat[last].reshape(3, 3)[:, 0] * length
    normal = data.xmat[frame].reshape(3, 3)[:, 2]
    deflection = float(normal @ (tip - data.xpos[frame]))
    return deflection, float(data.qpos[chain.torsion_dofs].sum())


def _period(motion, stepper, forces, start, record=False):
    """P(start): the elastic state after one forced period; the tip history if ``record``."""
    chain = motion.chain
    elastic, size = chain.elastic_dofs, chain.elastic_dofs.size
    qpos, qvel, _ = motion.rigid_trajectory()
    data = mujoco.MjData(chain.model)
    data.qpos[:], data.qvel[:] = qpos[0], qvel[0]
    data.qpos[elastic] += start[:size]
    data.qvel[elastic] += start[size:]
    mark = messages.warning_count()
    history = []
    for k in range(motion.steps_per_period):
        if record:
            mujoco.mj_kinematics(chain.model, data)
            history.append(_tip(chain, data))
        stepper.step(data, forces[k])
        _check_state(motion, data, 0, mark)
    return np.concatenate([data.qpos[elastic], data.qvel[elastic]]), np.array(history)


def forced_orbit(
    wing: WingDefinition,
    condition: FlightCondition,
    segments: int,
    fluid: ChainFluid | None,
) -> ChainForcedResponse:
    """The chain's periodic forced response at one flight condition (module docstring).

    Parameters
    ----------
    wing : WingDefinition
        Undamped; its kinematics drive the chain.
    condition : FlightCondition
        Phi, s and Theta.
    segments : int
        N.
    fluid : ChainFluid or None
        The medium; None: vacuum.

    Returns
    -------
    ChainForcedResponse

    Raises
    ------
    SimulationDiverged
        If a rollout diverges, or Newton's iteration does not converge.
    """
    chain = build_chain(wing, segments, condition.cantilever_frequency_ratio, fluid=fluid)
    chain = stepping_chain(chain, condition, wing.kinematics)
    motion = PrescribedMotion(chain, condition, wing.kinematics)
    linear = air_linearized_monodromy(motion)
    stepper = AirStepper(chain.model)
    forces = homogenising_forces(motion, stepper)
    forces[:, chain.elastic_dofs] = 0.0  # the drive alone: the forced, physical run
    state, iteration, relative = _fixed_point(motion, stepper, forces, linear.extra["monodromy"])
    _, history = _period(motion, stepper, forces, state, record=True)
    tau = motion.timestep * np.arange(motion.steps_per_period)
    return ChainForcedResponse(
        tau=tau,
        tip_bending=history[:, 0],
        tip_torsion=history[:, 1],
        max_multiplier=float(np.max(np.abs(linear.multipliers))),
        residual=float(relative),
        iterations=iteration,
        segments=segments,
    )


def _fixed_point(motion, stepper, forces, monodromy):
    """x = P(x): Newton-Broyden, then (for an attracting orbit) plain iteration of P."""
    size = monodromy.shape[0]
    best = _newton_broyden(motion, stepper, forces, monodromy)
    state, iteration, relative = best
    if relative < NEWTON_TOLERANCE:
        return best
    contraction = float(np.max(np.abs(np.linalg.eigvals(monodromy))))
    if contraction < 1.0:  # P contracts: x <- P(x) converges at the rate max|mu|
        periods = int(np.ceil(np.log(NEWTON_TOLERANCE) / np.log(contraction))) + 10
        state = np.zeros(size)
        for extra in range(1, min(periods, FIXED_POINT_PERIODS) + 1):
            image = _period(motion, stepper, forces, state)[0]
            relative = np.linalg.norm(image - state) / max(np.linalg.norm(image), 1e-300)
            state = image
            if relative < NEWTON_TOLERANCE:
                return state, iteration + extra, relative
    chain, condition = motion.chain, motion.condition
    raise SimulationDiverged(
        f"the chain's forced orbit (N = {chain.layout.segments}, Phi = "
        f"{condition.flap_stroke_deg:g}, s = {condition.cantilever_frequency_ratio:g}) did not "
        f"converge: residual {relative:.2g} (max|mu| = {contraction:.4g} of the map about the "
        "rigid motion)"
    )


def _newton_broyden(motion, stepper, forces, monodromy):
    """Newton's iteration on P(x) - x with Broyden's updates; the best iterate found."""
    size = monodromy.shape[0]
    jacobian = monodromy - np.eye(size)
    state = np.zeros(size)
    residual = _period(motion, stepper, forces, state)[0] - state
    best = (state, 0, np.inf)
    for iteration in range(1, NEWTON_ITERATIONS + 1):
        step = -np.linalg.solve(jacobian, residual)
        try:
            image = _period(motion, stepper, forces, state + step)[0]
        except SimulationDiverged:
            return best  # the step left the range the chain can follow
        state = state + step
        new_residual = image - state
        relative = np.linalg.norm(new_residual) / max(np.linalg.norm(image), 1e-300)
        if relative < best[2]:
            best = (state, iteration, relative)
        if relative < NEWTON_TOLERANCE:
            return best
        change = new_residual - residual
        jacobian += np.outer(change - jacobian @ step, step) / (step @ step)
        residual = new_residual
    return best
