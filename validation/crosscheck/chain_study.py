"""Convergence of the MuJoCo chain in N (segments) and hinge order, against the modal model.

The chain values are continuous-time linearised monodromies (mjcf.linear.continuous), so the
table shows the discretisation in N alone, with no time-step error mixed in.
"""

from __future__ import annotations

from flapwing.mjcf.chain.model import BEND_TWIST, HINGE_ORDERS, build_chain
from flapwing.mjcf.linear.continuous import continuous_monodromy
from flapwing.modal.definition.conditions import REFERENCE_POINT, FlightCondition
from flapwing.modal.definition.wing import baseline
from flapwing.modal.floquet import floquet
from flapwing.modal.solvers.extrapolation import observed_order, richardson

POINT = FlightCondition(*REFERENCE_POINT)
CASES = (
    (
        "bending-lag (e = e_A = 0)",
        dict(cg_offset=0.0, centroid_offset=0.0),
        (BEND_TWIST,),
        dict(cg_offset=0.0, centroid_offset=0.0, bending_modes=12, torsion_modes=6),
    ),
    (
        "coupled (e = -0.1c)",
        dict(),
        HINGE_ORDERS,
        dict(area_gyration2=0.0, bending_modes=12, torsion_modes=10),
    ),
)


def chain_values(wing_overrides: dict, hinge_order: str, segments, condition=POINT) -> list[float]:
    """max|mu| of the continuous-time chain map at each N.

    Parameters
    ----------
    wing_overrides : dict
        ``baseline(**wing_overrides)`` is the chain's wing.
    hinge_order : {"bend-twist", "twist-bend"}
    segments : sequence of int
        The values of N.
    condition : FlightCondition, optional
        Default Phi = 180 deg, s = 0.873, Theta = 0.

    Returns
    -------
    list of float
    """
    wing = baseline(**wing_overrides)
    return [
        continuous_monodromy(
            build_chain(wing, count, condition.cantilever_frequency_ratio, hinge_order),
            condition,
            wing.kinematics,
        ).max_multiplier
        for count in segments
    ]


def study(segments=(10, 20, 40, 80)) -> str:
    """The chain convergence study (``CASES`` at ``POINT``) as Markdown.

    Parameters
    ----------
    segments : sequence of int, optional
        The values of N, doubling (default 10, 20, 40, 80).

    Returns
    -------
    str
        Per case the modal reference and, per hinge order, max|mu| against N with the
        observed order and the Richardson limit.
    """
    lines = [
        "# Chain convergence in N and hinge order",
        "",
        f"Point: Phi = {POINT.flap_stroke_deg:g} deg, s = {POINT.cantilever_frequency_ratio}, "
        "Theta = 0. "
        "max|mu| of the chain (continuous-time linearised monodromy) against N; Richardson with "
        "the "
        "observed order of the last three N.",
        "",
    ]
    for label, overrides, orders, modal_overrides in CASES:
        modal = floquet(baseline(**modal_overrides), POINT).max_multiplier
        lines += [
            f"### {label}",
            "",
            f"modal reference ({modal_overrides.get('bending_modes')} + "
            f"{modal_overrides.get('torsion_modes')} modes, k_A = "
            f"{'0' if 'area_gyration2' in modal_overrides else 'as wing'}): "
            f"{modal:.5f}",
            "",
            "| hinge order | "
            + " | ".join(f"N = {n}" for n in segments)
            + " | observed order | extrapolated | vs modal |",
            "|---|" + "---|" * (len(segments) + 3),
        ]
        for order in orders:
            values = chain_values(overrides, order, segments)
            limit, used, observed = richardson(values, 1.0)
            measured = observed_order(values)
            order_text = "converged" if used is None else f"{used:.2f}"
            tail = (
                f" | {order_text} | {limit:.5f} | {100 * (limit / modal - 1):+.2f} % |"
                if observed
                else f" | {'non-monotone' if measured is None else f'{measured:.2f}'} | – | – |"
            )
            lines.append(f"| {order} | " + " | ".join(f"{v:.5f}" for v in values) + tail)
        lines.append("")
    return "\n".join(lines)
