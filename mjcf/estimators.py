"""The registry of the chain's growth-rate estimators, and the one path from a wing to them.

Every command, the validation sweep, the benchmark and the recordings get MuJoCo
multipliers through :func:`chain_floquet`: check the wing's damping, turn the joint damping
ratio into beta, build and calibrate the chain, pick MuJoCo's step for the flight
condition when the estimator steps in time, and run the estimator.

Adding an estimator: write a function ``(chain, condition, kinematics, **options) ->
MujocoFloquet`` and register it in :data:`ESTIMATORS` with a one-line summary.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from flapwing.modal.beam.frame_form import DEFAULT_MAGNUS_STEPS
from flapwing.modal.definition.conditions import FlightCondition, require_condition
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.kinematics import Kinematics
from flapwing.modal.definition.wing import WingDefinition, require_wing
from flapwing.modal.floquet import max_multipliers
from flapwing.modal.solvers.frame_stiffness import FrameRateStiffness
from flapwing.modal.solvers.resolution import (
    BELOW_BASIS_REACH,
    REFINEMENT_NOT_CONVERGED,
    RESOLVED_MAX_MULTIPLIER,
)

from .air.continuous import air_monodromy, identify_air
from .air.stepping import air_linearized_monodromy
from .chain.damping import damping_ratio_to_beta, require_undamped
from .chain.fluid import ChainFluid
from .chain.model import BEND_TWIST, ChainModel, build_chain, with_timestep
from .chain.motion import PrescribedMotion
from .chain.timestep import DEFAULT_H_OMEGA_MAX, stepping_timestep
from .linear.continuous import (
    MAGNUS_REFINE_TOLERANCE,
    MAGNUS_STEP_CAP,
    continuous_monodromy,
    identify,
)
from .linear.reduced import BASIS_REACH, RETAINED_MODES, RITZ_TOLERANCE, modes_of
from .linear.results import MujocoFloquet
from .linear.stepped import linearized_monodromy
from .linear.subspace import ROLLOUT_TOLERANCE, STALL_FACTOR, STALL_PERIODS, rollout_growth


@dataclass(frozen=True)
class Estimator:
    """One way to get the chain's Floquet multipliers.

    Attributes
    ----------
    name : str
    summary : str
        One line for help texts and error messages.
    time_stepped : bool
        Whether it runs MuJoCo's Euler steps (and so needs a step per flight condition).
    run : callable
        ``run(chain, condition, kinematics, **options) -> MujocoFloquet``.
    options : tuple of str
        The keyword options it accepts.
    in_fluid : callable or None
        ``in_fluid(chain, condition, kinematics, **options)`` for a chain in a fluid
        (mjcf.air.continuous, mjcf.air.stepping); None: the estimator is vacuum-only.
    """

    name: str
    summary: str
    time_stepped: bool
    run: Callable[..., MujocoFloquet]
    options: tuple[str, ...] = ()
    in_fluid: Callable[..., MujocoFloquet] | None = None


def _continuous(chain, condition, kinematics, magnus_steps: int = 128):
    return continuous_monodromy(chain, condition, kinematics, magnus_steps)


def _continuous_in_fluid(chain, condition, kinematics, magnus_steps: int = 128):
    return air_monodromy(chain, condition, kinematics, magnus_steps)


def _linearized(chain, condition, kinematics, scheme: str = "central"):
    return linearized_monodromy(PrescribedMotion(chain, condition, kinematics), scheme=scheme)


def _linearized_in_fluid(chain, condition, kinematics, scheme: str = "forward"):
    if scheme != "forward":
        raise ParameterError(
            "scheme", scheme, "in a fluid the time-stepped map takes forward differences only"
        )
    return air_linearized_monodromy(PrescribedMotion(chain, condition, kinematics))


def _rollout(chain, condition, kinematics, periods: int = 24):
    return rollout_growth(PrescribedMotion(chain, condition, kinematics), periods=periods)


def _reduced(
    chain,
    condition,
    kinematics,
    modes: int = RETAINED_MODES,
    ritz_tolerance: float = RITZ_TOLERANCE,
):
    """The chain reduced onto its lowest modes and their static corrections (mjcf.linear.reduced),
    through the modal Floquet kernels: what chain diagrams compute per point, with the same
    resolution (an unconverged refinement, a basis that leaves out modes within BASIS_REACH
    flap frequencies)."""
    chain_modes = modes_of(chain)
    reduced = chain_modes.reduced(modes, ritz_tolerance)
    stiffness = FrameRateStiffness(
        reduced, kinematics, condition.feather_stroke_deg, condition.flap_stroke_deg
    )
    # the springs already carry s^2: the point is evaluated at s = 1
    value, steps = max_multipliers(stiffness, [condition.flap_stroke_deg], [1.0])
    # in flap frequencies: the chain's frequencies are at its own s (omega = 1)
    truncated = chain_modes.lowest_truncated_frequency(modes, ritz_tolerance)
    reasons = [REFINEMENT_NOT_CONVERGED] if steps[0] < 0 else []
    if truncated < BASIS_REACH:
        reasons.append(BELOW_BASIS_REACH)
    return MujocoFloquet(
        np.array([value[0]]),
        "reduced",
        chain.layout.segments,
        0.0,
        {
            "reduced_size": reduced.mass.shape[0],
            "steps": abs(int(steps[0])),
            "refinement_converged": bool(steps[0] > 0),  # modal.solvers.adiabatic
            "lowest_truncated_frequency": None if math.isinf(truncated) else truncated,
            "basis_reach": BASIS_REACH,
        },
        tuple(reasons),
    )


ESTIMATORS: dict[str, Estimator] = {
    e.name: e
    for e in (
        Estimator(
            "continuous",
            "h -> 0 limit: mj_inverse derivatives as frame-rate polynomials, 4th-order Magnus",
            False,
            _continuous,
            ("magnus_steps",),
            _continuous_in_fluid,
        ),
        Estimator(
            "reduced",
            "the chain reduced onto its lowest modes plus static corrections, modal kernels "
            "(what chain diagrams compute)",
            False,
            _reduced,
            ("modes", "ritz_tolerance"),
        ),
        Estimator(
            "linearized",
            "MuJoCo's time-stepped map, finite differences of whole-period rollouts",
            True,
            _linearized,
            ("scheme",),
            _linearized_in_fluid,
        ),
        Estimator(
            "rollout",
            "restarted rollouts, subspace iteration with Ritz-residual uncertainty",
            True,
            _rollout,
            ("periods",),
        ),
    )
}


def estimator_rules() -> dict:
    """The settings, beyond an estimator's inputs, that decide its values (for resume keys).

    Returns
    -------
    dict
        The continuous method's Magnus refinement (first steps, tolerance, cap), the
        time-stepped maps' end-state limit and the rollouts' stall and tolerance settings.
    """
    return {
        "continuous": [DEFAULT_MAGNUS_STEPS, MAGNUS_REFINE_TOLERANCE, MAGNUS_STEP_CAP],
        "end_state_max_multiplier": RESOLVED_MAX_MULTIPLIER,
        "rollout": [STALL_PERIODS, STALL_FACTOR, ROLLOUT_TOLERANCE],
    }


def get_estimator(name: str) -> Estimator:
    """The registered estimator ``name``; an unknown name lists the choices.

    Parameters
    ----------
    name : str
        A key of :data:`ESTIMATORS`: ``"continuous"``, ``"linearized"`` or ``"rollout"``.

    Returns
    -------
    Estimator

    Raises
    ------
    ParameterError
        If the name is not registered.
    """
    if name not in ESTIMATORS:
        choices = "; ".join(f"{e.name}: {e.summary}" for e in ESTIMATORS.values())
        raise ParameterError("method", name, f"unknown estimator; choose from {choices}")
    return ESTIMATORS[name]


def stepping_chain(
    chain: ChainModel,
    condition: FlightCondition,
    kinematics: Kinematics,
    h_omega_max: float = DEFAULT_H_OMEGA_MAX,
) -> ChainModel:
    """The chain with MuJoCo's step for this flight condition (mjcf.chain.timestep).

    Parameters
    ----------
    chain : ChainModel
    condition : FlightCondition
    kinematics : Kinematics
    h_omega_max : float, optional
        h omega_max over the moving chain's frequencies (default 1.5).

    Returns
    -------
    ChainModel
        ``chain`` itself if its step is already the one chosen, else a recompiled copy.

    Raises
    ------
    ParameterError
        If the step would need more than 200,000 steps per flap period.
    """
    # in a fluid: the structure with its added mass (the drag only damps)
    system = identify(chain) if chain.fluid is None else identify_air(chain).polynomial()
    step = stepping_timestep(system, condition, kinematics, h_omega_max, chain.layout.segments)
    return chain if step == chain.timestep else with_timestep(chain, step)


def chain_floquet(
    wing: WingDefinition,
    condition: FlightCondition,
    segments: int,
    method: str = "continuous",
    hinge_order: str = BEND_TWIST,
    joint_damping: float = 0.0,
    h_omega_max: float = DEFAULT_H_OMEGA_MAX,
    fluid: ChainFluid | None = None,
    **options,
) -> MujocoFloquet:
    """Multipliers of the MuJoCo chain of ``wing`` at one flight condition.

    Parameters
    ----------
    wing : WingDefinition
        Its damping must be zero (:func:`mjcf.chain.damping.require_undamped`).
    condition : FlightCondition
        s must be > 0 for a chain.
    segments : int
        N.
    method : str
        A key of :data:`ESTIMATORS`.
    hinge_order : {"bend-twist", "twist-bend"}
    joint_damping : float
        zeta_w1, the first bending mode's damping ratio of stiffness-proportional joint
        damping (beta = 2 zeta_w1 / s).
    h_omega_max : float
        h omega_max of MuJoCo's step (time-stepped estimators only).
    fluid : ChainFluid, optional
        The medium (mjcf.chain.fluid); None or a density of 0: vacuum, exactly the vacuum path.
    **options
        The estimator's own options (``Estimator.options``).

    Returns
    -------
    MujocoFloquet
        ``extra["model"]`` holds the chain's metadata (calibration, step).

    Raises
    ------
    ParameterError
        On an unknown method or option, a damped wing, an input out of range, or a
        vacuum-only estimator in a fluid.
    SimulationDiverged
        If a time-stepped rollout diverges.
    """
    estimator = get_estimator(method)
    in_fluid = fluid is not None and not fluid.is_vacuum
    if in_fluid and estimator.in_fluid is None:
        available = ", ".join(e.name for e in ESTIMATORS.values() if e.in_fluid is not None)
        raise ParameterError("method", method, f"is vacuum-only; in a fluid use one of {available}")
    for name in options:
        if name not in estimator.options:
            raise ParameterError(
                name,
                options[name],
                f"is not an option of the {method} "
                f"estimator (it takes {', '.join(estimator.options) or 'none'})",
            )
    wing, condition = require_wing(wing), require_condition(condition)
    require_undamped(wing)
    ratio = condition.cantilever_frequency_ratio
    beta = damping_ratio_to_beta(joint_damping, ratio)
    chain = build_chain(
        wing,
        segments,
        ratio,
        hinge_order,
        joint_damping_ratio=beta,
        h_omega_max=h_omega_max,
        fluid=fluid,
    )
    if estimator.time_stepped:
        chain = stepping_chain(chain, condition, wing.kinematics, h_omega_max)
    run = estimator.in_fluid if in_fluid else estimator.run
    result = run(chain, condition, wing.kinematics, **options)
    result.extra.setdefault("model", dict(chain.metadata))
    return result
