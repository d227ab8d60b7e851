"""The chain reduced onto its own lowest nonrotating modes: the input of chain diagrams.

The chain's frame-rate matrices (mjcf.linear.continuous.identify) depend on neither Phi nor Theta,
and on s only through the springs: EI_0 and GJ_0 scale as s^2, so K_e(s) = s^2 K_e(1) while
the inertial matrices Q_ij, L_i, G_i do not change. One identification at s = 1 per wing and
N therefore serves a whole diagram. Projected onto the r lowest modes of (K_e(1), M),
plus the static corrections that the truncated modes would give (modal truncation
augmentation: the load-dependent Ritz vectors K_e^-1 T V of each inertial term T, Wilson,
Yuan & Dickens 1982), in a basis re-diagonalised so that V^T M V = I, the system is

    y** + G(t) y* + (s^2 Lambda + sum (2 - delta_ij) w_i w_j Q_ij + sum a_i L_i) y = 0,

with Lambda the squared nonrotating frequencies at s = 1: exactly the structure of Eq. (36) in
mass-normalised coordinates, so the modal model's Floquet kernels run it. The Coriolis
matrices vanish for the thin-plate sections of the chain (I_z = I_x + I_y; measured below
1e-9 of the stiffness, checked when reducing). The basis is set by RETAINED_MODES and the
singular-value tolerance RITZ_TOLERANCE (the whole chain where that basis would be most of it,
WHOLE_CHAIN_FRACTION); the truncation error is measured against the
unreduced continuous-time map at spot checks (mjcf/diagrams/ladder.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from flapwing.modal.beam.frame_form import FrameRateSystem
from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.wing import WingDefinition

from ..chain.damping import UNDAMPED_ONLY, require_undamped
from ..chain.model import BEND_TWIST, ChainModel, build_chain
from .continuous import identify

CORIOLIS_TOLERANCE = 1e-8  # relative to the elastic stiffness: the thin-plate sections have none
# Measured against the unreduced map at N = 20 (whole chain, 4th-order Magnus): at the
# feathering point (150 deg, 0.85, 120 deg) the 48 lowest modes alone leave 7.5e-4 (N = 40),
# 8 modes + static corrections at 1e-6 (17 in all) 2.2e-6. The paper-check spot checks found
# that basis 1.1e-2 off at (54 deg, 0.233, 60 deg) and 1.2e-3 at (132 deg, 0.667, 120 deg),
# where low s puts more modes within the drive's reach: 12 modes + corrections at 1e-9 (31)
# leave 3.7e-5 and 1.5e-7 there, 16 + 1e-9 (37) 7.1e-7 and 4.4e-9. A 121 x 121 chain
# diagram (N = 20/40/80) costs 16, 62 and 103 s with the three bases.
RETAINED_MODES = 16
RITZ_TOLERANCE = 1e-9  # of the largest singular value of the static corrections
# A basis of more than this fraction of the chain's 2N coordinates is replaced by the whole
# chain: at N = 20 the basis above is 37 of 40, and it saves (40/37)^3 = 1.26x of the kernel's
# n^3 while the truncation reaches 95 % at s = 0.033 (max|mu| = 3.3e160), 0.75 % at s = 0.3 and
# 4.7e-7 at s = 0.5 (Phi = 150 deg, Theta = 150 deg; the low-s modes lie within the drive's
# reach and the growth multiplies any error of the exponent). At N = 40 (38 of 80) the
# reduction saves 9x and is kept.
WHOLE_CHAIN_FRACTION = 0.75
# Below s = BASIS_REACH / omega_(r+1) (the lowest truncated nonrotating frequency over
# omega_w1, ChainModes.lowest_truncated_frequency) the truncated modes lie within BASIS_REACH
# flap frequencies and the reduced basis is not trusted: the point is not resolved
# (modal.solvers.resolution, below_basis_reach). Measured at N = 40 against the whole chain
# (omega_17 = 63.4; Theta = 0 and 120 deg, Phi = 15..180 deg): at s = 1/30 (reach 2.1) a point
# of max|mu| = 13.6 is 2.6e-3 off; at s = 1/15 and 0.1 (4.2, 6.3) every point with
# max|mu| <= 100 is within 3e-8 and at s >= 0.2 within 2e-7
# (docs/derivations/where_the_paper_is_wrong.md,
# section 2). 10 is deliberately conservative: 4.8 times the reach that failed, 2.4 times the
# lowest that passed.
BASIS_REACH = 10.0


@dataclass(frozen=True)
class ChainModes:
    """The identified chain at s = 1 and its nonrotating modes (M-orthonormal, ascending).

    Attributes
    ----------
    segments : int
    hinge_order : str
    system : FrameRateSystem
        The unreduced frame-rate system at s = 1 (mjcf.linear.continuous.identify).
    frequencies : ndarray
        Nonrotating frequencies at s = 1 over omega_w1, ascending.
    shapes : ndarray, shape (2N, 2N)
        The modes as columns, V^T M V = I.
    """

    segments: int
    hinge_order: str
    system: FrameRateSystem  # unreduced, s = 1
    frequencies: np.ndarray  # nonrotating omega_k / omega_w1 at s = 1, ascending
    shapes: np.ndarray  # (2N, 2N) columns: the modes, V^T M V = I

    def reduced(
        self, modes: int = RETAINED_MODES, ritz_tolerance: float | None = RITZ_TOLERANCE
    ) -> FrameRateSystem:
        """The frame-rate system projected onto the lowest modes and their static corrections.

        Parameters
        ----------
        modes : int
            Lowest nonrotating modes kept.
        ritz_tolerance : float or None
            Keep the static-correction directions whose singular value is at least this
            fraction of the largest (module docstring); None: the modes alone.

        Returns
        -------
        FrameRateSystem
            At s = 1, M = I, K_e diagonal (the basis re-diagonalised), undamped; the whole
            chain in its modal coordinates if the basis would hold more than
            WHOLE_CHAIN_FRACTION of its coordinates.
        """
        basis = self.basis(modes, ritz_tolerance)
        system = self.system
        stiffness, mass = basis.T @ system.elastic_stiffness @ basis, basis.T @ system.mass @ basis
        values, vectors = scipy.linalg.eigh(stiffness, mass)
        basis = basis @ vectors  # M-orthonormal, K_e-diagonal

        def project(matrix):
            return basis.T @ matrix @ basis

        size = basis.shape[1]
        zero = np.zeros((size, size))
        # undamped by construction; the Coriolis matrices are round-off (checked in chain_modes)
        return FrameRateSystem(
            np.eye(size),
            np.diag(values),
            zero,
            np.array([project(q) for q in system.centrifugal]),
            np.array([project(e) for e in system.euler]),
            np.array([zero, zero, zero]),
        )

    def basis(
        self, modes: int = RETAINED_MODES, ritz_tolerance: float | None = RITZ_TOLERANCE
    ) -> np.ndarray:
        """The columns :meth:`reduced` projects onto.

        Parameters
        ----------
        modes, ritz_tolerance
            As for :meth:`reduced`.

        Returns
        -------
        ndarray, shape (2N, k)
            The lowest ``modes`` modes and their static corrections, or every mode where
            that would be more than WHOLE_CHAIN_FRACTION of the chain.
        """
        count = min(
            qty.Quantity("reduced chain modes", 1, 1000, integer=True)(modes, "modes"),
            self.shapes.shape[1],
        )
        basis = self.shapes[:, :count]
        if ritz_tolerance is not None:
            basis = np.hstack([basis, self.static_corrections(count, ritz_tolerance)])
        if basis.shape[1] > WHOLE_CHAIN_FRACTION * self.shapes.shape[1]:
            return self.shapes
        return basis

    def lowest_truncated_frequency(
        self, modes: int = RETAINED_MODES, ritz_tolerance: float | None = RITZ_TOLERANCE
    ) -> float:
        """The lowest nonrotating frequency (s = 1, over omega_w1) outside the kept modes.

        Parameters
        ----------
        modes, ritz_tolerance
            As for :meth:`reduced`.

        Returns
        -------
        float
            omega_(r+1) / omega_w1 at s = 1; at s the truncated modes lie at s times it, in
            flap frequencies. inf where the basis is the whole chain.
        """
        if self.basis(modes, ritz_tolerance).shape[1] == self.shapes.shape[1]:
            return math.inf
        return float(self.frequencies[min(modes, self.shapes.shape[1])])

    def static_corrections(self, modes: int, tolerance: float) -> np.ndarray:
        """M-orthonormal directions of K_e^-1 T V_s outside the lowest ``modes`` modes.

        The quasi-static response of the truncated modes to every inertial term T (Q_ij,
        L_i) acting on the kept modes V_s: the load-dependent Ritz vectors of modal truncation
        augmentation, compressed by an SVD in the mass norm and cut at ``tolerance`` times
        the norm of the responses before the kept modes are removed.

        Parameters
        ----------
        modes : int
            The lowest modes kept, V_s.
        tolerance : float
            Relative singular-value cut.

        Returns
        -------
        ndarray, shape (2N, k)
            M-orthonormal columns, M-orthogonal to V_s.
        """
        system = self.system
        stiffness, mass = system.elastic_stiffness, system.mass
        kept = self.shapes[:, :modes]
        scale = np.abs(stiffness).max()
        terms = [t for t in (*system.centrifugal, *system.euler) if np.abs(t).max() > 1e-12 * scale]
        loads = np.hstack([np.linalg.solve(stiffness, term @ kept) for term in terms])
        lower = np.linalg.cholesky(mass)
        reference = np.linalg.norm(lower.T @ loads, 2)  # before the kept modes are removed
        loads -= kept @ (kept.T @ mass @ loads)
        left, singular, _ = np.linalg.svd(lower.T @ loads, full_matrices=False)
        room = self.shapes.shape[1] - modes  # at small N the modes already span everything
        keep = min(int(np.sum(singular >= tolerance * reference)), room)
        return scipy.linalg.solve_triangular(lower.T, left[:, :keep], lower=False)

    def scaled(self, system: FrameRateSystem, ratio: float) -> FrameRateSystem:
        """A (reduced or full) s = 1 system at s = ``ratio``: springs scale as s^2.

        Parameters
        ----------
        system : FrameRateSystem
            At s = 1.
        ratio : float
            s = omega_w1/omega.
        """
        return FrameRateSystem(
            system.mass,
            ratio**2 * system.elastic_stiffness,
            system.joint_damping,
            system.centrifugal,
            system.euler,
            system.coriolis,
        )


def chain_modes(wing: WingDefinition, segments: int, hinge_order: str = BEND_TWIST) -> ChainModes:
    """Identify the undamped chain of ``wing`` at s = 1 and its nonrotating modes.

    Parameters
    ----------
    wing : WingDefinition
        Must carry no damping (mjcf.chain.damping.require_undamped).
    segments : int
        N.
    hinge_order : {"bend-twist", "twist-bend"}

    Returns
    -------
    ChainModes
    """
    require_undamped(wing, UNDAMPED_ONLY)
    return modes_of(build_chain(wing, segments, 1.0, hinge_order))


def modes_of(chain: ChainModel) -> ChainModes:
    """Identify an undamped chain (at its own s) and its nonrotating modes.

    Parameters
    ----------
    chain : ChainModel
        Built without joint damping.

    Returns
    -------
    ChainModes
        Frequencies over omega_w1 at the chain's own s (s at the first bending mode).
    """
    if chain.metadata.get("joint_damping_ratio"):
        raise ParameterError(
            "joint damping", chain.metadata["joint_damping_ratio"], "the reduced chain is undamped"
        )
    return modes_from_system(identify(chain), chain.layout.segments, chain.layout.hinge_order)


def modes_from_system(system: FrameRateSystem, segments: int, hinge_order: str) -> ChainModes:
    """The nonrotating modes of an identified, undamped chain system.

    Parameters
    ----------
    system : FrameRateSystem
        The chain's identified system (mjcf.linear.continuous.identify), without joint damping.
    segments : int
        N.
    hinge_order : {"bend-twist", "twist-bend"}

    Returns
    -------
    ChainModes
        Frequencies over omega_w1 at the system's own s.

    Raises
    ------
    ParameterError
        If the sections have Coriolis coupling (the reduced chain assumes none).
    """
    scale = np.abs(system.elastic_stiffness).max()
    coriolis = np.abs(system.coriolis).max()
    if coriolis > CORIOLIS_TOLERANCE * scale:
        raise ParameterError(
            "wing",
            "chain sections",
            f"have Coriolis coupling {coriolis:.2e} "
            f"(relative {coriolis / scale:.1e}): the reduced chain assumes none",
        )
    values, shapes = scipy.linalg.eigh(system.elastic_stiffness, system.mass)
    return ChainModes(
        segments,
        hinge_order,
        system,
        np.sqrt(np.clip(values, 0.0, None)),
        shapes,
    )
