"""Lag kinematics of a beam rigid in its own chord plane (the chain's continuum limit).

The paper (Houbolt-Brooks with the lag displacement v = 0 in the feather frame) and a
beam that cannot bend chordwise in its own section frame differ at second order: with
twist, flatwise bending has an in-plane component. Under feathering (theta* != 0) this
adds O(1) torsion-bending couplings to Eq. (36) (docs/derivations/lag_kinematics.md).
``WingDefinition``
selects the kinematics with ``lag_kinematics = "paper" | "section"``.
"""

from __future__ import annotations

import numpy as np

from .modes import bending_modes, torsion_modes
from .quadrature import span_quadrature


def section_lag_terms(wing) -> dict[str, np.ndarray]:
    """Additions to the mass-level matrices S of Eq. (36)'s terms (matrices.TERM_NAMES).

    Inverting the frame-rate map of modal.beam.frame_form: S_1 += (W + U)/2 (phi** cos theta),
    S_6 += U/2 (phi* theta* sin theta), S_5 -= W_e/4 (theta*^2), S_4 += W_e/4 (phi*^2 cos^2 theta).

    Parameters
    ----------
    wing : WingDefinition
        Its distributions and mode counts.

    Returns
    -------
    dict of str to ndarray
        (n, n) symmetric additions, keyed ``"flap_acceleration_cos"``,
        ``"flap_feather_sin"``, ``"feather_rate2"`` and ``"flap_rate2_cos2"``; each has only
        torsion-bending blocks, in the ordering q = (q_gamma, q_w).
    """
    blocks = {
        name: _coupling_block(block, wing.torsion_modes)
        for name, block in section_lag_couplings(wing).items()
    }
    return {
        "flap_acceleration_cos": 0.5 * (blocks["W"] + blocks["U"]),
        "flap_feather_sin": 0.5 * blocks["U"],
        "feather_rate2": -0.25 * blocks["W_e"],
        "flap_rate2_cos2": 0.25 * blocks["W_e"],
    }


def _coupling_block(block: np.ndarray, torsion_modes: int) -> np.ndarray:
    """[[0, G], [G^T, 0]] for a torsion-bending block G in the ordering q = (q_gamma, q_w)."""
    size = block.shape[0] + block.shape[1]
    full = np.zeros((size, size))
    full[:torsion_modes, torsion_modes:] = block
    full[torsion_modes:, :torsion_modes] = block.T
    return full


def section_lag_couplings(wing) -> dict[str, np.ndarray]:
    """Torsion-bending couplings int weight chi_gamma chi_w'' of a beam rigid in its chord plane.

    A section that is rigid in its own plane cannot bend chordwise, so a twist gamma turns
    flatwise curvature w'' into in-plane curvature of the elastic axis: Y'' = -gamma w''
    (to second order; Hodges-Dowell with EI_lag -> infinity), with Y(0) = Y'(0) = 0, and
    the chord tilts by Y' in the wing plane. The paper's v = 0 drops both. Work of the
    zeroth-order in-plane inertial forces on these second-order displacements adds, per
    unit frame rate (derivation in docs/derivations/lag_kinematics.md; each checked against the
    MuJoCo chain's identified matrices):

      W(x)   = int_x^R m x1 (x1 - x) dx1           (spanwise force on Y: a_z and w_x w_y)
      U(x)   = int_x^R m (e_O e + k_m^2) dx1        (chordwise force on the chord tilt)
      W_e(x) = int_x^R m (e_O + e) (x1 - x) dx1     (chordwise force on Y: w_x^2 and w_z^2)

    in frame-rate form (modal.beam.frame_form) L_z += -(W + U), Q_xy += (U - W)/2, Q_xx += W_e,
    Q_zz += W_e, i.e. in the terms of Eq. (36) (section_lag_terms).

    Parameters
    ----------
    wing : WingDefinition
        Its distributions and mode counts.

    Returns
    -------
    dict of str to ndarray
        ``"W"``, ``"U"``, ``"W_e"``: the (N_gamma, N_w) blocks int weight chi_gamma chi_w''
        dxi, nondimensional like the matrices of Eq. (20).
    """
    rule = span_quadrature(wing.breakpoints())
    xi = rule.nodes

    def offset_mass(x):  # m (e_O + e), per unit span
        return wing.mass(x) * (wing.axis_offset(x) + wing.cg_offset(x)) * wing.chord(x)

    def tail_moment(function):  # int_x^R f(x1) (x1 - x) dx1
        return rule.tail_integral(lambda x: function(x) * x) - xi * rule.tail_integral(function)

    weights = {
        "W": tail_moment(lambda x: wing.mass(x) * x),
        "U": rule.tail_integral(
            lambda x: (
                wing.mass(x)
                * (wing.axis_offset(x) * wing.cg_offset(x) + wing.mass_gyration2(x))
                * wing.chord(x) ** 2
            )
        ),
        "W_e": tail_moment(offset_mass),
    }
    torsion = torsion_modes(wing.torsion_modes, xi)
    curvature = bending_modes(wing.bending_modes, xi, 2)
    return {
        name: (torsion * (weight * rule.weights)) @ curvature.T for name, weight in weights.items()
    }
