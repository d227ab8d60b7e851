"""Assumed modes on xi in [0, 1]: clamped-free uniform-beam bending and shaft torsion.

Bending (Eq. 17, docs/derivations/model.md section 2):
chi_w,j = cosh x - cos x - sigma_j (sinh x - sin x), x = beta_j xi, with
1 + cos(beta) cosh(beta) = 0 (beta_1 = 1.87510, beta_2 = 4.69409, ...). The naive form
subtracts numbers of size e^beta and loses all digits past about the 6th mode, so the
hyperbolic part is evaluated as e^(x-beta) and e^(-x) terms that never exceed O(1).
The shapes are normalised to integral chi^2 dxi = 1 (tip value 2 (-1)^(j+1)).

Torsion: chi_gamma,i = sqrt(2) sin((2i - 1) pi xi / 2), also of unit mean square.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from scipy.optimize import brentq


@cache
def cantilever_root(j: int) -> float:
    """beta_j R: the j-th root of 1 + cos(beta) cosh(beta) = 0, one in each ((j-1) pi, j pi).

    Solved as cos(beta) + 1/cosh(beta) = 0, which has no overflow for large beta.

    Parameters
    ----------
    j : int
        Mode number, >= 1.

    Returns
    -------
    float
        beta_j (beta_1 = 1.87510, beta_2 = 4.69409, ...), to ~1e-15.

    Raises
    ------
    ValueError
        If j < 1.
    """
    if j < 1:
        raise ValueError(f"mode number j = {j}: must be >= 1")

    def equation(b):
        return math.cos(b) + 2.0 * math.exp(-b) / (1.0 + math.exp(-2.0 * b))

    return brentq(equation, (j - 1) * math.pi + 1e-9, j * math.pi, xtol=1e-15, rtol=1e-15)


def _sigma(beta: float) -> float:
    """(cosh b + cos b)/(sinh b + sin b), with numerator and denominator divided by e^b/2."""
    eb = math.exp(-beta)
    return (1.0 + 2.0 * math.cos(beta) * eb + eb * eb) / (1.0 - eb * eb + 2.0 * math.sin(beta) * eb)


def bending_mode(j: int, xi, derivative: int = 0) -> np.ndarray:
    """d^n chi_w,j / d xi^n for n = derivative in 0..3, stable for any j (Eq. 17).

    Parameters
    ----------
    j : int
        Mode number, >= 1.
    xi : float or array_like
        Spanwise stations x/R in [0, 1].
    derivative : int, optional
        n in 0..3, derivatives with respect to xi (default 0: the shape).

    Returns
    -------
    ndarray
        Of the shape of ``xi``; the shape has unit mean square on [0, 1].

    Raises
    ------
    ValueError
        If ``derivative`` is not 0..3 or j < 1.
    """
    beta = cantilever_root(j)
    sigma = _sigma(beta)
    x = beta * np.asarray(xi, dtype=float)
    eb = math.exp(-beta)
    # cosh x - sigma sinh x = grow + decay; sinh x - sigma cosh x = grow - decay, where
    # grow = e^x (1 - sigma)/2 written with e^(x - beta) so that it stays O(1).
    one_minus_sigma_scaled = (math.sin(beta) - math.cos(beta) - eb) / (
        1.0 - eb * eb + 2.0 * math.sin(beta) * eb
    )
    grow = np.exp(x - beta) * one_minus_sigma_scaled
    decay = 0.5 * np.exp(-x) * (1.0 + sigma)
    trig = {
        0: -np.cos(x) + sigma * np.sin(x),
        1: np.sin(x) + sigma * np.cos(x),
        2: np.cos(x) - sigma * np.sin(x),
        3: -np.sin(x) - sigma * np.cos(x),
    }
    if derivative not in trig:
        raise ValueError(f"derivative = {derivative}: must be 0, 1, 2 or 3")
    hyperbolic = grow + decay if derivative % 2 == 0 else grow - decay
    return beta**derivative * (hyperbolic + trig[derivative])


def torsion_mode(i: int, xi, derivative: int = 0) -> np.ndarray:
    """d^n chi_gamma,i / d xi^n for the clamped-free shaft mode sqrt(2) sin(k xi) (Eq. 18).

    k = (2i - 1) pi / 2.

    Parameters
    ----------
    i : int
        Mode number, >= 1.
    xi : float or array_like
        Spanwise stations x/R in [0, 1].
    derivative : int, optional
        n >= 0, derivatives with respect to xi (default 0).

    Returns
    -------
    ndarray
        Of the shape of ``xi``.

    Raises
    ------
    ValueError
        If i < 1.
    """
    if i < 1:
        raise ValueError(f"mode number i = {i}: must be >= 1")
    k = (2 * i - 1) * math.pi / 2.0
    arg = k * np.asarray(xi, dtype=float) + derivative * math.pi / 2.0
    return math.sqrt(2.0) * k**derivative * np.sin(arg)


def bending_modes(count: int, xi, derivative: int = 0) -> np.ndarray:
    """Array (count, len(xi)) of bending mode derivatives, modes 1..count by row.

    Parameters
    ----------
    count : int
        N_w, >= 0 (0 gives an empty (0, len(xi)) array).
    xi : float or array_like
        Spanwise stations x/R in [0, 1].
    derivative : int, optional
        Order 0..3 (see :func:`bending_mode`).

    Returns
    -------
    ndarray, shape (count, xi.size)
    """
    return np.array([bending_mode(j, xi, derivative) for j in range(1, count + 1)]).reshape(
        count, np.size(xi)
    )


def torsion_modes(count: int, xi, derivative: int = 0) -> np.ndarray:
    """Array (count, len(xi)) of torsion mode derivatives, modes 1..count by row.

    Parameters
    ----------
    count : int
        N_gamma, >= 0 (0 gives an empty (0, len(xi)) array).
    xi : float or array_like
        Spanwise stations x/R in [0, 1].
    derivative : int, optional
        Order >= 0 (see :func:`torsion_mode`).

    Returns
    -------
    ndarray, shape (count, xi.size)
    """
    return np.array([torsion_mode(i, xi, derivative) for i in range(1, count + 1)]).reshape(
        count, np.size(xi)
    )
