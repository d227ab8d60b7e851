"""Lateral-torsional buckling of the beam: the textbook anchor of the section-rigid lag terms.

A clamped-free beam (flatwise EI, torsion GJ, rigid in its own chord plane) carries a dead
chordwise load f(x) on its elastic axis. A section rigid in its plane turns flatwise
curvature into in-plane curvature of the EA when it twists, Y'' = -gamma w'' with
Y(0) = Y'(0) = 0 (modal.beam.section_lag, docs/derivations/lag_kinematics.md section 4). With the
in-plane bending moment of the load

    M(x) = int_x^R f(x1) (x1 - x) dx1      (M(R) = M'(R) = 0, M'' = f),

two integrations by parts give the load's work on that second-order displacement,

    int f Y dx = int M Y'' dx = -int M gamma w'' dx,

so the potential energy of the modal coordinates q = (q_gamma, q_w) is

    Pi = 1/2 q^T blockdiag(D, E) q + lambda q_gamma^T G q_w,  G_ij = int M-hat chi_g,i chi''_w,j,

with D, E the torsion and bending stiffness matrices of Eq. (20) (docs/derivations/model.md section
2),
M = lambda M-hat and lambda the load's magnitude. The beam buckles laterally at the
smallest |lambda| for which [[D, lambda G], [lambda G^T, E]] is singular; eliminating
q_gamma, lambda^2 = 1 / max eig(G^T D^-1 G, E) (both signs of lambda alike). This is
Timoshenko & Gere's cantilever (Theory of Elastic Stability, lateral buckling of a
cantilever loaded through the shear centre): P R^2 / sqrt(EI GJ) = 4.013 for a tip load,
q R^3 / sqrt(EI GJ) = 12.85 for a uniform one.

The paper's kinematics (v = 0 in the feather frame; Eqs. 6-7 have no chordwise force)
give the EA no in-plane displacement, so a load on the EA does no work, G = 0, and the
eigenproblem has no finite critical value.

Units: lengths over R, EI and GJ over EI_0 and GJ_0 (the wing's distributions), so the
critical lambda of a unit-scale wing is the nondimensional coefficient lambda R^n /
sqrt(EI_0 GJ_0) with n = 2, 3, 4 for the tip, uniform and linear (f = lambda x) loads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..definition.distributions import check_points
from ..definition.errors import ParameterError
from ..definition.wing import WingDefinition
from .matrices import modal_matrices
from .modes import bending_modes, torsion_modes
from .quadrature import span_quadrature

LOAD_KINDS = ("tip", "uniform", "linear")
LOAD_UNITS = {
    "tip": "P R^2 / sqrt(EI GJ)",
    "uniform": "q R^3 / sqrt(EI GJ)",
    "linear": "lambda R^4 / sqrt(EI GJ)",
}
LOAD_NAMES = {"tip": "tip force P", "uniform": "uniform load q", "linear": "load f = lambda x"}
# Timoshenko & Gere, Theory of Elastic Stability, lateral buckling of a cantilever with the
# load through the shear centre (given there to four figures). The linear load has none.
TEXTBOOK = {"tip": 4.013, "uniform": 12.85}


def textbook_value(wing: WingDefinition, kind: str) -> float | None:
    """Timoshenko & Gere's coefficient for this wing, or None where the textbook has none.

    The textbook treats a uniform beam: with uniform EI-hat = b and GJ-hat = t the critical
    load over sqrt(EI_0 GJ_0) is TEXTBOOK * sqrt(b t). A non-uniform wing, or the linear
    load, has no textbook value.

    Parameters
    ----------
    wing : WingDefinition
    kind : {"tip", "uniform", "linear"}

    Returns
    -------
    float or None
    """
    check_load(kind)
    if kind not in TEXTBOOK:
        return None
    xi = check_points()
    scales = []
    for distribution in (wing.bending_stiffness, wing.torsion_stiffness):
        samples = distribution(xi)
        if np.ptp(samples) > 1e-12 * np.abs(samples).max():
            return None
        scales.append(float(samples[0]))
    return TEXTBOOK[kind] * math.sqrt(scales[0] * scales[1])


def check_load(kind: str, field: str = "load") -> str:
    """One of LOAD_KINDS, or a ParameterError naming ``field``.

    Parameters
    ----------
    kind : str
        "tip", "uniform" or "linear".
    field : str
        The input's name in the message.
    """
    if kind not in LOAD_KINDS:
        raise ParameterError(field, kind, f"must be one of {', '.join(LOAD_KINDS)}")
    return kind


def load_moment(kind: str, xi) -> np.ndarray:
    """M-hat(xi): the in-plane bending moment of a unit load, int_xi^1 f (x1 - xi) dx1.

    Parameters
    ----------
    kind : {"tip", "uniform", "linear"}
        A unit force at the tip; f = 1; f = xi.
    xi : array_like
        Spanwise stations x/R.

    Returns
    -------
    numpy.ndarray
        (1 - xi), (1 - xi)^2 / 2 and (1 - xi)^2 (2 + xi) / 6.
    """
    check_load(kind)
    xi = np.asarray(xi, dtype=float)
    if kind == "tip":
        return 1.0 - xi
    if kind == "uniform":
        return 0.5 * (1.0 - xi) ** 2
    return (1.0 - xi) ** 2 * (2.0 + xi) / 6.0


def load_coupling(wing: WingDefinition, kind: str) -> np.ndarray:
    """G = int M-hat chi_gamma chi''_w dxi, (N_gamma, N_w), per unit load.

    Parameters
    ----------
    wing : WingDefinition
        Its mode counts and lag kinematics are used; "paper" gives G = 0 (the EA has no
        in-plane displacement, Y = 0).
    kind : {"tip", "uniform", "linear"}

    Returns
    -------
    numpy.ndarray
    """
    check_load(kind)
    if wing.lag_kinematics == "paper":
        return np.zeros((wing.torsion_modes, wing.bending_modes))
    rule = span_quadrature(wing.breakpoints())
    xi = rule.nodes
    torsion = torsion_modes(wing.torsion_modes, xi)
    curvature = bending_modes(wing.bending_modes, xi, 2)
    return (torsion * (load_moment(kind, xi) * rule.weights)) @ curvature.T


@dataclass(frozen=True)
class ModalBuckling:
    """The modal model's critical load.

    Attributes
    ----------
    load : str
    coefficient : float or None
        lambda_cr R^n / sqrt(EI_0 GJ_0); None when no finite load makes the stiffness
        singular (the paper's kinematics).
    bending_modes, torsion_modes : int
    lag_kinematics : str
    largest_load_eigenvalue : float
        max eig(G^T D^-1 G, E) = 1 / coefficient^2 (exactly 0 for the paper's kinematics).
    """

    load: str
    coefficient: float | None
    bending_modes: int
    torsion_modes: int
    lag_kinematics: str
    largest_load_eigenvalue: float

    @property
    def buckles(self) -> bool:
        """Whether a finite critical load exists (the paper's v = 0 model has none)."""
        return self.coefficient is not None

    def to_dict(self) -> dict:
        """The JSON record of ``flapwing buckling --model modal``."""
        return {
            "coefficient": self.coefficient,
            "load": self.load,
            "units": LOAD_UNITS[self.load],
            "buckles": self.buckles,
            "bending_modes": self.bending_modes,
            "torsion_modes": self.torsion_modes,
            "lag_kinematics": self.lag_kinematics,
            "largest_load_eigenvalue": self.largest_load_eigenvalue,
        }


def critical_load(wing: WingDefinition, kind: str) -> ModalBuckling:
    """Smallest |lambda| at which blockdiag(D, E) + lambda [[0, G], [G^T, 0]] is singular.

    Parameters
    ----------
    wing : WingDefinition
        Distributions EI-hat, GJ-hat (uniform or not), mode counts N_w, N_gamma (both >= 1),
        lag kinematics ("section": the lateral-buckling coupling; "paper": none).
    kind : {"tip", "uniform", "linear"}

    Returns
    -------
    ModalBuckling
        The Ritz value: it decreases monotonically towards the exact one as modes are added
        (1/lambda_cr is the maximum of a Rayleigh quotient over the mode space).
    """
    check_load(kind)
    if not (wing.bending_modes and wing.torsion_modes):
        raise ParameterError(
            "modes",
            (wing.bending_modes, wing.torsion_modes),
            "lateral buckling couples bending and torsion: need at least one mode of each",
        )
    matrices = modal_matrices(wing)
    coupling = load_coupling(wing, kind)
    reduced = coupling.T @ np.linalg.solve(matrices.D, coupling)
    largest = float(
        scipy.linalg.eigh(0.5 * (reduced + reduced.T), matrices.E, eigvals_only=True)[-1]
    )
    # G^T D^-1 G is positive semi-definite: its zero (paper's kinematics) is exact, any
    # round-off below 1e-300 included
    coefficient = 1.0 / math.sqrt(largest) if largest > 1e-300 else None
    return ModalBuckling(
        kind,
        coefficient,
        wing.bending_modes,
        wing.torsion_modes,
        wing.lag_kinematics,
        max(largest, 0.0),
    )


def shooting_critical_load(wing: WingDefinition, kind: str, rtol: float = 1e-11) -> float:
    """The exact critical load of the lateral-buckling ODE, by shooting (an independent check).

    Eliminating w from the Euler-Lagrange equations of Pi (EI w'' + lambda M gamma = 0, from
    the free tip) leaves (GJ gamma')' + lambda^2 M-hat^2 gamma / EI = 0, gamma(0) = 0,
    gamma'(R) = 0. Integrated from the root with gamma'(0) = 1 (DOP853), the smallest
    lambda with GJ gamma'(R) = 0 is bracketed on a 25 % geometric ladder from 1e-2 (the
    second root lies 2.5 times beyond the first for the three uniform cases, so no step
    holds two) and found by brentq.

    Parameters
    ----------
    wing : WingDefinition
        Only EI-hat and GJ-hat are used.
    kind : {"tip", "uniform", "linear"}
    rtol : float
        Relative tolerance of the integration.

    Returns
    -------
    float
        lambda_cr R^n / sqrt(EI_0 GJ_0).
    """
    check_load(kind)

    def stiffness(distribution, x):
        return float(distribution(np.array([x]))[0])

    def tip_torque(load: float) -> float:
        def rhs(x, y):
            moment = load * load_moment(kind, x)
            return [
                y[1] / stiffness(wing.torsion_stiffness, x),
                -(moment**2) / stiffness(wing.bending_stiffness, x) * y[0],
            ]

        solution = solve_ivp(
            rhs, (0.0, 1.0), [0.0, 1.0], method="DOP853", rtol=rtol, atol=1e-3 * rtol
        )
        return float(solution.y[1, -1])

    low = 1e-2
    start = tip_torque(low)
    for _ in range(100):  # the ladder reaches 1e-2 * 1.25^100 = 5e7
        high = 1.25 * low
        if tip_torque(high) * start <= 0.0:
            return brentq(tip_torque, low, high, xtol=1e-13, rtol=1e-13)
        low = high
    raise ParameterError("wing", "EI, GJ", "no lateral-buckling load found below 5e7")


def euler_load_critical(wing: WingDefinition) -> dict:
    """Critical feather-frame angular acceleration a_z of the whole wing (Eq. 36's L_z term).

    The chordwise inertial force of a_z is -m a_z x acting at the CG (the load of the
    lateral-buckling problem when m is uniform, plus its chordwise offset e from the EA and
    the chord tilt), entering through L_z of modal.beam.frame_form. Solved as the singularity of
    K_e + a_z L_z, expressed as the linear-load coefficient m_0 a_z R^4 / sqrt(EI_0 GJ_0):
    with omega = m_0 = R = 1, EI_0 = s^2 / (lambda R)^4_w1 and GJ_0 = (omega_g1/omega_w1)^2
    s^2 / (lambda R)^2_g1 (Eqs. 31-35). The two signs differ when e != 0.

    Parameters
    ----------
    wing : WingDefinition

    Returns
    -------
    dict
        {"positive": coefficient or None, "negative": coefficient or None}.
    """
    from .frame_form import modal_frame_system
    from .matrices import modal_system

    system = modal_system(wing)
    frame = modal_frame_system(wing, 1.0)
    scale = wing.torsion_bending_ratio / math.sqrt(
        system.bending_eigenvalue * system.torsion_eigenvalue
    )
    factor = np.linalg.cholesky(frame.elastic_stiffness)
    euler = frame.euler[2]
    half = scipy.linalg.solve_triangular(factor, 0.5 * (euler + euler.T), lower=True)
    values = np.linalg.eigvalsh(scipy.linalg.solve_triangular(factor, half.T, lower=True).T)
    # K_e + a L_z singular where a = -1/mu for the eigenvalues mu of K_e^-1/2 L_z K_e^-1/2
    relevant = 1e-12 * max(np.abs(values).max(), 1e-300)
    negative_mu = values[values < -relevant]
    positive_mu = values[values > relevant]
    return {
        "positive": float(-1.0 / negative_mu.min() / scale) if negative_mu.size else None,
        "negative": float(-1.0 / positive_mu.max() / scale) if positive_mu.size else None,
    }


def coefficient_by_modes(wing: WingDefinition, kind: str, ladder) -> dict:
    """Coefficient per "NW+NG" of ``ladder`` ((N_w, N_gamma) pairs) for the wing's kinematics.

    Parameters
    ----------
    wing : WingDefinition
    kind : {"tip", "uniform", "linear"}
    ladder : iterable of (int, int)

    Returns
    -------
    dict
    """
    return {f"{b}+{t}": critical_load(wing.with_modes(b, t), kind).coefficient for b, t in ladder}
