"""Lateral-torsional buckling of the MuJoCo chain (the counterpart of modal.beam.buckling).

The chain of mjcf.chain.model, its drives locked at rest, carries a dead chordwise load (along
the feather frame's y axis) on its elastic axis. Each segment body is rigid and the load's
direction fixed, so the load on a body's stretch of EA is exactly its resultant applied at
the stretch's load centroid (sum f_i . r_i = F . r_c for a rigid line): a tip force at the
tip, f = 1 or f = x over [x_j, x_j + L_j] at the centroid of that stretch. The clamped root
piece [0, D/2] belongs to the hub and its load does no work. Body frames sit on the EA at
the segment root with the EA along the body x axis, so the load point is (a, 0, 0) in the
body frame.

The generalised force of the load, Q(q) = sum_j J_j(q)^T F_j (mj_applyFT at the material
point), is differenced centrally about the straight wing: K_load = -dQ/dq, the Hessian of
the load's potential -sum F_j . r_j (symmetric to round-off; its bend-bend and twist-twist
blocks vanish, as the y position of the EA is second order only through bend x twist
products). With the springs K_s = diag(joint stiffness), the chain buckles at the smallest
|lambda| with K_s + lambda K_load singular: 1 / max|eig(K_s^-1/2 K_load K_s^-1/2)|.

The coefficient lambda_cr R^n / sqrt(EI_0 GJ_0) uses the chain's own calibrated scales
(ChainModel.bending_scale, torsion_scale; R = 1), so it does not depend on the frequency
ratio s the chain is calibrated for. The hinge chain's second-order kinematics are
one-sided (a bend at a joint is turned by the twists of the joints before it, and, in the
twist-bend order, of its own), so the coefficient converges at first order in N; the two
hinge orders converge from opposite sides (docs/derivations/buckling.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from flapwing.modal.beam.buckling import check_load
from flapwing.modal.definition.wing import WingDefinition

from ..chain.model import BEND_TWIST, ChainModel, build_chain

CALIBRATION_RATIO = 1.0  # s the chain is built for; the coefficient does not depend on it
DIFFERENCE_STEP = 1e-6  # rad: central differences of Q are exact to O(step^2) ~ 1e-12


@dataclass(frozen=True)
class LoadPoint:
    """The resultant of the load on one segment body, per unit lambda, and where it acts.

    Attributes
    ----------
    body : int
        MuJoCo body id.
    offset : float
        Distance along the body x axis (the EA) from the body origin, over R.
    resultant : float
        The force on this body per unit load factor lambda.
    """

    body: int  # MuJoCo body id
    offset: float  # along the body x axis (the EA) from the body origin
    resultant: float


def load_points(chain: ChainModel, kind: str) -> list[LoadPoint]:
    """Resultant and load centroid of the load on each segment body's stretch of EA.

    Parameters
    ----------
    chain : ChainModel
    kind : {"tip", "uniform", "linear"}
        A unit force at the tip; f = 1; f = x (R = 1).

    Returns
    -------
    list of LoadPoint
    """
    check_load(kind)
    layout = chain.layout
    starts, lengths = layout.spring_stations(), layout.body_lengths()
    bodies = [chain.model.body(f"seg_{j:02d}").id for j in range(1, layout.segments + 1)]
    if kind == "tip":
        return [LoadPoint(bodies[-1], float(lengths[-1]), 1.0)]
    power = 0 if kind == "uniform" else 1  # f = x^power
    points = []
    for body, start, length in zip(bodies, starts, lengths):
        end = start + length
        resultant = (end ** (power + 1) - start ** (power + 1)) / (power + 1)
        moment = (end ** (power + 2) - start ** (power + 2)) / (power + 2)
        points.append(LoadPoint(body, float(moment / resultant - start), float(resultant)))
    return points


def load_force(
    chain: ChainModel,
    data: mujoco.MjData,
    qpos: np.ndarray,
    points: list[LoadPoint],
    direction: np.ndarray,
) -> np.ndarray:
    """Generalised force of the unit dead load at configuration ``qpos`` (all dofs).

    Parameters
    ----------
    chain : ChainModel
    data : mujoco.MjData
        Scratch data of chain.model.
    qpos : numpy.ndarray
    points : list of LoadPoint
    direction : numpy.ndarray
        The load's fixed world direction.

    Returns
    -------
    numpy.ndarray
        sum_j J_j(qpos)^T F_j, length nv.
    """
    model = chain.model
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)  # mj_applyFT's Jacobian needs the com-based frames
    force = np.zeros(model.nv)
    torque = np.zeros(3)
    for point in points:
        where = data.xpos[point.body] + data.xmat[point.body].reshape(3, 3)[:, 0] * point.offset
        mujoco.mj_applyFT(
            model, data, point.resultant * direction, torque, where, point.body, force
        )
    return force


def load_stiffness(chain: ChainModel, kind: str, step: float = DIFFERENCE_STEP) -> np.ndarray:
    """K_load = -dQ/dq of the unit chordwise load on the elastic dofs (drives locked at rest).

    Parameters
    ----------
    chain : ChainModel
    kind : {"tip", "uniform", "linear"}
    step : float
        Central-difference step of each hinge angle, rad.

    Returns
    -------
    numpy.ndarray
        (2N, 2N) in the order of ChainModel.elastic_dofs (bending, then torsion).
    """
    model = chain.model
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    chordwise = data.xmat[model.body("feather_frame").id].reshape(3, 3)[:, 1].copy()
    points = load_points(chain, kind)
    elastic = chain.elastic_dofs
    stiffness = np.empty((elastic.size, elastic.size))
    for column, dof in enumerate(elastic):
        address = model.jnt_qposadr[model.dof_jntid[dof]]
        plus, minus = np.zeros(model.nq), np.zeros(model.nq)
        plus[address], minus[address] = step, -step
        difference = load_force(chain, data, plus, points, chordwise) - load_force(
            chain, data, minus, points, chordwise
        )
        stiffness[:, column] = -difference[elastic] / (2.0 * step)
    return stiffness


@dataclass(frozen=True)
class ChainBuckling:
    """The chain's critical load at one N.

    Attributes
    ----------
    load : str
    segments : int
    hinge_order : str
    critical_load : float
        lambda_cr of the realisation (R = 1, its EI_0 and GJ_0).
    coefficient : float
        lambda_cr R^n / sqrt(EI_0 GJ_0).
    bending_scale, torsion_scale : float
        EI_0 and GJ_0 of the chain.
    load_asymmetry : float
        max|K_load - K_load^T| / max|K_load| (round-off: the load is conservative).
    sign_asymmetry : float
        |lambda_cr(+) / lambda_cr(-) - 1|: the two signs of the load buckle alike.
    """

    load: str
    segments: int
    hinge_order: str
    critical_load: float
    coefficient: float
    bending_scale: float
    torsion_scale: float
    load_asymmetry: float
    sign_asymmetry: float

    def to_dict(self) -> dict:
        """Every field, JSON-serialisable."""
        from dataclasses import asdict

        return asdict(self)


def chain_critical_load(
    wing: WingDefinition, kind: str, segments: int, hinge_order: str = BEND_TWIST
) -> ChainBuckling:
    """The chain's lateral-buckling coefficient at N = ``segments``.

    Parameters
    ----------
    wing : WingDefinition
        Its EI-hat, GJ-hat set the springs (mass and offsets do not enter a static load on
        the EA).
    kind : {"tip", "uniform", "linear"}
    segments : int
        N, in 2..200.
    hinge_order : {"bend-twist", "twist-bend"}

    Returns
    -------
    ChainBuckling
    """
    check_load(kind)
    chain = build_chain(wing, segments, CALIBRATION_RATIO, hinge_order)
    load = load_stiffness(chain, kind)
    springs = chain.model.jnt_stiffness[chain.model.dof_jntid[chain.elastic_dofs]]
    scale = 1.0 / np.sqrt(springs)
    symmetric = 0.5 * (load + load.T) * scale[:, None] * scale[None, :]
    values = np.linalg.eigvalsh(symmetric)
    critical = 1.0 / np.abs(values).max()
    reference = math.sqrt(chain.bending_scale * chain.torsion_scale)  # R = 1: R^n = 1
    return ChainBuckling(
        kind,
        segments,
        hinge_order,
        float(critical),
        float(critical / reference),
        chain.bending_scale,
        chain.torsion_scale,
        float(np.abs(load - load.T).max() / np.abs(load).max()),
        float(abs(values.max() / -values.min() - 1.0)),
    )
