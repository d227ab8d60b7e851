"""Force coefficients of a flapping flat plate: the translational fits and their derivatives.

Translational lift and drag of a revolving wing at Reynolds numbers ~ 1e2-1e4 (Dickinson,
Lehmann & Sane 1999, "Wing rotation and the aerodynamic basis of insect flight", Science
284:1954-1960, their fits to the Robofly wing, alpha in degrees):

    C_L(alpha) = 0.225 + 1.58 sin(2.13 alpha - 7.20),   C_D(alpha) = 1.92 - 1.55 cos(2.04 alpha -
    9.82),

for the acute incidence 0 <= alpha <= 90 deg. In the section's own axes (docs/derivations/air.md
section 2.3) the force is carried by the normal and chordwise coefficients

    C_N = C_L cos(alpha) + C_D sin(alpha),   C_T = C_L sin(alpha) - C_D cos(alpha),

(C_T > 0 along the direction of travel of the leading edge). Incidences outside [0, 90 deg]
follow from the plate's symmetry (docs/derivations/air.md section 2.3), so only the acute incidence
is ever evaluated. The fits are taken as independent of the Reynolds number in that range.

The fits are not symmetric about 90 deg as a plate's coefficients are (C_L(90) = 0.10,
dC_N/d alpha (90) = 0.24 instead of 0), so the extended coefficients have a step in C_T and
a kink in C_N at broadside incidence. Exactly there (|cos| or |sin| of the incidence below
BROADSIDE_TOLERANCE: the chord perpendicular or parallel to the motion, e.g. Theta = 0) the
plate's symmetric values are used: the mean of the two sides (``velocity_sign``).
"""

from __future__ import annotations

import math

import numpy as np

BROADSIDE_TOLERANCE = 1e-12  # relative: a velocity component below this is taken as zero

_LIFT_MEAN, _LIFT_AMPLITUDE, _LIFT_RATE, _LIFT_PHASE = 0.225, 1.58, 2.13, math.radians(7.20)
_DRAG_MEAN, _DRAG_AMPLITUDE, _DRAG_RATE, _DRAG_PHASE = 1.92, 1.55, 2.04, math.radians(9.82)


def lift_drag(alpha):
    """C_L, C_D of Dickinson, Lehmann & Sane (1999) and their derivatives d/d alpha.

    Parameters
    ----------
    alpha : ndarray
        The acute incidence in radians, 0 <= alpha <= pi/2.

    Returns
    -------
    lift, drag, lift_slope, drag_slope : ndarray
        C_L, C_D and dC_L/d alpha, dC_D/d alpha (per radian).
    """
    alpha = np.asarray(alpha, dtype=float)
    lift_arg = _LIFT_RATE * alpha - _LIFT_PHASE
    drag_arg = _DRAG_RATE * alpha - _DRAG_PHASE
    lift = _LIFT_MEAN + _LIFT_AMPLITUDE * np.sin(lift_arg)
    drag = _DRAG_MEAN - _DRAG_AMPLITUDE * np.cos(drag_arg)
    lift_slope = _LIFT_AMPLITUDE * _LIFT_RATE * np.cos(lift_arg)
    drag_slope = _DRAG_AMPLITUDE * _DRAG_RATE * np.sin(drag_arg)
    return lift, drag, lift_slope, drag_slope


def normal_drag() -> float:
    """C_D at 90 deg of the fits, 3.461: the plate broadside to its motion.

    Returns
    -------
    float
    """
    return float(lift_drag(math.pi / 2.0)[1])


def section_coefficients(alpha):
    """C_N, C_T of the section's axes (module docstring) and their derivatives d/d alpha.

    Parameters
    ----------
    alpha : ndarray
        The acute incidence in radians, 0 <= alpha <= pi/2.

    Returns
    -------
    normal, chordwise, normal_slope, chordwise_slope : ndarray
        C_N, C_T, dC_N/d alpha, dC_T/d alpha.
    """
    lift, drag, lift_slope, drag_slope = lift_drag(alpha)
    cos_a, sin_a = np.cos(alpha), np.sin(alpha)
    normal = lift * cos_a + drag * sin_a
    chordwise = lift * sin_a - drag * cos_a
    normal_slope = lift_slope * cos_a - lift * sin_a + drag_slope * sin_a + drag * cos_a
    chordwise_slope = lift_slope * sin_a + lift * cos_a - drag_slope * cos_a + drag * sin_a
    return normal, chordwise, normal_slope, chordwise_slope


def rotational_coefficient(rotation_axis, leading_edge_first):
    """C_rot of Sane & Dickinson (2002): pi (3/4 - x0-hat), x0-hat from the leading edge.

    Sane, S. P. & Dickinson, M. H. (2002), "The aerodynamic effects of wing rotation and a
    revised quasi-steady model of flapping flight", J. Exp. Biol. 205:1087-1096, their
    theoretical value (thin-airfoil theory: the circulation that makes the flow leave the
    trailing edge of a plate pitching about x0-hat). With the trailing edge first the roles
    of the edges swap: pi (x0-hat - 1/4) (docs/derivations/air.md section 2.4).

    Parameters
    ----------
    rotation_axis : ndarray
        x0-hat, the rotation axis in chords behind the leading edge.
    leading_edge_first : ndarray of bool
        Whether the geometric leading edge leads.

    Returns
    -------
    ndarray
    """
    return np.where(
        leading_edge_first, math.pi * (0.75 - rotation_axis), math.pi * (rotation_axis - 0.25)
    )


def velocity_sign(component, scale):
    """sign(component), but 0 where |component| <= BROADSIDE_TOLERANCE scale (module docstring).

    Parameters
    ----------
    component, scale : ndarray
        A velocity component and the speed it is relative to (broadcast together).

    Returns
    -------
    ndarray
    """
    component = np.asarray(component, dtype=float)
    return np.where(
        np.abs(component) <= BROADSIDE_TOLERANCE * np.abs(scale), 0.0, np.sign(component)
    )
