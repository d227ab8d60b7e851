"""Per-point set-up of the adiabatic-elimination method (modal.solvers.adiabatic), batched in numpy.

For a chunk of points, in the eigenbasis of the mean stiffness Kbar = V diag(lam) V^T:

* the retained modes lam <= omega_e^2 (r) and the eliminated ones (f);
* the projected terms W_a = w_a V^T M_a V (w_a = Phi^power_a);
* the refusal test: every eliminated mode stiff against the drive,
  lam_f >= kappa sum_a max_tau|g_a| sum_j |W_a,fj|, else the point needs more steps;
* the elimination term E(tau) = B_rf (Lam_f + B_ff)^-1 B_fr at the Q sample times, fitted by a
  trigonometric series (its coefficients enter with a minus sign: K_eff = B_rr - E);
* the exact flows (c, s, l) of x** + lam x = 0 over each distinct drift length.

Numpy's batched linear algebra does this as fast as a compiled loop at every size here and
costs no compilation: the compiled kernels (modal.solvers.adiabatic_kernels) only propagate.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

REFUSED = -1  # a size meaning: an eliminated mode is too soft for the drive


class PointSetup(NamedTuple):
    """The set-up of a chunk of P points (module docstring).

    Attributes
    ----------
    coefficients : ndarray (P, R + B, n, n)
        W_a on the retained block, then minus E's fit coefficients; valid in
        [:terms, :size, :size].
    lam : ndarray (P, n)
        Eigenvalues of Kbar, ascending.
    flows : ndarray (P, U, 3, n)
        (c, s, l) per drift length and mode.
    sizes : ndarray (P,) of int
        n_r, or REFUSED.
    terms : ndarray (P,) of int
        Coefficient terms in use: R, or R + B with eliminated modes.
    """

    coefficients: np.ndarray
    lam: np.ndarray
    flows: np.ndarray
    sizes: np.ndarray
    terms: np.ndarray


def exact_flows(lam: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """(c, s, l) of x** + lam x = 0 over each length: x <- c x + s p, p <- l x + c p.

    Parameters
    ----------
    lam : ndarray (P, n)
        Squared frequencies, any sign (lam < 0: centrifugal softening beyond the spring).
    lengths : ndarray (U,)
        Drift durations.

    Returns
    -------
    ndarray (P, U, 3, n)
    """
    length = lengths[None, :, None]
    z = lam[:, None, :] * length**2
    root = np.sqrt(np.abs(z))
    unstable_root = np.where(z < 0, root, 0.0)  # cosh of a stiff mode's root would overflow
    with np.errstate(invalid="ignore", divide="ignore"):
        c = np.where(z > 0, np.cos(root), np.cosh(unstable_root))
        sx = np.where(z > 0, np.sin(root), np.sinh(unstable_root)) / root
    small = np.abs(z) < 1e-2  # series of cos(sqrt z), sin(sqrt z)/sqrt z: no cancellation
    if small.any():
        zs = z[small]
        term_c, term_s = np.ones_like(zs), np.ones_like(zs)
        series_c, series_s = term_c.copy(), term_s.copy()
        for k in range(1, 9):
            term_c = term_c * (-zs) / ((2 * k - 1) * (2 * k))
            term_s = term_s * (-zs) / ((2 * k) * (2 * k + 1))
            series_c += term_c
            series_s += term_s
        c[small], sx[small] = series_c, series_s
    s = length * sx
    return np.stack([c, s, -lam[:, None, :] * s], axis=2)


def setup_points(terms, largest, kappa, samples, fit, phi, s2, omega_e, lengths) -> PointSetup:
    """The set-up of every point of a chunk (module docstring).

    Parameters
    ----------
    terms : modal.beam.drive_terms.DriveTerms
    largest : ndarray (R,)
        max over the period of |g_a - mean|.
    kappa : float
        Stiffness margin of an eliminated mode against the drive.
    samples : ndarray (Q, R)
        The zero-mean g_a at the elimination's sample times.
    fit : ndarray (B, Q)
        Rows of the trigonometric fit of E to its samples.
    phi, s2 : ndarray (P,)
        Phi (rad) and s^2 per point.
    omega_e : float
        The cutoff.
    lengths : ndarray (U,)
        The distinct drift lengths.

    Returns
    -------
    PointSetup
    """
    matrices, count = terms.matrices, terms.matrices.shape[0]
    weights = phi[:, None] ** terms.power[None, :]  # (P, R)
    n = matrices.shape[1]
    kbar = s2[:, None, None] * terms.strain
    kbar += ((weights * terms.mean) @ matrices.reshape(count, -1)).reshape(-1, n, n)
    lam, vectors = np.linalg.eigh(kbar)
    sizes = np.sum(lam <= omega_e**2, axis=1)
    projected = np.swapaxes(vectors, 1, 2)[:, None] @ matrices[None] @ vectors[:, None]
    projected *= weights[:, :, None, None]  # W_a, (P, R, n, n)
    points = lam.shape[0]
    coefficients = np.zeros((points, count + fit.shape[0], n, n))
    coefficients[:, :count] = projected
    term_counts = np.full(points, count)
    for nr in np.unique(sizes):
        group = np.flatnonzero(sizes == nr)
        if nr < n:
            _eliminate(
                projected[group],
                lam[group],
                int(nr),
                largest,
                kappa,
                samples,
                fit,
                coefficients,
                group,
                sizes,
            )
            term_counts[group] = count + fit.shape[0]
    return PointSetup(coefficients, lam, exact_flows(lam, lengths), sizes, term_counts)


def softest_refused(terms, largest, kappa, phi, s2) -> np.ndarray:
    """Per point: the largest eigenvalue of Kbar among the modes too soft to be eliminated.

    A mode f may be eliminated only if lam_f >= kappa sum_a max_tau|g_a| sum_j |W_a,fj|
    (the refusal test of :func:`setup_points`, which depends on the point, not on the step
    count). Every mode failing it must be retained, so a cutoff omega_e with omega_e^2 at or
    above the returned value refuses nothing, and a lower one refuses the point.

    Parameters
    ----------
    terms, largest, kappa, phi, s2
        As for :func:`setup_points`.

    Returns
    -------
    ndarray (P,)
        max lam_f over the failing modes; -inf where every mode passes.
    """
    matrices, count = terms.matrices, terms.matrices.shape[0]
    weights = phi[:, None] ** terms.power[None, :]
    n = matrices.shape[1]
    kbar = s2[:, None, None] * terms.strain
    kbar += ((weights * terms.mean) @ matrices.reshape(count, -1)).reshape(-1, n, n)
    lam, vectors = np.linalg.eigh(kbar)
    projected = np.swapaxes(vectors, 1, 2)[:, None] @ matrices[None] @ vectors[:, None]
    projected *= weights[:, :, None, None]
    points = lam.shape[0]
    drive = (largest @ np.abs(projected).reshape(points, count, -1)).reshape(points, n, n)
    failing = lam < kappa * drive.sum(axis=2)
    return np.where(failing, lam, -np.inf).max(axis=1)


def _eliminate(projected, lam, nr, largest, kappa, samples, fit, coefficients, group, sizes):
    """Refusal test and E's fit coefficients for points of one retained size (in place)."""
    points, count, n, _ = projected.shape
    drive = (largest @ np.abs(projected[:, :, nr:, :]).reshape(points, count, -1)).reshape(
        points, n - nr, n
    )
    refused = np.any(lam[:, nr:] < kappa * drive.sum(axis=2), axis=1)
    sizes[group[refused]] = REFUSED
    if nr == 0:  # every mode eliminated: no retained block to correct
        return
    # B(tau_q) at the sample times, (G, Q, n, n): B_rf and Lam_f + B_ff from its blocks
    sampled = (samples @ projected.reshape(points, count, -1)).reshape(points, -1, n, n)
    coupling = sampled[:, :, :nr, nr:]
    fast_block = sampled[:, :, nr:, nr:] + lam[:, None, nr:, None] * np.eye(n - nr)
    ok = ~refused
    if not ok.any():
        return
    solved = np.linalg.solve(fast_block[ok], np.swapaxes(coupling[ok], 2, 3))
    elimination = coupling[ok] @ solved  # (G, Q, nr, nr)
    elimination = 0.5 * (elimination + np.swapaxes(elimination, 2, 3))
    kept = elimination.shape[0]
    fitted = -(fit @ elimination.reshape(kept, fit.shape[1], -1)).reshape(kept, -1, nr, nr)
    coefficients[group[ok], count:, :nr, :nr] = fitted
