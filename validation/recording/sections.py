"""Wing sections as the recordings draw them: leading edge, elastic axis and trailing edge.

Every wing, chain or modal, is drawn the same way: at spanwise stations, the EA point and
the chord direction give the leading edge LEADING_EDGE chords ahead of the EA and the
trailing edge the rest of the chord behind it. Rows of three vertices (LE, EA, TE) form a
triangle strip, so a bent and twisted wing is a surface, and the EA is a row of its
vertices (the tip EA vertex is the tip deflection).
"""

from __future__ import annotations

import numpy as np
from flapwing.modal.beam.modes import bending_modes, torsion_modes

# chords ahead of the EA (Norberg's dragonfly EA at 0.21c, the paper's section model)
LEADING_EDGE = 0.21
MODAL_STATIONS = 21  # the modal shapes are smooth: 21 stations draw them to the eye's accuracy


def sections_from_axis(points: np.ndarray, chords: np.ndarray, chord: np.ndarray) -> np.ndarray:
    """(S, 3, 3): LE, EA, TE at each station from EA points and unit chord directions (S, 3).

    Parameters
    ----------
    points : ndarray (S, 3)
        The EA at each station.
    chords : ndarray (S, 3)
        Unit vectors along the chord, towards the leading edge.
    chord : ndarray (S,)
        The chord length c-hat at each station.

    Returns
    -------
    ndarray (S, 3, 3)
    """
    ahead = (LEADING_EDGE * chord)[:, None] * chords
    behind = ((1.0 - LEADING_EDGE) * chord)[:, None] * chords
    return np.stack([points + ahead, points, points - behind], axis=1)


def modal_shape(q: np.ndarray, torsion: int, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """w(xi) = sum q_w,j chi_w,j(xi) and gamma(xi) = sum q_g,i chi_g,i(xi) (Eqs. 17-18).

    Parameters
    ----------
    q : ndarray (F, n)
        Modal coordinates (q_gamma, q_w) per frame, as in TimeResponse.modal.
    torsion : int
        N_gamma, the number of torsion coordinates at the front of q.
    xi : ndarray (S,)

    Returns
    -------
    w, gamma : ndarray (F, S)
        Bending over R and twist in rad.
    """
    bending = q.shape[1] - torsion
    w = q[:, torsion:] @ bending_modes(bending, xi) if bending else np.zeros((len(q), xi.size))
    gamma = q[:, :torsion] @ torsion_modes(torsion, xi) if torsion else np.zeros_like(w)
    return w, gamma


def modal_sections(
    w: np.ndarray, gamma: np.ndarray, xi: np.ndarray, chord: np.ndarray, axis_offset
) -> np.ndarray:
    """Sections of one frame in the feather frame: the EA at (xi, e_O, w), the chord turned
    by gamma about the span (positive nose up, as the chain's twist hinges).

    Parameters
    ----------
    w, gamma : ndarray (S,)
        Bending (over R) and twist (rad) at the stations, as drawn.
    xi : ndarray (S,)
    chord : ndarray (S,)
    axis_offset : float or ndarray (S,)
        e_O c, the EA ahead of the feathering axis (over R), at the stations.

    Returns
    -------
    ndarray (S, 3, 3)
        LE, EA, TE per station.
    """
    points = np.column_stack([xi, np.broadcast_to(axis_offset, xi.shape), w])
    chords = np.column_stack([np.zeros(xi.size), np.cos(gamma), np.sin(gamma)])
    return sections_from_axis(points, chords, chord)


def strip_triangles(stations: int) -> np.ndarray:
    """Vertex indices of the surface through rows of (LE, EA, TE).

    Parameters
    ----------
    stations : int
        S, the rows.

    Returns
    -------
    ndarray (4 (S - 1), 3) of uint32
        Two triangles for each band, LE-EA and EA-TE, between two rows.
    """
    triangles = []
    for i in range(stations - 1):
        here, there = 3 * i, 3 * (i + 1)
        for k in (0, 1):  # the LE-EA and the EA-TE bands
            a, b, c, d = here + k, here + k + 1, there + k + 1, there + k
            triangles += [(a, b, c), (a, c, d)]
    return np.array(triangles, dtype=np.uint32)


def outline(sections: np.ndarray) -> list[np.ndarray]:
    """The planform's closed outline and its elastic axis, as line strips.

    Parameters
    ----------
    sections : ndarray (S, 3, 3)

    Returns
    -------
    list of ndarray
        The loop (LE out, tip chord, TE back, root chord) and the EA.
    """
    loop = np.vstack([sections[:, 0], sections[::-1, 2], sections[:1, 0]])
    return [loop, sections[:, 1]]
