"""Structural damping models for the modal equations.

* ``ModalDamping(zeta)``: the paper's 2 zeta I on q* after the inverse mass matrix (its
  "Damped Stability" section), i.e. mass-proportional damping C = 2 zeta omega M.
* ``MatrixDamping(matrix)``: any symmetric positive semi-definite matrix C-hat in the
  mass-level form M q** + C-hat q* + S(tau) q = 0 (Eq. 30 with damping), nondimensional
  like the modal matrices (divided by m_0 R^3 omega). This is the form into which
  MuJoCo joint damping is exported (SPEC 2.5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError


@dataclass(frozen=True)
class ModalDamping:
    zeta: float = 0.0

    def __post_init__(self):
        if not (isinstance(self.zeta, (int, float)) and math.isfinite(self.zeta) and 0.0 <= self.zeta < 1.0):
            raise ParameterError("damping.zeta", self.zeta, "must be a finite number in [0, 1)")

    def describe(self):
        return {"model": "modal", "zeta": float(self.zeta)}


@dataclass(frozen=True)
class MatrixDamping:
    matrix: tuple[tuple[float, ...], ...]

    def __post_init__(self):
        try:
            array = np.asarray(self.matrix, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError("damping.matrix", self.matrix, "must be a square matrix of numbers") from None
        if array.ndim != 2 or array.shape[0] != array.shape[1] or array.shape[0] == 0:
            raise ParameterError("damping.matrix", self.matrix, "must be a non-empty square matrix")
        if not np.all(np.isfinite(array)):
            raise ParameterError("damping.matrix", self.matrix, "entries must be finite")
        if not np.allclose(array, array.T, rtol=1e-10, atol=1e-14 * max(1.0, np.abs(array).max())):
            raise ParameterError("damping.matrix", self.matrix, "must be symmetric")
        if np.linalg.eigvalsh(array).min() < -1e-12 * max(1.0, np.abs(array).max()):
            raise ParameterError("damping.matrix", self.matrix, "must be positive semi-definite (no negative damping)")

    def as_array(self) -> np.ndarray:
        return np.asarray(self.matrix, dtype=float)

    def describe(self):
        return {"model": "matrix", "matrix": [list(row) for row in self.matrix]}


Damping = ModalDamping | MatrixDamping
UNDAMPED = ModalDamping(0.0)
