"""The notes panel of a recording: what runs, how to read the views, and the growth rates."""

from __future__ import annotations

import math

from flapwing.modal.solvers.resolution import point_resolution

from . import colours
from .entities import PER_PERIOD, TIMELINE
from .scene import STILL, Scene


def notes(scene: Scene) -> str:
    """Markdown for the /notes entity of ``scene``.

    Parameters
    ----------
    scene : Scene

    Returns
    -------
    str
    """
    parts = [
        f"# {scene.case_name or 'flapwing chain'}",
        f"*{scene.description}*" if scene.description else "",
        _run(scene),
        _growth(scene),
        *scene.explanation,
        _colours(scene),
        _views(scene),
        _angles(scene),
        _time(),
        _twist(scene),
    ]
    return "\n\n".join(part for part in parts if part)


def _run(scene: Scene) -> str:
    facts, c = scene.chain_facts, scene.condition
    kind = (
        "Forced (physical) run from rest: the inertial loading bends the wing"
        if scene.forced
        else f"Homogenised run from a tip deflection w/R = {scene.amplitude:.3g} (the first "
        "bending mode of each model)"
    )
    kind = scene.start_description or kind
    damping = facts["joint_damping"]
    damped = f", joint damping ζ_w1 = {damping:g}" if damping else ""
    return (
        f"**What runs.** {kind}, {scene.periods} flap periods, at Φ = {c.flap_stroke_deg:g}°, "
        f"s = ω_w1/ω = {c.cantilever_frequency_ratio:g}, Θ = {c.feather_stroke_deg:g}°. "
        f"MuJoCo chain of N = {facts['segments']} segments, {facts['steps_per_period']} steps "
        f"per flap period{damped}."
    )


def _growth(scene: Scene) -> str:
    if scene.sigma is None:
        return ""
    lines = [
        "**Growth per flap period** σ = ln max|μ| (docs/derivations/model.md, 4): each period multiplies "
        "the response by e^σ = max|μ|; σ > 0 is unstable.",
        "",
        f"- white, the chain (N = {scene.chain_facts['segments']}, restarted rollouts): "
        f"max|μ| = {math.exp(scene.sigma):.4g}, σ = {scene.sigma:.4g}"
        + _unresolved(scene.chain_resolution),
    ]
    for index, model in enumerate(scene.models):
        ratio = model.max_multiplier / math.exp(scene.sigma)
        lines.append(
            f"- {colours.model_colour_name(index)}, {model.label}: predicts max|μ| = "
            f"{model.max_multiplier:.4g}, σ = {math.log(model.max_multiplier):.4g} "
            f"({ratio:.3g} × the chain's max|μ|)"
            + _unresolved(point_resolution(model.max_multiplier))
        )
    lines += [
        "",
        f"Envelope {scene.envelope_amplitude:.3g} exp(σ τ/2π), the chain's σ, through the "
        "largest peak of the last period: the first-mode start is not the dominant Floquet "
        "mode, which takes over within the first periods.",
    ]
    return "\n".join(lines)


def _unresolved(resolution) -> str:
    """ " — not resolved (reasons)" where the value is not a number of the wing."""
    if resolution is None or resolution.resolved:
        return ""
    return f" — **not resolved** ({', '.join(resolution.reasons)}: only the verdict holds)"


def _colours(scene: Scene) -> str:
    modal = (
        " Modal models in the colours above: dots in the plots, outlines on the chain in the "
        "world frame, surfaces side by side in the feather frame."
        if scene.models
        else ""
    )
    return (
        "**Colours.** Surfaces by normal deflection: blue −w, grey 0, red +w, full colour at "
        f"|w| = {scene.full_colour / scene.scale:.3g} R (the bar beyond the tip). White: the "
        f"MuJoCo chain, a line in the plots.{modal} Dark grey wireframe: the rigid wing; grey "
        "curves: the envelope; yellow: the hinge and the clamped EA root."
    )


def _views(scene: Scene) -> str:
    return (
        "**3D views.** Top: the world frame, z the flap axis, the grey arc the rigid tip's "
        "stroke. Bottom: the feather frame (x span, y chord towards the leading edge, z normal "
        "= +w): flapping and feathering removed, only the deformation moves. "
        f"**Deformation × {scene.scale:.4g}** in both (chain: every hinge angle × "
        f"{scene.scale:.3g}; modal: w and γ × {scene.scale:.3g}); the plots are not scaled."
    )


def _angles(scene: Scene) -> str:
    stroke = scene.condition.feather_stroke_deg
    common = "**Angles** (Eqs. 28–29): φ = (Φ/2) φ̂(τ), θ = π/2 + (Θ/2) θ̂(τ)."
    if stroke == 0.0:
        return (
            common + " Θ = 0 holds the chord vertical (feather angle θ = 90°, nose up) all "
            "stroke long: the wing sweeps edge first and bends in the stroke plane, like a "
            "lagging rotor blade."
        )
    return (
        common + f" Θ = {stroke:g}° turns the chord between {90 - stroke / 2:g}° and "
        f"{90 + stroke / 2:g}° from the stroke plane (90°: vertical)."
    )


def _time() -> str:
    return (
        f"**Time.** The timeline `{TIMELINE}` counts hundredths of a flap period: "
        f"{PER_PERIOD} is one period (τ = 2π), so the ticks 100, 200, … are whole periods."
    )


def _twist(scene: Scene) -> str:
    if scene.twist_moves:
        return ""
    return (
        f"**Twist.** The tip twist γ stays at round-off (below {STILL:g} × the tip bending) on "
        "every wing, so it is not plotted: bending and torsion are decoupled for this wing and "
        "motion (at Θ = 0 with e = e_A = 0, docs/derivations/model.md, 3), and a bending start never "
        "twists it."
    )
