"""Modal coefficient matrices (Eq. 20, repaired: docs/derivations/model.md section 2) and Eq. (36).

State ordering follows the paper: q = (q_gamma, q_w). Every matrix here is the hatted,
nondimensional one: integrals over xi in [0, 1] of the nondimensional distributions.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
import scipy.linalg

from ..definition.damping import UNDAMPED
from ..definition.errors import ParameterError
from ..definition.wing import WingDefinition
from .modes import bending_modes, torsion_modes
from .quadrature import span_quadrature
from .section_lag import section_lag_terms


@dataclass(frozen=True)
class ModalMatrices:
    """The fifteen matrices of Eq. (20), nondimensional (hatted).

    Shapes: torsion-torsion (N_g, N_g): A, D, F, G, L, Q; torsion-bending (N_g, N_w):
    B, H, J, M, N; bending-bending (N_w, N_w): C, E, K, P. The text's E (chi' chi'') is
    chi'' chi''; its F and M lack the factor x that units and derivation need
    (docs/derivations/model.md).

    Each is an integral over xi in [0, 1] of the nondimensional distributions, with
    e = (e/c) c, e_A, e_O, k_m^2, k_A^2 in units of R (or R^2) and the tail moments
    S_x, S_e of Eqs. (14-15); chi_g, chi_w are the assumed modes (Eqs. 17-18), primes d/dxi.

    Attributes
    ----------
    A : ndarray
        int m k_m^2 chi_g chi_g (torsional inertia).
    B : ndarray
        int m e chi_g chi_w (inertial coupling).
    C : ndarray
        int m chi_w chi_w (bending inertia).
    D : ndarray
        int GJ chi_g' chi_g' (torsional stiffness).
    E : ndarray
        int EI chi_w'' chi_w'' (bending stiffness; repaired).
    F : ndarray
        int m e x chi_g chi_g (repaired).
    G : ndarray
        int k_A^2 S_e chi_g' chi_g'.
    H : ndarray
        int m (e_O e + k_m^2) chi_g chi_w'.
    J : ndarray
        int e_A S_e chi_g chi_w''.
    K : ndarray
        int S_e chi_w' chi_w'.
    L : ndarray
        int k_A^2 S_x chi_g' chi_g' (the trapeze term).
    M : ndarray
        int m e x chi_g chi_w' (repaired).
    N : ndarray
        int e_A S_x chi_g chi_w''.
    P : ndarray
        int S_x chi_w' chi_w' (centrifugal stiffening of bending).
    Q : ndarray
        int m e_O e chi_g chi_g.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    E: np.ndarray
    F: np.ndarray
    G: np.ndarray
    H: np.ndarray
    J: np.ndarray
    K: np.ndarray
    L: np.ndarray
    M: np.ndarray
    N: np.ndarray
    P: np.ndarray
    Q: np.ndarray


def modal_matrices(wing: WingDefinition) -> ModalMatrices:
    """Eq. (20) by composite Gauss-Legendre quadrature, with S_x, S_e of Eqs. (14-15).

    Parameters
    ----------
    wing : WingDefinition
        Its distributions and mode counts (kinematics and damping are not used).

    Returns
    -------
    ModalMatrices
    """
    rule = span_quadrature(wing.breakpoints())
    xi = rule.nodes
    m = wing.mass(xi)
    c = wing.chord(xi)
    e = wing.cg_offset(xi) * c
    e_area = wing.centroid_offset(xi) * c
    e_axis = wing.axis_offset(xi) * c
    k_m2 = wing.mass_gyration2(xi) * c**2
    k_a2 = wing.area_gyration2(xi) * c**2

    def mass_moment_x(x):  # integrand of S_x, Eq. (14)
        return wing.mass(x) * x

    def mass_moment_e(x):  # integrand of S_e, Eq. (15)
        chord = wing.chord(x)
        return wing.mass(x) * (wing.axis_offset(x) + wing.cg_offset(x)) * chord

    s_x = rule.tail_integral(mass_moment_x)
    s_e = rule.tail_integral(mass_moment_e)

    n_w, n_g = wing.bending_modes, wing.torsion_modes
    gam, gam1 = torsion_modes(n_g, xi), torsion_modes(n_g, xi, 1)
    w, w1, w2 = bending_modes(n_w, xi), bending_modes(n_w, xi, 1), bending_modes(n_w, xi, 2)

    def gram(weight, left, right):
        return (left * (weight * rule.weights)) @ right.T

    return ModalMatrices(
        A=gram(m * k_m2, gam, gam),
        B=gram(m * e, gam, w),
        C=gram(m, w, w),
        D=gram(wing.torsion_stiffness(xi), gam1, gam1),
        E=gram(wing.bending_stiffness(xi), w2, w2),
        F=gram(m * e * xi, gam, gam),
        G=gram(k_a2 * s_e, gam1, gam1),
        H=gram(m * (e_axis * e + k_m2), gam, w1),
        J=gram(e_area * s_e, gam, w2),
        K=gram(s_e, w1, w1),
        L=gram(k_a2 * s_x, gam1, gam1),
        M=gram(m * e * xi, gam, w1),
        N=gram(e_area * s_x, gam, w2),
        P=gram(s_x, w1, w1),
        Q=gram(m * e_axis * e, gam, gam),
    )


