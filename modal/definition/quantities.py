"""Every physical input, its allowed range, and the one function that checks it.

Each quantity is a :class:`Quantity`; calling it checks a value and returns it as a
float (or int). The same objects check the Python API (``FlightCondition``,
``WingDefinition``, the chain builder) and every command-line option, so a value is
accepted or refused the same way everywhere, with one message:
``<field> = <value>: <name> must lie in <range>``.

The ranges are physical ones: offsets and radii of gyration in chords keep the mass
centre, the centroid and the feathering axis on the chord; strokes are peak-to-peak
angles below a full turn. Where a value is legal but the computation it asks for is
unreasonable, :func:`require_budget` refuses it with the reason and the limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError


@dataclass(frozen=True)
class Quantity:
    """A named physical quantity with a closed or half-open range.

    Parameters
    ----------
    name : str
        What the quantity is, with its unit, as shown in messages and help.
    low, high : float
        The range ends.
    low_open, high_open : bool
        Whether an end is excluded.
    integer : bool
        Only integers are accepted.
    why : str
        Why the range is what it is, where that is not obvious; appended to the refusal.
    """

    name: str
    low: float
    high: float
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    why: str = ""

    @property
    def allowed(self) -> str:
        """The range in interval notation, e.g. ``[0, 360)``."""
        if self.integer:
            return f"{self.low:g}..{self.high:g}"
        return (
            f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}"
            f"{')' if self.high_open else ']'}"
        )

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies in the range, each end open or closed as declared.

        Parameters
        ----------
        value : float
            The value to test (finiteness is not checked here: see ``__call__``).

        Returns
        -------
        bool
        """
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below

    def __call__(self, value, field: str | None = None):
        """Check ``value`` and return it as float (int for integer quantities).

        Parameters
        ----------
        value : int or float
            The value given (a bool is refused even though it is an int).
        field : str, optional
            The input's name in the message; default the quantity's ``name``.

        Returns
        -------
        float or int
            ``value`` converted.

        Raises
        ------
        ParameterError
            If the value is not a finite number (an integer where required) in range.
        """
        field = field or self.name
        kind = "an integer" if self.integer else "a finite number"
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ParameterError(field, value, f"{self.name} must be {kind} in {self.allowed}")
        if self.integer and not float(value).is_integer():
            raise ParameterError(field, value, f"{self.name} must be {kind} in {self.allowed}")
        if not math.isfinite(value) or not self.contains(value):
            reason = f": {self.why}" if self.why else ""
            raise ParameterError(field, value, f"{self.name} must lie in {self.allowed}{reason}")
        return int(value) if self.integer else float(value)

    def check_samples(self, field: str, samples: np.ndarray, describe) -> None:
        """Check every sampled value of a spanwise distribution.

        Parameters
        ----------
        field : str
            The input's name in the message, e.g. ``"wing.chord"``.
        samples : ndarray
            The distribution evaluated at the check points (any shape).
        describe : object
            The distribution as the user gave it (its ``describe()``), shown as the value.

        Raises
        ------
        ParameterError
            If any sample lies outside the range; the message gives the first one.
        """
        bad = ~np.array([self.contains(float(v)) for v in np.ravel(samples)])
        if bad.any():
            worst = float(np.ravel(samples)[np.argmax(bad)])
            raise ParameterError(
                field,
                describe,
                f"{self.name} must lie in {self.allowed} on the whole span (found {worst:g})",
            )


