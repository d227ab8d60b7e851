"""Compiled (numba) kernels of the adiabatic-elimination Floquet method (modal.solvers.adiabatic).

Per point, in the eigenbasis of the mean stiffness Kbar = V diag(lam) V^T, after the set-up
of modal.solvers.adiabatic_setup (retained modes, projected terms, elimination term, drift flows):

* propagation of the 2 n_r fundamental matrix over the schedule: kicks p -= b K(tau_k) x with
  K = B_rr - E (symmetric), drifts the exact flow of x** + lam x = 0 (cos/sin, cosh/sinh, a
  series near lam = 0): every stage is symplectic;
* max|mu| of the monodromy by LAPACK dgeev (modal.solvers.lapack), or, for an even K(tau) integrated
  over half the period, from W = A D^T + B C^T (as modal.solvers.kernels).

Points of equal retained size are propagated together in SIMD lanes (point index innermost);
large retained sizes use BLAS for the kicks. There are two small entry points
(propagate_group, propagate_point), each compiled on first use only, and the set-up and the
grouping are numpy (modal.solvers.adiabatic_setup, modal.solvers.adiabatic): numba's compile time is
most of a cold start.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .lapack import eigenvalues_into, multiply_add, workspace

LANES = 32
BLAS_SIZE = 10  # retained modes from which one point's kicks go through BLAS (faster there)


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _propagate_lanes(rows, terms, weights, gaps, coefficients, flows, nr, x, p, k):
    """x, p (nr, 2 nr, lanes); coefficients (terms, nr, nr, lanes); flows (U, 3, nr, lanes)."""
    lanes = x.shape[2]
    m2 = 2 * nr
    kicks = weights.shape[0]
    for step in range(kicks):
        b = weights[step]
        for i in range(nr):
            for j in range(i, nr):
                for lane in range(lanes):
                    k[i, j, lane] = 0.0
        for t in range(terms):
            f = b * rows[step, t]
            for i in range(nr):
                for j in range(i, nr):
                    for lane in range(lanes):
                        k[i, j, lane] += f * coefficients[t, i, j, lane]
        for i in range(nr):
            for j in range(i):
                for lane in range(lanes):
                    k[i, j, lane] = k[j, i, lane]
        for i in range(nr):
            for j in range(nr):
                for c in range(m2):
                    for lane in range(lanes):
                        p[i, c, lane] -= k[i, j, lane] * x[j, c, lane]
        if step < kicks - 1:
            u = gaps[step]
            for i in range(nr):
                for c in range(m2):
                    for lane in range(lanes):
                        xv = x[i, c, lane]
                        pv = p[i, c, lane]
                        ci = flows[u, 0, i, lane]
                        x[i, c, lane] = ci * xv + flows[u, 1, i, lane] * pv
                        p[i, c, lane] = flows[u, 2, i, lane] * xv + ci * pv


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _propagate_single(rows, terms, weights, gaps, coefficients, flows, nr, x, p):
    """One point, the kicks by BLAS (retained sizes >= BLAS_SIZE).

    K is summed over the whole square as one contiguous vector per term, which vectorises
    (4x faster at nr = 26 than over the upper triangle), and then its upper triangle is
    mirrored: each upper entry is the same chain of products and sums, term by term, so K
    is the same to the bit as the triangle's.
    """
    m2 = 2 * nr
    square = nr * nr
    flat = np.empty(square)
    k = flat.reshape(nr, nr)
    terms_flat = coefficients.reshape(coefficients.shape[0], square)
    kicks = weights.shape[0]
    for step in range(kicks):
        b = weights[step]
        for q in range(square):
            flat[q] = 0.0
        for t in range(terms):
            f = b * rows[step, t]
            for q in range(square):
                flat[q] += f * terms_flat[t, q]
        for i in range(nr):
            for j in range(i):
                k[i, j] = k[j, i]
        multiply_add(-1.0, k, x, 1.0, p)
        if step < kicks - 1:
            u = gaps[step]
            for i in range(nr):
                ci, si, li = flows[u, 0, i], flows[u, 1, i], flows[u, 2, i]
                for c in range(m2):
                    xv = x[i, c]
                    pv = p[i, c]
                    x[i, c] = ci * xv + si * pv
                    p[i, c] = li * xv + ci * pv


@njit(cache=True, error_model="numpy")
def _reversible_modulus(re, im):
    """max(|lambda + r|, |lambda - r|), r = sqrt(lambda^2 - 1), in real arithmetic."""
    zr, zi = re * re - im * im - 1.0, 2.0 * re * im
    modulus = math.hypot(zr, zi)
    rr = math.sqrt(max(0.5 * (modulus + zr), 0.0))
    ri = math.copysign(math.sqrt(max(0.5 * (modulus - zr), 0.0)), zi)
    return max(math.hypot(re + rr, im + ri), math.hypot(re - rr, im - ri))


@njit(cache=True, error_model="numpy")
def _max_modulus(x, p, nr, reversible, buffers):
    """max|mu| of the fundamental matrix [[x], [p]]; half period of an even K if reversible.

    With the half-period matrix [[A, B], [C, D]] (x = [A B], p = [C D]) the monodromy over
    [-T/2, T/2] has (Q + Q^-1)/2 ~ blockdiag(W, W^T), W = A D^T + B C^T, and each eigenvalue
    lambda of W gives mu = lambda +- sqrt(lambda^2 - 1). NaN if LAPACK fails.
    """
    size = nr if reversible else 2 * nr
    matrix = np.empty((size, size))  # not buffers[0]: eigenvalues_into transposes into it
    if reversible:
        for i in range(nr):
            for j in range(nr):
                acc = 0.0
                for c in range(nr):
                    acc += x[i, c] * p[j, nr + c] + x[i, nr + c] * p[j, c]
                matrix[i, j] = acc
    else:
        for i in range(nr):
            for c in range(2 * nr):
                matrix[i, c] = x[i, c]
                matrix[nr + i, c] = p[i, c]
    if eigenvalues_into(matrix, buffers) != 0:
        return np.nan
    top = 0.0
    for i in range(size):
        if reversible:
            top = max(top, _reversible_modulus(buffers[1][i], buffers[2][i]))
        else:
            top = max(top, math.hypot(buffers[1][i], buffers[2][i]))
    return top


@njit(cache=True, nogil=True, error_model="numpy")
def _propagate_identity(rows, terms, weights, gaps, coefficients, flows, nr):
    """The state (x, p) of one point started from the identity, propagated over the schedule."""
    m2 = 2 * nr
    x = np.zeros((nr, m2))
    p = np.zeros((nr, m2))
    for i in range(nr):
        x[i, i] = 1.0
        p[i, nr + i] = 1.0
    _propagate_single(rows, terms, weights, gaps, coefficients, flows, nr, x, p)
    return x, p


@njit(cache=True, nogil=True, error_model="numpy")
def propagate_group(rows, terms, weights, gaps, coefficients, flows, nr, reversible, out):
    """max|mu| of points of one retained size, 32 at a time in SIMD lanes.

    Parameters
    ----------
    rows : ndarray (kicks, terms_max)
        The time functions at the kicks: the g_r, then E's fit basis.
    terms : int
        Coefficient terms in use.
    weights, gaps : ndarray
        Kick weights and each drift's length index.
    coefficients : ndarray (terms, nr, nr, P)
        The retained coefficients of the group's points, point index last.
    flows : ndarray (U, 3, nr, P)
        The exact drift flows.
    nr : int
        Retained modes.
    reversible : bool
        Half period of an even K(tau).
    out : ndarray (P,)
        max|mu| over the integrated period (NaN: LAPACK failed).
    """
    points = out.shape[0]
    m2 = 2 * nr
    size = nr if reversible else m2
    buffers = workspace(size)
    for start in range(0, points, LANES):
        lanes = min(LANES, points - start)
        x = np.zeros((nr, m2, lanes))
        p = np.zeros((nr, m2, lanes))
        k = np.empty((nr, nr, lanes))
        for lane in range(lanes):
            for i in range(nr):
                x[i, i, lane] = 1.0
                p[i, nr + i, lane] = 1.0
        own = np.ascontiguousarray(coefficients[:, :, :, start : start + lanes])
        drift = np.ascontiguousarray(flows[:, :, :, start : start + lanes])
        _propagate_lanes(rows, terms, weights, gaps, own, drift, nr, x, p, k)
        for lane in range(lanes):
            out[start + lane] = _max_modulus(
                np.ascontiguousarray(x[:, :, lane]),
                np.ascontiguousarray(p[:, :, lane]),
                nr,
                reversible,
                buffers,
            )


@njit(cache=True, nogil=True, error_model="numpy")
def propagate_point(rows, terms, weights, gaps, coefficients, flows, nr, reversible):
    """max|mu| of one point whose kicks go through BLAS (retained sizes >= BLAS_SIZE).

    Parameters
    ----------
    rows, terms, weights, gaps, nr, reversible
        As for :func:`propagate_group`.
    coefficients : ndarray (terms, nr, nr)
    flows : ndarray (U, 3, nr)

    Returns
    -------
    float
        max|mu| over the integrated period (NaN: LAPACK failed).
    """
    x, p = _propagate_identity(rows, terms, weights, gaps, coefficients, flows, nr)
    return _max_modulus(x, p, nr, reversible, workspace(nr if reversible else 2 * nr))


@njit(cache=True, nogil=True, error_model="numpy")
def fundamental_point(rows, terms, weights, gaps, coefficients, flows, nr):
    """The fundamental matrix [[x], [p]] of one point over the schedule (for checks).

    Parameters
    ----------
    rows, terms, weights, gaps, nr
        As for :func:`propagate_group`.
    coefficients : ndarray (terms, nr, nr)
    flows : ndarray (U, 3, nr)

    Returns
    -------
    ndarray (2 nr, 2 nr)
        The same propagation as :func:`propagate_point`, before its eigenvalues.
    """
    x, p = _propagate_identity(rows, terms, weights, gaps, coefficients, flows, nr)
    m2 = 2 * nr
    out = np.empty((m2, m2))
    out[:nr] = x
    out[nr:] = p
    return out
