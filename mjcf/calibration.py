"""Calibration of EI_0, GJ_0 from the chain's own mass and stiffness matrices (SPEC 2.1).

With the hub locked (flap and feather fixed) and the wing straight, the chain's
linear dynamics are M q** + K q = 0 with M from mj_fullM and K = diag(joint stiffness).
The uncoupled first bending frequency comes from the bending block alone (torsion locked)
and the torsion one from the torsion block, as in Eqs. (34-35). All bending springs share
the factor EI_0 (torsion: GJ_0), so one scaling makes each frequency exact.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import scipy.linalg

from flapwing.modal.errors import ParameterError
from flapwing.modal.wing import WingDefinition

from .chain import ChainLayout, ChainModel, chain_xml, section_properties


def mass_matrix(model: mujoco.MjModel, qpos: np.ndarray | None = None) -> np.ndarray:
    data = mujoco.MjData(model)
    if qpos is not None:
        data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    dense = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, dense)
    return dense


def block_frequencies(model: mujoco.MjModel, dofs: np.ndarray) -> np.ndarray:
    """Natural frequencies of the sub-chain ``dofs`` with every other dof locked."""
    mass = mass_matrix(model)[np.ix_(dofs, dofs)]
    stiffness = np.diag(model.jnt_stiffness[model.dof_jntid[dofs]])
    return np.sqrt(np.clip(scipy.linalg.eigh(stiffness, mass, eigvals_only=True), 0.0, None))


def build_chain(wing: WingDefinition, segments: int, ratio: float, hinge_order: str = "bend-twist",
                timestep: float | None = None, integrator: str = "Euler", joint_damping_ratio: float = 0.0,
                h_omega_max: float = None) -> ChainModel:
    """Generate and calibrate the chain for s = omega_w1/omega = ratio (omega = 1)."""
    if not (isinstance(ratio, (int, float)) and math.isfinite(ratio) and ratio > 0.0):
        raise ParameterError("ratio (omega_w1/omega)", ratio, "must be a finite number > 0 for a MuJoCo model")
    layout = ChainLayout(segments, hinge_order)
    unit = mujoco.MjModel.from_xml_string(chain_xml(wing, layout, 1.0, 1.0, 1e-3))
    probe = ChainModel(unit, "", layout, section_properties(wing, layout), 1.0, 1.0)
    bending_unit = block_frequencies(unit, probe.bending_dofs)[0]
    torsion_unit = block_frequencies(unit, probe.torsion_dofs)[0]
    bending_scale = (ratio / bending_unit) ** 2
    torsion_scale = (wing.torsion_bending_ratio * ratio / torsion_unit) ** 2
    fastest = fastest_frequency(unit, probe.elastic_dofs, bending_scale, torsion_scale)
    step = timestep if timestep is not None else default_timestep(fastest, h_omega_max or DEFAULT_H_OMEGA_MAX)
    check_timestep(step, fastest, integrator)
    metadata = {"R": 1.0, "m_0": 1.0, "omega": 1.0, "EI_0": bending_scale, "GJ_0": torsion_scale,
                "omega_w1_over_omega": ratio, "omega_g1_over_omega_w1": wing.torsion_bending_ratio,
                "segments": segments, "hinge_order": hinge_order, "fastest_frequency": fastest,
                "timestep": step, "integrator": integrator, "joint_damping_ratio": joint_damping_ratio}
    xml = chain_xml(wing, layout, bending_scale, torsion_scale, step, integrator, joint_damping_ratio, metadata)
    model = mujoco.MjModel.from_xml_string(xml)
    chain = ChainModel(model, xml, layout, probe.properties, bending_scale, torsion_scale, metadata)
    bending = block_frequencies(model, chain.bending_dofs)
    torsion = block_frequencies(model, chain.torsion_dofs)
    metadata["bending_frequency_ratios"] = (bending[:4] / bending[0]).tolist()   # omega_wk/omega_w1
    metadata["torsion_frequency_ratios"] = (torsion[:3] / bending[0]).tolist()    # omega_gk/omega_w1
    return chain


def fastest_frequency(model: mujoco.MjModel, dofs: np.ndarray, bending_scale: float, torsion_scale: float) -> float:
    """Highest natural frequency of the calibrated, hub-locked chain (sets the step)."""
    mass = mass_matrix(model)[np.ix_(dofs, dofs)]
    half = dofs.size // 2
    stiffness = np.diag(np.concatenate([model.jnt_stiffness[model.dof_jntid[dofs[:half]]] * bending_scale,
                                        model.jnt_stiffness[model.dof_jntid[dofs[half:]]] * torsion_scale]))
    return float(math.sqrt(scipy.linalg.eigh(stiffness, mass, eigvals_only=True)[-1]))


# Stability limits of h * omega_max for the undamped oscillator: symplectic Euler 2, RK4 2.83.
_STABILITY_LIMIT = {"Euler": 2.0, "RK4": 2.0 * math.sqrt(2.0), "implicit": 2.0, "implicitfast": 2.0}
# h omega_max of the default step. The fastest chain mode is a zigzag of the segments' small
# rod inertia (omega_max ~ 2.6 N^2 omega_w1) that the beam theory does not have; symplectic
# Euler keeps it stable below 2 and the physical modes (h omega ~ 1e-3) accurate. Measured
# (bending-lag case, N = 10): max|mu| changes by 2e-6 between h omega_max = 1.5 and 0.75.
DEFAULT_H_OMEGA_MAX = 1.5


def default_timestep(fastest: float, h_omega_max: float) -> float:
    """The largest step with h omega_max <= h_omega_max dividing 2 pi into whole steps."""
    steps = math.ceil(2.0 * math.pi * fastest / h_omega_max)
    return 2.0 * math.pi / steps


def check_timestep(timestep: float, fastest: float, integrator: str) -> None:
    if integrator not in _STABILITY_LIMIT:
        raise ParameterError("integrator", integrator, f"must be one of {', '.join(_STABILITY_LIMIT)}")
    if not (math.isfinite(timestep) and timestep > 0.0):
        raise ParameterError("timestep", timestep, "must be a finite number > 0")
    limit = _STABILITY_LIMIT[integrator] / fastest
    if integrator != "Euler":
        raise ParameterError("integrator", integrator, "only Euler (semi-implicit) is supported: the homogenising "
                             "forces are exact for its discrete trajectory")
    if timestep >= limit:
        raise ParameterError("timestep", timestep, f"must be < {limit:.3g} for {integrator}: the stiffest segment mode "
                             f"has omega = {fastest:.4g} and h omega must stay below {_STABILITY_LIMIT[integrator]:.3g}")
    steps = 2.0 * math.pi / timestep
    if abs(steps - round(steps)) > 1e-9 * steps:
        raise ParameterError("timestep", timestep, "must divide the flap period 2 pi into a whole number of steps")
