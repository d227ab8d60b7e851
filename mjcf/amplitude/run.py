"""The nonlinear rollouts of a finite-amplitude run, in blocks of whole flap periods.

Every start (one per sign of the critical vector) is advanced by batched ``mujoco.rollout``
calls of BLOCK_PERIODS periods (mjcf.chain.rollouts.run_rollouts), or in a fluid by the air
step (mjcf.air.stepping.sampled_air_rollouts), sampled ``per_period`` times per period. After
each block the deflection is measured (mjcf.chain.deflection) and the start is classified as
soon as its outcome is known (:func:`verdict`, docs/derivations/finite_amplitude.md, section
3); finished starts leave the batch. A divergence reported in a batch is attributed by running
that block again per start: the runs are independent per item, so this changes no number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from flapwing.modal.definition.errors import SimulationDiverged

from ..air.stepping import AirStepper, air_period_forces, sampled_air_rollouts
from ..chain.deflection import measure
from ..chain.motion import PrescribedMotion
from ..chain.rollouts import run_rollouts
from .envelope import period_envelope

BLOCK_PERIODS = 5
GROWN = 10.0  # the envelope has grown once it exceeds 10 x the start
NOT_GROWN = 2.0  # below 2 x the start at the end: the start did not grow (decays)
FALLBACK = 0.5  # undamped: the beat's maximum is passed when the envelope halves ...
CONFIRM_PERIODS = 10  # ... and stays below half for this long (a quasi-periodic wobble
# of the envelope dips below half and rises again)
PLATEAU_PERIODS = 10  # the envelope maximum this long before the end: bounded
SETTLE_PERIODS = 10  # damped: the envelope steady over this many periods
SETTLE_TOLERANCE = 1e-3  # relative change per period of a steady envelope
STABLE_PERIODS = 20  # a linearly stable start that has not grown after this many: decays


@dataclass
class StartTrack:
    """One start's samples and state as the run advances.

    Attributes
    ----------
    sign : int
        +1 or -1: the start is sign x the critical direction; 0: the forced run's reference,
        started on the linear forced orbit without a perturbation.
    state : ndarray
        The state at the last whole period: FULLPHYSICS, or AIR_STATE in a fluid
        (mjcf.air.stepping; the same time, qpos and qvel first).
    tip, twist, rotation, segment : list of ndarray
        Per block: tip deflection (total), tip twist (rad), largest segment rotation (rad)
        and which segment, at every sample.
    period_states : list of ndarray
        The state at the end of every period (for the energy window).
    outcome : str or None
        Set once known.
    where : str or None
        Where it diverged.
    """

    sign: int
    state: np.ndarray
    tip: list = field(default_factory=list)
    twist: list = field(default_factory=list)
    rotation: list = field(default_factory=list)
    segment: list = field(default_factory=list)
    period_states: list = field(default_factory=list)
    outcome: str | None = None
    where: str | None = None

    def series(self, name: str) -> np.ndarray:
        """All samples of ``tip``, ``twist``, ``rotation`` or ``segment`` so far."""
        parts = getattr(self, name)
        return np.concatenate(parts) if parts else np.zeros(0)


@dataclass(frozen=True)
class RunPlan:
    """What every start shares: the motion, the drive, the reference orbit and the limits.

    Attributes
    ----------
    motion : PrescribedMotion
        Its steps per period a multiple of ``per_period``.
    homogenised : bool
    per_period : int
        Samples per flap period.
    reference_tip, reference_twist : ndarray (per_period,)
        The linear forced orbit's tip deflection and twist at the sample phases (zero for
        a homogenised run): the growth is measured on the deviation from it.
    start_tip : float
    periods : int
    breaking_angle : float
        rad.
    damped : bool
        Whether the chain dissipates (joint damping, or a fluid).
    stable : bool
        The critical multiplier's verdict.
    growth_per_period : float
        ln max|mu|: a linearly unstable start that has not doubled is ``unsettled`` when the
        periods run are too few for this growth to double it, ``decays`` otherwise.
    stepper : AirStepper or None
        In a fluid, the step with the added mass on the left (mjcf.air.stepping); None in
        vacuum (MuJoCo's own step, batched by ``mujoco.rollout``).
    """

    motion: PrescribedMotion
    homogenised: bool
    per_period: int
    reference_tip: np.ndarray
    reference_twist: np.ndarray
    start_tip: float
    periods: int
    breaking_angle: float
    damped: bool
    stable: bool
    growth_per_period: float = 0.0
    stepper: AirStepper | None = None


def advance(plan: RunPlan, tracks: list[StartTrack], progress=None) -> None:
    """Run the tracks block by block until each has an outcome (module docstring).

    Parameters
    ----------
    plan : RunPlan
    tracks : list of StartTrack
        Updated in place.
    progress : callable, optional
        ``progress(done_periods, total_periods)`` after every block.
    """
    motion = plan.motion
    if plan.stepper is None:
        forces = motion.one_period_forces(plan.homogenised)
    else:
        forces = air_period_forces(motion, plan.stepper, plan.homogenised)
    every = motion.steps_per_period // plan.per_period
    done = 0
    while done < plan.periods and any(t.outcome is None for t in tracks if t.sign):
        block = min(BLOCK_PERIODS, plan.periods - done)
        running = [t for t in tracks if t.outcome is None]
        for track, (pieces, error) in zip(running, _run_block(plan, running, block, every, forces)):
            periods = done
            for samples in pieces:
                if track.outcome != "diverges":  # broken: nothing after it is kept
                    _record(plan, track, samples, periods)
                periods += len(samples) // plan.per_period
            if error and track.outcome != "diverges":  # error's times count from its period
                track.outcome = "diverges"
                track.where = f"in flap period {periods + 1} (times from its start): {error}"
        done += block
        reference = _reference(tracks)
        for track in running:
            if track.outcome is None and track.sign:
                if reference is not None and reference.outcome == "diverges":
                    track.outcome, track.where = (
                        "diverges",
                        f"the forced response {reference.where}",
                    )
                else:
                    track.outcome = verdict(plan, track, reference, final=done >= plan.periods)
        if progress:
            progress(done, plan.periods)
    if reference := _reference(tracks):
        reference.outcome = reference.outcome or "forced"


def _reference(tracks: list[StartTrack]) -> StartTrack | None:
    return next((t for t in tracks if t.sign == 0), None)


def _run_block(plan: RunPlan, running, block: int, every: int, forces) -> list[tuple]:
    """Per running track, (its block's samples as pieces of whole periods, MuJoCo's error).

    All tracks run as one batch; if MuJoCo reports a divergence, each track runs again
    alone, one period at a time, so that the periods before the divergence are kept and
    the track that diverged is named.
    """
    starts = np.array([t.state for t in running])
    try:
        return [([samples], None) for samples in _rollout(plan, starts, block, every, forces)]
    except SimulationDiverged:
        pass
    results = []
    for track in running:
        pieces, state, error = [], track.state, None
        for _ in range(block):
            try:
                samples = _rollout(plan, state[None], 1, every, forces)[0]
            except SimulationDiverged as exception:
                error = str(exception)
                break
            pieces.append(samples)
            state = samples[-1]
        results.append((pieces, error))
    return results


def _rollout(plan: RunPlan, starts, block, every, forces) -> np.ndarray:
    if plan.stepper is not None:
        return sampled_air_rollouts(plan.motion, plan.stepper, forces, starts, block, every)
    return run_rollouts(plan.motion, starts, block, plan.homogenised, every, forces=forces)


def _record(plan: RunPlan, track: StartTrack, samples: np.ndarray, done: int) -> None:
    """Measure a block's samples, keep them, and stop the track where the wing breaks."""
    deflection = measure(plan.motion.chain, samples)
    track.tip.append(deflection.tip_deflection)
    track.twist.append(deflection.tip_twist)
    track.rotation.append(deflection.segment_rotation)
    track.segment.append(deflection.rotated_segment)
    track.period_states += list(samples[plan.per_period - 1 :: plan.per_period])
    track.state = samples[-1]
    broken = np.flatnonzero(deflection.segment_rotation > plan.breaking_angle)
    if broken.size:
        k = int(broken[0])
        time = 2.0 * math.pi * (done + (k + 1) / plan.per_period)
        track.outcome = "diverges"
        track.where = (
            f"segment {deflection.rotated_segment[k]} of {plan.motion.chain.layout.segments} "
            f"turned {math.degrees(deflection.segment_rotation[k]):.0f} deg from the rigid "
            f"wing (beyond {math.degrees(plan.breaking_angle):g} deg) at t = {time:.4g} "
            f"(flap period {time / (2.0 * math.pi):.2f}), tip deflection "
            f"{deflection.tip_deflection[k]:+.3g} R"
        )


def deviation(plan: RunPlan, track: StartTrack, reference: StartTrack | None = None):
    """Tip deflection and twist samples minus the reference's: the growing part.

    Parameters
    ----------
    plan : RunPlan
    track : StartTrack
    reference : StartTrack, optional
        The forced run's unperturbed track (over the samples both have); default the plan's
        reference orbit (zero for a homogenised run, the linear forced orbit for the forced
        reference itself).

    Returns
    -------
    tip, twist : ndarray
        Per sample, over R and in rad.
    """
    tip, twist = track.series("tip"), track.series("twist")
    if reference is not None:
        count = min(tip.size, reference.series("tip").size)
        count -= count % plan.per_period
        return (
            tip[:count] - reference.series("tip")[:count],
            twist[:count] - reference.series("twist")[:count],
        )
    periods = tip.size // plan.per_period
    return (
        tip - np.tile(plan.reference_tip, periods),
        twist - np.tile(plan.reference_twist, periods),
    )


def verdict(
    plan: RunPlan, track: StartTrack, reference: StartTrack | None, final: bool
) -> str | None:
    """The outcome once it is known, else None (docs/derivations/finite_amplitude.md, section 3).

    Parameters
    ----------
    plan : RunPlan
    track : StartTrack
    reference : StartTrack or None
        The forced run's unperturbed track (the deviation is taken from it).
    final : bool
        Whether the last period has been run.

    Returns
    -------
    str or None
        "saturates", "decays", "unsettled" or None (not yet known).
    """
    envelope = period_envelope(deviation(plan, track, reference)[0], plan.per_period)
    start, peak = plan.start_tip, float(envelope.max())
    grown = peak >= GROWN * start
    recent = envelope[-CONFIRM_PERIODS:]
    returned = envelope.size > CONFIRM_PERIODS and recent.max() < FALLBACK * peak
    if grown and not plan.damped and returned:
        return "saturates"  # the beat's maximum is passed
    if grown and plan.damped and settled(envelope):
        return "saturates"  # the limit cycle
    if plan.stable and not grown and envelope.size >= STABLE_PERIODS:
        return "decays"
    if not final:
        return None
    if peak <= NOT_GROWN * start:  # too few periods for a linear growth to double: unsettled
        too_short = not plan.stable and plan.growth_per_period * envelope.size < math.log(NOT_GROWN)
        return "unsettled" if too_short else "decays"
    if grown and int(np.argmax(envelope)) <= envelope.size - PLATEAU_PERIODS:
        return "saturates"  # bounded: its maximum lies well before the end
    return "unsettled"


def settled(envelope: np.ndarray) -> bool:
    """Whether a damped run's envelope has been steady over the last SETTLE_PERIODS periods
    (relative change per period at most SETTLE_TOLERANCE): a limit cycle.

    Parameters
    ----------
    envelope : ndarray
        Per flap period.

    Returns
    -------
    bool
    """
    if envelope.size <= SETTLE_PERIODS:
        return False
    last = envelope[-SETTLE_PERIODS - 1 :]
    return bool(np.all(np.abs(np.diff(last)) <= SETTLE_TOLERANCE * last[1:]))
