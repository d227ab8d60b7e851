"""The chain's still-fluid modes: the wing at rest (no flapping) in its medium.

About rest the linear equations are (M + rho M_a) q** + C q* + K_e q = 0 (mjcf.air.continuous at
zero drive rates): the added mass lowers the frequencies; MuJoCo's drag and lift are
quadratic in the velocity and add nothing to C at rest (its viscous Stokes terms are off,
mjcf.chain.fluid), and so are the flat-plate law's (mjcf.air.plate_law), so the linear damping ratio
is the joint damping's alone (zero without it). The damping a wing shows in still air is
amplitude-dependent: :func:`equivalent_damping` gives the plates' quadratic drag as the
linear damping that dissipates the same energy over a
cycle of a given amplitude (harmonic balance), the number a free-decay measurement reports.

Frequencies are over the vacuum first bending frequency omega_w1 (the chain is calibrated at
s = 1); times the wing's f_w1 in Hz they are physical (modal.wingfile.physical).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import mujoco
import numpy as np
import scipy.linalg
from flapwing.modal.beam.frame_form import DriveState
from flapwing.modal.definition.medium import Medium
from flapwing.modal.definition.wing import WingDefinition
from flapwing.modal.wingfile.physical import PhysicalWing

from ..chain.fluid import ChainFluid
from ..chain.model import BEND_TWIST, ChainModel, build_chain
from ..linear.continuous import continuous_model, inverse_dynamics_jacobians
from .added_mass import AddedMassReaction
from .continuous import fluid_variant
from .plate_kinematics import PlateKinematics
from .plate_law import PlateLaw, generalised_force, plate_axis_offsets

CYCLE_SAMPLES = 64  # Gauss-Legendre nodes per cycle for the dissipated energy


@dataclass(frozen=True)
class ChainMode:
    """One still-fluid mode of the chain.

    Attributes
    ----------
    family : {"bending", "torsion"}
        The hinges that hold most of the mode's strain energy.
    frequency_ratio : float
        omega_k / omega_w1 (omega_w1: the vacuum first bending frequency).
    damping_ratio : float
        -Re(lambda)/|lambda| of the linear mode (joint damping only).
    bending_share : float
        Fraction of the strain energy in the bending hinges, in [0, 1].
    shape : ndarray, shape (2N,)
        The hinge angles (bending, then torsion), M-normalised.
    """

    family: str
    frequency_ratio: float
    damping_ratio: float
    bending_share: float
    shape: np.ndarray


def still_modes(
    wing: WingDefinition,
    fluid: ChainFluid | None,
    segments: int,
    hinge_order: str = BEND_TWIST,
    joint_damping_ratio: float = 0.0,
) -> list[ChainMode]:
    """The chain's modes at rest in its medium, lowest first.

    Parameters
    ----------
    wing : WingDefinition
    fluid : ChainFluid or None
        The medium; None or density 0: vacuum.
    segments : int
        N.
    hinge_order : {"bend-twist", "twist-bend"}
    joint_damping_ratio : float
        beta of stiffness-proportional joint damping at s = 1 (mjcf.chain.damping).

    Returns
    -------
    list of ChainMode
        All 2N, ascending in frequency; the shapes are M-normalised (M + rho M_a).
    """
    chain = build_chain(
        wing, segments, 1.0, hinge_order, joint_damping_ratio=joint_damping_ratio, fluid=fluid
    )
    mass, stiffness, damping = rest_matrices(chain)
    values, shapes = scipy.linalg.eigh(stiffness, mass)
    bending = chain.layout.segments
    modes = []
    for value, shape in zip(values, shapes.T):
        energy = shape * (stiffness @ shape)
        share = float(energy[:bending].sum() / energy.sum())
        frequency = math.sqrt(max(value, 0.0))
        modal_damping = float(shape @ damping @ shape)  # M-normalised: 2 zeta omega
        modes.append(
            ChainMode(
                "bending" if share >= 0.5 else "torsion",
                frequency,
                modal_damping / (2.0 * frequency),
                share,
                shape,
            )
        )
    return modes


def rest_matrices(chain: ChainModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M + rho M_a, K_e and the joint damping D of the chain at rest (elastic dofs).

    Parameters
    ----------
    chain : ChainModel
        In vacuum or in a fluid.

    Returns
    -------
    mass, stiffness, damping : ndarray, shape (2N, 2N)
        The inverse dynamics' derivatives at rest with the fluid off, symmetrised (central
        differences leave round-off asymmetry); the added mass of the plates at rest.
    """
    structure = chain if chain.fluid is None else fluid_variant(chain, 0.0, False, False)
    structure = continuous_model(structure)
    stiffness, damping = inverse_dynamics_jacobians(structure, DriveState())
    model = structure.model
    data = mujoco.MjData(model)
    data.qpos[chain.drive_dofs[1]] = DriveState().feather_angle
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    if chain.fluid is not None:
        added = fluid_variant(chain, chain.fluid.density_ratio, False, True).model
        mujoco.mj_kinematics(added, data)
        mass += AddedMassReaction(added).terms(data)[0]
    elastic = np.ix_(chain.elastic_dofs, chain.elastic_dofs)
    return tuple(0.5 * (m + m.T) for m in (mass[elastic], stiffness, damping))


