"""Wings in physical units: the [physical] table of a wing file, and back to SI.

A wing given by its span R, chord c(x), mass per length m'(x), bending and torsion
stiffnesses EI(x), GJ(x) and flap frequency f converts exactly to the paper's nondimensional
model (docs/derivations/air.md section 1):

* distributions over their root values, m-hat = m'/m_0, EI-hat = EI/EI_0, GJ-hat = GJ/GJ_0
  (Eq. 27), and c-hat = c/R (Eq. 25); offsets and radii of gyration stay in chords (Eqs. 1-5);
* omega_w1 = sqrt((lambda R)^4_w1 EI_0 / (m_0 R^4)) and omega_gamma1 = sqrt((lambda R)^2_gamma1
  GJ_0 / (m_0 R^4)) (Eqs. 32-35, with the eigenvalues of the wing's own assumed modes and real
  distributions), so s = omega_w1/omega with omega = 2 pi f and the ratio
  omega_gamma1/omega_w1 of K_omega (Eq. 36) follow;
* for a medium of density rho, the density ratio rho_hat = rho R^2 / m_0, the one group the
  aerodynamic loads add, and the classic mass ratio mu = m_0 / (pi rho b_0^2), b_0 = c_0/2, at
  the reference (root) section.

Back to SI: time tau/omega, lengths times R, frequencies (over omega) times f, a load per
unit span times m_0 omega^2 R, a force times m_0 omega^2 R^2 and a moment times
m_0 omega^2 R^3 (the scales of Eq. 30 divided through by m_0 omega^2 R^3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
import scipy.linalg

from ..beam.matrices import modal_matrices, modal_system
from ..beam.quadrature import span_quadrature
from ..definition import distributions as dist
from ..definition import quantities as qty
from ..definition.damping import UNDAMPED, Damping
from ..definition.errors import ParameterError
from ..definition.kinematics import HARMONIC, Kinematics
from ..definition.medium import Medium
from ..definition.wing import WingDefinition

# The section properties that stay in chords, with the names and defaults of [wing] (Eqs. 1-5).
CHORD_FRACTIONS = (
    "cg_offset",
    "centroid_offset",
    "axis_offset",
    "mass_gyration2",
    "area_gyration2",
)

_SI_DISTRIBUTIONS = {
    "chord_m": qty.CHORD_M,
    "mass_per_length_kg_m": qty.MASS_PER_LENGTH,
    "bending_stiffness_n_m2": qty.BENDING_STIFFNESS_SI,
    "torsion_stiffness_n_m2": qty.TORSION_STIFFNESS_SI,
}


@dataclass(frozen=True)
class _Scaled:
    """A distribution divided by a positive number (hashable, so wings stay cacheable)."""

    distribution: object
    scale: float

    def __call__(self, xi):
        return self.distribution(xi) / self.scale


def _divided(distribution: dist.Distribution, scale: float) -> dist.Distribution:
    """distribution / scale, exactly: a constant over itself is 1.0, a table's root 1.0."""
    if isinstance(distribution, dist.Constant):
        return dist.Constant(distribution.value / scale)
    if isinstance(distribution, dist.Table):
        return dist.Table(distribution.xi, tuple(v / scale for v in distribution.values))
    return dist.Function(_Scaled(distribution, scale), f"{distribution.label} / {scale:g}")


def _root(distribution: dist.Distribution) -> float:
    return float(distribution(np.zeros(1))[0])


# A refused nondimensional distribution is named by the [physical] key it came from.
_PHYSICAL_NAMES = {
    "wing.mass": "physical.mass_per_length_kg_m (over its root value)",
    "wing.bending_stiffness": "physical.bending_stiffness_n_m2 (over its root value)",
    "wing.torsion_stiffness": "physical.torsion_stiffness_n_m2 (over its root value)",
    "wing.chord": "physical.chord_m (over span_m)",
}


def _in_physical_terms(error: ParameterError) -> ParameterError:
    field_name = _PHYSICAL_NAMES.get(error.field)
    if field_name is None:
        field_name = error.field.replace("wing.", "physical.", 1)
    return ParameterError(field_name, error.value, error.allowed)


