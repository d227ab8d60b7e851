"""The wing definition: spanwise distributions, frequency ratio, modes, kinematics, damping.

All quantities are the paper's nondimensional ones (Eqs. 22-27): lengths over R, mass
per length over m_0, stiffnesses over EI_0 and GJ_0. Offsets and radii of gyration are
given, as in Eqs. (1-5), in units of the local chord: e = cg_offset * c, and so on, all
positive forward of the elastic axis (EA). ``baseline()`` is Table 2.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, replace

import numpy as np

from . import distributions as dist
from . import quantities as qty
from .damping import UNDAMPED, Damping, MatrixDamping, ModalDamping
from .errors import ParameterError
from .kinematics import HARMONIC, Kinematics

LAG_KINEMATICS = ("paper", "section")

_DISTRIBUTION_FIELDS = (
    "mass",
    "bending_stiffness",
    "torsion_stiffness",
    "chord",
    "cg_offset",
    "centroid_offset",
    "axis_offset",
    "mass_gyration2",
    "area_gyration2",
)

# The physical range of every distribution (modal.definition.quantities): offsets keep the CG, the
# centroid and the feathering axis on the chord; radii of gyration stay within a chord.
_RANGES = {
    "mass": qty.SECTION_SCALE,
    "bending_stiffness": qty.SECTION_SCALE,
    "torsion_stiffness": qty.SECTION_SCALE,
    "chord": qty.CHORD,
    "cg_offset": qty.CHORD_OFFSET,
    "centroid_offset": qty.CHORD_OFFSET,
    "axis_offset": qty.CHORD_OFFSET,
    "mass_gyration2": qty.GYRATION2,
    "area_gyration2": qty.GYRATION2,
}


@dataclass(frozen=True)
class WingDefinition:
    """A thin-beam wing (leading-edge spar) in bending w and torsion gamma.

    All quantities are nondimensional (Eqs. 22-27, docs/derivations/model.md section 1). A
    distribution is a number, an ``{xi, values}`` table or a vectorised callable of xi = x/R
    in [0, 1] (modal/definition/distributions.py); each is stored as a ``Distribution`` and
    checked against its physical range (modal/definition/quantities.py) on 257 points of the
    span. Defaults are Table 2.

    Attributes
    ----------
    mass : Distribution
        m-hat(xi), mass per length over m_0, in [1e-4, 1e4] (default 1).
    bending_stiffness : Distribution
        EI-hat(xi), over EI_0, in [1e-4, 1e4] (default 1).
    torsion_stiffness : Distribution
        GJ-hat(xi), over GJ_0, in [1e-4, 1e4] (default 1).
    chord : Distribution
        c-hat = c/R, in (0, 1] (default 0.25).
    cg_offset : Distribution
        e/c, CG ahead of the EA, in [-1, 1] (Eq. 1; default -0.10).
    centroid_offset : Distribution
        e_A/c, area centroid ahead of the EA, in [-1, 1] (Eq. 2; default -0.10).
    axis_offset : Distribution
        e_O/c, EA ahead of the feathering axis, in [-1, 1] (Eq. 3; default +0.10).
    mass_gyration2 : Distribution
        k_m^2/c^2, polar mass radius of gyration squared about the EA, in [0, 1] and
        >= (e/c)^2 everywhere (Eq. 4; default 0.068).
    area_gyration2 : Distribution
        k_A^2/c^2, polar area radius of gyration squared about the EA, in [0, 1] (Eq. 5;
        default 0.068).
    torsion_bending_ratio : float
        omega_gamma1/omega_w1 of the nonrotating uncoupled first modes, in (0, 1000]
        (default 2.84).
    bending_modes, torsion_modes : int
        N_w and N_gamma, each in 0..24, not both 0 (default 2 and 1).
    kinematics : Kinematics
        The shapes phi-hat, theta-hat (default harmonic).
    damping : ModalDamping or MatrixDamping
        ``ModalDamping(zeta)`` (the paper's 2 zeta I) or a (N_gamma + N_w) square
        ``MatrixDamping`` (default undamped).
    lag_kinematics : {"paper", "section"}
        "paper": v = 0 in the feather frame, Eq. (20) as derived; "section": rigid in the
        section's own chord plane, the MuJoCo chain's limit (modal/beam/section_lag.py,
        docs/derivations/lag_kinematics.md). Default "paper".

    Raises
    ------
    ParameterError
        If any value is of the wrong type or out of its range.
    """

    mass: dist.Distribution = 1.0
    bending_stiffness: dist.Distribution = 1.0
    torsion_stiffness: dist.Distribution = 1.0
    chord: dist.Distribution = 0.25
    cg_offset: dist.Distribution = -0.10
    centroid_offset: dist.Distribution = -0.10
    axis_offset: dist.Distribution = 0.10
    mass_gyration2: dist.Distribution = 0.068
    area_gyration2: dist.Distribution = 0.068
    torsion_bending_ratio: float = 2.84
    bending_modes: int = 2
    torsion_modes: int = 1
    kinematics: Kinematics = field(default=HARMONIC)
    damping: Damping = field(default=UNDAMPED)
    lag_kinematics: str = "paper"

    def __post_init__(self):
        for name in _DISTRIBUTION_FIELDS:
            object.__setattr__(
                self, name, dist.as_distribution(f"wing.{name}", getattr(self, name))
            )
        sampled = dist.check_points()
        for name, quantity in _RANGES.items():
            quantity.check_samples(
                f"wing.{name}", getattr(self, name)(sampled), getattr(self, name).describe()
            )
        self._check_gyration_exceeds_offset()
        self._check_modes()
        qty.TORSION_BENDING_RATIO(self.torsion_bending_ratio, "wing.torsion_bending_ratio")
        if not isinstance(self.kinematics, Kinematics):
            raise ParameterError(
                "kinematics", self.kinematics, "must be a flapwing.modal.Kinematics"
            )
        if self.lag_kinematics not in LAG_KINEMATICS:
            raise ParameterError(
                "wing.lag_kinematics",
                self.lag_kinematics,
                f"must be one of {', '.join(LAG_KINEMATICS)}",
            )
        if not isinstance(self.damping, (ModalDamping, MatrixDamping)):
            raise ParameterError("damping", self.damping, "must be ModalDamping or MatrixDamping")
        if isinstance(self.damping, MatrixDamping) and len(self.damping.matrix) != self.mode_count:
            size = len(self.damping.matrix)
            raise ParameterError(
                "damping.matrix",
                f"{size} x {size}",
                f"must be {self.mode_count} x {self.mode_count} (N_gamma + N_w)",
            )

    def _check_gyration_exceeds_offset(self):
        # m (k_m^2 - e^2) is the section's polar inertia about its own CG: it cannot be < 0.
        xi = dist.check_points()
        deficit = self.mass_gyration2(xi) - self.cg_offset(xi) ** 2
        if np.any(deficit < -1e-15):
            worst = int(np.argmin(deficit))
            raise ParameterError(
                "wing.mass_gyration2",
                self.mass_gyration2.describe(),
                f"k_m^2/c^2 must be >= (e/c)^2 = {self.cg_offset(xi)[worst] ** 2:g} "
                f"(at xi = {xi[worst]:g}): the inertia about the CG cannot be "
                "negative",
            )

    def _check_modes(self):
        for name in ("bending_modes", "torsion_modes"):
            qty.MODE_COUNT(getattr(self, name), f"modes.{name.split('_')[0]}")
        if self.bending_modes + self.torsion_modes == 0:
            raise ParameterError("modes", (0, 0), "need at least one bending or torsion mode")

    @property
    def mode_count(self) -> int:
        """N_gamma + N_w, the size n of the modal coordinates q."""
        return self.bending_modes + self.torsion_modes

    def with_modes(self, bending: int, torsion: int) -> WingDefinition:
        """The same wing with N_w, N_gamma changed (a damping matrix cannot follow).

        Parameters
        ----------
        bending : int
            N_w, in 0..24.
        torsion : int
            N_gamma, in 0..24.

        Returns
        -------
        WingDefinition

        Raises
        ------
        ParameterError
            If a count is out of range, or the wing's ``MatrixDamping`` no longer matches
            N_gamma + N_w.
        """
        return replace(self, bending_modes=bending, torsion_modes=torsion)

    def chain_limit(self) -> WingDefinition:
        """The section-rigid beam like with like: the MuJoCo chain's continuum limit.

        The chain's sections have no trapeze term and carry the tension through each
        segment's mass centre (docs/derivations/model.md, section 5), and its hinges give the
        section-rigid lag kinematics (docs/derivations/lag_kinematics.md): k_A = 0, e_A = e and
        ``lag_kinematics = "section"``, everything else as it is.

        Returns
        -------
        WingDefinition
        """
        return replace(
            self, area_gyration2=0.0, centroid_offset=self.cg_offset, lag_kinematics="section"
        )

    def breakpoints(self) -> tuple[float, ...]:
        """Sorted table stations of all distributions, where quadrature panels must end."""
        return tuple(
            sorted({b for name in _DISTRIBUTION_FIELDS for b in getattr(self, name).breakpoints})
        )

    def describe(self) -> dict:
        """Every input, JSON-serialisable, for result metadata."""
        record = {name: getattr(self, name).describe() for name in _DISTRIBUTION_FIELDS}
        record.update(
            torsion_bending_ratio=self.torsion_bending_ratio,
            bending_modes=self.bending_modes,
            torsion_modes=self.torsion_modes,
            kinematics=self.kinematics.describe(),
            damping=self.damping.describe(),
            lag_kinematics=self.lag_kinematics,
        )
        return record


def baseline(**overrides) -> WingDefinition:
    """Table 2: N_w = 2, N_gamma = 1, uniform, c = R/4, Eqs. (1-5), ratio 2.84, harmonic.

    Parameters
    ----------
    **overrides
        Any :class:`WingDefinition` field, e.g. ``baseline(cg_offset=0.0)``.

    Returns
    -------
    WingDefinition

    Raises
    ------
    ParameterError
        On a keyword that is not a field (the message lists the fields) or a value out of
        range.
    """
    fields = {f.name for f in dataclasses.fields(WingDefinition)}
    unknown = sorted(set(overrides) - fields)
    if unknown:
        raise ParameterError(
            unknown[0],
            overrides[unknown[0]],
            f"is not a wing field; choose from {', '.join(sorted(fields))}",
        )
    return WingDefinition(**overrides)


def require_wing(wing, field: str = "wing") -> WingDefinition:
    """``wing`` itself if it is a :class:`WingDefinition`, else a one-line ParameterError.

    Parameters
    ----------
    wing : object
    field : str, optional
        The argument's name in the message.

    Returns
    -------
    WingDefinition

    Raises
    ------
    ParameterError
        If ``wing`` is anything else (e.g. a dict of its fields: use ``WingDefinition(**d)``).
    """
    if not isinstance(wing, WingDefinition):
        raise ParameterError(
            field, type(wing).__name__, "must be a WingDefinition (baseline(), load_wing(path))"
        )
    return wing
