"""Everything a recording draws, computed before anything is written.

The chain and each modal model become a :class:`WingTrack`: its displayed sections per
frame in the feather frame (deformation multiplied by one scale common to all wings, so
their sizes compare), its rigid sections and its unscaled tip values. The envelope of the
tip response, A exp(sigma tau / 2 pi), grows at the chain's fitted rate sigma and is
anchored at the last period, where the dominant Floquet mode has taken over.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.solvers.resolution import Resolution

from . import colours
from .chain_frames import ChainFrames, chain_sections, chain_stations
from .entities import PER_PERIOD
from .models import ModalRun
from .sections import LEADING_EDGE, MODAL_STATIONS, modal_sections, modal_shape

DISPLAY_TIP = 0.15  # the largest displayed deflection of a tip edge, in R: visible, not folded
STILL = 1e-8  # a tip twist below STILL x max|w-hat| is round-off: the wing does not twist


@dataclass
class WingTrack:
    """One drawn wing over the recording.

    Attributes
    ----------
    key, label : str
        Entity-path name and the legend's name.
    colour : tuple of int
    sections : ndarray (F, S, 3, 3)
        Displayed LE, EA, TE per frame and station, in the feather frame.
    rigid : ndarray (S, 3, 3)
        The undeformed wing.
    tip_bending, tip_torsion : ndarray (F,)
        Unscaled w-hat (over R) and gamma-hat (rad) at the tip.
    max_multiplier : float or None
        Its Floquet max|mu| (the chain's: the rollout estimator; None for a forced run).
    """

    key: str
    label: str
    colour: tuple
    sections: np.ndarray
    rigid: np.ndarray
    tip_bending: np.ndarray
    tip_torsion: np.ndarray
    max_multiplier: float | None = None


@dataclass
class Scene:
    """The chain, the modal models and the run's facts, ready to be written.

    Attributes
    ----------
    condition : FlightCondition
    tau : ndarray (F,)
        The frames' nondimensional times.
    drives : ndarray (F, 2)
        The flap and feather angles phi, theta (rad) at the frames.
    chain : WingTrack
    models : list of WingTrack
        The modal models, in the order of their colours.
    scale : float
        The deformation scale common to all wings (:func:`display_scale`).
    amplitude : float
        The start's tip deflection (over R).
    periods, frames_per_period : int
        Flap periods recorded and frames per period.
    forced : bool
        The physical run from rest instead of the homogenised one.
    chain_facts : dict
        ``segments``, ``steps_per_period`` and ``joint_damping`` (zeta_w1) of the chain.
    case_name, description : str
        The notes' title and the line under it.
    explanation : tuple of str
        Markdown paragraphs added to the notes.
    sigma : float or None
        The chain's growth per flap period, None for a forced run.
    envelope_amplitude : float or None
        A of the envelope A exp(sigma tau / 2 pi) (:func:`anchored_amplitude`).
    """

    condition: FlightCondition
    tau: np.ndarray
    drives: np.ndarray  # (F, 2) phi, theta in rad
    chain: WingTrack
    models: list
    scale: float
    amplitude: float
    periods: int
    frames_per_period: int
    forced: bool
    chain_facts: dict  # segments, steps_per_period, joint_damping
    case_name: str = ""
    description: str = ""
    explanation: tuple = ()
    sigma: float | None = None  # the chain's growth per flap period
    envelope_amplitude: float | None = None
    chain_resolution: Resolution | None = None  # of sigma (modal.solvers.resolution)
    measured_envelope: np.ndarray | None = None  # a finite-amplitude run's, at the frames
    start_description: str = ""  # replaces the homogenised run's start in the notes

    @property
    def envelope_label(self) -> str:
        """The envelope's legend name."""
        return "amplitude envelope" if self.measured_envelope is not None else "envelope, chain's σ"

    @property
    def sequence(self) -> np.ndarray:
        """Frame times in hundredths of a flap period (the recording's timeline)."""
        return np.arange(self.tau.size) * (PER_PERIOD // self.frames_per_period)

    @property
    def wings(self) -> list:
        """The chain, then the modal models."""
        return [self.chain, *self.models]

    @property
    def twist_moves(self) -> bool:
        """Whether any wing twists beyond round-off (else no twist is plotted)."""
        largest = max(np.abs(w.tip_bending).max() for w in self.wings)
        return max(np.abs(w.tip_torsion).max() for w in self.wings) > STILL * largest

    @property
    def full_colour(self) -> float:
        """The displayed normal deflection drawn in full colour: the largest of any vertex."""
        return max(float(np.abs(w.sections[..., 2]).max()) for w in self.wings) or 1.0

    def envelope(self) -> np.ndarray | None:
        """A exp(sigma tau / 2 pi) at the frames (or the measured envelope of a
        finite-amplitude run), or None for a forced run."""
        if self.measured_envelope is not None:
            return self.measured_envelope
        if self.sigma is None:
            return None
        return self.envelope_amplitude * np.exp(self.sigma * self.tau / (2.0 * math.pi))

    def rotations(self) -> np.ndarray:
        """(F, 3, 3) the feathering axes (Fig. 2) in world axes: R_z(phi) R_x(theta)."""
        phi, theta = self.drives[:, 0], self.drives[:, 1]
        c, s = np.cos(phi), np.sin(phi)
        ct, st = np.cos(theta), np.sin(theta)
        zero, one = np.zeros_like(phi), np.ones_like(phi)
        flap = np.stack([[c, -s, zero], [s, c, zero], [zero, zero, one]]).transpose(2, 0, 1)
        feather = np.stack([[one, zero, zero], [zero, ct, -st], [zero, st, ct]]).transpose(2, 0, 1)
        return flap @ feather


def display_scale(
    frames: ChainFrames, runs: list[ModalRun], tip_chord: float, forced: bool
) -> float:
    """The one deformation scale of all wings, so that their sizes compare.

    Parameters
    ----------
    frames : ChainFrames
    runs : list of ModalRun
    tip_chord : float
        c-hat at the tip.
    forced : bool
        A forced run's deflection is physical and never drawn smaller than it is; the
        homogenised runs are linear, their size arbitrary (a modal model growing faster than
        the chain can end far beyond the chain's 0.02 R), so they may be shrunk.

    Returns
    -------
    float
        The factor that brings the largest tip-section deflection of any wing, bending plus
        the twist's lever to the trailing edge, to DISPLAY_TIP (the feathering case twists
        most).
    """
    lever = (1.0 - LEADING_EDGE) * tip_chord
    tips = [(frames.tip_bending, frames.tip_torsion)] + [
        (r.response.tip_bending, r.response.tip_torsion) for r in runs
    ]
    largest = max(float(np.max(np.abs(w) + lever * np.abs(g))) for w, g in tips)
    scale = DISPLAY_TIP / max(largest, 1e-12)
    return max(1.0, scale) if forced else scale


def anchored_amplitude(tau: np.ndarray, tip: np.ndarray, sigma: float, per_period: int) -> float:
    """A of the envelope A exp(sigma tau / 2 pi) through the highest peak of the last period.

    Parameters
    ----------
    tau, tip : ndarray (F,)
        The frames and the chain's tip w-hat.
    sigma : float
        The chain's growth per flap period.
    per_period : int
        Frames per flap period.

    Returns
    -------
    float
    """
    last = slice(max(0, tau.size - per_period - 1), tau.size)
    return float(np.max(np.abs(tip[last]) * np.exp(-sigma * tau[last] / (2.0 * math.pi))))


def chain_track(chain, frames: ChainFrames, wing, scale: float, label: str) -> WingTrack:
    """The chain as drawn: hinge angles times ``scale`` through MuJoCo's kinematics.

    Parameters
    ----------
    chain : ChainModel
    frames : ChainFrames
    wing : WingDefinition
        Its chord distribution draws the sections.
    scale : float
    label : str

    Returns
    -------
    WingTrack
    """
    chord = wing.chord(chain_stations(chain))
    sections = np.array([chain_sections(chain, state, scale, chord) for state in frames.states])
    rigid = chain_sections(chain, frames.states[0], 0.0, chord)
    return WingTrack(
        "chain", label, colours.CHAIN, sections, rigid, frames.tip_bending, frames.tip_torsion
    )


def modal_track(run: ModalRun, scale: float, colour) -> WingTrack:
    """A modal model as drawn: w and gamma of its modal coordinates times ``scale``.

    Parameters
    ----------
    run : ModalRun
    scale : float
    colour : tuple of int

    Returns
    -------
    WingTrack
    """
    wing = run.model.wing
    xi = np.linspace(0.0, 1.0, MODAL_STATIONS)
    chord = wing.chord(xi)
    axis_offset = wing.axis_offset(xi) * chord  # e_O c: the EA ahead of the feathering axis
    w, gamma = modal_shape(run.response.modal, wing.torsion_modes, xi)
    sections = np.array(
        [modal_sections(scale * a, scale * b, xi, chord, axis_offset) for a, b in zip(w, gamma)]
    )
    rigid = modal_sections(np.zeros(xi.size), np.zeros(xi.size), xi, chord, axis_offset)
    response = run.response
    return WingTrack(
        run.model.key,
        run.model.label,
        colour,
        sections,
        rigid,
        response.tip_bending,
        response.tip_torsion,
        run.max_multiplier,
    )
