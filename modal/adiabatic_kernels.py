"""Compiled (numba) kernels of the adiabatic-elimination Floquet method (modal.adiabatic).

Per point, in the eigenbasis of the mean stiffness Kbar = V diag(lam) V^T:

* setup: the retained modes lam <= omega_e^2 (r) and the eliminated ones (f); the projected
  terms W_a = w_a V^T M_a V; the elimination term E(tau) = B_rf (Lam_f + B_ff)^-1 B_fr at Q
  sample times (Cholesky), fitted by a trigonometric series; the exact drift flows;
* propagation of the 2 n_r fundamental matrix over the schedule: kicks p -= b K(tau_k) x with
  K = B_rr - E (symmetric), drifts the exact flow of x** + lam x = 0 (cos/sin, cosh/sinh, a
  series near lam = 0): every stage is symplectic;
* max|mu| of the monodromy by LAPACK dgeev (modal.lapack), or, for an even K(tau) integrated
  over half the period, from W = A D^T + B C^T (as modal.kernels).

Points of equal retained size are propagated together in SIMD lanes (point index innermost);
large retained sizes use BLAS for the kicks. A setup that finds an eliminated mode not stiff
enough against the drive returns -1: the driver then raises the step count. The entry points
are small (setup_points, propagate_group, propagate_point) and the grouping is done by
modal.adiabatic in numpy, so that each compiles on first use only: numba's compile time is
most of a cold start.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .lapack import eigenvalues_into, multiply_add, symmetric_eigen, workspace

LANES = 32
BLAS_SIZE = 10  # retained modes from which one point's kicks go through BLAS (faster there)


@njit(cache=True, error_model="numpy")
def flow(lam, length):
    """(c, s, l) of the exact flow of x** + lam x = 0: x <- c x + s p, p <- l x + c p.

    Parameters
    ----------
    lam : float
        The mode's squared frequency (any sign).
    length : float
        The drift's duration.
    """
    z = lam * length * length
    if abs(z) < 1e-2:  # series of cos(sqrt z) and sin(sqrt z)/sqrt z, any sign of z
        c = 1.0
        sx = 1.0
        tc = 1.0
        ts = 1.0
        for k in range(1, 9):
            tc = tc * (-z) / ((2 * k - 1) * (2 * k))
            c += tc
            ts = ts * (-z) / ((2 * k) * (2 * k + 1))
            sx += ts
    elif z > 0:
        r = math.sqrt(z)
        c = math.cos(r)
        sx = math.sin(r) / r
    else:  # lam < 0: centrifugal softening beyond the spring, a divergent mode
        r = math.sqrt(-z)
        c = math.cosh(r)
        sx = math.sinh(r) / r
    s = length * sx
    return c, s, -lam * s


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def _elimination_samples(W, nr, nf, lam, samples, out):
    """E(tau_q) = B_rf (Lam_f + B_ff)^-1 B_fr at the sample times (rows of ``samples``)."""
    terms = W.shape[0]
    brf = np.empty((nr, nf))
    a = np.empty((nf, nf))
    z = np.empty((nf, nr))
    for q in range(samples.shape[0]):
        brf[:] = 0.0
        a[:] = 0.0
        for t in range(terms):
            g = samples[q, t]
            for i in range(nr):
                for j in range(nf):
                    brf[i, j] += g * W[t, i, nr + j]
            for i in range(nf):
                for j in range(i + 1):
                    a[i, j] += g * W[t, nr + i, nr + j]
        for i in range(nf):
            a[i, i] += lam[nr + i]
        for j in range(nf):  # Cholesky, lower triangle
            d = a[j, j]
            for p in range(j):
                d -= a[j, p] * a[j, p]
            d = math.sqrt(d)
            a[j, j] = d
            for i in range(j + 1, nf):
                v = a[i, j]
                for p in range(j):
                    v -= a[i, p] * a[j, p]
                a[i, j] = v / d
        for i in range(nf):  # z = L^-1 B_fr
            for c in range(nr):
                v = brf[c, i]
                for p in range(i):
                    v -= a[i, p] * z[p, c]
                z[i, c] = v / a[i, i]
        for i in range(nr):
            for j in range(i, nr):
                acc = 0.0
                for p in range(nf):
                    acc += z[p, i] * z[p, j]
                out[q, i, j] = acc
                out[q, j, i] = acc


@njit(cache=True, fastmath={"contract"}, error_model="numpy")
def setup(
    strain,
    matrices,
    power,
    mean,
    largest,
    kappa,
    samples,
    fit,
    phi,
    s2,
    omega_e,
    coefficients,
    lam_out,
    lengths,
    flows,
):
    """One point: fill coefficients[:terms, :nr, :nr], lam_out[:nr], flows[:, :, :nr].

    Parameters
    ----------
    strain, matrices, power, mean, largest : ndarray
        The drive terms (modal.drive_terms): S, M_r, the powers of Phi, the means of g_r
        and max|g_r - mean|.
    kappa : float
        The stiffness margin of an eliminated mode against the drive.
    samples, fit : ndarray
        g_r at the elimination's sample times, and the rows of E's trigonometric fit.
    phi, s2, omega_e : float
        Phi (rad), s^2 and the cutoff.
    coefficients, lam_out, lengths, flows : ndarray
        Outputs (the retained terms, frequencies and drift flows) and the drift lengths.

    Returns
    -------
    (nr, terms), or (-1, 0) when an eliminated mode is not stiff against the drive
    (lam_f >= kappa sum_j max_tau |B_fj(tau)| fails), (-2, 0) if dsyev failed.
    """
    n = strain.shape[0]
    count = matrices.shape[0]
    weight = np.empty(count)
    for t in range(count):
        weight[t] = phi ** power[t]
    kbar = s2 * strain
    for t in range(count):
        c = weight[t] * mean[t]
        for i in range(n):
            for j in range(n):
                kbar[i, j] += c * matrices[t, i, j]
    lam = np.empty(n)
    vectors = np.empty((n, n))
    if symmetric_eigen(kbar, lam, vectors) != 0:
        return -2, 0
    cut = omega_e * omega_e
    nr = 0
    while nr < n and lam[nr] <= cut:
        nr += 1
    nf = n - nr
    # W_t = w_t V^T M_t V by two stacked products
    stacked = np.zeros((count * n, n))
    multiply_add(1.0, matrices.reshape(count * n, n), vectors, 0.0, stacked)
    side = np.empty((n, count * n))
    for t in range(count):
        for i in range(n):
            for j in range(n):
                side[i, t * n + j] = stacked[t * n + i, j]
    projected = np.zeros((n, count * n))
    multiply_add(1.0, np.ascontiguousarray(vectors.T), side, 0.0, projected)
    W = np.empty((count, n, n))
    for t in range(count):
        for i in range(n):
            for j in range(n):
                W[t, i, j] = weight[t] * projected[i, t * n + j]
    if nf > 0 and kappa > 0.0:
        for i in range(nr, n):
            drive = 0.0
            for t in range(count):
                for j in range(n):
                    drive += largest[t] * abs(W[t, i, j])
            if lam[i] < kappa * drive:
                return -1, 0
    extra = fit.shape[0] if nf > 0 else 0
    for t in range(count):
        for i in range(nr):
            for j in range(nr):
                coefficients[t, i, j] = W[t, i, j]
    if nf > 0:
        values = np.empty((samples.shape[0], nr, nr))
        _elimination_samples(W, nr, nf, lam, samples, values)
        for b in range(extra):
            for i in range(nr):
                for j in range(nr):
                    acc = 0.0
                    for q in range(samples.shape[0]):
                        acc += fit[b, q] * values[q, i, j]
                    coefficients[count + b, i, j] = -acc
    for i in range(nr):
        lam_out[i] = lam[i]
    for u in range(lengths.shape[0]):
        for i in range(nr):
            c, s, rate = flow(lam[i], lengths[u])
            flows[u, 0, i] = c
            flows[u, 1, i] = s
            flows[u, 2, i] = rate
    return nr, count + extra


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
    """One point, the kicks by BLAS (retained sizes >= BLAS_SIZE)."""
    m2 = 2 * nr
    k = np.empty((nr, nr))
    kicks = weights.shape[0]
    for step in range(kicks):
        b = weights[step]
        for i in range(nr):
            for j in range(i, nr):
                k[i, j] = 0.0
        for t in range(terms):
            f = b * rows[step, t]
            for i in range(nr):
                for j in range(i, nr):
                    k[i, j] += f * coefficients[t, i, j]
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
def setup_points(
    strain,
    matrices,
    power,
    mean,
    largest,
    kappa,
    samples,
    fit,
    phi,
    s2,
    omega_e,
    lengths,
    coefficients,
    lam,
    flows,
    sizes,
    terms,
):
    """:func:`setup` at every point; sizes[i] is n_r, or -1 (refused) or -2 (dsyev failed).

    Parameters
    ----------
    strain, matrices, power, mean, largest, kappa, samples, fit, lengths
        As for :func:`setup`.
    phi, s2, omega_e : ndarray (P,)
        Per point.
    coefficients, lam, flows : ndarray
        Outputs per point: (P, terms, n, n), (P, n), (P, U, 3, n).
    sizes, terms : ndarray (P,) of int
        Outputs: the retained size and the number of coefficient terms.
    """
    for q in range(phi.shape[0]):
        sizes[q], terms[q] = setup(
            strain,
            matrices,
            power,
            mean,
            largest,
            kappa,
            samples,
            fit,
            phi[q],
            s2[q],
            omega_e[q],
            coefficients[q],
            lam[q],
            lengths,
            flows[q],
        )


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
    m2 = 2 * nr
    x = np.zeros((nr, m2))
    p = np.zeros((nr, m2))
    for i in range(nr):
        x[i, i] = 1.0
        p[i, nr + i] = 1.0
    _propagate_single(rows, terms, weights, gaps, coefficients, flows, nr, x, p)
    return _max_modulus(x, p, nr, reversible, workspace(nr if reversible else m2))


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
    m2 = 2 * nr
    x = np.zeros((nr, m2))
    p = np.zeros((nr, m2))
    for i in range(nr):
        x[i, i] = 1.0
        p[i, nr + i] = 1.0
    _propagate_single(rows, terms, weights, gaps, coefficients, flows, nr, x, p)
    out = np.empty((m2, m2))
    out[:nr] = x
    out[nr:] = p
    return out
