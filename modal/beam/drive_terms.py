"""K(tau) as a few fixed matrices times scalar trigonometric series: the drive's terms.

Any tabulated stiffness (modal.solvers.stiffness.TabulatedStiffness) has K(tau) = s^2 S + C0(tau) +
Phi C1(tau) + Phi^2 C2(tau). Each C_p, sampled at equispaced times over the period T,
is a (samples x n^2) matrix whose singular value decomposition separates time from space:

    C_p(tau) = sum_r g_r(tau) M_r   (to the cut SVD_TOLERANCE of the largest term)

with symmetric M_r and scalar g_r(tau) = sum_m ghat_rm e^(2 pi i m tau / T), whose Fourier
coefficients are those of the samples (the kinematics are trigonometric polynomials of
limited bandwidth). Eq. (36) has six time functions, the chain's frame-rate form nine;
both collapse to five here (the baseline at Theta = 120 deg). The Floquet method of
modal.solvers.adiabatic works on this form: the mean of K per point, and the zero-mean rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SAMPLES = 256  # per period: 128 harmonics, far beyond any drive's bandwidth
# relative to the largest term at Phi = pi: Eq. (36)'s smallest genuine term is 5e-5 of it and
# its round-off 4e-16; a chain identified from mj_inverse carries difference noise of 1e-13 to
# 4e-9 (an exact zero at Theta = 0 identified as 3.6e-9 in the reduced basis of mjcf.linear.reduced
# at N = 40), at or below its 1e-8 identification error, so nothing resolved is cut
SVD_TOLERANCE = 1e-8
RECONSTRUCTION = 1e-7  # the decomposition must give back the tables to this (relative)
HARMONIC_CUT = (
    1e-12  # relative Fourier coefficient kept (the chain's spectra have a 1e-13 noise floor)
)


@dataclass(frozen=True)
class DriveTerms:
    """B(tau) = sum_r Phi^power_r g_r(tau) M_r, and the strain S (module docstring).

    Attributes
    ----------
    period : float
        T of K(tau), pi or 2 pi.
    strain : ndarray (n, n)
        S, the term multiplied by s^2.
    matrices : ndarray (R, n, n)
        The symmetric M_r.
    power : ndarray (R,)
        The power of Phi of each term (0, 1 or 2).
    fourier : ndarray (R, H + 1) complex
        ghat_rm for m = 0..H: g_r(tau) = Re ghat_r0 + 2 Re sum_m>=1 ghat_rm e^(2 pi i m tau / T).
    """

    period: float
    strain: np.ndarray
    matrices: np.ndarray
    power: np.ndarray
    fourier: np.ndarray

    @property
    def harmonics(self) -> int:
        """H, the highest harmonic (of 2 pi / T) with a coefficient above round-off."""
        return self.fourier.shape[1] - 1

    @property
    def mean(self) -> np.ndarray:
        """The mean of each g_r over the period, (R,)."""
        return self.fourier[:, 0].real

    def functions(self, tau) -> np.ndarray:
        """g_r(tau) - mean, the zero-mean time functions, shape (len(tau), R)."""
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        m = np.arange(1, self.harmonics + 1)
        phase = np.exp(2j * math.pi / self.period * np.multiply.outer(m, tau))  # (H, len)
        return (2.0 * np.real(self.fourier[:, 1:] @ phase)).T

    def weights(self, flap_stroke: float) -> np.ndarray:
        """Phi^power_r of each term at Phi (radians)."""
        return flap_stroke**self.power

    def largest_functions(self) -> np.ndarray:
        """max over the period of |g_r(tau) - mean|, (R,)."""
        tau = self.period * np.arange(4 * SAMPLES) / (4 * SAMPLES)
        return np.abs(self.functions(tau)).max(axis=0)


def drive_terms(stiffness) -> DriveTerms:
    """Decompose a tabulated stiffness's C0, C1, C2 (module docstring).

    Parameters
    ----------
    stiffness : modal.solvers.stiffness.TabulatedStiffness

    Returns
    -------
    DriveTerms

    Raises
    ------
    RuntimeError
        If the decomposition does not reproduce the tables (a kinematics beyond SAMPLES/2
        harmonics): a bug, not bad input, since the input ranges keep far below it.
    """
    period = stiffness.period
    tau = period * np.arange(SAMPLES) / SAMPLES
    size = stiffness.size
    functions, matrices, powers = [], [], []
    decompositions = [
        np.linalg.svd(table.reshape(SAMPLES, -1), full_matrices=False)
        for table in stiffness.coefficient_terms(tau)
    ]
    scale = max(
        singular[0] * math.pi**power for power, (_, singular, _) in enumerate(decompositions)
    )
    for power, (left, singular, right) in enumerate(decompositions):
        for r in range(int(np.sum(singular * math.pi**power > SVD_TOLERANCE * scale))):
            matrix = right[r].reshape(size, size)
            matrices.append(0.5 * (matrix + matrix.T))
            functions.append(left[:, r] * singular[r])
            powers.append(power)
    spectrum = np.fft.rfft(np.array(functions), axis=1) / SAMPLES
    largest = np.abs(spectrum).max(axis=0)
    top = int(np.flatnonzero(largest > HARMONIC_CUT * largest.max()).max()) if largest.size else 0
    terms = DriveTerms(
        period,
        np.asarray(stiffness.strain),
        np.array(matrices),
        np.array(powers, dtype=float),
        spectrum[:, : max(top, 1) + 1],
    )
    _check(stiffness, terms)
    return terms


def _check(stiffness, terms: DriveTerms) -> None:
    probe = np.random.default_rng(0).uniform(0.0, terms.period, 7)
    tables = stiffness.coefficient_terms(probe)
    functions = terms.functions(probe) + terms.mean
    # the scale of the cut: every term at its largest, Phi = pi
    scale = sum(float(np.abs(table).max()) * math.pi**power for power, table in enumerate(tables))
    for phi in (0.3, 3.0):
        exact = tables[0] + phi * tables[1] + phi**2 * tables[2]
        rebuilt = np.einsum("r,tr,rij->tij", terms.weights(phi), functions, terms.matrices)
        if np.abs(exact - rebuilt).max() > RECONSTRUCTION * scale:
            raise RuntimeError(
                "the drive terms do not reproduce K(tau): more harmonics than "
                f"{SAMPLES // 2} in the kinematics?"
            )
