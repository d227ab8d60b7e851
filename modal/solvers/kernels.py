"""Compiled (numba) kernels: fundamental matrices over one schedule, batched over points.

The stiffness at kick k is K_k = w_k s^2 S_strain + C0_k + Phi C1_k + Phi^2 C2_k, with
the kick weight w_k folded into the tables C0, C1, C2 (``stiffness.KernelTables``, built
from the exact kinematics): the kernels know nothing of the physics and only do algebra.

Points are processed in blocks of LANES with the point index innermost, so the
per-kick algebra runs in SIMD lanes across points. The kernels release the GIL and
floquet.py runs chunks of points on a thread pool. Undamped and matrix-damped drifts
are separate kernels because each is compiled on first use only (the damped one alone
took ~10 s to compile inside a shared kernel).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .lapack import eigenvalues_into, workspace

LANES = 32


@njit(cache=True, fastmath={"contract"})
def _kick(k, strain, kick_weights, c0, c1, c2, s2, phi, stiff, y, p):
    n, columns, lanes = y.shape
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


@njit(cache=True, fastmath={"contract"})
def propagate_block(strain, kick_weights, c0, c1, c2, drifts, s2, phi, y, p):
    """Advance (y, p), each (n, columns, lanes), over the whole schedule, in place.

    The scheme of modal.solvers.splitting on y** = -K(tau) y in mass-normalised coordinates: kick
    k is p -= K_k y with K_k = kick_weights[k] s^2 strain + c0[k] + Phi (c1[k] + Phi c2[k])
    (the tables already weighted, module docstring), drift k is y += drifts[k] p; the
    schedule begins and ends with a kick. Each lane is one point (s^2, Phi).

    Parameters
    ----------
    strain : ndarray (n, n)
        The symmetric strain term S of K(tau) (``KernelTables.strain``).
    kick_weights : ndarray (kicks,)
        b h of each kick.
    c0, c1, c2 : ndarray (kicks, n, n)
        The weighted terms of order Phi^0, Phi^1, Phi^2 at each kick.
    drifts : ndarray (kicks - 1,)
        a h of each drift.
    s2, phi : ndarray (lanes,)
        s^2 and Phi (rad) of each lane.
    y, p : ndarray (n, columns, lanes)
        Positions and velocities y* of ``columns`` solutions per lane, overwritten.
    """
    n, columns, lanes = y.shape
    stiff = np.empty((n, n, lanes))
    last = kick_weights.shape[0] - 1
    for k in range(last + 1):
        _kick(k, strain, kick_weights, c0, c1, c2, s2, phi, stiff, y, p)
        if k == last:
            break
        d = drifts[k]
        for i in range(n):
            for col in range(columns):
                for lane in range(lanes):
                    y[i, col, lane] += d * p[i, col, lane]


@njit(cache=True, fastmath={"contract"})
def propagate_block_damped(
    strain, kick_weights, c0, c1, c2, drift_integral, drift_decay, s2, phi, y, p
):
    """As propagate_block, with the exact drift of y* = p, p* = -C p: y += I_k p, p = E_k p.

    Over a drift of length d, [[I, I_k], [0, E_k]] = expm(d [[0, I], [0, -C]]) is the exact
    flow of the damping alone (``TabulatedStiffness``), so the scheme stays a splitting of
    y** + C y* + K(tau) y = 0 with a symmetric damping matrix C in mass-normalised form.

    Parameters
    ----------
    strain, kick_weights, c0, c1, c2
        As for :func:`propagate_block`.
    drift_integral, drift_decay : ndarray (kicks - 1, n, n)
        I_k and E_k of each drift.
    s2, phi : ndarray (lanes,)
        s^2 and Phi (rad) of each lane.
    y, p : ndarray (n, columns, lanes)
        Positions and velocities, overwritten.
    """
    n, columns, lanes = y.shape
    stiff = np.empty((n, n, lanes))
    new_p = np.empty((n, columns, lanes))
    last = kick_weights.shape[0] - 1
    for k in range(last + 1):
        _kick(k, strain, kick_weights, c0, c1, c2, s2, phi, stiff, y, p)
        if k == last:
            break
        new_p[:] = 0.0
        for i in range(n):
            for j in range(n):
                integral, decay = drift_integral[k, i, j], drift_decay[k, i, j]
                for col in range(columns):
                    for lane in range(lanes):
                        y[i, col, lane] += integral * p[j, col, lane]
                        new_p[i, col, lane] += decay * p[j, col, lane]
        p[:] = new_p


@njit(cache=True)
def _identity_block(n, lanes):
    y = np.zeros((n, 2 * n, lanes))
    p = np.zeros((n, 2 * n, lanes))
    for i in range(n):
        y[i, i, :] = 1.0
        p[i, n + i, :] = 1.0
    return y, p


@njit(cache=True)
def _lane_max_modulus(y, p, lane, reversible, matrix, buffers):
    """max |mu| of one lane's fundamental matrix; NaN if LAPACK fails.

    reversible: (y, p) cover half the period T of an even K(tau); with the half-period
    fundamental matrix [[A, B], [C, D]] the monodromy over [-T/2, T/2] satisfies
    (Q + Q^-1)/2 ~ blockdiag(W, W^T), W = A D^T + B C^T, so an n x n problem suffices and
    each eigenvalue lambda of W gives mu = lambda +- sqrt(lambda^2 - 1).
    """
    n = y.shape[0]
    if reversible:
        for i in range(n):
            for j in range(n):
                acc = 0.0
                for k in range(n):
                    acc += y[i, k, lane] * p[j, n + k, lane] + y[i, n + k, lane] * p[j, k, lane]
                matrix[i, j] = acc
    else:
        for i in range(n):
            for j in range(2 * n):
                matrix[i, j] = y[i, j, lane]
                matrix[n + i, j] = p[i, j, lane]
    if eigenvalues_into(matrix, buffers) != 0:
        return np.nan
    wr, wi = buffers[1], buffers[2]
    top = 0.0
    for i in range(wr.shape[0]):
        if reversible:
            lam = complex(wr[i], wi[i])
            root = np.sqrt(lam * lam - 1.0)
            top = max(top, abs(lam + root), abs(lam - root))
        else:
            top = max(top, math.hypot(wr[i], wi[i]))
    return top


@njit(cache=True)
def _lanes(s2, phi, start, stop):
    """One block of points in SIMD lanes; unused lanes carry s = Phi = 0 and are ignored."""
    lanes_s2 = np.zeros(LANES)
    lanes_phi = np.zeros(LANES)
    lanes_s2[: stop - start] = s2[start:stop]
    lanes_phi[: stop - start] = phi[start:stop]
    return lanes_s2, lanes_phi


@njit(cache=True, nogil=True)
def _batch(strain, kick_weights, c0, c1, c2, drifts, s2, phi, reversible):
    n = strain.shape[0]
    count = s2.shape[0]
    result = np.empty(count)
    size = n if reversible else 2 * n
    buffers = workspace(size)
    matrix = np.empty((size, size))
    for start in range(0, count, LANES):
        stop = min(start + LANES, count)
        lanes_s2, lanes_phi = _lanes(s2, phi, start, stop)
        y, p = _identity_block(n, LANES)
        propagate_block(strain, kick_weights, c0, c1, c2, drifts, lanes_s2, lanes_phi, y, p)
        for lane in range(stop - start):
            result[start + lane] = _lane_max_modulus(y, p, lane, reversible, matrix, buffers)
    return result


@njit(cache=True, nogil=True)
def _batch_damped(strain, kick_weights, c0, c1, c2, drift_integral, drift_decay, s2, phi):
    n = strain.shape[0]
    count = s2.shape[0]
    result = np.empty(count)
    buffers = workspace(2 * n)
    matrix = np.empty((2 * n, 2 * n))
    for start in range(0, count, LANES):
        stop = min(start + LANES, count)
        lanes_s2, lanes_phi = _lanes(s2, phi, start, stop)
        y, p = _identity_block(n, LANES)
        propagate_block_damped(
            strain, kick_weights, c0, c1, c2, drift_integral, drift_decay, lanes_s2, lanes_phi, y, p
        )
        for lane in range(stop - start):
            result[start + lane] = _lane_max_modulus(y, p, lane, False, matrix, buffers)
    return result


def max_multiplier_batch(tables, s2: np.ndarray, phi: np.ndarray, reversible: bool) -> np.ndarray:
    """max |mu| over the schedule's period at each point (s2[i], phi[i]); NaN on failure.

    Each point's fundamental matrix is propagated from z(0) = I (in blocks of LANES points)
    and its multipliers are the eigenvalues of the monodromy (Eq. 42, over the stiffness's
    period T rather than 2 pi; ``TabulatedStiffness.to_flap_period`` converts).

    Parameters
    ----------
    tables : stiffness.KernelTables
        The schedule over the period T, or over its first half when ``reversible``.
    s2, phi : ndarray (points,)
        s^2 and Phi (rad) of each point.
    reversible : bool
        K(tau) is even and ``tables`` cover half the period: the monodromy over T follows
        from the half-period fundamental matrix through an n x n eigenproblem,
        mu = lambda +- sqrt(lambda^2 - 1) (docs/derivations/model.md, 4).

    Returns
    -------
    ndarray (points,)
        max|mu| over T, NaN where LAPACK failed.

    Raises
    ------
    ValueError
        A damped schedule asked to be reversible.
    """
    t = tables
    if t.damped:
        if reversible:
            raise ValueError("a damped system is not time-reversible")
        return _batch_damped(
            t.strain, t.kick_weights, t.c0, t.c1, t.c2, t.drift_integral, t.drift_decay, s2, phi
        )
    return _batch(t.strain, t.kick_weights, t.c0, t.c1, t.c2, t.drifts, s2, phi, reversible)


@njit(cache=True, nogil=True)
def propagate_single(
    strain, kick_weights, c0, c1, c2, drifts, drift_integral, drift_decay, damped, s2, phi, y, p
):
    """The same schedule for one point with (n, 2n) matrices, the products done by BLAS.

    One point has no lanes to fill, and at n >= 20 the lane kernel's scalar loops were
    ~20 times slower than dgemm (20+16 modes, Theta = 120: 7 s against 0.4 s).

    Parameters
    ----------
    strain, kick_weights, c0, c1, c2, drifts
        As for :func:`propagate_block`.
    drift_integral, drift_decay : ndarray (kicks - 1, n, n)
        As for :func:`propagate_block_damped`; read only when ``damped``.
    damped : bool
        Drift with the damping matrix's exact flow instead of y += drifts[k] p.
    s2, phi : float
        s^2 and Phi (rad) of the point.
    y, p : ndarray (n, 2n)
        Positions and velocities of the 2n solutions, overwritten.
    """
    last = kick_weights.shape[0] - 1
    for k in range(last + 1):
        stiff = kick_weights[k] * s2 * strain + c0[k] + phi * (c1[k] + phi * c2[k])
        p -= np.dot(stiff, y)
        if k == last:
            break
        if damped:
            y += np.dot(drift_integral[k], p)
            p[:] = np.dot(drift_decay[k], p)
        else:
            y += drifts[k] * p


def fundamental_matrix(pieces, s2: float, phi: float) -> np.ndarray:
    """Fundamental matrix of one point over a schedule, state z = (y, y*), z(0) = I.

    Parameters
    ----------
    pieces : iterable of stiffness.KernelTables
        Consecutive pieces of one schedule (one whole schedule, or
        ``TabulatedStiffness.table_pieces`` when its tables are too large to hold).
    s2 : float
        s^2 = (omega_w1/omega)^2.
    phi : float
        Phi, rad.

    Returns
    -------
    ndarray (2n, 2n)
        z at the end of the schedule. Over a whole period T of K(tau) this is the period
        map in mass-normalised coordinates, whose 2 pi / T-th power is the monodromy of
        Eq. (42) (``floquet.floquet``).
    """
    y = p = None
    for t in pieces:
        if y is None:
            n = t.strain.shape[0]
            y = np.ascontiguousarray(np.eye(n, 2 * n))
            p = np.ascontiguousarray(np.eye(n, 2 * n, n))
        propagate_single(
            t.strain,
            t.kick_weights,
            t.c0,
            t.c1,
            t.c2,
            t.drifts,
            np.ascontiguousarray(t.drift_integral),
            np.ascontiguousarray(t.drift_decay),
            bool(t.damped),
            float(s2),
            float(phi),
            y,
            p,
        )
    return np.concatenate([y, p])


@njit(cache=True, nogil=True)
def _propagate_lanes(strain, kick_weights, c0, c1, c2, drifts, s2, phi, y, p):
    """One piece of a schedule for blocks of lanes: s2, phi (blocks, LANES); y, p (blocks, ...)."""
    for block in range(y.shape[0]):
        propagate_block(
            strain, kick_weights, c0, c1, c2, drifts, s2[block], phi[block], y[block], p[block]
        )


@njit(cache=True, nogil=True)
def _propagate_lanes_damped(strain, kick_weights, c0, c1, c2, integral, decay, s2, phi, y, p):
    """As _propagate_lanes with the damped drifts (a separate kernel: compiled on use only)."""
    for block in range(y.shape[0]):
        propagate_block_damped(
            strain,
            kick_weights,
            c0,
            c1,
            c2,
            integral,
            decay,
            s2[block],
            phi[block],
            y[block],
            p[block],
        )


@njit(cache=True, nogil=True)
def _blocks_max_modulus(y, p, count, reversible):
    n = y.shape[1]
    size = n if reversible else 2 * n
    buffers = workspace(size)
    matrix = np.empty((size, size))
    result = np.empty(count)
    for point in range(count):
        block, lane = divmod(point, LANES)
        result[point] = _lane_max_modulus(y[block], p[block], lane, reversible, matrix, buffers)
    return result


def max_multiplier_pieces(pieces, s2: np.ndarray, phi: np.ndarray, reversible: bool) -> np.ndarray:
    """As :func:`max_multiplier_batch`, the schedule given as consecutive pieces.

    For schedules whose tables are too large to hold at once (``table_pieces``): the
    states of all the points, (n, 2n) each, are kept instead, so callers pass few points.

    Parameters
    ----------
    pieces : iterable of stiffness.KernelTables
        Consecutive pieces of the schedule over T (or its first half when ``reversible``).
    s2, phi : ndarray (points,)
        s^2 and Phi (rad) of each point.
    reversible : bool
        As for :func:`max_multiplier_batch`.

    Returns
    -------
    ndarray (points,)
        max|mu| over T, NaN where LAPACK failed.

    Raises
    ------
    ValueError
        A damped schedule asked to be reversible.
    """
    count = s2.shape[0]
    blocks = -(-count // LANES)
    lanes_s2, lanes_phi = np.zeros(blocks * LANES), np.zeros(blocks * LANES)
    lanes_s2[:count], lanes_phi[:count] = s2, phi
    lanes_s2, lanes_phi = lanes_s2.reshape(blocks, LANES), lanes_phi.reshape(blocks, LANES)
    y = p = None
    for t in pieces:
        if y is None:
            n = t.strain.shape[0]
            y, p = np.zeros((blocks, n, 2 * n, LANES)), np.zeros((blocks, n, 2 * n, LANES))
            for i in range(n):
                y[:, i, i, :] = 1.0
                p[:, i, n + i, :] = 1.0
        if t.damped:
            if reversible:
                raise ValueError("a damped system is not time-reversible")
            arguments = (t.drift_integral, t.drift_decay)
            _propagate_lanes_damped(
                t.strain, t.kick_weights, t.c0, t.c1, t.c2, *arguments, lanes_s2, lanes_phi, y, p
            )
        else:
            _propagate_lanes(
                t.strain, t.kick_weights, t.c0, t.c1, t.c2, t.drifts, lanes_s2, lanes_phi, y, p
            )
    return _blocks_max_modulus(y, p, count, reversible)
