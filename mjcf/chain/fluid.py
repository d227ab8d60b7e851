"""MuJoCo's ellipsoid fluid model on the chain: one thin plate per segment
(docs/derivations/air_chain.md).

Each segment body (and the clamped root piece on the feather frame) carries a massless box
geom of span L, chord c and thickness t = THICKNESS_RATIO c, centred on the mid-chord (the
leading edge 0.21c ahead of the EA by default, as on the modal model), with
``fluidshape="ellipsoid"``. MuJoCo then applies to every plate, at its centre and from its
own 6D velocity, the terms of its ellipsoid model: blunt and slender drag, angular drag, Kutta
and Magnus lift, and the velocity-dependent (gyroscopic) part of added mass. It leaves out the
acceleration reaction of added mass; mjcf.air.added_mass supplies it, with the strip-theory
virtual masses written into ``geom_fluid`` after compilation (:func:`apply_strip_added_mass`),
because MuJoCo's own values for a short, wide ellipsoid are not those of a strip of a wing
(their sum over N segments falls as 1/N).

For a thin ellipsoid (t/c -> 0) MuJoCo's projected area ``A_proj`` is the full ellipse area
pi L c / 4 at every angle of attack alpha >> t/c (measured and derived in
docs/derivations/air_chain.md), so
on a strip of area S = L c the model gives the force coefficients

    C_D = (pi/2) C_blunt (any alpha),   C_L = (pi/4) C_K sin(2 alpha),

and a twist-rate torque rho C_angular (4 pi/15) L b^4 |omega| omega about the mid-chord
(b = c/2) against rho C_N L b^4 |omega| omega / 4 from strips of normal-force coefficient
C_N. :data:`FLAT_PLATE` sets them from the flapping-wing fits of Dickinson, Lehmann & Sane
(1999, Science 284:1954), C_D(alpha) = 1.92 - 1.55 cos(2.04 alpha - 9.82 deg) and
C_L(alpha) = 0.225 + 1.58 sin(2.13 alpha - 7.20 deg): C_D at alpha = 90 deg (the stroke of an
unfeathered wing, where the fit and MuJoCo's constant C_D then also give the same damping
derivative) and C_L at its peak.

The medium enters through the density ratio rho_hat = rho R^2 / m_0 alone (the realisation has
R = m_0 = omega = 1, so MuJoCo's density is rho_hat). MuJoCo's viscosity stays 0: its viscous
terms are Stokes' law for the equivalent sphere of each geom, built for Re <~ 10, and summed
over N plates they grow as N instead of converging; flapping wings fly at Re ~ 1e2-1e4.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import mujoco
import numpy as np
from flapwing.modal.air.blade_element import NORBERG_LEADING_EDGE, QuasiSteadyModel
from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.wing import WingDefinition

THICKNESS_RATIO = 0.01  # t/c of the plates: the thin-plate limit, alpha >> t/c in flight
PLATE_PREFIX = "plate_"
ROOT_PLATE = "plate_root"
DENSITY_RATIO = qty.Quantity("density ratio rho R^2/m_0", 0.0, 1e5)

# Dickinson, Lehmann & Sane (1999, Science 284:1954), Robofly fits, alpha in degrees
DRAG_AT_NORMAL_INCIDENCE = 1.92 - 1.55 * math.cos(math.radians(2.04 * 90.0 - 9.82))  # 3.461
PEAK_LIFT = 0.225 + 1.58  # at 2.13 alpha - 7.20 = 90 deg, alpha = 45.6 deg


@dataclass(frozen=True)
class FluidCoefficients:
    """The five numbers of MuJoCo's ``fluidcoef`` (its fluid-forces documentation).

    Attributes
    ----------
    blunt_drag, slender_drag, angular_drag : float
        C_D,blunt, C_D,slender, C_D,angular.
    kutta_lift, magnus_lift : float
        C_K and C_M.
    """

    blunt_drag: float
    slender_drag: float
    angular_drag: float
    kutta_lift: float
    magnus_lift: float

    def attribute(self) -> str:
        """The ``fluidcoef`` attribute text, at full double precision."""
        return " ".join(f"{v:.17g}" for v in self.as_tuple())

    def as_tuple(self) -> tuple[float, float, float, float, float]:
        """(blunt, slender, angular, Kutta, Magnus), MuJoCo's order."""
        return (
            self.blunt_drag,
            self.slender_drag,
            self.angular_drag,
            self.kutta_lift,
            self.magnus_lift,
        )


