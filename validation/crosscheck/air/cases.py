"""The cross-checks of the wing in air: still-air modes, rigid flapping forces, air vs helium.

Three case kinds of their own (the Floquet ValidationCase compares multipliers; these compare
frequencies, forces and forced responses), each with its tolerances and their reasons
(docs/derivations/air.md section 7):

* :class:`StillAirCase` (``still-air``): the first bending and torsion modes at rest in
  vacuum, air and helium, modal against the chain, the frequency drop against strip theory,
  the amplitude-dependent damping of both models, beside the published measurements;
* :class:`RigidFlapCase` (``rigid-flap-forces``): lift and drag of the rigid wing over a
  stroke from MuJoCo's fluid model (with the supplied added mass) against the blade-element
  model, term by term, and the two wings' mean lift against the moth's weight;
* :class:`AirHeliumCase` (``air-vs-helium``): Combes & Daniel's experiment, the Manduca wing
  flapped at its wing-beat frequency and stroke in air, helium and vacuum, the chain's
  nonlinear forced orbit against the modal model's linear forced response.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from flapwing.modal.wingfile.config import load_wing_file
from flapwing.modal.wingfile.examples import example_wing_file
from flapwing.modal.wingfile.physical import PhysicalWing, table2_physical

MEDIA = ("vacuum", "air", "helium")
# frequencies, modal against the chain extrapolated in N: the target asked of the two models
MODAL_CHAIN_TOLERANCE = 0.01
# the frequency drop against the strip-theory estimate: strip theory has no coupling through
# the offset CG and plate beyond the vacuum mode's (Rayleigh) or none at all (closed form)
STRIP_TOLERANCE = 0.03
# tip amplitudes of the harmonic-balance damping: 5 % of the span in bending (2.6 mm on
# Manduca), 0.1 rad of twist; quadratic drag makes zeta_eq proportional to them
BENDING_AMPLITUDE, TORSION_AMPLITUDE = 0.05, 0.1
# the mean lift of the rigid stroke, chain against the blade-element model: both use
# Dickinson's C_L (the chain's Kutta lift is fitted to its peak, mjcf.chain.fluid) and the same
# added mass; what is left is the velocity's reference point (measured 0.7 %)
MEAN_LIFT_TOLERANCE = 0.02
# MuJoCo's thin-plate drag is (pi/2) C_blunt at every incidence: its ratio to the fits'
# drag is predicted from the stroke's incidences (docs/derivations/air.md section 7.2)
DRAG_RATIO_TOLERANCE = 0.05
# the peak tip deflection of the forced orbit, chain against modal, where both orbits exist
# and attract: the chain's drag is twice the fits' (the thin-plate finding, which damps the
# orbit more), it is nonlinear at w ~ 0.2 R ((w/R)^2 ~ 4 %), and the coupled chain converges
# at first order in N (a few % at N = 10); 15 % is their sum, measured 8 % in air
FORCED_TOLERANCE = 0.15
# ... and only where the linear modal orbit is within the linear range: a peak tip deflection
# up to 0.3 R, where the geometric terms the chain has and the modal model lacks are of order
# (w/R)^2 = 9 %, inside the tolerance. The soft Manduca wing's modal orbit in air, 1.02 R
# (beyond the span), is a linear model outside its range, not a prediction to compare.
LINEAR_TIP_DEFLECTION = 0.3


def manduca() -> PhysicalWing:
    """The Manduca sexta forewing of examples/manduca_sexta.toml."""
    return load_wing_file(example_wing_file("manduca_sexta.toml")).physical


@dataclass(frozen=True)
class StillAirCase:
    """Still-air modes of physical wings in vacuum, air and helium, both models.

    Attributes
    ----------
    name, description : str
    wings : tuple of (str, PhysicalWing)
        Labelled wings; the modal model uses each wing's own modes.
    media : tuple of str
        Names of modal.definition.medium media; the first is the reference (vacuum).
    amplitudes : dict of str to float
        The tip amplitude of the harmonic-balance damping per family.
    tolerance, strip_tolerance : float
        Relative: modal frequency against the chain's extrapolated one; the frequency drop
        against the strip-theory estimate.
    notes : tuple of str
    """

    name: str
    description: str
    wings: tuple
    media: tuple = MEDIA
    amplitudes: dict = field(
        default_factory=lambda: {"bending": BENDING_AMPLITUDE, "torsion": TORSION_AMPLITUDE}
    )
    tolerance: float = MODAL_CHAIN_TOLERANCE
    strip_tolerance: float = STRIP_TOLERANCE
    notes: tuple = ()


@dataclass(frozen=True)
class RigidFlapCase:
    """The rigid wing's lift and drag over a stroke, chain against blade elements.

    Attributes
    ----------
    name, description : str
    wing : PhysicalWing
        With its operating point (flap and feather strokes) and body mass.
    medium : str
    samples : int
        Uniform samples over the stroke.
    mean_lift_tolerance, drag_ratio_tolerance : float
    notes : tuple of str
    """

    name: str
    description: str
    wing: PhysicalWing
    medium: str = "air"
    samples: int = 256
    mean_lift_tolerance: float = MEAN_LIFT_TOLERANCE
    drag_ratio_tolerance: float = DRAG_RATIO_TOLERANCE
    notes: tuple = ()


@dataclass(frozen=True)
class AirHeliumCase:
    """The forced response of the flapping wing in air, helium and vacuum, both models.

    Attributes
    ----------
    name, description : str
    wings : tuple of (str, PhysicalWing)
        Labelled wings, each at its own operating point.
    media : tuple of str
    modes : (int, int)
        N_w, N_gamma of the modal model (section-rigid lag, k_A = 0: like with like).
    tolerance : float or None
        Relative, on the peak tip deflection, modal against chain where both orbits
        exist and attract (None: reported).
    notes : tuple of str
    """

    name: str
    description: str
    wings: tuple
    media: tuple = MEDIA
    modes: tuple = (4, 2)
    tolerance: float | None = FORCED_TOLERANCE
    notes: tuple = ()


def combes_daniel_stiffness(wing: PhysicalWing) -> PhysicalWing:
    """The wing with the spanwise EI of Combes & Daniel's scaling, GJ at Table 2's ratio.

    Combes & Daniel (2003, J. Exp. Biol. 206:2979, Fig. 4A) fit the spanwise flexural
    stiffness of 16 species as log EI = 2.97 log(span) + 0.08 (r^2 = 0.95); read in
    consistent metric units (EI in uN m^2, span in cm) it gives 1.63e-4 N m^2 at
    R = 52.2 mm (examples/manduca_sexta.toml explains the reading). GJ keeps the FEM's
    ratio of first frequencies, 88/31.

    Parameters
    ----------
    wing : PhysicalWing

    Returns
    -------
    PhysicalWing
    """
    span_cm = wing.span_m * 100.0
    bending = 10.0 ** (2.97 * math.log10(span_cm) + 0.08) * 1e-6
    factor = bending / wing.root_bending_stiffness
    return replace(
        wing,
        bending_stiffness_n_m2=bending,
        torsion_stiffness_n_m2=wing.root_torsion_stiffness * factor,
    )


def air_cases() -> dict:
    """The built-in air cases, by name: still-air, rigid-flap-forces, air-vs-helium."""
    moth = manduca()
    cases = (
        StillAirCase(
            "still-air",
            "first bending and torsion modes at rest in vacuum, air and helium",
            (("Table 2 at its physical size", table2_physical(12, 10)), ("Manduca", moth)),
        ),
        RigidFlapCase(
            "rigid-flap-forces",
            "lift and drag of the rigid Manduca wing over its hovering stroke in air",
            moth,
        ),
        AirHeliumCase(
            "air-vs-helium",
            "Combes & Daniel's experiment: the Manduca wing flapped in air, helium, vacuum",
            (
                ("Manduca, EI from the FEM frequency (s = 1.24)", moth),
                ("Manduca, EI from Combes & Daniel's scaling", combes_daniel_stiffness(moth)),
            ),
        ),
    )
    return {case.name: case for case in cases}
