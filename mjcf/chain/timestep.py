"""MuJoCo's time step for the chain: stability, the drive's bandwidth, and a budget.

The fastest chain mode is a zigzag of the segments' small rod inertia (omega_max ~ 2.6 N^2
omega_w1, absent from beam theory); semi-implicit Euler keeps it stable for h omega < 2 and
the physical modes (h omega ~ 1e-3) accurate. Measured (bending-lag case, N = 10): max|mu|
changes by 2e-6 between h omega_max = 1.5 and 0.75, hence the default 1.5.

With the wing moving, the feather frame's rates add centrifugal and Euler stiffness; at
small s they dominate (s = 0.01, Phi = 60 deg, N = 10: omega_max 2.5 at rest, 11.1 in
motion). :func:`stepping_timestep` takes the largest frequency of M^-1 K(t) over the
period from the chain's identified frame-rate matrices (mjcf.linear.continuous), and never fewer
than MIN_STEPS_PER_PERIOD steps or STEPS_PER_DRIVE_HARMONIC steps per cycle of the drive's
highest harmonic.
"""

from __future__ import annotations

import math

import numpy as np
from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.errors import ParameterError

DEFAULT_H_OMEGA_MAX = 1.5
EULER_LIMIT = 2.0  # h omega_max of the undamped oscillator under symplectic Euler
MIN_STEPS_PER_PERIOD = 256
STEPS_PER_DRIVE_HARMONIC = 32
MAX_STEPS_PER_PERIOD = 200_000  # N = 40 at s = 0.873 needs 14,755 (~3 min for its monodromy)


def default_timestep(
    fastest: float, h_omega_max: float = DEFAULT_H_OMEGA_MAX, minimum_steps: int = 1
) -> float:
    """The largest step with h omega <= h_omega_max dividing 2 pi into whole steps.

    Parameters
    ----------
    fastest : float
        omega_max, rad per unit time (omega = 1).
    h_omega_max : float, optional
        The target h omega_max (default 1.5).
    minimum_steps : int, optional
        At least this many steps per flap period (default 1).

    Returns
    -------
    float
        h = 2 pi / steps.
    """
    steps = max(math.ceil(2.0 * math.pi * fastest / h_omega_max), minimum_steps)
    return 2.0 * math.pi / steps


def check_timestep(timestep: float, fastest: float) -> None:
    """Refuse a step at which Euler is unstable or that does not divide the flap period.

    Parameters
    ----------
    timestep : float
        h, in units of t = tau.
    fastest : float
        omega_max of the chain, rad per unit time.

    Raises
    ------
    ParameterError
        If h is not a finite number > 0, h omega_max >= 2, or 2 pi / h is not a whole
        number (to 1e-9).
    """
    if not (isinstance(timestep, (int, float)) and math.isfinite(timestep) and timestep > 0.0):
        raise ParameterError("timestep", timestep, "must be a finite number > 0")
    limit = EULER_LIMIT / fastest
    if timestep >= limit:
        raise ParameterError(
            "timestep",
            timestep,
            f"must be < {limit:.3g}: the stiffest segment "
            f"mode has omega = {fastest:.4g} and h omega must stay below "
            f"{EULER_LIMIT:g} for semi-implicit Euler",
        )
    steps = 2.0 * math.pi / timestep
    if abs(steps - round(steps)) > 1e-9 * steps:
        raise ParameterError(
            "timestep", timestep, "must divide the flap period 2 pi into a whole number of steps"
        )


def drive_harmonic(kinematics) -> int:
    """Highest harmonic of the flap and feather shapes with a coefficient above 1e-12.

    Parameters
    ----------
    kinematics : Kinematics

    Returns
    -------
    int
        The largest k whose |(cos_k, sin_k)| exceeds 1e-12 of the shape's largest (0 for
        constant shapes).
    """
    top = 0
    for shape in (kinematics.flap, kinematics.feather):
        size = np.hypot(np.asarray(shape.cos), np.asarray(shape.sin))
        significant = np.flatnonzero(size > 1e-12 * max(size.max(), 1e-300))
        top = max(top, int(significant.max()) if significant.size else 0)
    return top


def moving_frequency(system, condition, kinematics, samples: int = 64) -> float:
    """max over the period of sqrt |eig M^-1 K(t)| of a frame-rate system (modal.beam.frame_form).

    Parameters
    ----------
    system : FrameRateSystem
        E.g. the chain's, from ``mjcf.linear.continuous.identify``.
    condition : FlightCondition
    kinematics : Kinematics
    samples : int, optional
        Equally spaced times over the flap period 2 pi (default 64).

    Returns
    -------
    float
        omega_max, rad per unit time.
    """
    from flapwing.modal.beam.frame_form import drive_states

    times = 2.0 * math.pi * np.arange(samples) / samples
    top = 0.0
    for drive in drive_states(condition, kinematics, times):
        stiffness, _ = system.matrices(drive)
        # M^-1 K(t): the identified K need not be exactly symmetric (Euler terms)
        values = np.linalg.eigvals(np.linalg.solve(system.mass, stiffness))
        top = max(top, float(np.abs(values).max()))
    return math.sqrt(top)


def stepping_timestep(
    system,
    condition,
    kinematics,
    h_omega_max: float = DEFAULT_H_OMEGA_MAX,
    segments: int | None = None,
) -> float:
    """MuJoCo's step for one flight condition (module docstring).

    Parameters
    ----------
    system : FrameRateSystem
        The chain's identified frame-rate matrices (``mjcf.linear.continuous.identify``).
    condition : FlightCondition
    kinematics : Kinematics
    h_omega_max : float, optional
        Target h omega_max over the moving chain (default 1.5).
    segments : int, optional
        N, named in the error message.

    Returns
    -------
    float
        h = 2 pi / steps with at least 256 steps and 32 per cycle of the drive's highest
        harmonic.

    Raises
    ------
    ParameterError
        When the step would need more than MAX_STEPS_PER_PERIOD steps per flap period.
    """
    fastest = moving_frequency(system, condition, kinematics)
    minimum = max(MIN_STEPS_PER_PERIOD, STEPS_PER_DRIVE_HARMONIC * drive_harmonic(kinematics))
    step = default_timestep(fastest, h_omega_max, minimum)
    where = "" if segments is None else f" at N = {segments}"
    qty.require_budget(
        "ratio",
        condition.cantilever_frequency_ratio,
        round(2.0 * math.pi / step),
        MAX_STEPS_PER_PERIOD,
        f"MuJoCo Euler steps per flap period{where} (use the continuous-time method)",
    )
    return step
