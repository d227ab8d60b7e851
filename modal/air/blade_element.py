"""Quasi-steady blade-element loads on the strips of the deforming wing (docs/derivations/air.md
section 2).

Each strip x = xi R is a flat plate of chord c in its own plane, moved by the prescribed
flapping and feathering (Eqs. 28-29) and by the deformation: the elastic axis displaced by w
along the feather frame's normal k, the section turned by gamma about the span (Eqs. 17-18).
In the section's axes (t along the chord towards the leading edge, n its normal) a chord point
eta ahead of the elastic axis moves with (docs/derivations/air.md section 2.1, exact in w and gamma)

    u_t = cos(gamma) P + sin(gamma) N,    u_n(eta) = -sin(gamma) P + cos(gamma) N + eta Omega,
    P = phi* x cos(theta) - theta* w,     N = theta* e_O - phi* x sin(theta) + w*,
    Omega = theta* + gamma*,

and the strip carries three switchable loads (per unit span, in the model's units: density
ratio rho-hat = rho R^2/m_0, loads over m_0 omega^2 R, moments over m_0 omega^2 R^2):

* translational: 1/2 rho c U^2 (s_t C_T, -s_n C_N) at the reference point, the feathering
  axis (Dickinson, Lehmann & Sane 1999; modal.air.aero_coefficients), acting at the centre of
  pressure;
* rotational: C_rot rho c^2 u_t Omega normal to the chord (Sane & Dickinson 2002), at the
  centre of pressure;
* rotational damping: the normal pressure 1/2 rho C_D(90) u|u| of each chord element moving
  normal to itself at u = (eta - eta_r) Omega about the reference point, integrated over the
  chord (docs/derivations/air.md section 2.5);
* added mass (potential flow, Theodorsen's non-circulatory loads with C(k) = 1): normal force
  -rho pi b^2 dv_mid/dtau, chordwise rho pi b^2 Omega v_mid, moment about the elastic axis
  -rho pi b^4/8 Omega* + eta_mid F_n - rho pi b^2 (c/4) u_t Omega, b = c/2.

The loads of Eqs. (10-11) are L_z = F_n cos(gamma) + F_t sin(gamma) along k and M about the
elastic axis. modal.air.aero_matrices linearises them about the rigid motion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..definition import quantities as qty
from ..definition.errors import ParameterError
from ..definition.kinematics import Kinematics
from ..definition.wing import WingDefinition
from .aero_coefficients import (
    normal_drag,
    rotational_coefficient,
    section_coefficients,
    velocity_sign,
)

# Norberg, R. A. (1972), "The pterostigma of insect wings an inertial regulator of wing
# pitch", J. Comp. Physiol. 81:9-22: the elastic axis of a dragonfly forewing lies 0.21 c
# behind the leading edge; the paper builds its representative section (Eqs. 1-5) on it.
NORBERG_LEADING_EDGE = 0.21
# Thin-airfoil theory: the circulatory load of a plate acts at its quarter chord.
QUARTER_CHORD = 0.25

LOAD_TERMS = ("translational", "rotational", "rotational_damping", "added_mass")


@dataclass(frozen=True)
class QuasiSteadyModel:
    """The quasi-steady blade-element model and its switches (docs/derivations/air.md section 2).

    Attributes
    ----------
    translational, rotational, rotational_damping, added_mass : bool
        Each load on or off (all on by default), so that attribution can separate them.
    leading_edge : float
        The leading edge ahead of the elastic axis, in chords, in [0, 1] (default 0.21,
        Norberg 1972, as the paper's representative section).
    centre_of_pressure : float
        Where the circulatory loads act, in chords behind the leading edge, in [0, 1]
        (default 0.25, thin-airfoil theory).

    Raises
    ------
    ParameterError
        If a value is out of range.
    """

    translational: bool = True
    rotational: bool = True
    added_mass: bool = True
    rotational_damping: bool = True
    leading_edge: float = NORBERG_LEADING_EDGE
    centre_of_pressure: float = QUARTER_CHORD

    def __post_init__(self):
        object.__setattr__(
            self, "leading_edge", qty.LEADING_EDGE(self.leading_edge, "leading_edge")
        )
        object.__setattr__(
            self,
            "centre_of_pressure",
            qty.CENTRE_OF_PRESSURE(self.centre_of_pressure, "centre_of_pressure"),
        )
        for name in LOAD_TERMS:
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(name, getattr(self, name), "must be true or false")

    def describe(self) -> dict:
        """Every setting, JSON-serialisable, for result metadata."""
        return {
            "translational": self.translational,
            "rotational": self.rotational,
            "added_mass": self.added_mass,
            "rotational_damping": self.rotational_damping,
            "leading_edge": self.leading_edge,
            "centre_of_pressure": self.centre_of_pressure,
        }


class Section(NamedTuple):
    """The aerodynamic geometry of the strips at span stations xi (lengths over R).

    Attributes
    ----------
    xi, chord, axis_offset : ndarray
        xi, c-hat and e_O-hat (the elastic axis ahead of the feathering axis).
    leading_edge, reference, middle, pressure : ndarray
        eta of the leading edge, the feathering axis (-e_O), the mid-chord and the centre
        of pressure, ahead of the elastic axis.
    rotation_axis : ndarray
        The feathering axis in chords behind the leading edge (x0-hat of C_rot).
    damping_force, damping_moment : ndarray
        The rotational damping's normal force and moment about the elastic axis per unit
        span, density and Omega |Omega| (:func:`rotational_damping_loads`).
    """

    xi: np.ndarray
    chord: np.ndarray
    axis_offset: np.ndarray
    leading_edge: np.ndarray
    reference: np.ndarray
    middle: np.ndarray
    pressure: np.ndarray
    rotation_axis: np.ndarray
    damping_force: np.ndarray
    damping_moment: np.ndarray


def section(wing: WingDefinition, model: QuasiSteadyModel, xi: np.ndarray) -> Section:
    """The strips' geometry at the stations xi (Section).

    Parameters
    ----------
    wing : WingDefinition
        Its chord and feathering-axis offset (Eqs. 3, 25).
    model : QuasiSteadyModel
        The leading edge and the centre of pressure.
    xi : ndarray
        Span stations.

    Returns
    -------
    Section
    """
    chord = wing.chord(xi)
    axis = wing.axis_offset(xi) * chord
    leading = model.leading_edge * chord
    damping_force, damping_moment = rotational_damping_loads(chord, leading, -axis, 0.0)
    return Section(
        xi=xi,
        chord=chord,
        axis_offset=axis,
        leading_edge=leading,
        reference=-axis,
        middle=leading - 0.5 * chord,
        pressure=leading - model.centre_of_pressure * chord,
        rotation_axis=model.leading_edge + wing.axis_offset(xi),
        damping_force=damping_force,
        damping_moment=damping_moment,
    )


def rotational_damping_loads(chord, leading_edge, reference, about):
    """The rotational damping of a plate per unit span, density and Omega |Omega|.

    A plate turning at Omega about its reference point eta_r moves each chord element
    normal to itself at u = x Omega, x = eta - eta_r, which carries the normal pressure
    -1/2 C_D(90) u |u| of a plate broadside to its motion (the fits' C_D at 90 deg,
    modal.air.aero_coefficients.normal_drag): over the chord,

        F = -1/2 C_D(90) Omega |Omega| int x |x| dx,
        M_about = -1/2 C_D(90) Omega |Omega| int (x + eta_r - about) x |x| dx

    (docs/derivations/air.md section 2.5). Chord positions are ahead of a common origin.

    Parameters
    ----------
    chord, leading_edge, reference, about : ndarray or float
        c, and the leading edge, the reference point and the moment's point, each ahead of
        the same origin.

    Returns
    -------
    force, moment : ndarray or float
    """
    ahead, behind = leading_edge - reference, leading_edge - chord - reference
    first = (ahead**2 * np.abs(ahead) - behind**2 * np.abs(behind)) / 3.0  # int x|x| dx
    second = (ahead**3 * np.abs(ahead) - behind**3 * np.abs(behind)) / 4.0  # int x^2|x| dx
    pressure = -0.5 * normal_drag()
    return pressure * first, pressure * (second + (reference - about) * first)


class RigidMotion(NamedTuple):
    """The prescribed rotations at times tau (Eqs. 28-29), derivatives in tau.

    Attributes
    ----------
    tau, flap_rate, flap_acceleration, feather, feather_rate, feather_acceleration : ndarray
        tau, phi*, phi**, theta, theta*, theta** (rad, per unit tau).
    """

    tau: np.ndarray
    flap_rate: np.ndarray
    flap_acceleration: np.ndarray
    feather: np.ndarray
    feather_rate: np.ndarray
    feather_acceleration: np.ndarray


def rigid_motion(kinematics: Kinematics, flap_stroke: float, feather_stroke: float, tau):
    """phi = (Phi/2) phi-hat, theta = (Theta/2) theta-hat + pi/2 and their rates (Eqs. 28-29).

    Parameters
    ----------
    kinematics : Kinematics
    flap_stroke, feather_stroke : float
        Phi and Theta, peak to peak, in radians.
    tau : array_like

    Returns
    -------
    RigidMotion
    """
    tau = np.asarray(tau, dtype=float)
    half_flap, half_feather = 0.5 * flap_stroke, 0.5 * feather_stroke
    return RigidMotion(
        tau=tau,
        flap_rate=half_flap * kinematics.flap.derivative(tau, 1),
        flap_acceleration=half_flap * kinematics.flap.derivative(tau, 2),
        feather=half_feather * kinematics.feather.derivative(tau, 0) + 0.5 * math.pi,
        feather_rate=half_feather * kinematics.feather.derivative(tau, 1),
        feather_acceleration=half_feather * kinematics.feather.derivative(tau, 2),
    )


class Deformation(NamedTuple):
    """w, gamma of each strip and their tau-derivatives (arrays broadcast to (tau, xi)).

    Attributes
    ----------
    w, w_rate, w_acceleration, twist, twist_rate, twist_acceleration : ndarray or float
    """

    w: np.ndarray | float = 0.0
    w_rate: np.ndarray | float = 0.0
    w_acceleration: np.ndarray | float = 0.0
    twist: np.ndarray | float = 0.0
    twist_rate: np.ndarray | float = 0.0
    twist_acceleration: np.ndarray | float = 0.0


class StripLoads(NamedTuple):
    """Loads per unit span (model units), shape (tau, xi).

    Attributes
    ----------
    lift : ndarray
        L_z, along the feather frame's normal k (Eq. 10).
    moment : ndarray
        M, about the elastic axis (Eq. 11).
    chordwise, normal : ndarray
        F_t, F_n in the deformed section's axes.
    """

    lift: np.ndarray
    moment: np.ndarray
    chordwise: np.ndarray
    normal: np.ndarray


def strip_loads(
    model: QuasiSteadyModel,
    density_ratio: float,
    geometry: Section,
    motion: RigidMotion,
    deformation: Deformation = Deformation(),
) -> StripLoads:
    """The nonlinear quasi-steady loads of every strip at every time (module docstring).

    Parameters
    ----------
    model : QuasiSteadyModel
    density_ratio : float
        rho-hat = rho R^2 / m_0 (docs/derivations/air.md section 1.2).
    geometry : Section
    motion : RigidMotion
    deformation : Deformation, optional
        Default: the rigid wing.

    Returns
    -------
    StripLoads
        Shape (len(tau), len(xi)).
    """
    u_t, v_n, omega, omega_dot, v_n_dot = _strip_velocities(geometry, motion, deformation)
    c = geometry.chord[None, :]
    cos_g, sin_g = np.cos(deformation.twist), np.sin(deformation.twist)
    shape = np.broadcast_shapes(u_t.shape, v_n.shape, omega.shape)
    chordwise, circulatory = circulatory_loads(
        model,
        density_ratio,
        c,
        geometry.rotation_axis[None, :],
        u_t,
        v_n + geometry.reference[None, :] * omega,
        omega,
    )
    chordwise, circulatory = chordwise + np.zeros(shape), circulatory + np.zeros(shape)
    normal = circulatory
    moment = geometry.pressure[None, :] * circulatory
    if model.rotational_damping:
        spin = density_ratio * omega * np.abs(omega)
        normal = normal + geometry.damping_force[None, :] * spin
        moment = moment + geometry.damping_moment[None, :] * spin
    if model.added_mass:
        mass = density_ratio * math.pi * c**2 / 4.0
        middle = geometry.middle[None, :]
        f_am = -mass * (v_n_dot + middle * omega_dot)
        chordwise = chordwise + mass * omega * (v_n + middle * omega)
        normal = normal + f_am
        inertia = density_ratio * math.pi * c**4 / 128.0
        moment = moment - inertia * omega_dot + middle * f_am - mass * (c / 4.0) * u_t * omega
    lift = normal * cos_g + chordwise * sin_g
    return StripLoads(
        np.broadcast_to(lift, shape),
        np.broadcast_to(moment, shape),
        np.broadcast_to(chordwise, shape),
        np.broadcast_to(normal, shape),
    )


def circulatory_loads(
    model: QuasiSteadyModel, density_ratio: float, chord, rotation_axis, u_t, u_n, omega
):
    """(F_t, F_n) per unit span of the translational and rotational loads (module docstring).

    Both act at the centre of pressure; the chain's plates take the same law
    (mjcf.air.plate_law).

    Parameters
    ----------
    model : QuasiSteadyModel
        Its translational and rotational switches.
    density_ratio : float
    chord, rotation_axis : ndarray
        c and x0-hat, the reference point in chords behind the leading edge.
    u_t, u_n, omega : ndarray
        The chordwise velocity (towards the leading edge), the normal velocity at the
        reference point and the section's angular velocity.

    Returns
    -------
    chordwise, normal : ndarray
        Broadcast over the inputs (0.0 where both loads are off).
    """
    chordwise, normal = 0.0, 0.0
    if model.translational:
        chordwise, normal = _translational(density_ratio, chord, u_t, u_n)
    if model.rotational:
        coefficient = rotational_coefficient(rotation_axis, u_t >= 0.0)
        normal = normal + density_ratio * coefficient * chord**2 * u_t * omega
    return chordwise, normal


def _strip_velocities(geometry: Section, motion: RigidMotion, d: Deformation):
    """u_t, v_n (at the EA), Omega, Omega* and dv_n/dtau of the strips (module docstring)."""
    m = {name: np.asarray(value)[:, None] for name, value in motion._asdict().items()}
    x, axis = geometry.xi[None, :], geometry.axis_offset[None, :]
    sin_t, cos_t = np.sin(m["feather"]), np.cos(m["feather"])
    rate, feather_rate, feather_acc = m["flap_rate"], m["feather_rate"], m["feather_acceleration"]
    p = rate * x * cos_t - feather_rate * d.w
    n = feather_rate * axis - rate * x * sin_t + d.w_rate
    p_dot = (
        x * (m["flap_acceleration"] * cos_t - rate * feather_rate * sin_t)
        - feather_acc * d.w
        - feather_rate * d.w_rate
    )
    n_dot = (
        feather_acc * axis
        - x * (m["flap_acceleration"] * sin_t + rate * feather_rate * cos_t)
        + d.w_acceleration
    )
    cos_g, sin_g = np.cos(d.twist), np.sin(d.twist)
    u_t = cos_g * p + sin_g * n
    v_n = -sin_g * p + cos_g * n
    v_n_dot = -cos_g * d.twist_rate * p - sin_g * p_dot - sin_g * d.twist_rate * n + cos_g * n_dot
    return u_t, v_n, feather_rate + d.twist_rate, feather_acc + d.twist_acceleration, v_n_dot


def _translational(density_ratio, chord, u_t, u_n):
    """(F_t, F_n) = 1/2 rho c U^2 (s_t C_T, -s_n C_N) at incidence atan(|u_n|/|u_t|)."""
    speed2 = u_t**2 + u_n**2
    speed = np.sqrt(speed2)
    s_t, s_n = velocity_sign(u_t, speed), velocity_sign(u_n, speed)
    alpha = np.arctan2(np.abs(s_n * u_n), np.abs(s_t * u_t))
    normal, chordwise, _, _ = section_coefficients(alpha)
    pressure = 0.5 * density_ratio * chord * speed2
    return pressure * s_t * chordwise, -pressure * s_n * normal
