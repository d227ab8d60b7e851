"""Lateral buckling records shared by ``flapwing buckling`` and the ``lateral-buckling`` case.

The modal coefficient comes from modal.beam.buckling, the chain's per N from mjcf.linear.buckling;
the chain's values are extrapolated in N here (docs/derivations/buckling.md).
"""

from __future__ import annotations

from flapwing.mjcf.chain.model import BEND_TWIST
from flapwing.mjcf.linear.buckling import chain_critical_load
from flapwing.modal.solvers.extrapolation import Extrapolation, richardson

# The chain's measured order in N (bend-twist 1.03, twist-bend 0.96 on N = 20/40/80,
# docs/derivations/buckling.md): used when a ladder has two values or is not yet asymptotic.
CHAIN_ORDER = 1.0


def chain_coefficient(wing, load: str, segments: int, hinge_order: str = BEND_TWIST) -> float:
    """The chain's coefficient at one N (a picklable work item of the validation sweep).

    Parameters
    ----------
    wing : WingDefinition
    load : {"tip", "uniform", "linear"}
    segments : int
    hinge_order : {"bend-twist", "twist-bend"}

    Returns
    -------
    float
    """
    return chain_critical_load(wing, load, segments, hinge_order).coefficient


def extrapolate(values) -> Extrapolation:
    """The chain's limit in N from coefficients at N doubling (Richardson, observed order).

    Parameters
    ----------
    values : sequence of float
        At least two, at N doubling each time.

    Returns
    -------
    Extrapolation
        modal.solvers.extrapolation.richardson with the chain's fallback order CHAIN_ORDER.
    """
    return richardson(list(values), CHAIN_ORDER)


def textbook_difference(textbook: float | None, value: float | None) -> float | None:
    """value / textbook - 1, or None without a textbook value or a value.

    Parameters
    ----------
    textbook : float or None
        modal.beam.buckling.textbook_value.
    value : float or None
        A computed coefficient.
    """
    if textbook is None or value is None:
        return None
    return value / textbook - 1.0
