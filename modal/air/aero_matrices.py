"""The quasi-steady loads linearised about the rigid motion, in modal coordinates.

With w = chi_w^T q_w and gamma = chi_gamma^T q_gamma (Eqs. 17-18) the generalised loads of
Eq. (21), F_wA = int L_z chi_w and F_gammaA = int M chi_gamma, are to first order

    F_A(tau) = F_0(tau) - M_a q** - C_a(tau) q* - K_a(tau) q,

so Eq. (30) in air reads (M + M_a) q** + (C + C_a(tau)) q* + (S(tau) + K_a(tau)) q = F_0(tau)
(docs/derivations/air.md section 3). Every strip derivative is a sum of products of a function of
the rigid motion alone and a function of the span alone (docs/derivations/air.md section 3.2), so

    C_a(tau) = rho-hat sum_k f_k(tau) C_k,    K_a(tau) = rho-hat sum_k f_k(tau) K_k,

with constant matrices C_k, K_k = -int g_k(xi) chi chi^T (per wing) and scalar f_k of
(Phi, Theta, kinematics) only: the matrices of a point do not depend on s, and any time can
be evaluated cheaply. M_a is constant (flat-plate added mass does not depend on the motion).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..beam.modes import bending_modes, torsion_modes
from ..beam.quadrature import span_quadrature
from ..definition.wing import WingDefinition
from .aero_coefficients import rotational_coefficient, section_coefficients, velocity_sign
from .blade_element import (
    Deformation,
    QuasiSteadyModel,
    RigidMotion,
    section,
    strip_loads,
)

# The deformation variables a strip derivative is taken with respect to, and the block of
# the modal matrices each belongs to: (family of the column, matrix).
_VARIABLES = {
    "w": ("bending", "stiffness"),
    "twist": ("torsion", "stiffness"),
    "w_rate": ("bending", "damping"),
    "twist_rate": ("torsion", "damping"),
    "w_acceleration": ("bending", "mass"),
    "twist_acceleration": ("torsion", "mass"),
}


def tau_functions(motion: RigidMotion) -> dict[str, np.ndarray]:
    """The scalar functions f_k of the rigid motion (docs/derivations/air.md section 3.2), keyed by
    name.

    Parameters
    ----------
    motion : RigidMotion

    Returns
    -------
    dict of str to ndarray
        Each of the shape of ``motion.tau``.
    """
    p, pa = motion.flap_rate, motion.flap_acceleration
    t1 = motion.feather_rate
    sin_t, cos_t = np.sin(motion.feather), np.cos(motion.feather)
    # the signs of u_t = phi* x cos(theta) and u_n = -phi* x sin(theta), with the plate's
    # symmetric values at broadside (modal.air.aero_coefficients)
    s_t = velocity_sign(cos_t, 1.0) * np.sign(p)
    s_n = -velocity_sign(sin_t, 1.0) * np.sign(p)
    alpha = np.arctan2(np.abs(s_n * sin_t), np.abs(s_t * cos_t))
    normal, chordwise, normal_slope, _ = section_coefficients(alpha)
    speed = np.abs(p)
    # d F_n / d u_t and d F_n / d u_n of the translational load, over rho c x / 2
    j_nt = -s_n * s_t * (2.0 * normal * np.abs(cos_t) - normal_slope * np.abs(sin_t))
    j_nn = -(2.0 * normal * np.abs(sin_t) + normal_slope * np.abs(cos_t))
    first = (p * cos_t) >= 0.0  # the geometric leading edge leads
    f = {
        "tr_w": -t1 * speed * j_nt,
        "tr_twist_e": t1 * speed * j_nt,
        "tr_twist_x": -speed * (p * sin_t * j_nt + p * cos_t * j_nn),
        "tr_w_rate": speed * j_nn,
        "tr_twist_rate": -speed * j_nn,
        "tr_projection": p**2 * s_t * chordwise,
        "am_constant": -np.ones_like(p),
        "p_cos": p * cos_t,
        "am_twist_lift": pa * cos_t - 2.0 * p * t1 * sin_t,
        "am_twist_moment": pa * cos_t - p * t1 * sin_t,
        "t1_squared": t1**2,
        "t1_p_sin": t1 * p * sin_t,
        "rd_twist_rate": np.abs(t1),
    }
    for branch, where in (("lead", first), ("trail", ~first)):
        indicator = where.astype(float)
        f[f"rot_{branch}_w"] = -(t1**2) * indicator
        f[f"rot_{branch}_twist_e"] = t1**2 * indicator
        f[f"rot_{branch}_twist_x"] = -t1 * p * sin_t * indicator
        f[f"rot_{branch}_twist_rate"] = p * cos_t * indicator
    return f


def _strip_terms(model: QuasiSteadyModel, geometry):
    """(output, variable, key, g(xi)) of every term of the linearised strip loads.

    output "lift" (L_z) or "moment" (M); the loads' derivatives are f_key(tau) g(xi)
    (docs/derivations/air.md section 3.2), before the factor rho-hat.
    """
    x, c, e = geometry.xi, geometry.chord, geometry.axis_offset
    middle, pressure = geometry.middle, geometry.pressure
    terms = []
    if model.translational:
        half = 0.5 * c * x
        for output, arm in (("lift", 1.0), ("moment", pressure)):
            terms += [
                (output, "w", "tr_w", half * arm),
                (output, "twist", "tr_twist_e", half * e * arm),
                (output, "twist", "tr_twist_x", half * x * arm),
                (output, "w_rate", "tr_w_rate", half * arm),
                (output, "twist_rate", "tr_twist_rate", half * e * arm),
            ]
        terms.append(("lift", "twist", "tr_projection", half * x))
    if model.rotational:
        for branch, lead in (("lead", True), ("trail", False)):
            base = rotational_coefficient(geometry.rotation_axis, np.full(x.shape, lead)) * c**2
            for output, arm in (("lift", 1.0), ("moment", pressure)):
                terms += [
                    (output, "w", f"rot_{branch}_w", base * arm),
                    (output, "twist", f"rot_{branch}_twist_e", base * e * arm),
                    (output, "twist", f"rot_{branch}_twist_x", base * x * arm),
                    (output, "twist_rate", f"rot_{branch}_twist_rate", base * x * arm),
                ]
    if model.rotational_damping:
        # d(Omega |Omega|)/d Omega = 2 |theta*| about the rigid motion
        terms += [
            ("lift", "twist_rate", "rd_twist_rate", 2.0 * geometry.damping_force),
            ("moment", "twist_rate", "rd_twist_rate", 2.0 * geometry.damping_moment),
        ]
    if model.added_mass:
        mass = math.pi * c**2 / 4.0
        inertia = math.pi * c**4 / 128.0
        quarter = 0.25 * c
        terms += [
            ("lift", "w_acceleration", "am_constant", mass),
            ("lift", "twist_acceleration", "am_constant", mass * middle),
            ("lift", "twist_rate", "p_cos", mass * x),
            ("lift", "twist", "am_twist_lift", mass * x),
            ("lift", "twist", "t1_squared", mass * (e + middle)),
            ("moment", "w_acceleration", "am_constant", mass * middle),
            ("moment", "twist_acceleration", "am_constant", inertia + mass * middle**2),
            ("moment", "twist_rate", "p_cos", mass * (middle - quarter) * x),
            ("moment", "twist", "am_twist_moment", mass * middle * x),
            ("moment", "twist", "t1_squared", -mass * quarter * e),
            ("moment", "twist", "t1_p_sin", mass * quarter * x),
            ("moment", "w", "t1_squared", mass * quarter),
        ]
    return terms


@dataclass(frozen=True)
class AerodynamicMatrices:
    """M_a and the constant matrices of C_a(tau), K_a(tau) (module docstring), mass level.

    Build with :func:`aerodynamic_matrices`. Ordering q = (q_gamma, q_w), nondimensional as
    Eq. (30) (over m_0 R^3 omega^2, times omega for damping and omega^2 for mass).

    Attributes
    ----------
    wing : WingDefinition
    model : QuasiSteadyModel
    density_ratio : float
        rho-hat.
    added_mass : ndarray (n, n)
        M_a, symmetric.
    damping_terms, stiffness_terms : dict of str to ndarray (n, n)
        C_k and K_k, keyed by their function in :func:`tau_functions`.
    """

    wing: WingDefinition
    model: QuasiSteadyModel
    density_ratio: float
    added_mass: np.ndarray
    damping_terms: dict
    stiffness_terms: dict

    def damping(self, motion: RigidMotion) -> np.ndarray:
        """C_a(tau) at the motion's times, shape (len(tau), n, n).

        Parameters
        ----------
        motion : RigidMotion

        Returns
        -------
        ndarray
        """
        return self._combine(self.damping_terms, motion)

    def stiffness(self, motion: RigidMotion) -> np.ndarray:
        """K_a(tau) at the motion's times, shape (len(tau), n, n).

        Parameters
        ----------
        motion : RigidMotion

        Returns
        -------
        ndarray
        """
        return self._combine(self.stiffness_terms, motion)

    def _combine(self, terms: dict, motion: RigidMotion) -> np.ndarray:
        return combine_terms(terms, motion, self.added_mass.shape[0])


def combine_terms(terms: dict, motion: RigidMotion, size: int) -> np.ndarray:
    """sum_k f_k(tau) A_k for matrices A_k keyed by their function (tau_functions).

    Parameters
    ----------
    terms : dict of str to ndarray (n, n)
    motion : RigidMotion
    size : int
        n (for an empty ``terms``).

    Returns
    -------
    ndarray (len(tau), n, n)
    """
    tau = np.atleast_1d(motion.tau)
    if not terms:
        return np.zeros((tau.size, size, size))
    functions = tau_functions(motion)
    weights = np.stack([np.atleast_1d(functions[key]) for key in terms], axis=1)
    stacked = np.stack(list(terms.values())).reshape(len(terms), -1)
    return (weights @ stacked).reshape(tau.size, size, size)


@lru_cache(maxsize=32)
def aerodynamic_matrices(
    wing: WingDefinition, model: QuasiSteadyModel, density_ratio: float
) -> AerodynamicMatrices:
    """The modal matrices of the linearised strip loads (docs/derivations/air.md section 3).

    Parameters
    ----------
    wing : WingDefinition
        Its modes, chord and feathering-axis offset.
    model : QuasiSteadyModel
    density_ratio : float
        rho-hat = rho R^2 / m_0 (docs/derivations/air.md section 1.2), >= 0.

    Returns
    -------
    AerodynamicMatrices
        Cached for the last 32 (wing, model, rho-hat).
    """
    rule = span_quadrature(wing.breakpoints())
    geometry = section(wing, model, rule.nodes)
    n_g, n_w = wing.torsion_modes, wing.bending_modes
    shapes = {
        "torsion": torsion_modes(n_g, rule.nodes),
        "bending": bending_modes(n_w, rule.nodes),
    }
    rows = {"moment": ("torsion", slice(0, n_g)), "lift": ("bending", slice(n_g, n_g + n_w))}
    columns = {"torsion": slice(0, n_g), "bending": slice(n_g, n_g + n_w)}
    n = n_g + n_w
    matrices = {"mass": {}, "damping": {}, "stiffness": {}}
    for output, variable, key, weight in _strip_terms(model, geometry):
        family, kind = _VARIABLES[variable]
        row_family, row_slice = rows[output]
        gram = (shapes[row_family] * (weight * rule.weights)) @ shapes[family].T
        block = matrices[kind].setdefault(key, np.zeros((n, n)))
        # F_A = F_0 - M_a q** - C_a q* - K_a q: the matrices carry minus the derivatives
        block[row_slice, columns[family]] -= density_ratio * gram
    added = sum(matrices["mass"].values(), np.zeros((n, n)))
    # the constant function of the added mass is -1 (tau_functions): M_a = -(-1) sum
    added_mass = -added
    return AerodynamicMatrices(
        wing=wing,
        model=model,
        density_ratio=float(density_ratio),
        added_mass=0.5 * (added_mass + added_mass.T),
        damping_terms=matrices["damping"],
        stiffness_terms=matrices["stiffness"],
    )


def zero_deformation_load(
    wing: WingDefinition, model: QuasiSteadyModel, density_ratio: float, motion: RigidMotion
) -> np.ndarray:
    """F_0(tau): the generalised loads of Eq. (21) on the rigid wing, (len(tau), n).

    Parameters
    ----------
    wing : WingDefinition
    model : QuasiSteadyModel
    density_ratio : float
    motion : RigidMotion

    Returns
    -------
    ndarray
        Ordered (F_gammaA, F_wA), over m_0 R^3 omega^2 like Eq. (30).
    """
    rule = span_quadrature(wing.breakpoints())
    loads = strip_loads(model, density_ratio, section(wing, model, rule.nodes), motion)
    torsion = (loads.moment * rule.weights) @ torsion_modes(wing.torsion_modes, rule.nodes).T
    bending = (loads.lift * rule.weights) @ bending_modes(wing.bending_modes, rule.nodes).T
    return np.concatenate([torsion, bending], axis=1)


@dataclass(frozen=True)
class RigidWingForces:
    """The aerodynamic force on the rigid flapping wing over time (docs/derivations/air.md section
    2.6).

    Attributes
    ----------
    tau : ndarray
    lift : ndarray
        The vertical force (along k_0), over m_0 omega^2 R^2.
    drag : ndarray
        The horizontal force against the stroke (along -sign(phi*) j_phi), same unit.
    mean_lift, mean_drag : float
        Their means over the samples (a uniform grid over one flap period).
    """

    tau: np.ndarray
    lift: np.ndarray
    drag: np.ndarray
    mean_lift: float
    mean_drag: float


def rigid_wing_forces(
    wing: WingDefinition,
    model: QuasiSteadyModel,
    density_ratio: float,
    motion: RigidMotion,
) -> RigidWingForces:
    """Lift and drag of the rigid wing, integrated over the span (docs/derivations/air.md section
    2.6).

    Parameters
    ----------
    wing : WingDefinition
    model : QuasiSteadyModel
    density_ratio : float
    motion : RigidMotion
        Times on a uniform grid over one flap period (the means are grid means).

    Returns
    -------
    RigidWingForces
    """
    rule = span_quadrature(wing.breakpoints())
    loads = strip_loads(model, density_ratio, section(wing, model, rule.nodes), motion)
    sin_t, cos_t = np.sin(motion.feather)[:, None], np.cos(motion.feather)[:, None]
    vertical = loads.chordwise * sin_t + loads.normal * cos_t
    along_stroke = loads.chordwise * cos_t - loads.normal * sin_t
    lift = vertical @ rule.weights
    drag = -np.sign(motion.flap_rate) * (along_stroke @ rule.weights)
    return RigidWingForces(motion.tau, lift, drag, float(lift.mean()), float(drag.mean()))


def linearised_strip_loads(
    model: QuasiSteadyModel, density_ratio: float, geometry, motion: RigidMotion
) -> dict[tuple[str, str], np.ndarray]:
    """d(L_z, M)/d(deformation variable) of every strip, (tau, xi), from the separable terms.

    For the tests against finite differences of :func:`strip_loads`; the modal matrices are
    assembled from the same terms.

    Parameters
    ----------
    model : QuasiSteadyModel
    density_ratio : float
    geometry : blade_element.Section
    motion : RigidMotion

    Returns
    -------
    dict of (output, variable) to ndarray
        output "lift" or "moment", variable one of Deformation's fields.
    """
    functions = tau_functions(motion)
    shape = (np.size(motion.tau), geometry.xi.size)
    result = {(o, v): np.zeros(shape) for o in ("lift", "moment") for v in Deformation._fields}
    for output, variable, key, weight in _strip_terms(model, geometry):
        result[(output, variable)] += density_ratio * np.multiply.outer(functions[key], weight)
    return result
