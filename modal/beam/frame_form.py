"""Eq. (36) written in the feather frame's angular velocity and acceleration.

Any structure hung from the feather frame (origin fixed, no gravity) feels the drive only
through the frame's angular velocity w and angular acceleration a, in frame axes
(x spanwise, y chordwise, z normal to the wing plane; theta = pi/2 is the vertical stroke
plane of Eq. 29)::

    w = (theta*, phi* sin(theta), phi* cos(theta)),
    a = (theta**, phi** sin(theta) + phi* theta* cos(theta),
         phi** cos(theta) - phi* theta* sin(theta)).

Its linear equations about the rigid motion are M q** + C q* + K q = 0 with::

    K = K_e + sum_{i<=j} (2 - delta_ij) w_i w_j Q_ij + sum_i a_i L_i,   C = D + sum_i w_i G_i,

exactly (centrifugal forces are quadratic in w, Euler forces linear in a, Coriolis forces
linear in w). The MuJoCo chain's matrices are identified in this form (mjcf.linear.continuous),
and Eq. (36)'s seven terms map onto it (modal_frame_system), so one Magnus integrator
serves both models and a term can be switched off on either side by zeroing one matrix.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..definition.conditions import FlightCondition
from ..definition.errors import SimulationDiverged
from ..definition.kinematics import Kinematics
from ..definition.wing import WingDefinition
from .matrices import modal_system

# the symmetric pairs (i, j), i <= j, of the quadratic form in w
PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))
TERM_LABELS = {
    "Q_xx": "w_x^2 = theta*^2",
    "Q_yy": "w_y^2 = phi*^2 sin^2 theta",
    "Q_zz": "w_z^2 = phi*^2 cos^2 theta",
    "Q_xy": "w_x w_y = phi* theta* sin theta",
    "Q_xz": "w_x w_z",
    "Q_yz": "w_y w_z",
    "L_x": "a_x = theta**",
    "L_y": "a_y",
    "L_z": "a_z = phi** cos theta - phi* theta* sin theta",
}


@dataclass(frozen=True)
class DriveState:
    """Feather angle, flap and feather rates and accelerations at one instant.

    The drive angles themselves (not the hatted shapes), with omega = 1 so that t = tau:
    phi* = (Phi/2) phi-hat*, theta* = (Theta/2) theta-hat*, and so on (Eqs. 28-29).

    Attributes
    ----------
    feather_angle : float
        theta, in radians (default pi/2: the vertical stroke plane).
    flap_rate, feather_rate : float
        phi* and theta*, rad per unit tau (default 0).
    flap_acceleration, feather_acceleration : float
        phi** and theta**, rad per unit tau^2 (default 0).
    """

    feather_angle: float = 0.5 * math.pi
    flap_rate: float = 0.0
    feather_rate: float = 0.0
    flap_acceleration: float = 0.0
    feather_acceleration: float = 0.0


def drive_states(
    condition: FlightCondition, kinematics: Kinematics, t: np.ndarray
) -> list[DriveState]:
    """phi, theta of Eqs. (28-29) with omega = 1 and their derivatives at times t.

    Parameters
    ----------
    condition : FlightCondition
        Phi and Theta (s is not used).
    kinematics : Kinematics
        The shapes phi-hat, theta-hat.
    t : float or array_like
        Times, t = tau (omega = 1).

    Returns
    -------
    list of DriveState
        One per time.
    """
    half_flap, half_feather = 0.5 * condition.flap_stroke, 0.5 * condition.feather_stroke
    theta = half_feather * kinematics.feather.derivative(t, 0) + 0.5 * math.pi
    rates = [
        half_flap * kinematics.flap.derivative(t, 1),
        half_feather * kinematics.feather.derivative(t, 1),
        half_flap * kinematics.flap.derivative(t, 2),
        half_feather * kinematics.feather.derivative(t, 2),
    ]
    return [
        DriveState(*map(float, values))
        for values in zip(np.atleast_1d(theta), *map(np.atleast_1d, rates))
    ]


def frame_rates(drive: DriveState) -> tuple[np.ndarray, np.ndarray]:
    """Angular velocity and acceleration of the feather frame in its own axes (module docstring).

    Parameters
    ----------
    drive : DriveState

    Returns
    -------
    velocity, acceleration : ndarray, shape (3,)
        w and a in frame axes (x span, y chord, z normal), per unit tau and tau^2.
    """
    sin, cos = math.sin(drive.feather_angle), math.cos(drive.feather_angle)
    flap, feather = drive.flap_rate, drive.feather_rate
    velocity = np.array([feather, flap * sin, flap * cos])
    acceleration = np.array(
        [
            drive.feather_acceleration,
            drive.flap_acceleration * sin + flap * feather * cos,
            drive.flap_acceleration * cos - flap * feather * sin,
        ]
    )
    return velocity, acceleration


@dataclass(frozen=True)
class FrameRateSystem:
    """M, and K(t), C(t) as polynomials in the feather frame's rates (module docstring).

    K = K_e + sum_{i<=j} (2 - delta_ij) w_i w_j Q_ij + sum_i a_i L_i, C = D + sum_i w_i G_i
    (docs/derivations/model.md, section 6). Built by :func:`modal_frame_system` for the beam or
    identified from MuJoCo by mjcf/linear/continuous.py for the chain; n is the number of
    coordinates (modes, or the chain's 2N elastic hinges).

    Attributes
    ----------
    mass : ndarray, shape (n, n)
        M, symmetric positive definite.
    elastic_stiffness : ndarray, shape (n, n)
        K_e: the springs (or s^2 S_omega), nothing else (gravity off).
    joint_damping : ndarray, shape (n, n)
        D.
    centrifugal : ndarray, shape (6, n, n)
        Q_ij for the pairs ``PAIRS`` (xx, yy, zz, xy, xz, yz).
    euler : ndarray, shape (3, n, n)
        L_x, L_y, L_z.
    coriolis : ndarray, shape (3, n, n)
        G_x, G_y, G_z.
    """

    mass: np.ndarray
    elastic_stiffness: np.ndarray  # K_e: springs, and nothing else (gravity off)
    joint_damping: np.ndarray  # D
    centrifugal: np.ndarray  # Q_ij for PAIRS, shape (6, n, n)
    euler: np.ndarray  # L_i, shape (3, n, n)
    coriolis: np.ndarray  # G_i, shape (3, n, n)

    def matrices(self, drive: DriveState) -> tuple[np.ndarray, np.ndarray]:
        """K(t) and C(t) at one drive state.

        Parameters
        ----------
        drive : DriveState

        Returns
        -------
        stiffness, damping : ndarray, shape (n, n)
        """
        velocity, acceleration = frame_rates(drive)
        weights = np.array([velocity[i] * velocity[j] * (1.0 if i == j else 2.0) for i, j in PAIRS])
        stiffness = (
            self.elastic_stiffness
            + np.tensordot(weights, self.centrifugal, 1)
            + np.tensordot(acceleration, self.euler, 1)
        )
        return stiffness, self.joint_damping + np.tensordot(velocity, self.coriolis, 1)

    def state_matrix(self, drive: DriveState) -> np.ndarray:
        """A(t) of x* = A x, x = (q, q*): [[0, I], [-M^-1 K, -M^-1 C]].

        Parameters
        ----------
        drive : DriveState

        Returns
        -------
        ndarray, shape (2n, 2n)
        """
        stiffness, damping = self.matrices(drive)
        size = self.mass.shape[0]
        solved = scipy.linalg.cho_solve(self._mass_factor, np.hstack([stiffness, damping]))
        return np.block(
            [[np.zeros((size, size)), np.eye(size)], [-solved[:, :size], -solved[:, size:]]]
        )

    @property
    def _mass_factor(self):
        cached = self.__dict__.get("_factor")
        if cached is None:
            cached = scipy.linalg.cho_factor(self.mass)
            object.__setattr__(self, "_factor", cached)
        return cached

    def without(self, *terms: str) -> FrameRateSystem:
        """The same system with the named terms (keys of TERM_LABELS) switched off.

        Parameters
        ----------
        *terms : str
            ``"Q_xx"``, ..., ``"Q_yz"`` (a centrifugal matrix) or ``"L_x"``, ``"L_y"``,
            ``"L_z"`` (an Euler matrix); each is set to zero.

        Returns
        -------
        FrameRateSystem
            A new system; this one is not changed.

        Raises
        ------
        ValueError
            If a term is not a key of ``TERM_LABELS``.
        """
        centrifugal, euler = self.centrifugal.copy(), self.euler.copy()
        for term in terms:
            if term not in TERM_LABELS:
                raise ValueError(f"term {term!r}: must be one of {', '.join(TERM_LABELS)}")
            if term.startswith("Q_"):
                centrifugal[PAIRS.index(tuple("xyz".index(axis) for axis in term[2:]))] = 0.0
            else:
                euler["xyz".index(term[2:])] = 0.0
        return FrameRateSystem(
            self.mass, self.elastic_stiffness, self.joint_damping, centrifugal, euler, self.coriolis
        )


def modal_frame_system(wing: WingDefinition, ratio: float) -> FrameRateSystem:
    """Eq. (36) of the undamped wing in frame-rate form, in modal coordinates q = (q_gamma, q_w).

    With Phi phi-hat* = 2 phi*, Theta theta-hat* = 2 theta* (Eqs. 28-29) and the mass-level
    matrices S of the seven terms (matrices.TERM_NAMES, K = mass^-1 S), Eq. (36) reads::

        K = s^2 S_omega - 2 phi** cos(theta) S_1 + 4 phi*^2 (S_2 - sin^2 theta S_3
            + cos^2 theta S_4) - 4 theta*^2 S_5 + 4 phi* theta* sin(theta) S_6,

    and phi** cos(theta) = a_z + w_x w_y gives Q_xx = -4 S_5, Q_yy = 4 (S_2 - S_3),
    Q_zz = 4 (S_2 + S_4), 2 Q_xy = 4 S_6 - 2 S_1, L_z = -2 S_1, and no other term.
    With wing.lag_kinematics = "section" the seven matrices already carry the couplings of
    modal.beam.section_lag, which appear here as L_z -= W + U, Q_xy += (U - W)/2, Q_xx, Q_zz += W_e.

    Parameters
    ----------
    wing : WingDefinition
        Its damping is ignored: D and the Coriolis matrices are zero.
    ratio : float
        s = omega_w1/omega, which scales the elastic stiffness to s^2 S_omega.

    Returns
    -------
    FrameRateSystem
        Mass-level matrices (M = [[A, B], [B^T, C]]), n = N_gamma + N_w.
    """
    system = modal_system(wing)
    s = system.inertial
    zero = np.zeros_like(system.mass)
    centrifugal = np.array(
        [
            -4.0 * s["feather_rate2"],
            4.0 * (s["flap_rate2"] - s["flap_rate2_sin2"]),
            4.0 * (s["flap_rate2"] + s["flap_rate2_cos2"]),
            2.0 * s["flap_feather_sin"] - s["flap_acceleration_cos"],
            zero,
            zero,
        ]
    )
    euler = np.array([zero, zero, -2.0 * s["flap_acceleration_cos"]])
    return FrameRateSystem(
        system.mass, ratio**2 * system.strain, zero, centrifugal, euler, np.zeros((3, *zero.shape))
    )


# two-point Gauss nodes of the fourth-order Magnus method
_GAUSS = (0.5 - math.sqrt(3.0) / 6.0, 0.5 + math.sqrt(3.0) / 6.0)
DEFAULT_MAGNUS_STEPS = 128


def magnus_monodromy(
    system: FrameRateSystem,
    condition: FlightCondition,
    kinematics: Kinematics,
    steps: int = DEFAULT_MAGNUS_STEPS,
) -> np.ndarray:
    """One-period transition matrix of x* = A(t) x by the 4th-order Magnus method.

    Omega = h/2 (A1 + A2) + sqrt(3) h^2/12 [A2, A1] with A at the two Gauss nodes; the step
    is exp(Omega). Being exact for constant A, it needs no step below 1/omega_max: the
    measured error is set by how fast A(t) varies (bending-lag, N = 40: 64 steps within
    7e-6, 128 within 3e-7 of 256; order 4 at N = 10).

    Parameters
    ----------
    system : FrameRateSystem
    condition : FlightCondition
        Phi and Theta of the drive (s is already in ``system``).
    kinematics : Kinematics
    steps : int, optional
        Magnus steps over the flap period 2 pi, an integer >= 8 (default 128).

    Returns
    -------
    ndarray, shape (2n, 2n)
        The monodromy of x = (q, q*) over t in [0, 2 pi] (omega = 1).

    Raises
    ------
    ValueError
        If ``steps`` is not an integer >= 8.
    SimulationDiverged
        If the monodromy overflows float64.
    """
    transition = np.eye(2 * system.mass.shape[0])
    for step in _magnus_steps(system, condition, kinematics, steps):
        transition = step @ transition
    _require_finite(transition, condition, "the continuous-time map")
    return transition


def magnus_trajectory(
    system: FrameRateSystem,
    condition: FlightCondition,
    kinematics: Kinematics,
    start: np.ndarray,
    steps: int = DEFAULT_MAGNUS_STEPS,
    forcing=None,
) -> np.ndarray:
    """States x = (q, q*) at the Magnus step times of one flap period, from ``start``.

    The same 4th-order Magnus steps as :func:`magnus_monodromy`. With ``forcing``, the
    system is M q** + C q* + K q = F(t) and is integrated as the linear system of the
    augmented state (x, 1), whose matrix carries M^-1 F(t) in its last column: the Magnus
    steps stay exact for a constant A and F.

    Parameters
    ----------
    system : FrameRateSystem
    condition : FlightCondition
    kinematics : Kinematics
    start : ndarray, shape (2n,)
        x at t = 0 (real or complex).
    steps : int, optional
        Magnus steps over the flap period, an integer >= 8 (default 128).
    forcing : callable, optional
        ``forcing(times) -> ndarray (len(times), n)``: the generalised force F(t).

    Returns
    -------
    ndarray, shape (steps + 1, 2n)
        x at t = 2 pi k / steps, k = 0..steps.

    Raises
    ------
    ValueError
        If ``steps`` is not an integer >= 8.
    SimulationDiverged
        If the state overflows float64.
    """
    state = np.asarray(start)
    if forcing is not None:
        state = np.concatenate([state, [1.0]])
    states = [state]
    for step in _magnus_steps(system, condition, kinematics, steps, forcing):
        states.append(step @ states[-1])
    trajectory = np.array(states)
    _require_finite(trajectory, condition, "the continuous-time trajectory")
    return trajectory[:, : start.size]


def _magnus_steps(system, condition, kinematics, steps, forcing=None):
    """The exponentials exp(Omega) of the Magnus steps over one flap period, in order."""
    if not (isinstance(steps, int) and steps >= 8):
        raise ValueError(
            f"steps = {steps!r}: the Magnus integrator needs an integer >= 8 steps per period"
        )
    h = 2.0 * math.pi / steps
    times = h * (np.arange(steps)[:, None] + np.array(_GAUSS)[None]).ravel()
    matrices = [system.state_matrix(drive) for drive in drive_states(condition, kinematics, times)]
    if forcing is not None:
        loads = scipy.linalg.cho_solve(system._mass_factor, np.asarray(forcing(times)).T).T
        size = system.mass.shape[0]
        matrices = [_augmented(matrix, load, size) for matrix, load in zip(matrices, loads)]
    for first, second in zip(matrices[0::2], matrices[1::2]):
        omega = 0.5 * h * (first + second) + (math.sqrt(3.0) / 12.0) * h * h * (
            second @ first - first @ second
        )
        yield scipy.linalg.expm(omega)


def _augmented(matrix: np.ndarray, load: np.ndarray, size: int) -> np.ndarray:
    """[[A, f], [0, 0]] with f = (0, M^-1 F): x* = A x + f as a linear system in (x, 1)."""
    augmented = np.zeros((matrix.shape[0] + 1, matrix.shape[0] + 1))
    augmented[:-1, :-1] = matrix
    augmented[size:-1, -1] = load
    return augmented


def _require_finite(values: np.ndarray, condition: FlightCondition, what: str) -> None:
    if not np.all(np.isfinite(values)):
        raise SimulationDiverged(
            f"{what} at Phi = {condition.flap_stroke_deg:g} deg, "
            f"s = {condition.cantilever_frequency_ratio:g}, "
            f"Theta = {condition.feather_stroke_deg:g} deg "
            "overflowed float64: max|mu| over one flap period is beyond ~1e308"
        )