# --- flight condition (Eqs. 28-29) ---------------------------------------------------
FLAP_STROKE = Quantity("Phi (flap stroke, peak to peak, deg)", 0.0, 360.0, high_open=True)
FEATHER_STROKE = Quantity(
    "Theta (feathering stroke, peak to peak, deg)", 0.0, 360.0, high_open=True
)
FREQUENCY_RATIO = Quantity(
    "s = omega_w1/omega (cantilever frequency over flap frequency)", 0.0, 1000.0
)
# The modal model's s = 0 is a wing without elastic stiffness, the lower edge of the paper's
# diagrams; a chain has no such limit (docs/results/reliability.md, "Two domains of s")
CHAIN_FREQUENCY_RATIO = Quantity(
    "s = omega_w1/omega of a MuJoCo chain",
    0.0,
    1000.0,
    low_open=True,
    why="s > 0 because the chain's springs and MuJoCo's step are calibrated on omega_w1 = "
    "s omega, and s = 0 leaves neither; the modal model's s = 0 (Eq. 36 without K_omega) is "
    "the lower edge of the paper's diagrams",
)

# --- damping ----------------------------------------------------------------------
MODAL_DAMPING = Quantity("zeta (the paper's modal damping 2 zeta I)", 0.0, 1.0, high_open=True)
JOINT_DAMPING = Quantity(
    "zeta_w1 (first-bending damping ratio of stiffness-proportional joint damping)",
    0.0,
    1.0,
    high_open=True,
)

# --- section properties (Eqs. 1-5), in chords; nondimensional distributions ------------
CHORD_OFFSET = Quantity("offset in chords (on the chord)", -1.0, 1.0)
GYRATION2 = Quantity("radius of gyration squared in chords^2", 0.0, 1.0)
SECTION_SCALE = Quantity("nondimensional section property (over its root reference)", 1e-4, 1e4)
CHORD = Quantity("chord over span c/R", 0.0, 1.0, low_open=True)
TORSION_BENDING_RATIO = Quantity("omega_gamma1/omega_w1", 0.0, 1000.0, low_open=True)

# --- the medium and the physical wing (definition/medium.py, wingfile/physical.py; air.md) ---
# The densest liquid at room temperature, mercury, is 13,546 kg/m^3 (CRC Handbook); the
# bound leaves room for it and refuses typing slips of orders of magnitude.
FLUID_DENSITY = Quantity("fluid density, kg/m^3", 0.0, 2.0e4)
# Glycerol is 1.41 Pa s at 20 C (CRC Handbook); quasi-steady coefficients of flapping wings
# at Re ~ 1e2-1e4 would be far outside their range long before this bound.
FLUID_VISCOSITY = Quantity("dynamic viscosity, Pa s", 0.0, 100.0)
SPAN_M = Quantity("wing span R (root to tip), m", 0.0, 100.0, low_open=True)
CHORD_M = Quantity("chord, m", 0.0, 100.0, low_open=True)
MASS_PER_LENGTH = Quantity("mass per length m', kg/m", 0.0, 1.0e4, low_open=True)
BENDING_STIFFNESS_SI = Quantity("bending stiffness EI, N m^2", 0.0, 1.0e12, low_open=True)
TORSION_STIFFNESS_SI = Quantity("torsion stiffness GJ, N m^2", 0.0, 1.0e12, low_open=True)
FLAP_FREQUENCY_HZ = Quantity("flap frequency omega/(2 pi), Hz", 0.0, 1.0e4, low_open=True)
BODY_MASS = Quantity("body mass of the flier, kg", 0.0, 1.0e4, low_open=True)
# rho-hat = rho R^2/m_0: water around a Table 2-sized wing is 3,200; the bound only refuses
# overflow-scale input.
DENSITY_RATIO = Quantity("density ratio rho R^2/m_0", 0.0, 1.0e6)
LEADING_EDGE = Quantity("leading edge ahead of the elastic axis, in chords", 0.0, 1.0)
CENTRE_OF_PRESSURE = Quantity("centre of pressure behind the leading edge, in chords", 0.0, 1.0)