MUJOCO_DEFAULT = FluidCoefficients(0.5, 0.25, 1.5, 1.0, 1.0)
# Module docstring: C_D = (pi/2) C_blunt, C_L = (pi/4) C_K sin 2 alpha, C_angular from the
# strips' normal-force coefficient C_N = C_D(90 deg). C_slender = 0: on a thin plate the
# slender term acts only within alpha ~ t/c of edge-on and, about the chord and normal axes,
# with the inertia of the chord-wide ellipse, a property of the short segment and not of the
# wing. C_M = 0: MuJoCo's Magnus force scales with the ellipsoid's volume, so with thickness;
# the rotational circulation of a pitching plate is not modelled on the chain.
FLAT_PLATE = FluidCoefficients(
    blunt_drag=2.0 * DRAG_AT_NORMAL_INCIDENCE / math.pi,
    slender_drag=0.0,
    angular_drag=15.0 * DRAG_AT_NORMAL_INCIDENCE / (16.0 * math.pi),
    kutta_lift=4.0 * PEAK_LIFT / math.pi,
    magnus_lift=0.0,
)


NO_DRAG_OR_LIFT = FluidCoefficients(0.0, 0.0, 0.0, 0.0, 0.0)
CENTROID = "centroid"


@dataclass(frozen=True)
class ChainFluid:
    """The medium around the chain, nondimensional (docs/derivations/air_chain.md).

    Attributes
    ----------
    density_ratio : float
        rho_hat = rho R^2 / m_0, in [0, 1e5]; 0 is vacuum, and then the chain is built
        exactly as without a fluid.
    law : QuasiSteadyModel or FluidCoefficients
        The plates' drag and lift. A QuasiSteadyModel (default, all loads on): the modal
        model's flat-plate law applied plate by plate (mjcf.air.plate_law), MuJoCo's ellipsoid
        model carrying the added mass only (``fluidcoef`` all 0), and the added mass on or
        off with the law's switch. A FluidCoefficients: MuJoCo's own ellipsoid drag and lift
        with these ``fluidcoef`` (e.g. :data:`FLAT_PLATE`), added mass always on.
    thickness_ratio : float
        t/c of the plates (default THICKNESS_RATIO), in (0, 0.5].
    leading_edge : float, "centroid" or None
        The plates' leading edge ahead of the EA, in chords, in [0, 1]: the mid-chord is
        (leading_edge - 1/2) c ahead of the EA. None (default): the law's, a
        QuasiSteadyModel's ``leading_edge`` (so that both models load the same plate), else
        Norberg's 0.21 (modal.air.blade_element). A number must equal a QuasiSteadyModel
        law's. "centroid" (MuJoCo's law only): the mid-chord at the wing's own area
        centroid, e_A c ahead of the EA.

    Raises
    ------
    ParameterError
        A value out of range, or a leading edge the plate law does not have.
    """

    density_ratio: float
    law: QuasiSteadyModel | FluidCoefficients = QuasiSteadyModel()
    thickness_ratio: float = THICKNESS_RATIO
    leading_edge: float | str | None = None

    def __post_init__(self):
        object.__setattr__(
            self, "density_ratio", DENSITY_RATIO(self.density_ratio, "density_ratio")
        )
        qty.Quantity("plate thickness over chord", 0.0, 0.5, low_open=True)(
            self.thickness_ratio, "thickness_ratio"
        )
        if not isinstance(self.law, QuasiSteadyModel | FluidCoefficients):
            raise ParameterError("law", self.law, "must be a QuasiSteadyModel or FluidCoefficients")
        edge, plate_law = self.leading_edge, isinstance(self.law, QuasiSteadyModel)
        if edge == CENTROID and plate_law:
            raise ParameterError(
                "leading_edge", edge, "the plate law loads the modal model's plate: a number"
            )
        if edge is not None and edge != CENTROID:
            qty.Quantity("leading edge ahead of the EA, chords", 0.0, 1.0)(edge, "leading_edge")
            if plate_law and edge != self.law.leading_edge:
                raise ParameterError(
                    "leading_edge",
                    edge,
                    f"must be the plate law's {self.law.leading_edge:g} (set it in the law)",
                )

    @property
    def is_vacuum(self) -> bool:
        """Density exactly zero: no fluid geom or option is written."""
        return self.density_ratio == 0.0

    @property
    def plate_law(self) -> QuasiSteadyModel | None:
        """The flat-plate law (a QuasiSteadyModel), or None for MuJoCo's drag and lift."""
        return self.law if isinstance(self.law, QuasiSteadyModel) else None

    @property
    def coefficients(self) -> FluidCoefficients:
        """The ``fluidcoef`` written on the plates (all 0 under the plate law)."""
        return NO_DRAG_OR_LIFT if self.plate_law is not None else self.law

    @property
    def has_added_mass(self) -> bool:
        """Whether the plates carry the strip-theory added mass (the law's switch)."""
        return self.plate_law is None or self.plate_law.added_mass

    @property
    def plate_leading_edge(self) -> float | None:
        """The plates' leading edge ahead of the EA in chords; None: at the area centroid."""
        if self.leading_edge == CENTROID:
            return None
        if self.leading_edge is not None:
            return float(self.leading_edge)
        law = self.plate_law
        return NORBERG_LEADING_EDGE if law is None else law.leading_edge

    def describe(self) -> dict:
        """JSON-ready record for chain metadata."""
        law = self.plate_law
        loads = (
            {"plate_law": law.describe()}
            if law is not None
            else {"fluidcoef": list(self.law.as_tuple())}
        )
        return {
            "density_ratio": self.density_ratio,
            **loads,
            "thickness_ratio": self.thickness_ratio,
            "leading_edge": self.plate_leading_edge,
            "added_mass": "strip theory (rho pi b^2 normal, rho pi b^4/8 pitch), reaction supplied"
            if self.has_added_mass
            else "off",
        }


