"""Lift and drag of the rigid chain under the prescribed motion, from MuJoCo's fluid model.

The chain is held rigid (elastic hinges at zero) and driven through phi(t), theta(t) with
their exact rates and accelerations. Each plate's force is MuJoCo's own, evaluated by the
probe of mjcf.air.plate_forces (every plate alone on a free body, from its 6D velocity
V = B qvel in its own axes): blunt and slender drag, angular drag, Kutta and Magnus lift and
the velocity-dependent added-mass terms, with the plates' coefficients and virtual masses.
The acceleration reaction MuJoCo leaves out, -M_A dV/dt with dV/dt = B qacc + (the rate
terms of mjcf.air.plate_kinematics), is added as mjcf.air.added_mass supplies it in time-stepped
runs. Each plate's force is turned into the world frame and summed: lift along the flap axis
(world z = k_0), drag against the stroke, -sign(phi*) times the component along the hub's
j_phi, the definitions of modal.air.aero_matrices.rigid_wing_forces. Units: the chain's
realisation (R = m_0 = omega = 1), forces over m_0 omega^2 R^2.

Each term can be kept alone, so that a difference from the blade-element model can be
measured term by term (``CHAIN_TERMS``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.kinematics import Kinematics
from flapwing.modal.definition.wing import WingDefinition

from ..chain.fluid import ChainFluid, plate_geoms
from ..chain.model import build_chain
from .plate_forces import PlateForceProbe
from .plate_kinematics import PlateKinematics

# MuJoCo's fluidcoef entries (geom_fluid[1:6]) by term, and the added mass (virtual masses
# geom_fluid[6:12] and the supplied reaction) as one term
CHAIN_TERMS = {
    "blunt_drag": (1,),
    "slender_drag": (2,),
    "angular_drag": (3,),
    "kutta_lift": (4,),
    "magnus_lift": (5,),
    "added_mass": (),
}
ALL_TERMS = tuple(CHAIN_TERMS)
DEFAULT_SAMPLES = 256


@dataclass(frozen=True)
class ChainWingForces:
    """The rigid chain's lift and drag over one flap period (module docstring).

    Attributes
    ----------
    tau : ndarray
        Uniform over [0, 2 pi).
    lift, drag : ndarray
        Over m_0 omega^2 R^2.
    mean_lift, mean_drag : float
        Their means.
    terms : tuple of str
        The terms kept (``CHAIN_TERMS`` keys).
    """

    tau: np.ndarray
    lift: np.ndarray
    drag: np.ndarray
    mean_lift: float
    mean_drag: float
    terms: tuple


def _probe(model: mujoco.MjModel, terms) -> PlateForceProbe:
    """The plates' force law with only ``terms`` (virtual masses kept for added mass)."""
    probe = PlateForceProbe(model)
    plates = plate_geoms(model)
    for name, columns in CHAIN_TERMS.items():
        if name not in terms:
            for column in columns:
                probe.model.geom_fluid[:, column] = 0.0
    if "added_mass" in terms:
        probe.model.geom_fluid[:, 6:12] = model.geom_fluid[plates, 6:12]
    return probe


def _drive_state(kinematics: Kinematics, condition: FlightCondition, tau: float):
    """(angles, rates, accelerations) of the flap and feather drives at tau (Eqs. 28-29)."""
    half_flap, half_feather = 0.5 * condition.flap_stroke, 0.5 * condition.feather_stroke
    angles = np.array(
        [
            half_flap * float(kinematics.flap.derivative(tau, 0)),
            half_feather * float(kinematics.feather.derivative(tau, 0)) + 0.5 * math.pi,
        ]
    )
    rates = np.array(
        [
            half_flap * float(kinematics.flap.derivative(tau, 1)),
            half_feather * float(kinematics.feather.derivative(tau, 1)),
        ]
    )
    accelerations = np.array(
        [
            half_flap * float(kinematics.flap.derivative(tau, 2)),
            half_feather * float(kinematics.feather.derivative(tau, 2)),
        ]
    )
    return angles, rates, accelerations


def chain_wing_forces(
    wing: WingDefinition,
    condition: FlightCondition,
    segments: int,
    fluid: ChainFluid,
    terms=ALL_TERMS,
    samples: int = DEFAULT_SAMPLES,
) -> ChainWingForces:
    """Lift and drag of the rigid chain in ``fluid`` over one flap period.

    Parameters
    ----------
    wing : WingDefinition
        Its chord and kinematics (the stiffness does not enter: the wing is held rigid).
    condition : FlightCondition
        Phi and Theta.
    segments : int
        N (N + 1 plates with the root piece).
    fluid : ChainFluid
        A medium of positive density.
    terms : iterable of str, optional
        ``CHAIN_TERMS`` keys to keep (default all).
    samples : int, optional
        Uniform samples over the period (default 256).

    Returns
    -------
    ChainWingForces
    """
    terms = tuple(terms)
    chain = build_chain(wing, segments, 1.0, fluid=fluid)
    model = chain.model
    probe = _probe(model, terms)
    kinematics = PlateKinematics(model)
    data = mujoco.MjData(model)
    density = model.opt.density
    plates = plate_geoms(model)
    virtual = density * np.hstack([model.geom_fluid[plates, 9:12], model.geom_fluid[plates, 6:9]])
    hub = model.body("hub").id
    dofs = chain.drive_dofs
    tau = 2.0 * math.pi * np.arange(samples) / samples
    lift, drag = np.empty(samples), np.empty(samples)
    for k, t in enumerate(tau):
        angles, rates, accelerations = _drive_state(wing.kinematics, condition, t)
        data.qpos[:], data.qvel[:] = 0.0, 0.0
        data.qpos[dofs], data.qvel[dofs] = angles, rates
        qacc = np.zeros(model.nv)
        qacc[dofs] = accelerations
        mujoco.mj_kinematics(model, data)
        jacobians, rate_terms = kinematics.jacobians(data)
        velocity = jacobians @ data.qvel
        local = density * probe.forces(velocity)
        if "added_mass" in terms:
            local -= virtual * (jacobians @ qacc + rate_terms)
        orientation = data.geom_xmat[plates].reshape(-1, 3, 3)
        world = np.einsum("gij,gj->i", orientation, local[:, 3:])
        stroke = data.xmat[hub].reshape(3, 3)[:, 1]  # j_phi
        lift[k] = world[2]
        drag[k] = -math.copysign(1.0, rates[0]) * float(world @ stroke) if rates[0] else 0.0
    return ChainWingForces(tau, lift, drag, float(lift.mean()), float(drag.mean()), terms)