@dataclass(frozen=True)
class PhysicalWing:
    """A wing in SI units: the [physical] table of a wing file (docs/derivations/air.md section 1).

    Distributions are numbers, ``{xi, values}`` tables or callables of xi = x/R, as in
    :class:`WingDefinition`; the offsets and radii of gyration are in chords, as there.

    Attributes
    ----------
    span_m : float
        R, root to tip, in (0, 100] m.
    chord_m : Distribution
        c(xi) in m, positive and at most R.
    mass_per_length_kg_m : Distribution
        m'(xi) in kg/m, positive; its root value is m_0.
    bending_stiffness_n_m2, torsion_stiffness_n_m2 : Distribution
        EI(xi), GJ(xi) in N m^2, positive; their root values are EI_0, GJ_0.
    flap_frequency_hz : float
        f = omega/(2 pi), in (0, 1e4] Hz.
    cg_offset, centroid_offset, axis_offset, mass_gyration2, area_gyration2 : Distribution
        e/c, e_A/c, e_O/c, k_m^2/c^2, k_A^2/c^2 (Eqs. 1-5; defaults Table 2).
    bending_modes, torsion_modes : int
        N_w, N_gamma (default 2 and 1).
    kinematics : Kinematics
        The shapes phi-hat, theta-hat (default harmonic).
    damping : Damping
        Structural damping of the nondimensional model (default undamped).
    lag_kinematics : {"paper", "section"}
        As in :class:`WingDefinition` (default "paper").
    flap_stroke_deg, feather_stroke_deg : float or None
        The flier's own Phi and Theta (peak to peak), its operating point, when known.
    body_mass_kg : float or None
        The flier's body mass, for its weight, when known.

    Raises
    ------
    ParameterError
        If a value is out of range, or the nondimensional wing it converts to is refused.
    """

    span_m: float
    chord_m: dist.Distribution
    mass_per_length_kg_m: dist.Distribution
    bending_stiffness_n_m2: dist.Distribution
    torsion_stiffness_n_m2: dist.Distribution
    flap_frequency_hz: float
    cg_offset: dist.Distribution = -0.10
    centroid_offset: dist.Distribution = -0.10
    axis_offset: dist.Distribution = 0.10
    mass_gyration2: dist.Distribution = 0.068
    area_gyration2: dist.Distribution = 0.068
    bending_modes: int = 2
    torsion_modes: int = 1
    kinematics: Kinematics = field(default=HARMONIC)
    damping: Damping = field(default=UNDAMPED)
    lag_kinematics: str = "paper"
    flap_stroke_deg: float | None = None
    feather_stroke_deg: float | None = None
    body_mass_kg: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "span_m", qty.SPAN_M(self.span_m, "physical.span_m"))
        object.__setattr__(
            self,
            "flap_frequency_hz",
            qty.FLAP_FREQUENCY_HZ(self.flap_frequency_hz, "physical.flap_frequency_hz"),
        )
        sampled = dist.check_points()
        for name, quantity in _SI_DISTRIBUTIONS.items():
            value = dist.as_distribution(f"physical.{name}", getattr(self, name))
            quantity.check_samples(f"physical.{name}", value(sampled), value.describe())
            object.__setattr__(self, name, value)
        for name in CHORD_FRACTIONS:  # their ranges are checked by WingDefinition
            value = dist.as_distribution(f"physical.{name}", getattr(self, name))
            object.__setattr__(self, name, value)
        for name, quantity in (
            ("flap_stroke_deg", qty.FLAP_STROKE),
            ("feather_stroke_deg", qty.FEATHER_STROKE),
            ("body_mass_kg", qty.BODY_MASS),
        ):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, quantity(getattr(self, name), f"physical.{name}"))
        self.wing()  # every nondimensional check runs now, not at first use

    # --- reference scales (docs/derivations/air.md section 1)
    # ---------------------------------------
    @property
    def angular_frequency(self) -> float:
        """omega = 2 pi f in rad/s, the unit of 1/time (tau = omega t, Eq. 23)."""
        return 2.0 * math.pi * self.flap_frequency_hz

    @property
    def root_mass_per_length(self) -> float:
        """m_0 = m'(0) in kg/m, the unit of mass per length (Eq. 27)."""
        return _root(self.mass_per_length_kg_m)

    @property
    def root_bending_stiffness(self) -> float:
        """EI_0 = EI(0) in N m^2 (Eq. 33)."""
        return _root(self.bending_stiffness_n_m2)

    @property
    def root_torsion_stiffness(self) -> float:
        """GJ_0 = GJ(0) in N m^2 (Eq. 32)."""
        return _root(self.torsion_stiffness_n_m2)

    @property
    def root_chord(self) -> float:
        """c_0 = c(0) in m, the chord of the reference section."""
        return _root(self.chord_m)

    # --- the nondimensional model ------------------------------------------------------
    def wing(self) -> WingDefinition:
        """The nondimensional wing: distributions over root values, c/R, Eqs. (32-35).

        Returns
        -------
        WingDefinition
            With ``torsion_bending_ratio`` = omega_gamma1/omega_w1 from the wing's own
            assumed modes (docs/derivations/air.md section 1).

        Raises
        ------
        ParameterError
            If a nondimensional distribution or the frequency ratio is out of range.
        """
        return self._wing

    @cached_property
    def _wing(self) -> WingDefinition:
        scaled = self._unit_ratio_wing
        ratio = math.sqrt(
            self._torsion_eigenvalue
            * self.root_torsion_stiffness
            / (self._bending_eigenvalue * self.root_bending_stiffness)
        )
        if not qty.TORSION_BENDING_RATIO.contains(ratio):
            raise ParameterError(
                "physical.torsion_stiffness_n_m2",
                self.torsion_stiffness_n_m2.describe(),
                f"gives omega_gamma1/omega_w1 = {ratio:g}: "
                f"{qty.TORSION_BENDING_RATIO.name} must lie in {qty.TORSION_BENDING_RATIO.allowed}",
            )
        return replace(scaled, torsion_bending_ratio=ratio)

    @cached_property
    def _unit_ratio_wing(self) -> WingDefinition:
        # The eigenvalues of Eqs. (34-35) do not depend on the frequency ratio, so a wing
        # with ratio 1 gives them; the final wing only changes that ratio.
        arguments = {name: getattr(self, name) for name in CHORD_FRACTIONS}
        scaled = {
            "mass": _divided(self.mass_per_length_kg_m, self.root_mass_per_length),
            "bending_stiffness": _divided(self.bending_stiffness_n_m2, self.root_bending_stiffness),
            "torsion_stiffness": _divided(self.torsion_stiffness_n_m2, self.root_torsion_stiffness),
            "chord": _divided(self.chord_m, self.span_m),
        }
        try:
            return WingDefinition(
                **arguments,
                **scaled,
                torsion_bending_ratio=1.0,
                bending_modes=self.bending_modes,
                torsion_modes=self.torsion_modes,
                kinematics=self.kinematics,
                damping=self.damping,
                lag_kinematics=self.lag_kinematics,
            )
        except ParameterError as error:
            raise _in_physical_terms(error) from None

    @cached_property
    def _bending_eigenvalue(self) -> float:
        """(lambda R)^4_w1 exactly as the model uses it (Eq. 35, modal.beam.matrices)."""
        return modal_system(self._unit_ratio_wing).bending_eigenvalue

    @cached_property
    def _torsion_eigenvalue(self) -> float:
        """(lambda R)^2_gamma1 (Eq. 34); from one torsion mode when N_gamma = 0."""
        wing = self._unit_ratio_wing
        if wing.torsion_modes:
            return modal_system(wing).torsion_eigenvalue
        one = modal_matrices(replace(wing, bending_modes=0, torsion_modes=1, damping=UNDAMPED))
        return float(scipy.linalg.eigh(one.D, one.A, eigvals_only=True)[0])

    def bending_frequency_hz(self) -> float:
        """omega_w1/(2 pi): the first nonrotating bending frequency (Eq. 33), in Hz."""
        scale = self.root_bending_stiffness / (self.root_mass_per_length * self.span_m**4)
        return math.sqrt(self._bending_eigenvalue * scale) / (2.0 * math.pi)

    def torsion_frequency_hz(self) -> float:
        """omega_gamma1/(2 pi): the first nonrotating torsion frequency (Eq. 32), in Hz."""
        scale = self.root_torsion_stiffness / (self.root_mass_per_length * self.span_m**4)
        return math.sqrt(self._torsion_eigenvalue * scale) / (2.0 * math.pi)

    def cantilever_frequency_ratio(self) -> float:
        """s = omega_w1/omega, the paper's normalised cantilever frequency (Eq. 36)."""
        return self.bending_frequency_hz() / self.flap_frequency_hz

    def density_ratio(self, medium: Medium) -> float:
        """rho_hat = rho R^2 / m_0, the aerodynamic loads' one group (docs/derivations/air.md
        section 1).

        Parameters
        ----------
        medium : Medium

        Returns
        -------
        float
            0 for a vacuum.
        """
        return medium.density_kg_m3 * self.span_m**2 / self.root_mass_per_length

    def mass_ratio(self, medium: Medium) -> float | None:
        """mu = m_0 / (pi rho b_0^2) = 4 / (pi rho_hat c_hat_0^2) at the root section.

        Parameters
        ----------
        medium : Medium

        Returns
        -------
        float or None
            None for a vacuum (the ratio is infinite).
        """
        if medium.is_vacuum:
            return None
        half_chord = 0.5 * self.root_chord
        return self.root_mass_per_length / (math.pi * medium.density_kg_m3 * half_chord**2)

    def reynolds_number(self, medium: Medium, flap_stroke_deg: float) -> float | None:
        """Re = U c_mean / nu with U = 2 Phi f R, the mean wingtip speed (Ellington 1984).

        Ellington, C. P. (1984), "The aerodynamics of hovering insect flight. III.
        Kinematics", Phil. Trans. R. Soc. Lond. B 305, 41-78, defines the hovering Reynolds
        number on the mean chord and the mean wingtip speed 2 Phi n R.

        Parameters
        ----------
        medium : Medium
        flap_stroke_deg : float
            Phi, peak to peak, in degrees.

        Returns
        -------
        float or None
            None for a vacuum.
        """
        nu = medium.kinematic_viscosity_m2_s()
        if nu is None or nu == 0.0:
            return None
        stroke = math.radians(qty.FLAP_STROKE(flap_stroke_deg, "flap_stroke_deg"))
        tip_speed = 2.0 * stroke * self.flap_frequency_hz * self.span_m
        return tip_speed * self.mean_chord_m() / nu

    def _span_integral(self, distribution) -> float:
        rule = span_quadrature(self.wing().breakpoints())
        return float(rule.integrate(distribution(rule.nodes)))

    def mean_chord_m(self) -> float:
        """c_mean = (wing area)/R, in m."""
        return self._span_integral(self.chord_m)

    def wing_area_m2(self) -> float:
        """The planform area R int_0^1 c dxi, in m^2."""
        return self.span_m * self.mean_chord_m()

    def wing_mass_kg(self) -> float:
        """The wing's mass R int_0^1 m' dxi, in kg."""
        return self.span_m * self._span_integral(self.mass_per_length_kg_m)

    # --- back to SI ----------------------------------------------------------------------
    def time_s(self, tau):
        """t = tau / omega, in s (Eq. 23).

        Parameters
        ----------
        tau : float or ndarray

        Returns
        -------
        float or ndarray
        """
        return np.asarray(tau) / self.angular_frequency

    def frequency_hz(self, nondimensional):
        """A frequency over omega (the model's unit) in Hz: times f.

        Parameters
        ----------
        nondimensional : float or ndarray

        Returns
        -------
        float or ndarray
        """
        return np.asarray(nondimensional) * self.flap_frequency_hz

    def length_mm(self, nondimensional):
        """A length over R (x/R, w/R, Eqs. 22, 24) in mm.

        Parameters
        ----------
        nondimensional : float or ndarray

        Returns
        -------
        float or ndarray
        """
        return np.asarray(nondimensional) * self.span_m * 1e3

    def load_per_span_n_m(self, nondimensional):
        """A load per unit span over m_0 omega^2 R (docs/derivations/air.md section 1) in N/m.

        Parameters
        ----------
        nondimensional : float or ndarray

        Returns
        -------
        float or ndarray
        """
        return np.asarray(nondimensional) * self._force_per_span_scale

    def force_n(self, nondimensional):
        """A force over m_0 omega^2 R^2 (a load per span integrated over xi) in N.

        Parameters
        ----------
        nondimensional : float or ndarray

        Returns
        -------
        float or ndarray
        """
        return np.asarray(nondimensional) * self._force_per_span_scale * self.span_m

    def moment_n_m(self, nondimensional):
        """A moment over m_0 omega^2 R^3 in N m.

        Parameters
        ----------
        nondimensional : float or ndarray

        Returns
        -------
        float or ndarray
        """
        return np.asarray(nondimensional) * self._force_per_span_scale * self.span_m**2

    @property
    def _force_per_span_scale(self) -> float:
        return self.root_mass_per_length * self.angular_frequency**2 * self.span_m

    def describe(self, medium: Medium | None = None) -> dict:
        """The SI inputs and the derived groups, JSON-serialisable, for result metadata.

        Parameters
        ----------
        medium : Medium, optional
            When given, its density ratio and mass ratio are included.

        Returns
        -------
        dict
        """
        record = {
            "span_m": self.span_m,
            "flap_frequency_hz": self.flap_frequency_hz,
            **{name: getattr(self, name).describe() for name in _SI_DISTRIBUTIONS},
            "bending_frequency_hz": self.bending_frequency_hz(),
            "torsion_frequency_hz": self.torsion_frequency_hz(),
            "cantilever_frequency_ratio": self.cantilever_frequency_ratio(),
            "torsion_bending_ratio": self.wing().torsion_bending_ratio,
        }
        if medium is not None:
            record.update(
                medium=medium.describe(),
                density_ratio=self.density_ratio(medium),
                mass_ratio=self.mass_ratio(medium),
            )
        return record