@dataclass(frozen=True)
class PlateStrips:
    """The flat-plate strips the chain carries: the root piece first, then segments 1..N.

    Lengths over R (R = 1).

    Attributes
    ----------
    spans : ndarray, shape (N + 1,)
        Spanwise length of each plate (D/2 for the root piece and the tip body).
    centres : ndarray, shape (N + 1,)
        Spanwise position of each plate's centre.
    chords : ndarray, shape (N + 1,)
        c at each centre.
    mid_chord_offsets : ndarray, shape (N + 1,)
        e_A c at each centre: the mid-chord ahead of the EA (a flat plate's area centroid).
    thicknesses : ndarray, shape (N + 1,)
        t = thickness_ratio c.
    added_mass : bool
        Whether the plates carry the strip-theory added mass (ChainFluid.has_added_mass).
    """

    spans: np.ndarray
    centres: np.ndarray
    chords: np.ndarray
    mid_chord_offsets: np.ndarray
    thicknesses: np.ndarray
    added_mass: bool = True


def plate_strips(wing: WingDefinition, layout, fluid: ChainFluid) -> PlateStrips:
    """One strip per rigid piece of the chain, sampled at its spanwise centre.

    Parameters
    ----------
    wing : WingDefinition
        Its chord and centroid-offset distributions.
    layout : ChainLayout
    fluid : ChainFluid
        Its thickness ratio and leading edge.

    Returns
    -------
    PlateStrips
    """
    half = 0.5 * layout.element
    spans = np.concatenate([[half], layout.body_lengths()])
    centres = np.concatenate([[0.5 * half], layout.body_middles()])
    chords = wing.chord(centres)
    if fluid.plate_leading_edge is None:
        middles = wing.centroid_offset(centres) * chords
    else:
        middles = (fluid.plate_leading_edge - 0.5) * chords
    return PlateStrips(
        spans, centres, chords, middles, fluid.thickness_ratio * chords, fluid.has_added_mass
    )