# --- discretisation ------------------------------------------------------------------
MODE_COUNT = Quantity("number of assumed modes per family", 0, 24, integer=True)
SEGMENTS = Quantity("number of chain segments N", 2, 200, integer=True)
GRID = Quantity("mesh points per side", 2, 4001, integer=True)
COARSE_STRIDE = Quantity(
    "coarse level's spacing of an adaptive mesh, in mesh points", 2, 1000, integer=True
)
ADAPTIVE_MARGIN = Quantity(
    "cells of margin around an adaptive mesh's flagged cells", 0, 8, integer=True
)
MAGNUS_STEPS = Quantity("Magnus steps per flap period (even)", 8, 8192, integer=True)
ROLLOUT_PERIODS = Quantity("flap periods of restarted rollouts", 3, 1000, integer=True)
RECORD_PERIODS = Quantity("flap periods to record", 1, 100, integer=True)
RESPONSE_PERIODS = Quantity("flap periods of a time response", 0.0, 10000.0, low_open=True)
TIP_AMPLITUDE = Quantity("initial tip deflection (w-hat over R, or gamma-hat in rad)", -1.0, 1.0)
SAMPLE = Quantity("number of sampled points", 1, 10000, integer=True)
MAX_STROKE = Quantity("largest Phi of the mesh, deg", 0.0, 360.0, low_open=True, high_open=True)
MAX_RATIO = Quantity("largest s of the mesh", 0.0, 1000.0, low_open=True)
H_OMEGA_MAX = Quantity(
    "h omega_max of MuJoCo's Euler step", 0.0, 2.0, low_open=True, high_open=True
)

# --- finite amplitude (docs/derivations/finite_amplitude.md) ------------------------------
AMPLITUDE_PERIODS = Quantity("flap periods of a finite-amplitude run", 1, 100000, integer=True)
# below 1 % of span: the linear growth is fitted there; above 1e-8: far above round-off
START_TIP = Quantity("start tip deflection w-hat over R", 1e-8, 1e-2, high_open=True)
BREAKING_ANGLE = Quantity(
    "segment rotation that breaks the wing, deg", 0.0, 180.0, low_open=True, high_open=True
)


def even_magnus_steps(value, field: str | None = None) -> int:
    """Magnus steps: in range and even (the error estimate halves them).

    Parameters
    ----------
    value : int
        Magnus steps per flap period, an even integer in 8..8192.
    field : str, optional
        The input's name in the message; default the quantity's name.

    Returns
    -------
    int

    Raises
    ------
    ParameterError
        If ``value`` is not an even integer in range.
    """
    steps = MAGNUS_STEPS(value, field)
    if steps % 2:
        raise ParameterError(
            field or MAGNUS_STEPS.name,
            value,
            f"{MAGNUS_STEPS.name} must be even (the error estimate uses half)",
        )
    return steps


def tip_amplitude(value, field: str | None = None) -> float:
    """A non-zero initial tip deflection within the span.

    Parameters
    ----------
    value : float
        w-hat(1) = w/R at the tip, or gamma-hat(1) in radians; in [-1, 1], not 0.
    field : str, optional
        The input's name in the message; default the quantity's name.

    Returns
    -------
    float

    Raises
    ------
    ParameterError
        If ``value`` is zero (the response is linear: it would stay zero) or out of range.
    """
    amplitude = TIP_AMPLITUDE(value, field)
    if amplitude == 0.0:
        raise ParameterError(
            field or TIP_AMPLITUDE.name,
            value,
            f"{TIP_AMPLITUDE.name} must be non-zero (the response is linear)",
        )
    return amplitude


def require_budget(field: str, value, needed: float, limit: float, what: str) -> None:
    """Refuse a legal input whose computation would need more than ``limit``.

    Parameters
    ----------
    field, value : str, object
        The input responsible, as named in the message.
    needed, limit : float
        The cost it asks for and the most that is allowed, in the unit ``what``.
    what : str
        The unit of cost, e.g. "steps per flap period".

    Raises
    ------
    ParameterError
        If ``needed > limit``.
    """
    if needed > limit:
        raise ParameterError(
            field, value, f"needs {needed:.3g} {what}; at most {limit:.3g} are allowed"
        )
