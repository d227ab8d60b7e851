"""Convergence of the MuJoCo chain in N (segments) and hinge order, against the modal model."""

from __future__ import annotations

import math

from flapwing.mjcf.calibration import build_chain
from flapwing.mjcf.growth import linearized_monodromy
from flapwing.mjcf.motion import PrescribedMotion
from flapwing.modal.floquet import FlightCondition, floquet
from flapwing.modal.wing import baseline

POINT = FlightCondition(180.0, 0.873, 0.0)
CASES = (
    ("bending-lag (e = e_A = 0)", dict(cg_offset=0.0, centroid_offset=0.0), ("bend-twist",),
     dict(cg_offset=0.0, centroid_offset=0.0, bending_modes=12, torsion_modes=6)),
    ("coupled (e = -0.1c)", dict(), ("bend-twist", "twist-bend"),
     dict(area_gyration2=0.0, bending_modes=12, torsion_modes=10)),
)


def chain_values(wing_overrides: dict, hinge_order: str, segments, condition=POINT) -> list[float]:
    wing = baseline(**wing_overrides)
    values = []
    for count in segments:
        chain = build_chain(wing, count, condition.cantilever_frequency_ratio, hinge_order)
        motion = PrescribedMotion(chain, condition, wing.kinematics)
        values.append(linearized_monodromy(motion, scheme="forward").max_multiplier)
    return values


def study(segments=(10, 20, 40)) -> str:
    lines = [f"Point: Phi = {POINT.flap_stroke_deg:g} deg, s = {POINT.cantilever_frequency_ratio}, Theta = 0. "
             "max|mu| of the chain (linearised monodromy, forward differences) against N; Richardson assumes order 2.", ""]
    for label, overrides, orders, modal_overrides in CASES:
        modal = floquet(baseline(**modal_overrides), POINT).max_multiplier
        lines += [f"### {label}", "", f"modal reference ({modal_overrides.get('bending_modes')} + "
                  f"{modal_overrides.get('torsion_modes')} modes, k_A = {'0' if 'area_gyration2' in modal_overrides else 'as wing'}): "
                  f"{modal:.5f}", "", "| hinge order | " + " | ".join(f"N = {n}" for n in segments) +
                  " | Richardson | observed order | vs modal |", "|---|" + "---|" * (len(segments) + 3)]
        for order in orders:
            values = chain_values(overrides, order, segments)
            richardson = values[-1] + (values[-1] - values[-2]) / 3.0
            observed = (math.log2(abs(values[-3] - values[-2]) / abs(values[-2] - values[-1]))
                        if len(values) >= 3 and values[-2] != values[-1] else float("nan"))
            lines.append(f"| {order} | " + " | ".join(f"{v:.5f}" for v in values) +
                         f" | {richardson:.5f} | {observed:.2f} | {100 * (richardson / modal - 1):+.2f} % |")
        lines.append("")
    return "\n".join(lines)