def _number(values) -> str:
    return " ".join(f"{float(v):.17g}" for v in np.atleast_1d(values))


def add_plate(
    body: ET.Element, name: str, strips: PlateStrips, index: int, centre, coefficients
) -> None:
    """A massless, contact-free box geom with MuJoCo's ellipsoid fluid model on ``body``.

    Parameters
    ----------
    body : xml.etree.ElementTree.Element
        The MJCF body.
    name : str
    strips : PlateStrips
    index : int
        Which strip (0: the root piece).
    centre : sequence of 3 float
        The plate's centre in the body frame.
    coefficients : FluidCoefficients
    """
    size = (
        0.5 * strips.spans[index],
        0.5 * strips.chords[index],
        0.5 * strips.thicknesses[index],
    )
    ET.SubElement(
        body,
        "geom",
        name=name,
        type="box",
        size=_number(size),
        pos=_number(centre),
        contype="0",
        conaffinity="0",
        mass="0",
        fluidshape="ellipsoid",
        fluidcoef=coefficients.attribute(),
    )


def strip_added_mass(span: float, chord: float) -> tuple[np.ndarray, np.ndarray]:
    """Potential-flow added mass of a flat strip per unit density, in its own axes.

    Normal translation rho pi b^2 L and pitch about the mid-chord rho pi b^4 L / 8 per strip
    of span L (b = c/2): the non-circulatory terms of the 2D flat plate (Theodorsen 1935,
    NACA Report 496: apparent mass pi rho b^2, pitch inertia pi rho b^4 (1/8 + a^2) about
    an axis a b behind the mid-chord). Roll about the chord axis rho pi b^2 L^3 / 12 is the
    normal added mass spread over the span; nothing in the plane of a plate of zero
    thickness.

    Parameters
    ----------
    span, chord : float
        L and c.

    Returns
    -------
    virtual_mass, virtual_inertia : ndarray, shape (3,)
        In the plate's axes (x span, y chord, z normal), per unit density, as MuJoCo's
        ``geom_fluid`` stores them.
    """
    b2 = (0.5 * chord) ** 2
    virtual_mass = np.array([0.0, 0.0, math.pi * b2 * span])
    virtual_inertia = np.array([math.pi * b2 * b2 * span / 8.0, math.pi * b2 * span**3 / 12.0, 0.0])
    return virtual_mass, virtual_inertia


def plate_geoms(model: mujoco.MjModel) -> np.ndarray:
    """Ids of the geoms that carry MuJoCo's ellipsoid fluid model (``geom_fluid[0] > 0``).

    Parameters
    ----------
    model : mujoco.MjModel

    Returns
    -------
    ndarray of int
    """
    return np.flatnonzero(model.geom_fluid[:, 0] > 0.0)


def apply_strip_added_mass(model: mujoco.MjModel, strips: PlateStrips) -> None:
    """Write the strip-theory virtual mass and inertia into the plates' ``geom_fluid``.

    Zeros where the strips carry no added mass (``strips.added_mass`` False).

    The plates are found by name (``plate_root``, ``plate_01``, ...). MuJoCo's velocity-
    dependent added-mass terms then use these values, and so does mjcf.air.added_mass.

    Parameters
    ----------
    model : mujoco.MjModel
        Changed in place.
    strips : PlateStrips
    """
    names = [ROOT_PLATE] + [f"{PLATE_PREFIX}{j:02d}" for j in range(1, strips.spans.size)]
    for index, name in enumerate(names):
        geom = model.geom(name).id
        mass, inertia = strip_added_mass(strips.spans[index], strips.chords[index])
        model.geom_fluid[geom, 6:9] = mass if strips.added_mass else 0.0
        model.geom_fluid[geom, 9:12] = inertia if strips.added_mass else 0.0
