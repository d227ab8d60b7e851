"""The modal model's flat-plate law on each plate of the chain (docs/derivations/air_chain.md).

MuJoCo's ellipsoid model puts its blunt drag along -v with the full plate area at every angle
of attack, so a feathered plate carries a chordwise force a flat plate does not have
(docs/derivations/air_chain.md section 1: chordwise coefficient 2.22 at 30 deg against 0.05
in the fits of Dickinson, Lehmann & Sane 1999, whose resultant is nearly normal to the chord).
A chain in a fluid with a :class:`~flapwing.modal.air.blade_element.QuasiSteadyModel` law keeps
MuJoCo's added mass (its Kirchhoff terms, with the reaction of mjcf.air.added_mass) and applies,
plate by plate, the loads of docs/derivations/air.md section 2 instead of MuJoCo's drag and
lift, from the plate's own 6D velocity (omega, v) in its axes (x span, y chord towards the
leading edge, z normal) at its centre, the mid-chord:

* the chordwise velocity u_t = v_y, the normal velocity of the reference point (the section's
  feathering-axis point, eta_r - eta_mid ahead of the centre) u_n = v_z + omega_x (eta_r -
  eta_mid) and Omega = omega_x give the translational and rotational loads
  (modal.air.blade_element.circulatory_loads) at the centre of pressure;
* the rotational damping (modal.air.blade_element.rotational_damping_loads) about the reference
  point;
* the Munk moment correction +m_a u_t v_(3/4), m_a = rho pi b^2 L: MuJoCo's Kirchhoff terms
  hold the acyclic flow's Munk moment -m_a u_t v_mid, of which the Kutta condition moves
  -m_a u_t v_(3/4) into the circulatory load at the quarter chord (Theodorsen's split,
  docs/derivations/air.md section 2.5), so without it the chain would carry that part twice.
  It belongs to the added mass and follows its switch.

The spanwise velocity and the other angular rates do not load a strip (blade-element theory,
as on the modal model). Every force is per unit density, like MuJoCo's fluid model scaled by
``opt.density``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from flapwing.modal.air.blade_element import (
    QuasiSteadyModel,
    circulatory_loads,
    rotational_damping_loads,
)

from ..chain.fluid import PlateStrips
from .plate_forces import central_jacobians
from .plate_kinematics import PlateKinematics


class PlateLaw:
    """The flat-plate loads of every plate of a chain (module docstring).

    Parameters
    ----------
    model : mujoco.MjModel
        The chain with its plates (the ids of ``PlateKinematics(model).geoms``).
    strips : PlateStrips
        The plates' spans, chords and mid-chord offsets, root piece first.
    axis_offsets : ndarray, shape (N + 1,)
        The elastic axis ahead of the feathering axis at each plate (e_O c of the body the
        plate is on).
    law : QuasiSteadyModel
        Which loads, the centre of pressure.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        strips: PlateStrips,
        axis_offsets: np.ndarray,
        law: QuasiSteadyModel,
    ):
        names = [model.geom(int(g)).name for g in PlateKinematics(model).geoms]
        expected = ["plate_root"] + [f"plate_{j:02d}" for j in range(1, strips.spans.size)]
        if names != expected:
            raise ValueError(f"the plates are not in strip order: {names}")
        self.law = law
        self.span, self.chord = strips.spans, strips.chords
        c = self.chord
        # chord positions ahead of the plate's centre (the mid-chord)
        self.reference = -np.asarray(axis_offsets) - strips.mid_chord_offsets
        self.pressure = (0.5 - law.centre_of_pressure) * c
        self.rotation_axis = (0.5 * c - self.reference) / c
        self.damping_force, self.damping_moment = rotational_damping_loads(
            c, 0.5 * c, self.reference, 0.0
        )
        self.added_mass = math.pi * (0.5 * c) ** 2 * self.span

    def forces(self, velocities: np.ndarray) -> np.ndarray:
        """The loads of every plate per unit density, in its axes (torque first, at its centre).

        Parameters
        ----------
        velocities : ndarray, shape (G, 6)
            (omega, v) of each plate at its centre, in its own axes.

        Returns
        -------
        ndarray, shape (G, 6)
        """
        law = self.law
        omega, v_t, v_n = velocities[:, 0], velocities[:, 4], velocities[:, 5]
        chordwise, normal = circulatory_loads(
            law, 1.0, self.chord, self.rotation_axis, v_t, v_n + omega * self.reference, omega
        )
        torque = self.pressure * normal
        if law.rotational_damping:
            spin = omega * np.abs(omega)
            normal = normal + self.damping_force * spin
            torque = torque + self.damping_moment * spin
        if law.added_mass:
            torque = torque + (self.added_mass / self.span) * v_t * (
                v_n - 0.25 * self.chord * omega
            )
        result = np.zeros_like(velocities)
        result[:, 0] = torque * self.span
        result[:, 4] = chordwise * self.span
        result[:, 5] = normal * self.span
        return result

    def derivatives(self, velocities: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """f(V) and D = df/dV of every plate by central differences (step DELTA).

        The loads have kinks where u_t or u_n changes sign (broadside and edge-on); there the
        central difference is the mean of the two one-sided derivatives, the plate's
        symmetric value that the modal model takes too (modal.air.aero_coefficients).

        Parameters
        ----------
        velocities : ndarray, shape (G, 6)

        Returns
        -------
        forces : ndarray, shape (G, 6)
        jacobians : ndarray, shape (G, 6, 6)
        """
        return central_jacobians(self.forces, velocities)


def plate_law(chain) -> PlateLaw | None:
    """The flat-plate law of a chain in a fluid, or None for MuJoCo's own drag and lift.

    Parameters
    ----------
    chain : ChainModel
        In a fluid (``chain.fluid``), vacuum (None returned).

    Returns
    -------
    PlateLaw or None
    """
    fluid = chain.fluid
    if fluid is None or fluid.plate_law is None:
        return None
    return PlateLaw(chain.model, chain.strips, plate_axis_offsets(chain), fluid.plate_law)


def plate_axis_offsets(chain) -> np.ndarray:
    """e_O c of the body each plate is on: the root piece's (the first joint's), then each
    segment's root (mjcf.chain.model.SectionProperties.axis_offset).

    Parameters
    ----------
    chain : ChainModel

    Returns
    -------
    ndarray, shape (N + 1,)
    """
    axis = chain.properties.axis_offset
    return np.concatenate([axis[:1], axis])


def generalised_force(
    law: PlateLaw,
    kinematics: PlateKinematics,
    data: mujoco.MjData,
    density: float,
    jacobians: np.ndarray | None = None,
) -> np.ndarray:
    """The plates' loads as generalised forces, Q = rho sum B^T f(B qvel).

    Parameters
    ----------
    law : PlateLaw
    kinematics : PlateKinematics
        Of the same model.
    data : mujoco.MjData
        Kinematics computed at its qpos; its qvel is used.
    density : float
        MuJoCo's density (rho-hat).
    jacobians : ndarray, shape (G, 6, nv), optional
        The plates' Jacobians at ``data`` (``kinematics.jacobians(data)[0]``), when the caller
        has them.

    Returns
    -------
    ndarray, shape (nv,)
    """
    if jacobians is None:
        jacobians, _ = kinematics.jacobians(data)
    forces = law.forces(jacobians @ np.array(data.qvel))
    return density * np.einsum("gin,gi->n", jacobians, forces)
