"""The single-mode finite-amplitude theory: a Mathieu equation with its leading nonlinearity.

At Theta = 0 (theta = pi/2, the chord vertical) the wing lags in the stroke plane, which
turns at Omega = phi* = -(Phi/2) sin tau. With the bending slope psi = x psi-hat(xi) of the
first cantilever mode (psi-hat = chi'/chi(1), so x is the tip deflection to first order)
the beam is inextensible, and the section at arc length xi sits at X = int cos psi,
W = int sin psi: the foreshortening 1 - X/xi is quadratic in x. The strain energy stays
1/2 int EI psi'^2, quadratic in x; the nonlinearity is in the kinetic energy, in the
centrifugal potential -1/2 Omega^2 int m (X^2 + W^2) and in the Euler load -Omega* int m
(X W_x - W X_x). To cubic order (docs/derivations/finite_amplitude.md, section 6):

    (1 + mu x^2) x** + mu x x*^2 + (a - 2q cos 2 tau) x - 2 c Omega^2 x^3 + Omega* G x^2 = 0,

with a, q of Eqs. (39-40) (K = P11 / (4 C11)), mu = M2/M0 (inertia of the foreshortening),
c = C4/M0 (the centrifugal quartic), G = G2/M0 (the Euler load on the rotated, foreshortened
beam): a Mathieu-Duffing equation with a parametric quadratic term. Multiple scales
(Nayfeh & Mook, Nonlinear Oscillations, 1979, ch. 5) near the principal tongue, a ~ 1:

    A' = (i/2) [delta A - q A-bar + g (|A|^2 + A^2/2)] - zeta s A,   x = A e^(i tau) + c.c.,

delta = a - 1, g = -(Phi/2) G; its linear part is taken with the exact edges a_1(q), b_1(q)
(delta - q -> a - a_1 on the cos component, delta + q -> a - b_1 on the sin component).
The quadratic term is resonant: it acts on the cos tau component only. At the upper edge a =
a_1(q) (critical mode ce_1 ~ cos tau) the branch is transcritical: undamped, the orbit from
the origin returns after a beat whose largest tip deflection is 2 eps/g, eps = a_1 - a,
around a centre at 4 eps/(3g), the zeta -> 0 limit cycle; one sign of the start takes this
loop, the other escapes. At the lower edge b_1 (se_1 ~ sin tau) the quadratic term enters
only through the cos component it drives: the slaved quartic g^2/(16 q) > 0 puts the branch
outside the tongue: subcritical.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from ..definition.wing import WingDefinition
from .mathieu import characteristic_values
from .modes import bending_mode
from .quadrature import span_quadrature


@dataclass(frozen=True)
class SingleModeCoefficients:
    """The single-mode coefficients of the module docstring, tip-normalised.

    Attributes
    ----------
    mass : float
        M0 = int m w-hat^2 (w-hat = chi/chi(1)): C11 / chi(1)^2.
    southwell : float
        P11/C11 (1.193336 for the uniform cantilever; K = southwell / 4, Eq. 37).
    inertia : float
        mu = M2/M0, M2 = int m (u^2 - w-hat int_0^xi psi-hat^3), u = int_0^xi psi-hat^2.
    centrifugal : float
        c = C4/M0, C4 = int m (u^2/4 + xi int_0^xi psi-hat^4 / 12 - w-hat int_0^xi psi^3 / 3).
    euler : float
        G = G2/M0, G2 = int m (u w-hat / 2 - xi int_0^xi psi-hat^3 / 2).
    tip_cubic : float
        int_0^1 psi-hat^3 / 6: the tip deflection is x - tip_cubic x^3.
    """

    mass: float
    southwell: float
    inertia: float
    centrifugal: float
    euler: float
    tip_cubic: float

    @property
    def coefficient(self) -> float:
        """K = P11 / (4 C11) of Eqs. (37-40)."""
        return 0.25 * self.southwell


def single_mode_coefficients(wing: WingDefinition) -> SingleModeCoefficients:
    """The coefficients of the first cantilever bending mode on ``wing``'s mass (module
    docstring); composite Gauss-Legendre, inner integrals by panel (modal.beam.quadrature).

    Parameters
    ----------
    wing : WingDefinition
        Its mass distribution m(xi) (the mode is the uniform cantilever's, Eq. 17).

    Returns
    -------
    SingleModeCoefficients
    """
    rule = span_quadrature()
    xi = rule.nodes
    tip = float(bending_mode(1, 1.0))

    def slope(x):
        return bending_mode(1, x, 1) / tip

    def from_root(power):  # int_0^xi psi-hat^power at the nodes
        total = rule.integrate(slope(xi) ** power)
        return total - rule.tail_integral(lambda x: slope(x) ** power)

    mass = wing.mass(xi)
    shape = bending_mode(1, xi) / tip
    foreshortening, cubes, quartics = from_root(2), from_root(3), from_root(4)
    tension = rule.tail_integral(lambda x: wing.mass(x) * x)  # S_x, Eq. (14)
    m0 = rule.integrate(mass * shape**2)
    return SingleModeCoefficients(
        mass=float(m0),
        southwell=float(rule.integrate(tension * slope(xi) ** 2) / m0),
        inertia=float(rule.integrate(mass * (foreshortening**2 - shape * cubes)) / m0),
        centrifugal=float(
            rule.integrate(mass * (foreshortening**2 / 4 + xi * quartics / 12 - shape * cubes / 3))
            / m0
        ),
        euler=float(rule.integrate(mass * (foreshortening * shape - xi * cubes) / 2) / m0),
        tip_cubic=float(rule.integrate(slope(xi) ** 3) / 6.0),
    )


def mathieu_parameters(
    coefficients: SingleModeCoefficients, flap_stroke_deg: float, ratio: float
) -> tuple[float, float]:
    """(a, q) of Eqs. (39-40): a = s^2 + Phi^2 (K - 1/4)/2, q = Phi^2 (K - 1/4)/4.

    Parameters
    ----------
    coefficients : SingleModeCoefficients
    flap_stroke_deg : float
        Phi in degrees.
    ratio : float
        s = omega_w1/omega.

    Returns
    -------
    a, q : float
    """
    stroke = math.radians(flap_stroke_deg)
    q = stroke**2 * (coefficients.coefficient - 0.25) / 4.0
    return ratio**2 + 2.0 * q, q


@dataclass(frozen=True)
class MultipleScales:
    """The principal tongue's edges and its small-amplitude branch (module docstring).

    Attributes
    ----------
    lower_ratio, upper_ratio : float
        s at the edges b_1(q) and a_1(q) of the principal tongue.
    q : float
        Eq. (40).
    g : float
        -(Phi/2) G: the resonant quadratic coefficient.
    supercritical_edge : str
        "upper": the transcritical edge a_1, whose small branch is bounded.
    """

    lower_ratio: float
    upper_ratio: float
    q: float
    g: float
    supercritical_edge: str = "upper"

    def detuning(self, ratio: float) -> float:
        """eps = a_1(q) - a at s = ``ratio``: the distance inside from the upper edge."""
        return self.upper_ratio**2 - ratio**2

    def beat_maximum(self, ratio: float) -> float:
        """The undamped beat's largest tip deflection, 2 eps / |g| (over R)."""
        return 2.0 * self.detuning(ratio) / abs(self.g)

    def centre(self, ratio: float) -> float:
        """The centre's tip deflection, 4 eps / (3 |g|): the limit cycle as zeta -> 0."""
        return 4.0 * self.detuning(ratio) / (3.0 * abs(self.g))

    def limit_cycle(self, ratio: float, zeta: float) -> float:
        """The damped limit cycle's tip deflection: the slow flow's focus (module docstring).

        Parameters
        ----------
        ratio : float
            s.
        zeta : float
            zeta_w1 of the mode (the slow flow decays at zeta s).

        Returns
        -------
        float
            2 |A| at the fixed point near the centre.
        """
        # the linear part with the exact edges: -eps_upper on cos, eps_lower on sin
        upper, lower = self.detuning(ratio), ratio**2 - self.lower_ratio**2
        g, rate = abs(self.g), zeta * ratio

        def flow(point):
            u, v = point
            real = -upper * u + g * (1.5 * u * u + 0.5 * v * v)
            imaginary = lower * v + g * u * v
            return [-0.5 * imaginary - rate * u, 0.5 * real - rate * v]

        u, v = fsolve(flow, [0.5 * self.centre(ratio), 0.0], xtol=1e-13)
        return 2.0 * math.hypot(u, v)


def multiple_scales(coefficients: SingleModeCoefficients, flap_stroke_deg: float) -> MultipleScales:
    """The principal tongue of Eq. (38) at Phi and its quadratic coefficient.

    Parameters
    ----------
    coefficients : SingleModeCoefficients
    flap_stroke_deg : float

    Returns
    -------
    MultipleScales
    """
    _, q = mathieu_parameters(coefficients, flap_stroke_deg, 0.0)
    a, b = characteristic_values(q, 1)
    g = -0.5 * math.radians(flap_stroke_deg) * coefficients.euler
    return MultipleScales(math.sqrt(b[1] - 2.0 * q), math.sqrt(a[1] - 2.0 * q), q, g)


def integrate_single_mode(
    coefficients: SingleModeCoefficients,
    flap_stroke_deg: float,
    ratio: float,
    start: float,
    periods: int,
    zeta: float = 0.0,
    per_period: int = 32,
) -> np.ndarray:
    """Direct integration of the module docstring's equation (DOP853, rtol 1e-11).

    Parameters
    ----------
    coefficients : SingleModeCoefficients
    flap_stroke_deg : float
    ratio : float
    start : float
        x at tau = 0 (x* = 0).
    periods : int
    zeta : float, optional
        zeta_w1: a damping term 2 zeta s x* (default 0).
    per_period : int, optional
        Samples per flap period (default 32).

    Returns
    -------
    ndarray, shape (periods * per_period,)
        The tip deflection x - tip_cubic x^3 at tau = 2 pi k / per_period, k = 1.. (the
        integration stops early, with fewer samples, if x leaves |x| < 1).
    """
    rhs = _single_mode_rhs(coefficients, 0.5 * math.radians(flap_stroke_deg), ratio, zeta)

    def escaped(_, y):  # the expansion holds for |x| well below 1: stop at 1
        return 1.0 - abs(y[0])

    escaped.terminal = True
    times = 2.0 * math.pi * np.arange(1, periods * per_period + 1) / per_period
    solution = solve_ivp(
        rhs,
        (0.0, times[-1]),
        [start, 0.0],
        method="DOP853",
        t_eval=times,
        rtol=1e-11,
        atol=1e-15,
        events=escaped,
    )
    x = solution.y[0]
    return x - coefficients.tip_cubic * x**3


def _single_mode_rhs(c: SingleModeCoefficients, half_stroke: float, ratio: float, zeta: float):
    """(x, x*)* of the module docstring's equation, Omega = -(Phi/2) sin tau."""

    def rhs(tau, y):
        x, v = y
        rate, acceleration = -half_stroke * math.sin(tau), -half_stroke * math.cos(tau)
        stiffness = ratio**2 + rate**2 * (c.southwell - 1.0)
        force = (
            c.inertia * x * v * v
            + stiffness * x
            - 2.0 * c.centrifugal * rate**2 * x**3
            + acceleration * c.euler * x * x
            + 2.0 * zeta * ratio * v
        )
        return [v, -force / (1.0 + c.inertia * x * x)]

    return rhs
