"""The linearised system in air for one wing, feathering stroke and density ratio.

(M + M_a) q** + (C_s + C_a(tau)) q* + (S(tau) + K_a(tau)) q = 0 (docs/derivations/air.md section 3),
with the structure's Eq. (30) (S(tau) = s^2 S_omega + the inertial terms of Eq. 36 at mass level,
C_s its damping: 2 zeta M for the paper's 2 zeta I, or a damping matrix) and the quasi-steady
loads of modal.air.aero_matrices. The added mass is constant, so the system is put in the mass-
normalised coordinates of the wing in air, y = L_a^T q with M + M_a = L_a L_a^T: the structural
terms stay symmetric, the aerodynamic ones are not. Everything but s^2 S_omega depends on
(Phi, Theta, rho-hat, kinematics) only, so a column of a (Phi, s) diagram shares it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg

from ..definition import quantities as qty
from ..definition.damping import MatrixDamping
from ..definition.errors import ParameterError
from ..definition.wing import WingDefinition
from ..solvers.stiffness import PeriodicStiffness
from .aero_matrices import AerodynamicMatrices, aerodynamic_matrices, combine_terms
from .blade_element import QuasiSteadyModel, rigid_motion


@dataclass(frozen=True)
class AirCondition:
    """The air around the wing for one analysis: its density ratio and the load model.

    Attributes
    ----------
    density_ratio : float
        rho-hat = rho R^2 / m_0 (docs/derivations/air.md section 1.2), >= 0; 0 is vacuum, the
        paper's model, computed by the vacuum code unchanged.
    model : QuasiSteadyModel
        The quasi-steady loads and their switches (default all on).
    medium : dict or None
        The medium's record (modal.definition.medium.Medium.describe), for metadata only.

    Raises
    ------
    ParameterError
        If the density ratio is negative or not finite.
    """

    density_ratio: float
    model: QuasiSteadyModel = QuasiSteadyModel()
    medium: dict | None = None

    def __post_init__(self):
        object.__setattr__(
            self, "density_ratio", qty.DENSITY_RATIO(self.density_ratio, "density_ratio")
        )

    @property
    def is_vacuum(self) -> bool:
        """True when rho-hat is exactly 0: the vacuum code path is used."""
        return self.density_ratio == 0.0

    def describe(self) -> dict:
        """The record for result metadata and diagram fingerprints."""
        return {
            "density_ratio": self.density_ratio,
            "loads": self.model.describe(),
            "medium": self.medium,
        }


class AirStiffness(PeriodicStiffness):
    """Eq. (30) in air, mass-normalised with the added mass (module docstring).

    The inherited ``strain`` and ``coefficient_terms`` are the structure's, normalised with
    M + M_a; ``zeta`` is 0 and ``damping_matrix`` None: all damping is in :meth:`damping`.

    Parameters
    ----------
    wing : WingDefinition
    feather_stroke_deg : float
        Theta, deg.
    density_ratio : float
        rho-hat = rho R^2 / m_0 (docs/derivations/air.md section 1.2), > 0.
    model : QuasiSteadyModel, optional
        The loads and their switches (default all on).
    max_flap_stroke_deg : float, optional
        As for PeriodicStiffness (default 180).
    """

    def __init__(
        self,
        wing: WingDefinition,
        feather_stroke_deg: float,
        density_ratio: float,
        model: QuasiSteadyModel = QuasiSteadyModel(),
        max_flap_stroke_deg: float = 180.0,
    ):
        super().__init__(wing, feather_stroke_deg, max_flap_stroke_deg)
        if not density_ratio > 0.0:
            raise ParameterError(
                "density_ratio", density_ratio, "must be > 0 (a vacuum uses PeriodicStiffness)"
            )
        self.density_ratio = float(density_ratio)
        self.model = model
        self.aero: AerodynamicMatrices = aerodynamic_matrices(wing, model, self.density_ratio)
        self.mass = self.system.mass + self.aero.added_mass
        self.cholesky = np.linalg.cholesky(self.mass)
        normalise = self.normalise
        self.strain = normalise(self.system.strain)
        self.terms = {name: normalise(level) for name, level in self.system.inertial.items()}
        self.structural_damping = self._structural_damping()
        self.zeta, self.damping_matrix = 0.0, None
        self.damping_terms = {k: normalise(v) for k, v in self.aero.damping_terms.items()}
        self.stiffness_terms = {k: normalise(v) for k, v in self.aero.stiffness_terms.items()}

    def normalise(self, mass_level: np.ndarray) -> np.ndarray:
        """L_a^-1 A L_a^-T for a mass-level matrix A (any, not only symmetric).

        Parameters
        ----------
        mass_level : ndarray (..., n, n)

        Returns
        -------
        ndarray (..., n, n)
        """
        lower = self.cholesky
        half = np.linalg.solve(lower, mass_level)
        return np.swapaxes(np.linalg.solve(lower, np.swapaxes(half, -1, -2)), -1, -2)

    def _structural_damping(self) -> np.ndarray:
        return self.normalise(self.structural_damping_level)

    @property
    def structural_damping_level(self) -> np.ndarray:
        """C_s at mass level: the damping matrix, or 2 zeta M for the paper's 2 zeta I."""
        damping = self.wing.damping
        if isinstance(damping, MatrixDamping):
            return damping.as_array()
        return 2.0 * damping.zeta * self.system.mass

    @cached_property
    def reversible(self) -> bool:
        """Never: aerodynamic damping breaks the time reversal (docs/derivations/air.md section 4)."""
        return False

    def motion(self, flap_stroke: float, tau):
        """The rigid motion at Phi (rad) and this Theta, at times tau (blade_element).

        Parameters
        ----------
        flap_stroke : float
            Phi, rad.
        tau : array_like

        Returns
        -------
        RigidMotion
        """
        return rigid_motion(self.kinematics, flap_stroke, self.feather_stroke, tau)

    def rest_stiffness(self, flap_stroke: float, tau) -> np.ndarray:
        """K(tau) - s^2 S_omega: the inertial terms and K_a, normalised, (len(tau), n, n).

        Parameters
        ----------
        flap_stroke : float
            Phi, rad.
        tau : array_like

        Returns
        -------
        ndarray
        """
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        c0, c1, c2 = self.coefficient_terms(tau)
        aero = self._combine(self.stiffness_terms, flap_stroke, tau)
        return c0 + flap_stroke * c1 + flap_stroke**2 * c2 + aero

    def damping(self, flap_stroke: float, tau) -> np.ndarray:
        """C(tau) = C_s + C_a(tau), normalised, (len(tau), n, n).

        Parameters
        ----------
        flap_stroke : float
            Phi, rad.
        tau : array_like

        Returns
        -------
        ndarray
        """
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        return self.structural_damping + self._combine(self.damping_terms, flap_stroke, tau)

    def _combine(self, terms: dict, flap_stroke: float, tau: np.ndarray) -> np.ndarray:
        return combine_terms(terms, self.motion(flap_stroke, tau), self.size)

    def mass_level(self, flap_stroke: float, ratio: float, tau: float):
        """(M + M_a, C(tau), K(tau)) at mass level in q = (q_gamma, q_w), for references.

        Parameters
        ----------
        flap_stroke : float
            Phi, rad.
        ratio : float
            s.
        tau : float

        Returns
        -------
        mass, damping, stiffness : ndarray (n, n)
        """
        lower = self.cholesky

        def level(normalised):
            return lower @ normalised @ lower.T

        stiffness = ratio**2 * self.strain + self.rest_stiffness(flap_stroke, tau)[0]
        return self.mass, level(self.damping(flap_stroke, tau)[0]), level(stiffness)


def mass_normalised_state(stiffness: AirStiffness) -> np.ndarray:
    """The change of basis z_q = T z_y from (y, y*) to the paper's (q, q*), q = L_a^-T y.

    Parameters
    ----------
    stiffness : AirStiffness

    Returns
    -------
    ndarray (2n, 2n)
    """
    n = stiffness.size
    inverse_transpose = scipy.linalg.solve_triangular(stiffness.cholesky.T, np.eye(n), lower=False)
    zero = np.zeros((n, n))
    return np.block([[inverse_transpose, zero], [zero, inverse_transpose]])
