"""The modal models a recording shows beside the chain, sampled at the chain's frames."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.wing import WingDefinition
from flapwing.modal.response import TimeResponse, tip_response


@dataclass(frozen=True)
class ShownModel:
    """A modal model drawn beside the chain.

    Attributes
    ----------
    key : str
        Its name in entity paths (letters, digits and underscores).
    label : str
        What the legend and the notes call it.
    wing : WingDefinition
        The modal wing, its damping included.
    """

    key: str
    label: str
    wing: WingDefinition


@dataclass
class ModalRun:
    """A shown model's response from the chain's start amplitude, at the chain's frames.

    Attributes
    ----------
    model : ShownModel
    response : TimeResponse
        The tip response (Eq. 36) kept at the chain's frame times only.
    max_multiplier : float
        max|mu| over one flap period of the same propagator (``TimeResponse.metadata``).
    """

    model: ShownModel
    response: TimeResponse
    max_multiplier: float

    @property
    def growth_per_period(self) -> float:
        """sigma = ln max|mu| per flap period (docs/derivations/model.md, 4)."""
        return math.log(self.max_multiplier)


def entity_name(text: str) -> str:
    """``text`` as one entity-path part.

    Parameters
    ----------
    text : str
        E.g. a variant key, "section-20+16".

    Returns
    -------
    str
        Letters and digits, other runs as one underscore: "section_20_16".
    """
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_") or "modal"


def run_model(
    model: ShownModel,
    condition: FlightCondition,
    amplitude: float,
    periods: int,
    frames_per_period: int,
) -> ModalRun:
    """Tip response (Eq. 36) from the tip deflection ``amplitude``, at k/F flap periods.

    The response is sampled ``frames_per_period`` times per period of K(tau), which is
    2 pi or pi (half-wave symmetric kinematics); either way the chain's frame times are
    samples, and only those are kept. The sample count sets no accuracy: the response
    takes as many sub-steps per sample as its step control asks for.

    Parameters
    ----------
    model : ShownModel
    condition : FlightCondition
    amplitude : float
        The start's tip deflection w-hat(1), in the first bending mode.
    periods : int
    frames_per_period : int
        F, the chain's frames per flap period.

    Returns
    -------
    ModalRun
        With max|mu| over a flap period of the same propagator.
    """
    response = tip_response(model.wing, condition, "bending", amplitude, periods, frames_per_period)
    frame = response.tau * frames_per_period / (2.0 * math.pi)
    keep = np.flatnonzero(np.abs(frame - np.rint(frame)) < 1e-6)
    at_frames = TimeResponse(
        response.tau[keep],
        response.tip_bending[keep],
        response.tip_torsion[keep],
        response.modal[keep],
        response.flap_rate[keep],
        response.metadata,
    )
    return ModalRun(model, at_frames, response.metadata["max_multiplier"])