def _blocks(torsion, coupling, bending) -> np.ndarray:
    return np.block([[torsion, coupling], [coupling.T, bending]])


# The six time-varying terms of Eq. (36), in order, named for their coefficients (the
# seventh term, s^2 K_omega, is constant: ModalSystem.strain).
TERM_NAMES = (
    "flap_acceleration_cos",  # -Phi phi**  cos(theta)      K_phi**c
    "flap_rate2",  # +Phi^2 phi*^2               K_phi*2
    "flap_rate2_sin2",  # -Phi^2 phi*^2 sin^2(theta)  K_phi*2s2 = I/4
    "flap_rate2_cos2",  # +Phi^2 phi*^2 cos^2(theta)  K_phi*2c2
    "feather_rate2",  # -Theta^2 theta*^2           K_theta*2
    "flap_feather_sin",  # +Phi Theta phi* theta* sin(theta)  K_phi*theta*s
)


@dataclass(frozen=True)
class ModalSystem:
    """The nondimensional LTP system q** + 2 zeta q* + K(tau) q = 0 of Eq. (36).

    ``mass`` is the mass matrix [[A, B], [B^T, C]]; ``strain`` and ``inertial`` hold the
    *mass-level* (symmetric) stiffnesses S, so that K = mass^-1 S. For integration the
    system is put in the mass-normalised coordinates y = L^T q (mass = L L^T), where every
    stiffness L^-1 S L^-T is symmetric and the undamped flow is canonically Hamiltonian.
    Built (and cached per wing) by :func:`modal_system`; n = N_gamma + N_w.

    Attributes
    ----------
    wing : WingDefinition
    matrices : ModalMatrices
        The fifteen matrices of Eq. (20).
    torsion_eigenvalue : float
        (lambda R)^2_gamma1 = min eig(A^-1 D) (Eq. 34); 1 when N_gamma = 0 (unused).
    bending_eigenvalue : float
        (lambda R)^4_w1 = min eig(C^-1 E) (Eq. 35); with N_w = 0 from one bending mode.
    mass : ndarray, shape (n, n)
        [[A, B], [B^T, C]].
    strain : ndarray, shape (n, n)
        S_omega = blockdiag((omega_g1/omega_w1)^2 D/(lambda R)^2_g1, E/(lambda R)^4_w1),
        so K_omega = mass^-1 S_omega (Eqs. 31-36).
    inertial : dict of str to ndarray
        The mass-level S of each time-varying term, keyed by ``TERM_NAMES`` (with the
        section-rigid lag additions when ``wing.lag_kinematics == "section"``).
    cholesky : ndarray, shape (n, n)
        L, lower triangular, mass = L L^T.
    tip_torsion : ndarray, shape (N_gamma,)
        chi_gamma,i(1).
    tip_bending : ndarray, shape (N_w,)
        chi_w,j(1).
    """

    wing: WingDefinition
    matrices: ModalMatrices
    torsion_eigenvalue: float  # (lambda R)^2_gamma1, Eq. (34)
    bending_eigenvalue: float  # (lambda R)^4_w1, Eq. (35)
    mass: np.ndarray
    strain: np.ndarray  # S_omega: K_omega = mass^-1 S_omega (Eqs. 31-36)
    inertial: dict[str, np.ndarray]  # S for each TERM_NAMES entry
    cholesky: np.ndarray  # L, lower triangular, mass = L L^T
    tip_torsion: np.ndarray  # chi_gamma,i(1)
    tip_bending: np.ndarray  # chi_w,j(1)

    @property
    def size(self) -> int:
        """n = N_gamma + N_w."""
        return self.mass.shape[0]

    def symmetric(self, mass_level: np.ndarray) -> np.ndarray:
        """L^-1 S L^-T for a mass-level matrix S (mass-normalised coordinates y = L^T q).

        Parameters
        ----------
        mass_level : ndarray, shape (n, n)
            S, e.g. ``strain`` or an entry of ``inertial``.

        Returns
        -------
        ndarray, shape (n, n)
        """
        half = scipy.linalg.solve_triangular(self.cholesky, mass_level, lower=True)
        return scipy.linalg.solve_triangular(self.cholesky, half.T, lower=True).T

    def stiffness_matrix(self, name: str) -> np.ndarray:
        """The K matrix of Eq. (36): mass^-1 S (``"strain"`` gives K_omega).

        Parameters
        ----------
        name : str
            ``"strain"`` or one of ``TERM_NAMES``.

        Returns
        -------
        ndarray, shape (n, n)
            Not symmetric in general.
        """
        level = self.strain if name == "strain" else self.inertial[name]
        return np.linalg.solve(self.mass, level)

    def nonrotating_frequencies(self) -> np.ndarray:
        """Coupled nonrotating natural frequencies over omega_w1 (Eqs. 32-33): sqrt eig K_omega.

        Returns
        -------
        ndarray, shape (n,)
            Ascending; negative eigenvalues (round-off) are clipped to 0.
        """
        values = np.linalg.eigvalsh(self.symmetric(self.strain))
        return np.sqrt(np.clip(values, 0.0, None))

    def tip_displacements(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tip w-hat and gamma-hat from modal coordinates q = (q_gamma, q_w) (..., n).

        Parameters
        ----------
        q : ndarray, shape (..., n)
            Modal coordinates, ordered (q_gamma, q_w).

        Returns
        -------
        tip_bending, tip_torsion : ndarray, shape (...)
            w-hat(1) = w/R at the tip and gamma-hat(1) in radians (Eqs. 17-18).
        """
        n_g = self.tip_torsion.size
        return q[..., n_g:] @ self.tip_bending, q[..., :n_g] @ self.tip_torsion


def _first_eigenvalue(stiffness: np.ndarray, mass: np.ndarray) -> float:
    return float(scipy.linalg.eigh(stiffness, mass, eigvals_only=True)[0])


@lru_cache(maxsize=64)
def modal_system(wing: WingDefinition) -> ModalSystem:
    """Assemble Eq. (36) for a wing: (lambda R) values, K_omega and the inertial terms.

    The result is cached for the last 64 wings (a ``WingDefinition`` is hashable).

    Parameters
    ----------
    wing : WingDefinition

    Returns
    -------
    ModalSystem

    Raises
    ------
    ParameterError
        If the mass matrix [[A, B], [B^T, C]] is not positive definite.
    """
    mats = modal_matrices(wing)
    mass = _blocks(mats.A, mats.B, mats.C)
    try:
        cholesky = np.linalg.cholesky(mass)
    except np.linalg.LinAlgError:
        raise ParameterError(
            "wing",
            "mass matrix [[A, B], [B^T, C]]",
            "is not positive definite: k_m^2 must exceed e^2 somewhere on the span",
        ) from None

    # Eqs. (34-35). Without retained modes of a family its first eigenvalue is taken from
    # one mode of that family, so that omega_w1 (the scale of s) stays defined.
    if wing.bending_modes:
        bending_eigenvalue = _first_eigenvalue(mats.E, mats.C)
    else:
        bending_eigenvalue = _first_eigenvalue(*_single_mode(wing, "bending"))
    if wing.torsion_modes:
        torsion_eigenvalue = _first_eigenvalue(mats.D, mats.A)
    else:
        torsion_eigenvalue = 1.0  # no torsion block: the value is never used
    ratio2 = wing.torsion_bending_ratio**2
    strain = scipy.linalg.block_diag(
        ratio2 / torsion_eigenvalue * mats.D, mats.E / bending_eigenvalue
    )

    n_g, n_w = wing.torsion_modes, wing.bending_modes
    zero_gw, zero_ww = np.zeros((n_g, n_w)), np.zeros((n_w, n_w))
    coriolis_coupling = -mats.H + mats.J
    inertial = {
        "flap_acceleration_cos": 0.5 * _blocks(mats.F - mats.G, coriolis_coupling, -mats.K),
        "flap_rate2": 0.25 * _blocks(mats.L, mats.M - mats.N, mats.P),
        "flap_rate2_sin2": 0.25 * mass,
        "flap_rate2_cos2": 0.25 * _blocks(mats.A + mats.Q, zero_gw, zero_ww),
        "feather_rate2": 0.25 * _blocks(-mats.Q, mats.B, mats.C),
        "flap_feather_sin": 0.5 * _blocks(-mats.G, coriolis_coupling, -mats.K),
    }
    if wing.lag_kinematics == "section":
        for name, addition in section_lag_terms(wing).items():
            inertial[name] = inertial[name] + addition
    nodes = np.array([1.0])
    return ModalSystem(
        wing=wing,
        matrices=mats,
        torsion_eigenvalue=torsion_eigenvalue,
        bending_eigenvalue=bending_eigenvalue,
        mass=mass,
        strain=strain,
        inertial=inertial,
        cholesky=cholesky,
        tip_torsion=torsion_modes(n_g, nodes)[:, 0],
        tip_bending=bending_modes(n_w, nodes)[:, 0],
    )


def _single_mode(wing: WingDefinition, family: str):
    counts = (1, 0) if family == "bending" else (0, 1)
    one = replace(wing, bending_modes=counts[0], torsion_modes=counts[1], damping=UNDAMPED)
    mats = modal_matrices(one)
    return (mats.E, mats.C) if family == "bending" else (mats.D, mats.A)
