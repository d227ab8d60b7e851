"""Margins of a wing at its operating point: how far the nearest instability is, and damping.

At the operating point of the wing file (Phi, Theta, s = f_w1/f of its [physical] table):

* the distance in s (Phi held) and in Phi (s held) to the nearest unstable point, below and
  above, on fine lines through the point, for the modal panels' beam in vacuum and in air and
  for the chain in vacuum and in air (extrapolated in N);
* the aerodynamic damping ratio of each of the first still-air modes averaged over a stroke:
  zeta_k = <phi_k^T C_a(tau) phi_k> / (2 omega_k) with phi_k the mode at rest in air
  (M + M_a normalised), omega_k its frequency in flap frequencies and <.> the mean over one
  flap period of the linearised aerodynamic damping C_a(tau) (modal: modal.air.aero_matrices;
  chain: the added mass's velocity terms and the tabulated drag and lift, mjcf.air.continuous).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg
from flapwing.mjcf.air.continuous import CirculatoryProbe, identify_air
from flapwing.mjcf.air.still_modes import rest_matrices, still_modes
from flapwing.mjcf.chain.model import build_chain
from flapwing.mjcf.diagrams.air import compute_air_chain_diagram
from flapwing.mjcf.diagrams.ladder import compute_chain_diagram
from flapwing.modal.air.stiffness import AirStiffness
from flapwing.modal.beam.frame_form import drive_states
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.medium import AIR
from flapwing.modal.diagram import compute_diagram

from .wings import StudyWing

PERIOD_SAMPLES = 256  # of C_a(tau) over a flap period: the mean of a kinked periodic function


@dataclass(frozen=True)
class MarginSettings:
    """The lines through the operating point and the modes reported.

    Attributes
    ----------
    ratio_points, stroke_points : int
        Points of the line in s over [0, 4] and in Phi over [0, 180] deg (modal).
    chain_ratio_points, chain_stroke_points : int
        The same for the chain.
    modes : (int, int)
    segments : tuple of int
    reported_modes : int
        How many of the lowest still-air modes get a damping ratio.
    """

    ratio_points: int = 1601
    stroke_points: int = 721
    chain_ratio_points: int = 401
    chain_stroke_points: int = 181
    modes: tuple = (12, 10)
    segments: tuple = (20, 40, 80)
    reported_modes: int = 4


@dataclass(frozen=True)
class LineMargin:
    """The nearest unstable points below and above a point on one line.

    Attributes
    ----------
    below, above : float or None
        Distance to the nearest unstable point of the line at or below (above) the point;
        0 when the point itself is unstable, None when the line has none there.
    unstable_at : bool
        The verdict at the line's point nearest the operating point.
    resolution : float
        The line's step (the distances are exact to it).
    """

    below: float | None
    above: float | None
    unstable_at: bool
    resolution: float


@dataclass(frozen=True)
class MediumMargins:
    """The margins of one model in one medium.

    Attributes
    ----------
    ratio : LineMargin
        Along s, Phi held.
    stroke : LineMargin
        Along Phi (deg), s held.
    max_multiplier : float or None
        max|mu| at the operating point (None for the chain, whose lines need not hold it).
    """

    ratio: LineMargin
    stroke: LineMargin
    max_multiplier: float | None = None


@dataclass(frozen=True)
class ModeDamping:
    """The stroke-averaged aerodynamic damping ratio of one still-air mode.

    Attributes
    ----------
    family : str
        ``"bending"`` or ``"torsion"``.
    frequency_hz : float
        Its still-air frequency.
    damping_ratio : float
        zeta_k of the module docstring.
    """

    family: str
    frequency_hz: float
    damping_ratio: float


@dataclass(frozen=True)
class OperatingPoint:
    """Phi, Theta (deg) and s of a wing file's operating point.

    Attributes
    ----------
    flap_stroke_deg, feather_stroke_deg, ratio : float
    """

    flap_stroke_deg: float
    feather_stroke_deg: float
    ratio: float

    @classmethod
    def of(cls, wing: StudyWing) -> OperatingPoint:
        """The [physical] table's strokes and s = f_w1/f."""
        physical = wing.physical
        return cls(
            float(physical.flap_stroke_deg),
            float(physical.feather_stroke_deg),
            float(physical.cantilever_frequency_ratio()),
        )


