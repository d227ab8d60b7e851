"""Convergence tables of the modal model: multipliers against mode count and time step."""

from __future__ import annotations

import math

import numpy as np
from flapwing.modal.definition.conditions import REFERENCE_POINT, FlightCondition
from flapwing.modal.definition.wing import baseline
from flapwing.modal.floquet import floquet

CONVERGENCE_MODE_LADDER = ((1, 1), (2, 1), (4, 2), (6, 3), (8, 4), (12, 6), (16, 8), (24, 12))
POINTS = (
    ("Phi = 180, s = 0.873, Theta = 0", FlightCondition(*REFERENCE_POINT)),
    ("Phi = 150, s = 0.85, Theta = 120", FlightCondition(150.0, 0.85, 120.0)),
    ("Phi = 150, s = 0.44, Theta = 0", FlightCondition(150.0, 0.44, 0.0)),
)


def convergence_in_modes(ladder=CONVERGENCE_MODE_LADDER, points=POINTS, wing=None) -> dict:
    """max|mu| at each point against the mode counts (N_w, N_gamma).

    Parameters
    ----------
    ladder : sequence of (int, int), optional
        (N_w, N_gamma) rungs (default ``CONVERGENCE_MODE_LADDER``, 1+1 to 24+12).
    points : sequence of (str, FlightCondition), optional
        Labelled points (default ``POINTS``).
    wing : WingDefinition, optional
        Default ``baseline()``; its mode counts are replaced by each rung.

    Returns
    -------
    dict
        ``{"points": [labels], "rows": [{"bending", "torsion", "max_multiplier": [...]}]}``.
    """
    wing = wing or baseline()
    rows = []
    for bending, torsion in ladder:
        modal = wing.with_modes(bending, torsion)
        rows.append(
            {
                "bending": bending,
                "torsion": torsion,
                "max_multiplier": [
                    floquet(modal, condition).max_multiplier for _, condition in points
                ],
            }
        )
    return {"points": [label for label, _ in points], "rows": rows}


def step_convergence(condition=POINTS[1][1], steps=(10, 20, 40, 80), wing=None) -> dict:
    """The monodromy's error against the splitting's step count, and the observed order.

    Parameters
    ----------
    condition : FlightCondition, optional
        Default Phi = 150 deg, s = 0.85, Theta = 120 deg.
    steps : sequence of int, optional
        Steps over the integrated period (pi or 2 pi); the reference uses 16 times the
        last.
    wing : WingDefinition, optional
        Default ``baseline()``.

    Returns
    -------
    dict
        ``steps``, ``errors`` (max abs entry error of Q) and ``observed_orders`` (log2 of
        successive error ratios).
    """
    wing = wing or baseline()
    reference = floquet(wing, condition, steps=16 * steps[-1]).monodromy
    errors = [
        float(np.abs(floquet(wing, condition, steps=n).monodromy - reference).max()) for n in steps
    ]
    orders = [math.log2(a / b) for a, b in zip(errors, errors[1:])]
    return {"steps": list(steps), "errors": errors, "observed_orders": orders}


def markdown(modes: dict, steps: dict) -> str:
    """Markdown tables of :func:`convergence_in_modes` and :func:`step_convergence`.

    Parameters
    ----------
    modes : dict
        The result of :func:`convergence_in_modes`.
    steps : dict
        The result of :func:`step_convergence`.

    Returns
    -------
    str
    """
    lines = [
        "# Convergence in modes and in the time step",
        "",
        "| N_w + N_gamma | " + " | ".join(modes["points"]) + " |",
        "|---|" + "---|" * len(modes["points"]),
    ]
    for row in modes["rows"]:
        lines.append(
            f"| {row['bending']} + {row['torsion']} | "
            + " | ".join(f"{v:.6f}" for v in row["max_multiplier"])
            + " |"
        )
    lines += ["", "| steps per pi | max abs error of Q | observed order |", "|---|---|---|"]
    for index, (n, error) in enumerate(zip(steps["steps"], steps["errors"])):
        order = f"{steps['observed_orders'][index - 1]:.2f}" if index else ""
        lines.append(f"| {n} | {error:.3e} | {order} |")
    return "\n".join(lines) + "\n"