# The paper's own hawkmoth numbers (Combes 2002, as quoted in its "Estimation of Physical
# Properties") give Table 2 its physical size; examples/table2_physical.toml is the same wing.
TABLE2_SPAN_M = 0.0522
TABLE2_MASS_PER_LENGTH = 8.52e-4  # 0.852 mg/mm
TABLE2_BENDING_STIFFNESS = 1.94135e-5  # first bending mode at 31 Hz (Wootton et al. 2003)
TABLE2_TORSION_STIFFNESS = 3.3341965735e-6  # omega_gamma1/omega_w1 = 2.84 (Table 2)
TABLE2_FLAP_FREQUENCY_HZ = 25.0  # an operating point: Manduca's hovering frequency


def table2_physical(bending_modes: int = 2, torsion_modes: int = 1) -> PhysicalWing:
    """Table 2's wing at its physical size (examples/table2_physical.toml, docs/derivations/air.md
    1.4).

    Parameters
    ----------
    bending_modes, torsion_modes : int, optional
        N_w, N_gamma (default Table 2's 2 and 1).

    Returns
    -------
    PhysicalWing
        Whose ``wing()`` is ``baseline()`` (with these mode counts) to 1e-9 in the ratio.
    """
    return PhysicalWing(
        span_m=TABLE2_SPAN_M,
        chord_m=TABLE2_SPAN_M / 4.0,
        mass_per_length_kg_m=TABLE2_MASS_PER_LENGTH,
        bending_stiffness_n_m2=TABLE2_BENDING_STIFFNESS,
        torsion_stiffness_n_m2=TABLE2_TORSION_STIFFNESS,
        flap_frequency_hz=TABLE2_FLAP_FREQUENCY_HZ,
        bending_modes=bending_modes,
        torsion_modes=torsion_modes,
    )