def nearest_unstable(axis: np.ndarray, unstable: np.ndarray, at: float) -> LineMargin:
    """Distances from ``at`` to the nearest unstable point below and above on a line.

    Parameters
    ----------
    axis : ndarray
        Ascending.
    unstable : ndarray of bool
    at : float

    Returns
    -------
    LineMargin
    """
    nearest = int(np.argmin(np.abs(axis - at)))
    if unstable[nearest]:
        return LineMargin(below=0.0, above=0.0, unstable_at=True, resolution=_step(axis))
    below = axis[(axis <= at) & unstable]
    above = axis[(axis >= at) & unstable]
    return LineMargin(
        below=float(at - below.max()) if below.size else None,
        above=float(above.min() - at) if above.size else None,
        unstable_at=False,
        resolution=_step(axis),
    )


def _step(axis: np.ndarray) -> float:
    return float(axis[1] - axis[0]) if axis.size > 1 else 0.0


def modal_lines(wing: StudyWing, point: OperatingPoint, settings: MarginSettings) -> dict:
    """The margins of the modal beam in vacuum and in air (module docstring).

    Parameters
    ----------
    wing : StudyWing
    point : OperatingPoint
    settings : MarginSettings

    Returns
    -------
    dict of str to MediumMargins
        Keyed ``vacuum`` and ``air``.
    """
    modal = wing.modal_wing(settings.modes)
    ratios = np.linspace(0.0, 4.0, settings.ratio_points)
    strokes = np.linspace(0.0, 180.0, settings.stroke_points)
    result = {}
    for name, air in (("vacuum", None), ("air", wing.air(AIR))):
        along_s = compute_diagram(
            modal, point.feather_stroke_deg, [point.flap_stroke_deg], ratios, air=air
        )
        along_phi = compute_diagram(
            modal, point.feather_stroke_deg, strokes, [point.ratio], air=air
        )
        at = compute_diagram(
            modal, point.feather_stroke_deg, [point.flap_stroke_deg], [point.ratio], air=air
        )
        result[name] = MediumMargins(
            ratio=nearest_unstable(ratios, along_s.unstable[:, 0], point.ratio),
            stroke=nearest_unstable(strokes, along_phi.unstable[0], point.flap_stroke_deg),
            max_multiplier=float(at.max_multiplier[0, 0]),
        )
    return result


def chain_lines(wing: StudyWing, point: OperatingPoint, settings: MarginSettings, out: Path):
    """The chain's margins in vacuum and in air, extrapolated in N, kept under ``out``.

    Parameters
    ----------
    wing : StudyWing
    point : OperatingPoint
    settings : MarginSettings
    out : Path

    Returns
    -------
    dict of str to MediumMargins
        As :func:`modal_lines` (no max|mu| at the point: the lines do not hold it exactly).
    """
    chain_wing = wing.chain_wing()
    ratios = np.linspace(0.0, 4.0, settings.chain_ratio_points)[1:]
    strokes = np.linspace(0.0, 180.0, settings.chain_stroke_points)
    theta, phi, s = point.feather_stroke_deg, [point.flap_stroke_deg], [point.ratio]
    result = {}
    for name in ("vacuum", "air"):

        def diagram(strokes_, ratios_, folder, name=name):
            where = Path(out) / name / folder
            if name == "vacuum":
                return compute_chain_diagram(
                    chain_wing, theta, settings.segments, where, strokes_, ratios_
                )
            return compute_air_chain_diagram(
                chain_wing, wing.fluid(), theta, settings.segments, where, strokes_, ratios_
            )

        along_s = diagram(phi, ratios, "along-s")
        along_phi = diagram(strokes, s, "along-phi")
        result[name] = MediumMargins(
            ratio=nearest_unstable(ratios, along_s.unstable[:, 0], point.ratio),
            stroke=nearest_unstable(strokes, along_phi.unstable[0], point.flap_stroke_deg),
        )
    return result


