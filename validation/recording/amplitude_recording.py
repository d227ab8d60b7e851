"""A Rerun recording of a finite-amplitude run: the nonlinear chain, with its amplitude envelope.

The run (mjcf.amplitude.point) is made on a chain whose step holds whole frames and whole envelope
samples per period; the recorded start is then rolled out again from the same state, so the
frames are the run's own trajectory (rollouts are deterministic), up to the period in which
it breaks. The scene is the recording package's (scene, layout, writer), with no modal model
beside the chain (the modal models are linear) and the measured envelope on the timeline.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
from flapwing.mjcf.amplitude.floquet_start import critical_start
from flapwing.mjcf.amplitude.point import (
    SAMPLES_PER_PERIOD,
    AmplitudeResult,
    AmplitudeSettings,
    amplitude_from,
    base_chain,
)
from flapwing.mjcf.chain.deflection import measure
from flapwing.mjcf.chain.model import with_timestep
from flapwing.mjcf.chain.motion import PrescribedMotion, state_slices
from flapwing.mjcf.chain.rollouts import run_rollouts
from flapwing.mjcf.chain.timestep import stepping_timestep
from flapwing.mjcf.linear.continuous import identify
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.errors import SimulationDiverged
from flapwing.modal.definition.wing import WingDefinition
from threadpoolctl import threadpool_limits

from .chain_frames import ChainFrames
from .layout import blueprint
from .notes import notes
from .scene import Scene, chain_track, display_scale
from .writer import write_recording

FRAMES_PER_PERIOD = 20  # divides the timeline's 100 per period


def record_amplitude(
    path,
    wing: WingDefinition,
    condition: FlightCondition,
    segments: int,
    settings: AmplitudeSettings,
    sign: int,
) -> tuple[AmplitudeResult, Path]:
    """Run one start and write its recording ``path`` (.rrd), breaking included.

    Parameters
    ----------
    path : path
        The .rrd file, written atomically.
    wing : WingDefinition
    condition : FlightCondition
    segments : int
    settings : AmplitudeSettings
        Its ``signs`` are replaced by ``sign``.
    sign : int
        +1 or -1.

    Returns
    -------
    AmplitudeResult, Path
        The run (one start) and the recording.
    """
    settings = replace(settings, signs=(sign,))
    with threadpool_limits(limits=1, user_api="blas"):
        base = base_chain(wing, condition.cantilever_frequency_ratio, segments, settings)
        system = identify(base)
        step = stepping_timestep(system, condition, wing.kinematics, settings.h_omega_max, segments)
        chain = with_timestep(base, 2.0 * math.pi / _aligned(round(2.0 * math.pi / step)))
        critical = critical_start(chain, system, condition, wing.kinematics)
        result = amplitude_from(chain, system, critical, condition, wing, settings)
    motion = PrescribedMotion(chain, condition, wing.kinematics)
    start = motion.initial_state(*np.split(settings.start_tip * sign * critical.direction, 2))
    frames = _frames(motion, start, result.starts[0].periods_run, settings.homogenised)
    scene = _scene(wing, condition, motion, frames, result)
    write_recording(path, scene, blueprint(scene), notes(scene))
    return result, Path(path)


def _aligned(steps: int) -> int:
    """The next step count holding whole frames and whole envelope samples per period."""
    unit = math.lcm(FRAMES_PER_PERIOD, SAMPLES_PER_PERIOD)
    return math.ceil(steps / unit) * unit


def _frames(motion: PrescribedMotion, start, periods: int, homogenised: bool) -> ChainFrames:
    """The run's states at FRAMES_PER_PERIOD per period, one period at a time until it breaks
    or MuJoCo diverges (the last period kept is the last whole one)."""
    every = motion.steps_per_period // FRAMES_PER_PERIOD
    forces = motion.one_period_forces(homogenised)
    states, state = [start], start
    for _ in range(periods):
        try:
            block = run_rollouts(motion, state, 1, homogenised, every, forces=forces)[0]
        except SimulationDiverged:
            break
        states += list(block)
        state = block[-1]
    states = np.array(states)
    deflection = measure(motion.chain, states)
    drives = states[:, state_slices(motion.chain.model)[0]][:, motion.chain.drive_dofs]
    return ChainFrames(
        states[:, 0].copy(), states, drives, deflection.tip_deflection, deflection.tip_twist
    )


def _scene(wing, condition, motion, frames: ChainFrames, result: AmplitudeResult) -> Scene:
    run = result.starts[0]
    scale = display_scale(frames, [], float(wing.chord(np.array([1.0]))[0]), forced=True)
    periods = (frames.tau.size - 1) // FRAMES_PER_PERIOD
    centres = 2.0 * math.pi * (np.arange(run.envelope.size) + 0.5)
    envelope = np.interp(frames.tau, centres, run.envelope)
    sign = "+" if run.sign > 0 else "-"
    return Scene(
        condition=condition,
        tau=frames.tau,
        drives=frames.drives,
        chain=chain_track(
            motion.chain, frames, wing, scale, f"chain (MuJoCo, N = {result.segments})"
        ),
        models=[],
        scale=scale,
        amplitude=result.settings.start_tip,
        periods=periods,
        frames_per_period=FRAMES_PER_PERIOD,
        forced=not result.settings.homogenised,
        chain_facts={
            "segments": result.segments,
            "steps_per_period": motion.steps_per_period,
            "joint_damping": result.settings.joint_damping,
        },
        case_name=f"finite amplitude: {run.outcome}",
        description=_outcome_line(result),
        explanation=_explanation(result),
        measured_envelope=envelope,
        start_description=(
            f"Nonlinear run ({'homogenised' if result.settings.homogenised else 'forced'}) from "
            f"{sign} the critical Floquet vector, first-period tip deflection "
            f"{result.settings.start_tip:.3g} R"
        ),
    )


def _outcome_line(result: AmplitudeResult) -> str:
    run = result.starts[0]
    if run.outcome == "saturates":
        return (
            f"saturates at {100 * run.tip_deflection_amplitude:.3g} % of span, tip twist "
            f"{run.twist_amplitude_deg:.3g}°"
        )
    if run.outcome == "diverges":
        return f"the wing breaks: {run.where}"
    return f"{run.outcome} after {run.periods_run} periods"


def _explanation(result: AmplitudeResult) -> tuple[str, ...]:
    run = result.starts[0]
    mu = result.critical.multiplier
    fitted = run.linear_growth_per_period
    return (
        f"**Growth.** Critical multiplier μ = {mu.real:.5g} {mu.imag:+.3g}i (continuous-time "
        f"map, N = {result.segments}): σ = ln|μ| = {result.critical.growth_per_period:.4g} per "
        f"flap period; the run's linear phase (tip below 1 % of span) grows at "
        f"{'–' if fitted is None else f'{fitted:.4g}'}.",
        "**Envelope.** The grey curve is the largest |w|/R of each flap period (the measured "
        "amplitude envelope), through the middle of its period; in the log view the linear "
        "phase is a straight line of slope σ / ln 10, and its bend is where linear stops "
        "(docs/derivations/finite_amplitude.md).",
    )
