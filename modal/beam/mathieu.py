"""Mathieu characteristic values and the single-mode Strutt transform (Eqs. 37-40).

y** + (a - 2 q cos 2 tau) y = 0 has pi- or 2 pi-periodic solutions exactly when a is a
characteristic value a_n(q) (even, ce_n) or b_n(q) (odd, se_n). They are computed here as
eigenvalues of the symmetric tridiagonal (Hill) matrices of the Fourier recurrences
(Abramowitz & Stegun 20.2.3-20.2.4), not with scipy.special.mathieu_a/b, which are wrong
for large q (scipy GitHub #4479). The tests check them against the Floquet solver.

For q >= 0: a_0 < b_1 < a_1 < b_2 < a_2 < ...; the equation is unstable for a < a_0 and
for a between b_n and a_n (n >= 1); for q < 0 the same holds with |q|.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import eigvalsh_tridiagonal

from ..definition.damping import UNDAMPED
from ..definition.errors import ParameterError
from ..definition.wing import WingDefinition
from .matrices import modal_matrices


def _truncation(order: int, q: float) -> int:
    # Fourier coefficients decay once k^2 >> 2|q|; 30 extra terms keep 1e-15 for any q used.
    return order + 30 + int(4.0 * math.sqrt(abs(q)))


def characteristic_values(q: float, order: int) -> tuple[np.ndarray, np.ndarray]:
    """(a_0..a_order, b_0..b_order) at q; b_0 is NaN (there is no se_0).

    Eigenvalues of the Hill matrices (Abramowitz & Stegun 20.2.3-20.2.4, docs/derivations/model.md
    section 3), truncated far enough for ~1e-15 at any q.

    Parameters
    ----------
    q : float
        The Mathieu parameter, any finite value (q < 0 is allowed).
    order : int
        The highest index n, >= 0.

    Returns
    -------
    a, b : ndarray, shape (order + 1,)
        a_n(q) (even solutions ce_n) and b_n(q) (odd se_n), b[0] = NaN.

    Raises
    ------
    ParameterError
        If q is not finite.
    """
    if not math.isfinite(q):
        raise ParameterError("q", q, "must be finite")
    size = _truncation(order, q) // 2 + 2
    k = np.arange(size)
    off = np.full(size - 1, float(q))
    # a_2r: cos 2k tau, k >= 0; symmetrised by sqrt 2 on the first coupling.
    even_cos = eigvalsh_tridiagonal((2.0 * k) ** 2, np.concatenate([[math.sqrt(2.0) * q], off[1:]]))
    # b_2r+2: sin 2k tau, k >= 1.
    even_sin = eigvalsh_tridiagonal((2.0 * (k + 1)) ** 2, off)
    # a_2r+1 and b_2r+1: cos / sin (2k+1) tau, first diagonal entry 1 + q / 1 - q.
    odd = (2.0 * k + 1.0) ** 2
    odd_cos = eigvalsh_tridiagonal(odd + np.concatenate([[q], np.zeros(size - 1)]), off)
    odd_sin = eigvalsh_tridiagonal(odd - np.concatenate([[q], np.zeros(size - 1)]), off)
    a = np.empty(order + 1)
    b = np.full(order + 1, np.nan)
    for n in range(order + 1):
        a[n] = even_cos[n // 2] if n % 2 == 0 else odd_cos[n // 2]
        if n >= 1:
            b[n] = even_sin[n // 2 - 1] if n % 2 == 0 else odd_sin[n // 2]
    return a, b


def mathieu_unstable(a: np.ndarray, q: float) -> np.ndarray:
    """Verdict for y** + (a - 2q cos 2 tau) y = 0 at one q and many a (Strutt diagram).

    Unstable for a < a_0(|q|) and for a strictly between b_n(|q|) and a_n(|q|), n >= 1.

    Parameters
    ----------
    a : array_like
        Values of the parameter a.
    q : float
        The parameter q (its sign does not matter).

    Returns
    -------
    ndarray of bool
        True where unstable, of the shape of ``a``.
    """
    a = np.asarray(a, dtype=float)
    q = abs(q)
    order = int(math.sqrt(max(float(np.max(a, initial=0.0)), 0.0) + 2.0 * q)) + 3
    a_values, b_values = characteristic_values(q, order)
    unstable = a < a_values[0]
    for n in range(1, order + 1):
        low, high = sorted((a_values[n], b_values[n]))
        unstable |= (a > low) & (a < high)
    return unstable


@dataclass(frozen=True)
class MathieuReduction:
    """One uncoupled mode of Eq. (36) at Theta = 0 as a Mathieu equation (Eqs. 37-40).

    Built by :func:`single_mode_reduction`.

    Attributes
    ----------
    family : {"bending", "torsion"}
    coefficient : float
        K, the K_phi*2 entry of the mode: P11/(4 C11) in bending (0.298334 for the
        cantilever mode), L11/(4 A11) in torsion.
    frequency_ratio2 : float
        r^2 = (omega_mode/omega_w1)^2: 1 for the first bending mode,
        (omega_gamma1/omega_w1)^2 for the first torsion mode.
    """

    family: str
    coefficient: float
    frequency_ratio2: float

    def parameters(self, flap_stroke, ratio):
        """Eqs. (39-40): a = r^2 s^2 + Phi^2 (K - 1/4)/2, q = Phi^2 (K - 1/4)/4 (Phi in rad).

        Parameters
        ----------
        flap_stroke : float or array_like
            Phi, peak to peak, in radians.
        ratio : float or array_like
            s = omega_w1/omega (broadcast against ``flap_stroke``).

        Returns
        -------
        a, q : ndarray
            The Mathieu parameters.
        """
        pumping = np.asarray(flap_stroke, dtype=float) ** 2 * (self.coefficient - 0.25)
        return self.frequency_ratio2 * np.asarray(
            ratio, dtype=float
        ) ** 2 + pumping / 2.0, pumping / 4.0

    def unstable(self, flap_strokes_deg: np.ndarray, ratios: np.ndarray) -> np.ndarray:
        """Exact verdict on the grid (ratio rows x stroke columns) from the Strutt diagram.

        Parameters
        ----------
        flap_strokes_deg : array_like
            Phi of the columns, in degrees.
        ratios : array_like
            s of the rows.

        Returns
        -------
        ndarray of bool, shape (len(ratios), len(flap_strokes_deg))
            True where unstable.
        """
        phi = np.radians(np.asarray(flap_strokes_deg, dtype=float))
        ratios = np.asarray(ratios, dtype=float)
        verdict = np.zeros((ratios.size, phi.size), dtype=bool)
        for column, stroke in enumerate(phi):
            a, q = self.parameters(stroke, ratios)
            verdict[:, column] = mathieu_unstable(a, float(q))
        return verdict

    def boundaries(self, flap_strokes_deg: np.ndarray, max_ratio: float) -> dict[str, np.ndarray]:
        """Tongue boundaries s(Phi) for a_n and b_n with s in [0, max_ratio] (NaN elsewhere).

        Parameters
        ----------
        flap_strokes_deg : array_like
            Phi, in degrees.
        max_ratio : float
            The largest s of interest; orders n up to r max_ratio + 2 are drawn.

        Returns
        -------
        dict of str to ndarray
            ``"a0"``, ``"a1"``, ``"b1"``, ...: s on each boundary a = a_n(q) or b_n(q) at
            each stroke, NaN where it falls outside [0, max_ratio].
        """
        phi = np.radians(np.asarray(flap_strokes_deg, dtype=float))
        order = int(math.sqrt(self.frequency_ratio2) * max_ratio) + 2
        curves = {f"a{n}": np.full(phi.size, np.nan) for n in range(order + 1)}
        curves.update({f"b{n}": np.full(phi.size, np.nan) for n in range(1, order + 1)})
        for column, stroke in enumerate(phi):
            a0, q = self.parameters(stroke, 0.0)
            a_values, b_values = characteristic_values(abs(float(q)), order)
            for name, value in [(f"a{n}", a_values[n]) for n in range(order + 1)] + [
                (f"b{n}", b_values[n]) for n in range(1, order + 1)
            ]:
                s2 = (value - a0) / self.frequency_ratio2
                if 0.0 <= s2 <= max_ratio**2:
                    curves[name][column] = math.sqrt(s2)
        return curves


def single_mode_reduction(wing: WingDefinition, family: str = "bending") -> MathieuReduction:
    """The first bending (Eq. 37) or first torsion mode of ``wing`` as a Mathieu equation.

    Exact for the wing's Eq. (36) at Theta = 0 when that mode is uncoupled (one mode, or
    e = e_A = 0): then theta = pi/2, phi-hat* = -sin tau, and K = a - 2q cos 2 tau.

    Parameters
    ----------
    wing : WingDefinition
        Its distributions (and, for torsion, omega_gamma1/omega_w1); its mode counts and
        damping are ignored.
    family : {"bending", "torsion"}, optional
        Which first mode (default bending).

    Returns
    -------
    MathieuReduction

    Raises
    ------
    ParameterError
        If ``family`` is neither.
    """
    if family == "bending":
        mats = modal_matrices(_one_mode(wing, 1, 0))
        return MathieuReduction("bending", float(mats.P[0, 0] / (4.0 * mats.C[0, 0])), 1.0)
    if family == "torsion":
        mats = modal_matrices(_one_mode(wing, 0, 1))
        # With one torsion mode (lambda R)^2 = D11/A11 (Eq. 34), so K_omega = r^2 exactly.
        return MathieuReduction(
            "torsion", float(mats.L[0, 0] / (4.0 * mats.A[0, 0])), wing.torsion_bending_ratio**2
        )
    raise ParameterError("family", family, "must be 'bending' or 'torsion'")


def _one_mode(wing: WingDefinition, bending: int, torsion: int) -> WingDefinition:
    return replace(wing, bending_modes=bending, torsion_modes=torsion, damping=UNDAMPED)
