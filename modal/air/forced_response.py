"""The periodic forced response of the linearised wing: Eq. (19) with its right-hand side.

The stability analysis keeps only the homogeneous part of Eq. (19); the prescribed rigid motion
also forces the wing. With the external loads of the rigid wing F_0 (modal.air.aero_matrices,
zero in vacuum) the linear forced system is (docs/derivations/air.md section 7)

    (M + M_a) q** + C(tau) q* + K(tau) q = F_0(tau) + phi** sin(theta) F_B
                                              - (theta** + phi*^2 sin(theta) cos(theta)) F_C,

with the forcing vectors of Eq. (21), F_B = (int m e x chi_gamma, int m x chi_w) and
F_C = (int m (e_O e + k_m^2) chi_gamma, int m (e_O + e) chi_w), in the model's units. Its
periodic solution starts from z(0) = (I - Q)^-1 z_p(T), Q the monodromy and z_p the response
from rest over one flap period T = 2 pi (the forcing has the flap period even where K(tau) has
half of it), both by DOP853 between the kinks of the strip loads (modal.air.reference). The
solution is periodic whatever the stability of Q, as long as no multiplier is 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from ..beam.modes import bending_modes, torsion_modes
from ..beam.quadrature import span_quadrature
from ..definition.conditions import FlightCondition
from ..definition.wing import WingDefinition
from ..solvers.reference import state_matrix_function
from ..solvers.stiffness import PeriodicStiffness
from .aero_matrices import zero_deformation_load
from .blade_element import rigid_motion
from .reference import air_state_matrix_function, kink_times
from .stiffness import AirCondition, AirStiffness

FLAP_PERIOD = 2.0 * math.pi
DEFAULT_SAMPLES = 256  # per flap period
DEFAULT_TOLERANCE = 1e-9  # DOP853 rtol = atol
# The forcing is tabulated on each smooth piece between kinks and interpolated by cubic
# splines: 513 nodes per piece leave an interpolation error ~ (pi/512)^4 ~ 1e-9 of it
TABLE_NODES = 513


def inertial_forcing_vectors(wing: WingDefinition) -> tuple[np.ndarray, np.ndarray]:
    """F_B and F_C of Eq. (21), nondimensional, ordered (gamma, w) like q.

    Parameters
    ----------
    wing : WingDefinition

    Returns
    -------
    flap, feather : ndarray, shape (n,)
        F_B = (int m e xi chi_gamma, int m xi chi_w) and
        F_C = (int m (e_O e + k_m^2) chi_gamma, int m (e_O + e) chi_w).
    """
    rule = span_quadrature(wing.breakpoints())
    xi = rule.nodes
    chord = wing.chord(xi)
    m = wing.mass(xi) * rule.weights
    e, e_axis = wing.cg_offset(xi) * chord, wing.axis_offset(xi) * chord
    k_m2 = wing.mass_gyration2(xi) * chord**2
    gamma = torsion_modes(wing.torsion_modes, xi)
    w = bending_modes(wing.bending_modes, xi)
    flap = np.concatenate([gamma @ (m * e * xi), w @ (m * xi)])
    feather = np.concatenate([gamma @ (m * (e_axis * e + k_m2)), w @ (m * (e_axis + e))])
    return flap, feather


def forcing(wing: WingDefinition, condition: FlightCondition, air: AirCondition | None, tau):
    """The right-hand side of the module docstring at times tau, mass level, (len(tau), n).

    Parameters
    ----------
    wing : WingDefinition
    condition : FlightCondition
        Phi and Theta of the rigid motion.
    air : AirCondition or None
        The medium's loads on the rigid wing (None or density 0: vacuum, inertia only).
    tau : array_like

    Returns
    -------
    ndarray
    """
    motion = rigid_motion(
        wing.kinematics, condition.flap_stroke, condition.feather_stroke, np.atleast_1d(tau)
    )
    flap, feather = inertial_forcing_vectors(wing)
    sin_t, cos_t = np.sin(motion.feather), np.cos(motion.feather)
    load = np.outer(motion.flap_acceleration * sin_t, flap) - np.outer(
        motion.feather_acceleration + motion.flap_rate**2 * sin_t * cos_t, feather
    )
    if air is not None and not air.is_vacuum:
        load = load + zero_deformation_load(wing, air.model, air.density_ratio, motion)
    return load


@dataclass(frozen=True)
class ForcedResponse:
    """One flap period of the periodic forced response (module docstring).

    Attributes
    ----------
    tau : ndarray, shape (m,)
        Uniform over [0, 2 pi).
    modal : ndarray, shape (m, n)
        q = (q_gamma, q_w).
    tip_bending, tip_torsion : ndarray, shape (m,)
        w-hat(1) = w/R and gamma-hat(1) (rad).
    max_multiplier : float
        max|mu| of the homogeneous system over the flap period (the orbit is attracting
        when it is below 1).
    periodicity_error : float
        |z(2 pi) - z(0)| / |z(0)| of the integrated orbit.
    """

    tau: np.ndarray
    modal: np.ndarray
    tip_bending: np.ndarray
    tip_torsion: np.ndarray
    max_multiplier: float
    periodicity_error: float


def _system(wing, condition, air):
    """(state matrix function, mass-level mass, kink times over the flap period)."""
    if air is None or air.is_vacuum:
        stiffness = PeriodicStiffness(wing, condition.feather_stroke_deg)
        return state_matrix_function(stiffness, condition), stiffness.system.mass, []
    stiffness = AirStiffness(
        wing, condition.feather_stroke_deg, air.density_ratio, air.model, condition.flap_stroke_deg
    )
    kinks = kink_times(stiffness, condition.flap_stroke, FLAP_PERIOD)
    return air_state_matrix_function(stiffness, condition), stiffness.mass, kinks


def periodic_response(
    wing: WingDefinition,
    condition: FlightCondition,
    air: AirCondition | None = None,
    samples: int = DEFAULT_SAMPLES,
    tolerance: float = DEFAULT_TOLERANCE,
) -> ForcedResponse:
    """The periodic response of the linear forced system (module docstring).

    Parameters
    ----------
    wing : WingDefinition
        Its modes, distributions, damping and kinematics.
    condition : FlightCondition
    air : AirCondition, optional
        Default None: vacuum (inertial forcing of Eq. 19 only).
    samples : int, optional
        Uniform samples over the flap period (default 256).
    tolerance : float, optional
        DOP853 rtol = atol (default 1e-9).

    Returns
    -------
    ForcedResponse

    Raises
    ------
    RuntimeError
        If an integration piece fails.
    """
    state_matrix, mass, kinks = _system(wing, condition, air)
    n = mass.shape[0]
    edges = [0.0]
    for time in [*kinks, FLAP_PERIOD]:  # kinks of different signals may coincide
        if time - edges[-1] > 1e-9:
            edges.append(time)
    edges[-1] = FLAP_PERIOD
    load = _forcing_table(wing, condition, air, mass, edges)

    def rhs(tau, flat):
        columns = flat.reshape(2 * n, -1)
        derivative = state_matrix(tau) @ columns
        derivative[n:, -1] += load(tau)  # the last column carries the particular solution
        return derivative.ravel()

    start = np.hstack([np.eye(2 * n), np.zeros((2 * n, 1))])
    final = _integrate(rhs, edges, start, tolerance, None)[-1].reshape(2 * n, -1)
    monodromy, particular = final[:, :-1], final[:, -1]
    initial = np.linalg.solve(np.eye(2 * n) - monodromy, particular)
    tau = FLAP_PERIOD * np.arange(samples) / samples
    orbit = np.array(_integrate(rhs, edges, initial[:, None], tolerance, tau))
    end = orbit[-1]
    q = orbit[:-1, :n]
    system = PeriodicStiffness(wing, condition.feather_stroke_deg).system
    tip_bending, tip_torsion = system.tip_displacements(q)
    scale = max(float(np.linalg.norm(initial)), 1e-300)
    return ForcedResponse(
        tau=tau,
        modal=q,
        tip_bending=tip_bending,
        tip_torsion=tip_torsion,
        max_multiplier=float(np.max(np.abs(np.linalg.eigvals(monodromy)))),
        periodicity_error=float(np.linalg.norm(end - initial) / scale),
    )


def _forcing_table(wing, condition, air, mass, edges):
    """tau -> (M + M_a)^-1 F(tau), by cubic splines on each piece between ``edges``."""
    pieces = []
    for begin, end in zip(edges[:-1], edges[1:]):
        nodes = np.linspace(begin, end, TABLE_NODES)
        values = np.linalg.solve(mass, forcing(wing, condition, air, nodes).T).T
        pieces.append(CubicSpline(nodes, values, axis=0))
    inner = np.array(edges[1:-1])

    def load(tau):
        return pieces[int(np.searchsorted(inner, tau, side="right"))](tau)

    return load


def _integrate(rhs, edges, start, tolerance, times):
    """DOP853 over the pieces between ``edges``; the states at ``times`` and at the end."""
    state, kept = start.ravel(), []
    for begin, end in zip(edges[:-1], edges[1:]):
        solution = solve_ivp(
            rhs,
            (begin, end),
            state,
            method="DOP853",
            rtol=tolerance,
            atol=tolerance,
            dense_output=times is not None,
        )
        if not solution.success:
            raise RuntimeError(f"forced-response integration failed: {solution.message}")
        if times is not None:
            inside = times[(times >= begin) & (times < end)]
            kept += list(solution.sol(inside).T) if inside.size else []
        state = solution.y[:, -1]
    return kept + [state]
