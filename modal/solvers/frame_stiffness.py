"""Kernel tables of a mass-normalised frame-rate system: the reduced MuJoCo chain.

A system M y** + K(t) y = 0 with M = I and K = s^2 K_e + sum (2 - delta_ij) w_i w_j Q_ij +
sum a_i L_i (modal.beam.frame_form) is grouped by powers of Phi for the kernels of
modal.floquet, using w and a of the feather frame (docs/derivations/model.md, section 6):

    w_x = (Theta/2) theta-hat*,  w_y = (Phi/2) phi-hat* sin(theta),  w_z = (Phi/2) phi-hat*
    cos(theta), a_x = (Theta/2) theta-hat**,
    a_y = (Phi/2) (phi-hat** sin(theta) + (Theta/2) phi-hat* theta-hat* cos(theta)),
    a_z = (Phi/2) (phi-hat** cos(theta) - (Theta/2) phi-hat* theta-hat* sin(theta)),

so C0 = w_x^2 Q_xx + a_x L_x, Phi C1 = 2 w_x w_y Q_xy + 2 w_x w_z Q_xz + a_y L_y + a_z L_z and
Phi^2 C2 = w_y^2 Q_yy + w_z^2 Q_zz + 2 w_y w_z Q_yz.
"""

from __future__ import annotations

import math

import numpy as np

from ..beam.frame_form import PAIRS, FrameRateSystem
from ..definition import quantities as qty
from ..definition.errors import ParameterError
from ..definition.kinematics import Kinematics
from .stiffness import TabulatedStiffness


class FrameRateStiffness(TabulatedStiffness):
    """K(tau) of a frame-rate system with M = I at one feathering stroke.

    Parameters
    ----------
    system : FrameRateSystem
        Mass-normalised (identity mass), undamped, without Coriolis terms; its elastic
        stiffness is the s = 1 one (it is scaled by s^2 per point).
    kinematics : Kinematics
    feather_stroke_deg : float
        Theta, deg.
    max_flap_stroke_deg : float
        The largest Phi that will be asked for.
    """

    # The reduced chain's stronger second drive harmonic (docs/derivations/floquet_method.md,
    # section 5)
    # leaves the step rule 9e-4 off at max|mu| = 1.3 and 3.5e-3 at 10..1e4 (N = 20, 121 x 121,
    # Theta = 150 deg): every strongly unstable point is refined
    refine_above = 1.25
    # A tenth of the chain diagrams' 1e-3 truncation target (mjcf/diagrams/ladder.py):
    # against 1e-5, the 121 x 121 N = 20 sweep at Theta = 120 deg takes 115 s instead of 172 s
    # and resolved values move by at most 1.7e-4 (docs/derivations/floquet_method.md, section 5)
    refine_tolerance = 1e-4
    # No ceiling: the staged sweep (mjcf/diagrams/sweep.py) decides which points to refine from
    # the rule values at every N, and the uniform sweep refines every strongly unstable point
    refine_below = math.inf

    def __init__(
        self,
        system: FrameRateSystem,
        kinematics: Kinematics,
        feather_stroke_deg: float,
        max_flap_stroke_deg: float = 180.0,
    ):
        size = system.mass.shape[0]
        if not np.allclose(system.mass, np.eye(size), atol=1e-10):
            raise ParameterError("system", "mass", "must be the identity (mass-normalised)")
        if np.any(system.joint_damping) or np.any(system.coriolis):
            raise ParameterError("system", "damping", "must be undamped and without Coriolis terms")
        self.system, self.kinematics, self.size = system, kinematics, size
        self.feather_stroke = math.radians(
            qty.FEATHER_STROKE(feather_stroke_deg, "feather_stroke_deg")
        )
        self.period = kinematics.period(math.radians(max_flap_stroke_deg), self.feather_stroke)
        self.strain = 0.5 * (system.elastic_stiffness + system.elastic_stiffness.T)
        self._q = {pair: 0.5 * (m + m.T) for pair, m in zip(PAIRS, system.centrifugal)}
        self._l = [0.5 * (m + m.T) for m in system.euler]

    def coefficient_terms(self, tau: np.ndarray):
        """C0, C1, C2 at the times tau (module docstring), each (len(tau), n, n)."""
        kin, half_theta = self.kinematics, 0.5 * self.feather_stroke
        flap_rate, flap_acc = 0.5 * kin.flap_rate(tau), 0.5 * kin.flap_acceleration(tau)
        theta_rate = half_theta * kin.feather_rate(tau)
        theta_acc = half_theta * kin.feather.derivative(tau, 2)
        theta = half_theta * kin.feather_shape(tau) + 0.5 * math.pi
        sin, cos = np.sin(theta), np.cos(theta)
        outer, q, lin = np.multiply.outer, self._q, self._l
        c0 = outer(theta_rate**2, q[(0, 0)]) + outer(theta_acc, lin[0])
        c1 = (
            outer(2.0 * theta_rate * flap_rate * sin, q[(0, 1)])
            + outer(2.0 * theta_rate * flap_rate * cos, q[(0, 2)])
            + outer(flap_acc * sin + flap_rate * theta_rate * cos, lin[1])
            + outer(flap_acc * cos - flap_rate * theta_rate * sin, lin[2])
        )
        c2 = (
            outer((flap_rate * sin) ** 2, q[(1, 1)])
            + outer((flap_rate * cos) ** 2, q[(2, 2)])
            + outer(2.0 * flap_rate**2 * sin * cos, q[(1, 2)])
        )
        return c0, c1, c2
