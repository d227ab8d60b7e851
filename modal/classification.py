"""Which family carries an instability: torsion, bending or coupled (Fig. 13).

The kind comes from the mass-weighted share of the torsion block (A against C, the
coupling B left out) in the displacement part of the critical Floquet vector (the
eigenvector of the largest multiplier): above 0.8 torsion, below 0.2 bending, otherwise
coupled.
"""

from __future__ import annotations

import numpy as np

from .beam.matrices import modal_system
from .definition.conditions import FlightCondition
from .definition.wing import WingDefinition
from .floquet import floquet

TORSION_SHARE, BENDING_SHARE = 0.8, 0.2


def instability_kind(wing: WingDefinition, result) -> str:
    """The kind of the dominant Floquet vector of a FloquetResult.

    The share is q_g^H A q_g / (q_g^H A q_g + q_w^H C q_w) over the displacement half
    q = (q_g, q_w) of the eigenvector of the largest multiplier (the coupling B is left
    out).

    Parameters
    ----------
    wing : WingDefinition
        The wing the result was computed for (its A and C blocks weight the share).
    result : FloquetResult
        Its monodromy, in the paper's state (q, q*).

    Returns
    -------
    {"torsion", "bending", "coupled"}
        Torsion above a share of 0.8, bending below 0.2, coupled between.
    """
    values, vectors = np.linalg.eig(result.monodromy)
    vector = vectors[: len(values) // 2, int(np.argmax(np.abs(values)))]
    mats = modal_system(wing).matrices
    n_g = wing.torsion_modes
    torsion = float(np.real(np.conj(vector[:n_g]) @ mats.A @ vector[:n_g]))
    bending = float(np.real(np.conj(vector[n_g:]) @ mats.C @ vector[n_g:]))
    share = torsion / (torsion + bending)
    return "torsion" if share > TORSION_SHARE else "bending" if share < BENDING_SHARE else "coupled"


def classify_instabilities(
    wing: WingDefinition, flap_stroke_deg: float, ratios: np.ndarray
) -> dict[str, tuple[float, float]]:
    """Most unstable s of each kind along a line of s at Theta = 0: kind -> (s, max|mu|).

    Parameters
    ----------
    wing : WingDefinition
    flap_stroke_deg : float
        Phi, in degrees, held fixed.
    ratios : array_like
        The values of s = omega_w1/omega to scan.

    Returns
    -------
    dict of str to (float, float)
        For each kind found among the unstable points (:func:`instability_kind`), the s
        with the largest max|mu| and that multiplier; stable points are skipped.
    """
    best: dict[str, tuple[float, float]] = {}
    for ratio in ratios:
        result = floquet(wing, FlightCondition(flap_stroke_deg, float(ratio)))
        if result.stable:
            continue
        kind = instability_kind(wing, result)
        if kind not in best or result.max_multiplier > best[kind][1]:
            best[kind] = (float(ratio), result.max_multiplier)
    return best
