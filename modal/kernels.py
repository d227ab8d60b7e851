"""Compiled (numba) kernels: fundamental matrices over one schedule, batched over points.

The stiffness at kick k is K_k = w_k s^2 S_strain + C0_k + Phi C1_k + Phi^2 C2_k, with
the kick weight w_k folded into the tables C0, C1, C2 (built by floquet.py from the
exact kinematics): the kernels know nothing of the physics and only do algebra.

Points are processed in blocks of LANES with the point index innermost, so the
per-kick algebra runs in SIMD lanes across points; blocks run in parallel threads.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .lapack import eigenvalues_into, workspace

LANES = 32


@njit(cache=True, fastmath={"contract"})
def propagate_block(strain, kick_weights, c0, c1, c2, drifts, damped, drift_integral, drift_decay, s2, phi, y, p):
    """Advance (y, p), each (n, columns, lanes), over the whole schedule, in place."""
    n, columns, lanes = y.shape
    stiff = np.empty((n, n, lanes))
    scratch = np.empty((n, columns, lanes))
    last = kick_weights.shape[0] - 1
    for k in range(last + 1):
        for i in range(n):
            for j in range(n):
                weighted_strain = kick_weights[k] * strain[i, j]
                a, b, c = c0[k, i, j], c1[k, i, j], c2[k, i, j]
                for lane in range(lanes):
                    stiff[i, j, lane] = weighted_strain * s2[lane] + a + phi[lane] * (b + phi[lane] * c)
        for i in range(n):
            for col in range(columns):
                for j in range(n):
                    for lane in range(lanes):
                        p[i, col, lane] -= stiff[i, j, lane] * y[j, col, lane]
        if k == last:
            break
        if damped:
            # exact flow of y* = p, p* = -C p over the drift: y += I_k p, p = E_k p
            for i in range(n):
                for col in range(columns):
                    for lane in range(lanes):
                        acc_y = 0.0
                        acc_p = 0.0
                        for j in range(n):
                            acc_y += drift_integral[k, i, j] * p[j, col, lane]
                            acc_p += drift_decay[k, i, j] * p[j, col, lane]
                        y[i, col, lane] += acc_y
                        scratch[i, col, lane] = acc_p
            p[:, :, :] = scratch
        else:
            d = drifts[k]
            for i in range(n):
                for col in range(columns):
                    for lane in range(lanes):
                        y[i, col, lane] += d * p[i, col, lane]


@njit(cache=True)
def _identity_block(n, lanes):
    y = np.zeros((n, 2 * n, lanes))
    p = np.zeros((n, 2 * n, lanes))
    for i in range(n):
        y[i, i, :] = 1.0
        p[i, n + i, :] = 1.0
    return y, p


@njit(cache=True)
def fundamental_matrix(strain, kick_weights, c0, c1, c2, drifts, damped, drift_integral, drift_decay, s2, phi):
    """Fundamental matrix of one point over the schedule, state z = (y, y*), z(0) = I."""
    n = strain.shape[0]
    y, p = _identity_block(n, 1)
    propagate_block(strain, kick_weights, c0, c1, c2, drifts, damped, drift_integral, drift_decay,
                    np.array([s2]), np.array([phi]), y, p)
    result = np.empty((2 * n, 2 * n))
    result[:n, :] = y[:, :, 0]
    result[n:, :] = p[:, :, 0]
    return result


@njit(cache=True)
def _max_modulus(buffers):
    wr, wi = buffers[1], buffers[2]
    top = 0.0
    for i in range(wr.shape[0]):
        top = max(top, math.hypot(wr[i], wi[i]))
    return top


@njit(cache=True)
def _max_modulus_from_half_period(buffers):
    """max |mu| from the eigenvalues lambda = (mu + 1/mu)/2 of W (reversible systems)."""
    wr, wi = buffers[1], buffers[2]
    top = 0.0
    for i in range(wr.shape[0]):
        lam = complex(wr[i], wi[i])
        root = np.sqrt(lam * lam - 1.0)
        top = max(top, abs(lam + root), abs(lam - root))
    return top


@njit(cache=True, parallel=True)
def max_multiplier_batch(strain, kick_weights, c0, c1, c2, drifts, damped, drift_integral, drift_decay, s2, phi,
                         reversible):
    """max |mu| per point over the schedule's period, or (reversible) over twice it.

    reversible: the schedule covers half the period T of an even K(tau); with the half-
    period fundamental matrix [[A, B], [C, D]] the monodromy over [-T/2, T/2] satisfies
    (Q + Q^-1)/2 ~ blockdiag(W, W^T), W = A D^T + B C^T, so an n x n problem suffices.
    """
    n = strain.shape[0]
    count = s2.shape[0]
    blocks = (count + LANES - 1) // LANES
    result = np.empty(count)
    for block in prange(blocks):
        start = block * LANES
        stop = min(start + LANES, count)
        lanes_s2 = np.zeros(LANES)
        lanes_phi = np.zeros(LANES)
        lanes_s2[: stop - start] = s2[start:stop]
        lanes_phi[: stop - start] = phi[start:stop]
        y, p = _identity_block(n, LANES)
        propagate_block(strain, kick_weights, c0, c1, c2, drifts, damped, drift_integral, drift_decay,
                        lanes_s2, lanes_phi, y, p)
        size = n if reversible else 2 * n
        buffers = workspace(size)
        matrix = np.empty((size, size))
        for lane in range(stop - start):
            if reversible:
                for i in range(n):
                    for j in range(n):
                        acc = 0.0
                        for k in range(n):
                            acc += y[i, k, lane] * p[j, n + k, lane] + y[i, n + k, lane] * p[j, k, lane]
                        matrix[i, j] = acc
                info = eigenvalues_into(matrix, buffers)
                modulus = _max_modulus_from_half_period(buffers)
            else:
                matrix[:n, :] = y[:, :, lane]
                matrix[n:, :] = p[:, :, lane]
                info = eigenvalues_into(matrix, buffers)
                modulus = _max_modulus(buffers)
            result[start + lane] = modulus if info == 0 else np.nan
        # a failed eigen-solve is NaN, reported by the caller, never a number
    return result
