"""The chain in a fluid reduced for diagrams: once per (wing, N), once per Phi column, per s.

What the parts of mjcf.air.continuous depend on sets the work of a (Phi, s) diagram in air:

* the structure and the added mass depend on s only through the springs, K_e(s) = s^2 K_e(1)
  (mjcf.linear.reduced): identified once per wing and N at s = 1, with the basis (the lowest modes
  of (K_e, M + rho M_a) and their static corrections under the inertial terms, as
  mjcf.linear.reduced.ChainModes builds them);
* the drag and lift depend on (Phi, Theta, kinematics) and not on s: tabulated once per Phi
  column at the Magnus nodes over the half period and projected onto the basis;
* per point only the reduced state matrices and the Magnus steps remain.

The Magnus method replaces the symplectic adiabatic kernels of vacuum diagrams: the fluid's
damping makes the flow non-Hamiltonian. Its cost per point is set by the steps per half
period and the basis size; the truncation error is measured against the unreduced map
(tests/test_mjcf_air_reduced.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from flapwing.modal.beam.frame_form import DEFAULT_MAGNUS_STEPS, FrameRateSystem, drive_states
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.kinematics import Kinematics
from flapwing.modal.definition.wing import WingDefinition

from ..chain.fluid import ChainFluid
from ..chain.model import BEND_TWIST, ChainModel, build_chain
from ..linear.reduced import RETAINED_MODES, RITZ_TOLERANCE, ChainModes
from .continuous import (
    AirLinearisation,
    CirculatoryProbe,
    identify_air,
    magnus_nodes,
)

RESCALE = 1e100  # the transition's largest entry at which it is rescaled (AirColumn)
LARGEST_GROWTH = math.log(np.finfo(float).max)  # beyond it max|mu| is not a float64


@dataclass(frozen=True)
class AirChainBasis:
    """A chain in a fluid at s = 1, its polynomial part reduced onto a basis.

    Attributes
    ----------
    chain : ChainModel
        The chain at s = 1 (its plates give the drag and lift of every s).
    linearisation : AirLinearisation
        At s = 1.
    basis : ndarray, shape (2N, r)
        The columns the system is projected on.
    reduced : FrameRateSystem
        V^T (structure + rho added mass) V at s = 1, each matrix projected.
    lowest_truncated_frequency : float
        The lowest frequency of (K_e, M + rho M_a) at s = 1 outside the basis, over omega_w1
        (mjcf.linear.reduced.ChainModes.lowest_truncated_frequency); inf for the whole chain.
    """

    chain: ChainModel
    linearisation: AirLinearisation
    basis: np.ndarray
    reduced: FrameRateSystem
    lowest_truncated_frequency: float

    @property
    def is_whole_chain(self) -> bool:
        """The basis spans every coordinate of the chain (nothing is truncated)."""
        return self.basis.shape[1] == self.basis.shape[0]

    def scaled(self, ratio: float) -> FrameRateSystem:
        """The reduced polynomial system at s = ``ratio`` (springs as s^2).

        Parameters
        ----------
        ratio : float
            s.

        Returns
        -------
        FrameRateSystem
        """
        r = self.reduced
        return FrameRateSystem(
            r.mass,
            ratio**2 * r.elastic_stiffness,
            r.joint_damping,
            r.centrifugal,
            r.euler,
            r.coriolis,
        )


def air_chain_basis(
    wing: WingDefinition,
    segments: int,
    fluid: ChainFluid,
    hinge_order: str = BEND_TWIST,
    modes: int = RETAINED_MODES,
    ritz_tolerance: float | None = RITZ_TOLERANCE,
) -> AirChainBasis:
    """Identify the chain in its fluid at s = 1 and reduce its polynomial part.

    Parameters
    ----------
    wing : WingDefinition
        Undamped.
    segments : int
        N.
    fluid : ChainFluid
        Of density > 0.
    hinge_order : {"bend-twist", "twist-bend"}
    modes, ritz_tolerance
        The basis: lowest modes of (K_e, M + rho M_a) and static corrections
        (mjcf.linear.reduced.ChainModes.basis; the whole chain where that would be most of it).

    Returns
    -------
    AirChainBasis
    """
    chain = build_chain(wing, segments, 1.0, hinge_order, fluid=fluid)
    linearisation = identify_air(chain)
    polynomial = linearisation.polynomial()
    values, shapes = scipy.linalg.eigh(
        0.5 * (polynomial.elastic_stiffness + polynomial.elastic_stiffness.T),
        0.5 * (polynomial.mass + polynomial.mass.T),
    )
    chain_modes = ChainModes(
        segments, hinge_order, polynomial, np.sqrt(np.clip(values, 0.0, None)), shapes
    )
    basis = chain_modes.basis(modes, ritz_tolerance)

    def project(matrix):
        return basis.T @ matrix @ basis

    reduced = FrameRateSystem(
        project(polynomial.mass),
        project(polynomial.elastic_stiffness),
        project(polynomial.joint_damping),
        np.array([project(q) for q in polynomial.centrifugal]),
        np.array([project(e) for e in polynomial.euler]),
        np.array([project(g) for g in polynomial.coriolis]),
    )
    truncated = chain_modes.lowest_truncated_frequency(modes, ritz_tolerance)
    return AirChainBasis(chain, linearisation, basis, reduced, truncated)


@dataclass(frozen=True)
class AirColumn:
    """One Phi column of a diagram in air, down to what changes with s.

    The state matrix at each Magnus node is A_k(s) = A_k + s^2 E, with E = [[0, 0],
    [-M^-1 K_e, 0]] (the springs, K_e at s = 1) and A_k everything else: the inertial terms of
    the frame-rate form and the tabulated drag and lift. So each Magnus exponent is
    Omega_k(s) = Omega_k + s^2 Omega'_k, the commutator's s^4 term [E, E] vanishing, and a
    point costs one matrix exponential per step.

    Attributes
    ----------
    exponents : ndarray, shape (steps, 2r, 2r)
        Omega_k at s = 0.
    spring_exponents : ndarray, shape (steps, 2r, 2r)
        Omega'_k, the coefficient of s^2.
    squared : bool
        The steps cover half the period (half-wave symmetric kinematics): the map is
        squared.
    """

    exponents: np.ndarray
    spring_exponents: np.ndarray
    squared: bool

    def monodromy(self, ratio: float) -> np.ndarray:
        """The reduced one-flap-period map at s = ``ratio``.

        Parameters
        ----------
        ratio : float
            s.

        Returns
        -------
        ndarray, shape (2r, 2r)
        """
        transition, scale = self.scaled_transition(ratio)
        transition = math.exp(scale) * transition
        return transition @ transition if self.squared else transition

    def scaled_transition(self, ratio: float) -> tuple[np.ndarray, float]:
        """The product of the step exponentials over the steps' span, and its log scale.

        Rescaled whenever its largest entry passes RESCALE, so that strongly unstable points
        (max|mu| beyond 1e308 deep in the tongues at low s) neither overflow nor lose their
        growth.

        Parameters
        ----------
        ratio : float
            s.

        Returns
        -------
        transition : ndarray, shape (2r, 2r)
            The map over the steps' span divided by e^scale.
        scale : float
        """
        transition = np.eye(self.exponents.shape[1])
        scale = 0.0
        for fixed, springs in zip(self.exponents, self.spring_exponents):
            transition = scipy.linalg.expm(fixed + ratio**2 * springs) @ transition
            largest = float(np.abs(transition).max())
            if largest > RESCALE:
                transition /= largest
                scale += math.log(largest)
        return transition, scale

    def growth(self, ratio: float) -> float:
        """sigma = ln max|mu| over one flap period at s = ``ratio`` (any size, no overflow).

        Parameters
        ----------
        ratio : float

        Returns
        -------
        float
        """
        transition, scale = self.scaled_transition(ratio)
        growth = scale + math.log(float(np.abs(np.linalg.eigvals(transition)).max()))
        return 2.0 * growth if self.squared else growth

    def max_multiplier(self, ratio: float) -> float:
        """max|mu| over one flap period: exp of :meth:`growth` (inf beyond float64).

        Parameters
        ----------
        ratio : float

        Returns
        -------
        float
        """
        growth = self.growth(ratio)
        # numpy's exp, as the diagrams take it of whole arrays: its SIMD loops (AVX-512 on
        # some CPUs) and the C library's exp can differ in the last bit
        return math.inf if growth > LARGEST_GROWTH else float(np.exp(growth))


def air_column(
    basis: AirChainBasis,
    probe: CirculatoryProbe,
    flap_stroke_deg: float,
    feather_stroke_deg: float,
    kinematics: Kinematics,
    steps: int = DEFAULT_MAGNUS_STEPS,
) -> AirColumn:
    """Tabulate the drag and lift of one Phi column and project them onto the basis.

    Parameters
    ----------
    basis : AirChainBasis
    probe : CirculatoryProbe
        Of ``basis.chain``.
    flap_stroke_deg, feather_stroke_deg : float
        Phi and Theta.
    kinematics : Kinematics
    steps : int, optional
        Magnus steps per flap period (default 128).

    Returns
    -------
    AirColumn
    """
    condition = FlightCondition(flap_stroke_deg, 1.0, feather_stroke_deg)
    span = kinematics.period(condition.flap_stroke, condition.feather_stroke)
    count = steps if span == 2.0 * math.pi else steps // 2
    nodes = magnus_nodes(count, span)
    table = probe.table(condition, kinematics, nodes)
    rho, v = basis.linearisation.density_ratio, basis.basis
    system = basis.scaled(0.0)
    size = system.mass.shape[0]
    factor = scipy.linalg.cho_factor(system.mass)
    fixed = np.zeros((nodes.size, 2 * size, 2 * size))
    fixed[:, :size, size:] = np.eye(size)
    for k, drive in enumerate(drive_states(condition, kinematics, nodes)):
        stiffness, damping = system.matrices(drive)
        stiffness = stiffness + rho * (v.T @ table.stiffness[k] @ v)
        damping = damping + rho * (v.T @ table.damping[k] @ v)
        fixed[k, size:] = -scipy.linalg.cho_solve(factor, np.hstack([stiffness, damping]))
    springs = np.zeros((2 * size, 2 * size))
    springs[size:, :size] = -scipy.linalg.cho_solve(factor, basis.reduced.elastic_stiffness)
    h = span / count
    first, second = fixed[0::2], fixed[1::2]
    weight = math.sqrt(3.0) / 12.0 * h * h  # Omega = h/2 (A1 + A2) + weight [A2, A1]
    exponents = 0.5 * h * (first + second) + weight * (second @ first - first @ second)
    spring_exponents = h * springs + weight * (
        (second - first) @ springs - springs @ (second - first)
    )
    return AirColumn(exponents, spring_exponents, span < 2.0 * math.pi)