def modal_damping_ratios(wing: StudyWing, point: OperatingPoint, settings: MarginSettings):
    """The stroke-averaged aerodynamic damping ratio of the lowest modes (module docstring).

    Parameters
    ----------
    wing : StudyWing
    point : OperatingPoint
    settings : MarginSettings

    Returns
    -------
    list of ModeDamping
        Lowest first.
    """
    modal = wing.modal_wing(settings.modes)
    stiffness = AirStiffness(
        modal, point.feather_stroke_deg, wing.physical.density_ratio(AIR)
    )  # mass-normalised with M + M_a: the still-air modes are eigenvectors of s^2 S
    squares, vectors = np.linalg.eigh(point.ratio**2 * stiffness.strain)
    tau = 2.0 * math.pi * (np.arange(PERIOD_SAMPLES) + 0.5) / PERIOD_SAMPLES
    mean = stiffness.damping(math.radians(point.flap_stroke_deg), tau).mean(axis=0)
    frequency_hz = wing.physical.flap_frequency_hz
    torsion = modal.torsion_modes
    rows = []
    for square, vector in list(zip(squares, vectors.T))[: settings.reported_modes]:
        omega = math.sqrt(square)
        shape = scipy.linalg.solve_triangular(stiffness.cholesky.T, vector, lower=False)
        mass = stiffness.mass
        kinetic = [
            float(shape[p] @ mass[p, p] @ shape[p])
            for p in (slice(0, torsion), slice(torsion, None))
        ]
        rows.append(
            ModeDamping(
                family="torsion" if kinetic[0] > kinetic[1] else "bending",
                frequency_hz=float(omega * frequency_hz),
                damping_ratio=float(vector @ mean @ vector) / (2.0 * omega),
            )
        )
    return rows


def chain_damping_ratios(
    wing: StudyWing, point: OperatingPoint, segments: int, reported: int
) -> list[ModeDamping]:
    """The chain's stroke-averaged aerodynamic damping ratios of its lowest modes at N.

    Parameters
    ----------
    wing : StudyWing
    point : OperatingPoint
    segments : int
    reported : int

    Returns
    -------
    list of ModeDamping
        As :func:`modal_damping_ratios`.
    """
    chain_wing, fluid = wing.chain_wing(), wing.fluid()
    chain = build_chain(chain_wing, segments, 1.0, fluid=fluid)  # the tables do not depend on s
    condition = FlightCondition(point.flap_stroke_deg, 1.0, point.feather_stroke_deg)
    tau = 2.0 * math.pi * (np.arange(PERIOD_SAMPLES) + 0.5) / PERIOD_SAMPLES
    table = CirculatoryProbe(chain).table(condition, chain_wing.kinematics, tau)
    added = identify_air(chain).added_mass
    drives = drive_states(condition, chain_wing.kinematics, tau)
    mean = fluid.density_ratio * (
        table.damping.mean(axis=0) + np.mean([added.matrices(d)[1] for d in drives], axis=0)
    )
    mass = rest_matrices(chain)[0]
    rows = []
    for mode in still_modes(chain_wing, fluid, segments)[:reported]:
        omega = mode.frequency_ratio * point.ratio  # over the flap frequency at s
        shape = mode.shape
        rows.append(
            ModeDamping(
                family=mode.family,
                frequency_hz=float(omega * wing.physical.flap_frequency_hz),
                damping_ratio=float(shape @ mean @ shape / (2.0 * omega * (shape @ mass @ shape))),
            )
        )
    return rows