def tip_amplitude(chain: ChainModel, mode: ChainMode) -> float:
    """The tip's amplitude in ``mode``: deflection over R (bending) or twist (torsion).

    Small hinge angles: a bending hinge at x_j moves the tip by beta_j (R - x_j), and the
    tip twist is the sum of the twist angles.

    Parameters
    ----------
    chain : ChainModel
    mode : ChainMode

    Returns
    -------
    float
        Of the mode's shape as stored (M-normalised), its sign dropped.
    """
    bending = chain.layout.segments
    if mode.family == "bending":
        arms = 1.0 - chain.layout.spring_stations()
        return abs(float(mode.shape[:bending] @ arms))
    return abs(float(mode.shape[bending:].sum()))


def equivalent_damping(
    chain: ChainModel, mode: ChainMode, amplitude: float, samples: int = CYCLE_SAMPLES
) -> float:
    """The plates' drag on a cycle of ``mode`` as a linear damping ratio (harmonic balance).

    With q(t) = a phi sin(omega t), a scaling the shape to the tip ``amplitude``
    (:func:`tip_amplitude`), the energy W that the drag and lift take out over a cycle
    equals that of a linear damper of ratio zeta = W / (2 pi omega^2 a^2 phi^T M phi). The
    added mass does no net work over a cycle and is left out. The wing is at rest and
    upright (no flapping).

    Parameters
    ----------
    chain : ChainModel
        In a fluid, the chain the mode is of (``build_chain(..., 1.0, fluid=...)``).
    mode : ChainMode
    amplitude : float
        The tip's amplitude: deflection over R for a bending mode, twist in radians for a
        torsion mode.
    samples : int, optional
        Gauss-Legendre nodes over the cycle (default 64; the integrand, cubic in the
        velocity with kinks at its zeros, converges at second order).

    Returns
    -------
    float
        zeta_eq; 0 in vacuum.
    """
    if chain.fluid is None:
        return 0.0
    drag = _DragAndLift(chain)
    data = mujoco.MjData(drag.model)
    elastic = chain.elastic_dofs
    shape = amplitude * mode.shape / tip_amplitude(chain, mode)
    omega = mode.frequency_ratio
    nodes, weights = np.polynomial.legendre.leggauss(samples)
    dissipated = 0.0
    for phase, weight in zip(math.pi * (nodes + 1.0), weights):  # omega t over [0, 2 pi]
        data.qpos[:], data.qvel[:] = 0.0, 0.0
        data.qpos[chain.drive_dofs[1]] = DriveState().feather_angle
        data.qpos[elastic] = shape * math.sin(phase)
        data.qvel[elastic] = shape * omega * math.cos(phase)
        power = float(drag(data)[elastic] @ data.qvel[elastic])
        dissipated -= power * weight * math.pi / omega  # dt = d(phase) / omega
    kinetic = omega**2 * float(shape @ rest_matrices(chain)[0] @ shape)
    return dissipated / (2.0 * math.pi * kinetic)


class _DragAndLift:
    """The generalised force of a chain's drag and lift alone (no added mass) at a state."""

    def __init__(self, chain: ChainModel):
        law = chain.fluid.plate_law
        if law is None:  # MuJoCo's own: its fluid forces with the virtual masses zeroed
            self.law = None
            self.model = fluid_variant(chain, chain.fluid.density_ratio, True, False).model
        else:  # the plate law without its added-mass part (the Munk correction)
            self.model = chain.model
            self.law = PlateLaw(
                chain.model, chain.strips, plate_axis_offsets(chain), replace(law, added_mass=False)
            )
            self.plates = PlateKinematics(chain.model)

    def __call__(self, data: mujoco.MjData) -> np.ndarray:
        if self.law is None:
            mujoco.mj_forward(self.model, data)
            return np.array(data.qfrc_fluid)
        mujoco.mj_kinematics(self.model, data)
        return generalised_force(self.law, self.plates, data, self.model.opt.density)


@dataclass(frozen=True)
class StillMode:
    """A still-fluid mode of a physical wing's chain, in SI.

    Attributes
    ----------
    family : {"bending", "torsion"}
    frequency_hz : float
    damping_ratio : float
        Linear (joint damping only; MuJoCo's drag adds none at rest).
    """

    family: str
    frequency_hz: float
    damping_ratio: float

    def to_dict(self) -> dict:
        """``{"family", "frequency_hz", "damping_ratio"}`` for JSON output."""
        return {
            "family": self.family,
            "frequency_hz": self.frequency_hz,
            "damping_ratio": self.damping_ratio,
        }


def physical_still_modes(
    physical: PhysicalWing,
    medium: Medium,
    segments: int,
    hinge_order: str = BEND_TWIST,
    count: int | None = None,
) -> list[StillMode]:
    """The chain's modes of a physical wing at rest in ``medium``, lowest first, in Hz.

    Parameters
    ----------
    physical : PhysicalWing
    medium : Medium
        Vacuum or a fluid; its density gives rho_hat = rho R^2 / m_0.
    segments : int
        N.
    hinge_order : {"bend-twist", "twist-bend"}
    count : int, optional
        How many of the lowest modes (default all 2N).

    Returns
    -------
    list of StillMode
        Frequencies are the chain's omega_k/omega_w1 times the wing's f_w1 (the chain is
        calibrated to the wing's own first bending frequency, modal.wingfile.physical).
    """
    fluid = None if medium.is_vacuum else ChainFluid(physical.density_ratio(medium))
    modes = still_modes(physical.wing(), fluid, segments, hinge_order)[:count]
    scale = physical.bending_frequency_hz()
    return [StillMode(m.family, m.frequency_ratio * scale, m.damping_ratio) for m in modes]
