"""The chain's continuous-time Floquet map in a fluid (docs/derivations/air_chain.md).

About the rigid motion the elastic dofs obey

    (M + rho M_a) q** + (C(t) + rho C_a(t) + rho C_f(t)) q* + (K(t) + rho K_a(t) + rho K_f(t)) q =
    0,

rho = rho_hat (MuJoCo's density; every fluid force is linear in it). Three parts:

* the structure, K(t), C(t): mjcf.linear.continuous.identify of the chain with the fluid off;
* added mass, M_a, K_a(t), C_a(t): MuJoCo's velocity-dependent added-mass terms plus the
  supplied reaction (mjcf.air.added_mass) together are the Euler-Lagrange forces of the fluid's
  kinetic energy, an inertia: they are polynomial in the feather frame's rates like the
  structure's, so the same fifteen-matrix frame-rate form holds (identified at unit density
  with the drag and lift coefficients zeroed);
* drag and lift, K_f(t), C_f(t): MuJoCo's blunt and angular drag and Kutta lift depend on
  |v| and on the direction of each plate's velocity, not polynomially on the rates, so the
  frame-rate form does not hold. They are tabulated instead, at every Gauss node of the
  Magnus steps (unit density, virtual masses zeroed): each plate's force law differenced in
  its own velocity and assembled through the chain's kinematics (mjcf.air.plate_forces). That
  costs 13 evaluations of the plates' forces and O(N^2) work per node, 2 x steps nodes per
  period, and depends on (Phi, Theta, kinematics) but not on s (EI and GJ do not enter), so
  a diagram tabulates it once per Phi column (mjcf.air.reduced).

The equations are invariant under reflection in the wing's plane (every elastic coordinate
is odd under it, and so are the plates' forces), so for half-wave symmetric kinematics
w(t + pi) is the reflected w(t) and the coefficients are pi-periodic: Q_2pi = Q_pi^2
(tested against the full period). Time reversal at Theta = 0 does not survive the drag.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import mujoco
import numpy as np
import scipy.linalg
from flapwing.modal.beam.frame_form import (
    DEFAULT_MAGNUS_STEPS,
    DriveState,
    FrameRateSystem,
    drive_states,
)
from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.errors import SimulationDiverged
from flapwing.modal.definition.kinematics import Kinematics
from threadpoolctl import threadpool_limits

from ..chain.fluid import plate_geoms
from ..chain.model import ChainModel, compile_xml
from ..linear.continuous import (
    MAGNUS_REFINE_TOLERANCE,
    MAGNUS_STEP_CAP,
    continuous_model,
    frame_rate_fit,
    identify,
    refined_result,
    refined_steps,
    state_jacobians,
)
from ..linear.results import MujocoFloquet
from .added_mass import AddedMassReaction
from .plate_forces import CirculatoryLinearisation
from .plate_law import plate_law

# two-point Gauss nodes of the fourth-order Magnus method (modal.beam.frame_form)
GAUSS_NODES = (0.5 - math.sqrt(3.0) / 6.0, 0.5 + math.sqrt(3.0) / 6.0)


def fluid_variant(chain: ChainModel, density: float, circulatory: bool, added_mass: bool):
    """The chain with the fluid at ``density`` and only the chosen terms of the plates.

    Parameters
    ----------
    chain : ChainModel
        In a fluid (with plates).
    density : float
        MuJoCo's density for the copy (0 switches every fluid force off).
    circulatory : bool
        Keep the drag and lift coefficients (``fluidcoef``).
    added_mass : bool
        Keep the virtual masses and inertias.

    Returns
    -------
    ChainModel
        A copy with its own, continuous-time (invdiscrete off) model.
    """
    model = compile_xml(chain.xml, chain.strips)
    model.opt.density = density
    plates = plate_geoms(model)
    if not circulatory:
        model.geom_fluid[plates, 1:6] = 0.0
    if not added_mass:
        model.geom_fluid[plates, 6:12] = 0.0
    return continuous_model(replace(chain, model=model))


@dataclass(frozen=True)
class AirLinearisation:
    """The polynomial part of the chain's equations in a fluid (module docstring).

    Attributes
    ----------
    structural : FrameRateSystem
        The chain without the fluid (mjcf.linear.continuous.identify).
    added_mass : FrameRateSystem
        Per unit density: M_a and the added mass's K_a, C_a in frame-rate form.
    density_ratio : float
        rho_hat.
    """

    structural: FrameRateSystem
    added_mass: FrameRateSystem
    density_ratio: float

    def polynomial(self) -> FrameRateSystem:
        """Structure plus rho_hat times added mass, term by term.

        Returns
        -------
        FrameRateSystem
        """
        rho, a, b = self.density_ratio, self.structural, self.added_mass
        return FrameRateSystem(
            a.mass + rho * b.mass,
            a.elastic_stiffness + rho * b.elastic_stiffness,
            a.joint_damping + rho * b.joint_damping,
            a.centrifugal + rho * b.centrifugal,
            a.euler + rho * b.euler,
            a.coriolis + rho * b.coriolis,
        )


def added_mass_system(chain: ChainModel, delta: float = 1e-6) -> FrameRateSystem:
    """M_a and the frame-rate matrices of added mass, per unit density.

    The force differentiated is -qfrc_fluid (MuJoCo's velocity-dependent terms, drag and
    lift coefficients zeroed) plus M_a qacc + h_a, the part of the inverse dynamics that the
    reaction -M_a qacc - h_a contributes.

    Parameters
    ----------
    chain : ChainModel
        In a fluid.
    delta : float, optional
        The finite-difference step (default 1e-6).

    Returns
    -------
    FrameRateSystem
        Elastic block of M_a as ``mass``; K_e = 0 and D = 0 up to round-off.
    """
    variant = fluid_variant(chain, 1.0, circulatory=False, added_mass=True)
    model = variant.model
    data = mujoco.MjData(model)
    reaction = AddedMassReaction(model)

    def force(data):
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_comVel(model, data)
        mujoco.mj_passive(model, data)
        return reaction.inertial_force(data, data.qacc) - data.qfrc_fluid

    system = frame_rate_fit(lambda drive: state_jacobians(variant, drive, force, delta, data))
    rest = mujoco.MjData(model)
    mujoco.mj_kinematics(model, rest)
    elastic = chain.elastic_dofs
    return replace(system, mass=reaction.terms(rest)[0][np.ix_(elastic, elastic)])


def identify_air(chain: ChainModel, delta: float = 1e-6) -> AirLinearisation:
    """The structure and the added mass of a chain in a fluid, each in frame-rate form.

    Parameters
    ----------
    chain : ChainModel
        Built with a fluid (``build_chain(..., fluid=...)``).
    delta : float, optional
        The finite-difference step (default 1e-6).

    Returns
    -------
    AirLinearisation
    """
    structural = identify(fluid_variant(chain, 0.0, circulatory=False, added_mass=False), delta)
    return AirLinearisation(
        structural, added_mass_system(chain, delta), float(chain.model.opt.density)
    )


@dataclass(frozen=True)
class CirculatoryTable:
    """MuJoCo's drag and lift linearised about the rigid motion at given times, unit density.

    Attributes
    ----------
    times : ndarray, shape (m,)
        t = tau.
    stiffness, damping : ndarray, shape (m, 2N, 2N)
        -d qfrc_fluid / d qpos and -d qfrc_fluid / d qvel of the elastic dofs (K_f, C_f).
    """

    times: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray


class CirculatoryProbe:
    """The plates' drag and lift of a chain, linearised about its rigid motion on demand.

    The chain's law: the flat-plate law (mjcf.air.plate_law) or MuJoCo's own ellipsoid drag and
    lift. Plate by plate (mjcf.air.plate_forces): each plate's force law differenced in its own 6D
    velocity, assembled through the chain's kinematics in closed form; equal to central
    differences of the whole chain's fluid forces (tests/test_mjcf_air_map.py) at a tenth of
    the cost.

    Parameters
    ----------
    chain : ChainModel
        In a fluid.
    """

    def __init__(self, chain: ChainModel):
        self.chain = chain
        self._linearisation = CirculatoryLinearisation(chain.model, plate_law(chain))
        self._data = mujoco.MjData(chain.model)

    def jacobians(self, drive: DriveState) -> tuple[np.ndarray, np.ndarray]:
        """K_f, C_f per unit density at one drive state (elastic dofs).

        Parameters
        ----------
        drive : DriveState

        Returns
        -------
        stiffness, damping : ndarray, shape (2N, 2N)
        """
        chain, data = self.chain, self._data
        (flap, feather), elastic = chain.drive_dofs, chain.elastic_dofs
        data.qpos[:], data.qvel[:] = 0.0, 0.0
        data.qpos[feather] = drive.feather_angle
        data.qvel[flap], data.qvel[feather] = drive.flap_rate, drive.feather_rate
        mujoco.mj_kinematics(chain.model, data)
        stiffness, damping = self._linearisation.matrices(data)
        block = np.ix_(elastic, elastic)
        return stiffness[block], damping[block]

    def table(
        self, condition: FlightCondition, kinematics: Kinematics, times: np.ndarray
    ) -> CirculatoryTable:
        """K_f(t), C_f(t) at ``times`` (:meth:`jacobians` at each drive state).

        Parameters
        ----------
        condition : FlightCondition
            Phi and Theta (s does not enter).
        kinematics : Kinematics
        times : ndarray
            Where to tabulate.

        Returns
        -------
        CirculatoryTable
        """
        times = np.asarray(times, dtype=float)
        pairs = [self.jacobians(drive) for drive in drive_states(condition, kinematics, times)]
        return CirculatoryTable(
            times, np.array([k for k, _ in pairs]), np.array([c for _, c in pairs])
        )


def magnus_nodes(steps: int, span: float) -> np.ndarray:
    """The two Gauss nodes of each of ``steps`` Magnus steps over [0, span], in order.

    Parameters
    ----------
    steps : int
    span : float

    Returns
    -------
    ndarray, shape (2 steps,)
    """
    h = span / steps
    return h * (np.arange(steps)[:, None] + np.array(GAUSS_NODES)[None]).ravel()


def state_matrices(
    linearisation: AirLinearisation,
    table: CirculatoryTable,
    condition: FlightCondition,
    kinematics: Kinematics,
) -> np.ndarray:
    """A(t) = [[0, I], [-M^-1 K, -M^-1 C]] of the chain in the fluid at the table's times.

    Parameters
    ----------
    linearisation : AirLinearisation
    table : CirculatoryTable
    condition : FlightCondition
    kinematics : Kinematics

    Returns
    -------
    ndarray, shape (m, 4N, 4N)
    """
    polynomial = linearisation.polynomial()
    rho = linearisation.density_ratio
    factor = scipy.linalg.cho_factor(polynomial.mass)
    size = polynomial.mass.shape[0]
    matrices = np.zeros((table.times.size, 2 * size, 2 * size))
    matrices[:, :size, size:] = np.eye(size)
    drives = drive_states(condition, kinematics, table.times)
    for k, drive in enumerate(drives):
        stiffness, damping = polynomial.matrices(drive)
        stiffness = stiffness + rho * table.stiffness[k]
        damping = damping + rho * table.damping[k]
        solved = scipy.linalg.cho_solve(factor, np.hstack([stiffness, damping]))
        matrices[k, size:] = -solved
    return matrices


def magnus_transition(matrices: np.ndarray, span: float) -> np.ndarray:
    """Fourth-order Magnus transition over [0, span] from A at consecutive Gauss-node pairs.

    Omega = h/2 (A1 + A2) + sqrt(3) h^2/12 [A2, A1] per step, the step exp(Omega), as
    modal.beam.frame_form.magnus_monodromy.

    Parameters
    ----------
    matrices : ndarray, shape (2 steps, n, n)
        A at :func:`magnus_nodes`.
    span : float

    Returns
    -------
    ndarray, shape (n, n)
    """
    transition = np.eye(matrices.shape[1])
    for step in _magnus_steps(matrices, span):
        transition = step @ transition
    return transition


def magnus_states(matrices: np.ndarray, span: float, start: np.ndarray) -> np.ndarray:
    """The linear solution from ``start`` at the ends of the Magnus steps of
    :func:`magnus_transition` (the same steps, applied to a state).

    Parameters
    ----------
    matrices : ndarray, shape (2 steps, n, n)
        A at :func:`magnus_nodes`.
    span : float
    start : ndarray, shape (n,)

    Returns
    -------
    ndarray, shape (steps + 1, n)
        ``start`` first.
    """
    states = [np.asarray(start, dtype=float)]
    for step in _magnus_steps(matrices, span):
        states.append(step @ states[-1])
    return np.array(states)


def _magnus_steps(matrices: np.ndarray, span: float):
    """exp(Omega) of each fourth-order Magnus step, in order (:func:`magnus_transition`)."""
    h = span / (matrices.shape[0] // 2)
    for first, second in zip(matrices[0::2], matrices[1::2]):
        omega = 0.5 * h * (first + second) + (math.sqrt(3.0) / 12.0) * h * h * (
            second @ first - first @ second
        )
        yield scipy.linalg.expm(omega)


def air_period_map(
    chain: ChainModel,
    probe: CirculatoryProbe,
    linearisation: AirLinearisation,
    condition: FlightCondition,
    kinematics: Kinematics,
    steps: int,
) -> np.ndarray:
    """The one-flap-period monodromy at ``steps`` Magnus steps per period (tabulating).

    Over pi and squared when the kinematics are half-wave symmetric (module docstring).

    Parameters
    ----------
    chain : ChainModel
    probe : CirculatoryProbe
        Of ``chain``.
    linearisation : AirLinearisation
    condition : FlightCondition
    kinematics : Kinematics
    steps : int
        Magnus steps per flap period (even).

    Returns
    -------
    ndarray, shape (4N, 4N)

    Raises
    ------
    SimulationDiverged
        If the monodromy overflows float64.
    """
    period = kinematics.period(condition.flap_stroke, condition.feather_stroke)
    count = steps if period == 2.0 * math.pi else steps // 2
    table = probe.table(condition, kinematics, magnus_nodes(count, period))
    transition = magnus_transition(
        state_matrices(linearisation, table, condition, kinematics), period
    )
    if period < 2.0 * math.pi:
        transition = transition @ transition
    if not np.all(np.isfinite(transition)):
        raise SimulationDiverged(
            f"the continuous-time map in air at Phi = {condition.flap_stroke_deg:g} deg, "
            f"Theta = {condition.feather_stroke_deg:g} deg, N = {chain.layout.segments} "
            "overflowed float64: max|mu| over one flap period is beyond ~1e308"
        )
    return transition


def air_monodromy(
    chain: ChainModel,
    condition: FlightCondition,
    kinematics: Kinematics,
    steps: int = DEFAULT_MAGNUS_STEPS,
    linearisation: AirLinearisation | None = None,
) -> MujocoFloquet:
    """Multipliers of the chain's continuous-time linearised one-period map in its fluid.

    As mjcf.linear.continuous.continuous_monodromy, with the added mass and the tabulated drag and
    lift: the Magnus steps double from ``steps`` until two successive max|mu| agree to
    MAGNUS_REFINE_TOLERANCE (mjcf.linear.continuous.refined_steps; each count its own table).

    Parameters
    ----------
    chain : ChainModel
        Built with a fluid.
    condition : FlightCondition
        Phi and Theta (s is the chain's calibration).
    kinematics : Kinematics
    steps : int, optional
        The first Magnus steps per flap period, even, in 8..8192 (default 128).
    linearisation : AirLinearisation, optional
        From :func:`identify_air`, to skip it.

    Returns
    -------
    MujocoFloquet
        As mjcf.linear.continuous.refined_result, with the density ratio and the timings (s).
    """
    first = qty.even_magnus_steps(steps, "magnus_steps")
    start = time.perf_counter()
    # small dense matrices (4N <= 320): threaded BLAS only contends for the cores
    with threadpool_limits(limits=1, user_api="blas"):
        linearisation = linearisation or identify_air(chain)
        identified = time.perf_counter()
        probe = CirculatoryProbe(chain)

        def period_map(count: int) -> np.ndarray:
            return air_period_map(chain, probe, linearisation, condition, kinematics, count)

        monodromy, steps, change = refined_steps(
            period_map, first, MAGNUS_REFINE_TOLERANCE, MAGNUS_STEP_CAP
        )
    done = time.perf_counter()
    return refined_result(
        chain,
        monodromy,
        (first, steps, change),
        {
            "density_ratio": linearisation.density_ratio,
            "identify_seconds": identified - start,
            "integrate_seconds": done - identified,
        },
    )
