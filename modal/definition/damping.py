"""Structural damping models for the modal equations.

* ``ModalDamping(zeta)``: the paper's 2 zeta I on q* after the inverse mass matrix (its
  "Damped Stability" section), i.e. mass-proportional damping C = 2 zeta omega M.
* ``MatrixDamping(matrix)``: any symmetric positive semi-definite matrix C-hat in the
  mass-level form M q** + C-hat q* + S(tau) q = 0 (Eq. 30 with damping), nondimensional
  like the modal matrices (divided by m_0 R^3 omega). This is the form into which
  MuJoCo joint damping is exported (docs/derivations/model.md, section 5).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParameterError
from .quantities import MODAL_DAMPING

# Largest entry of a damping matrix: it refuses overflow-scale input, not physics. The
# chain's stiffness-proportional damping exported to 12 bending modes (validate's damped case)
# reaches 4.8e3, since mode k's entry grows as beta (lambda_k R)^4 s^2; 24 modes at the
# largest allowed s stay below 1e9.
MAX_ENTRY = 1e9


@dataclass(frozen=True)
class ModalDamping:
    """The paper's 2 zeta I on q* (mass-proportional damping).

    In Eq. (36) the term 2 zeta q* acts after the inverse mass matrix; dimensionally
    C = 2 zeta omega M (docs/derivations/model.md, section 2).

    Attributes
    ----------
    zeta : float
        The modal damping ratio per unit tau, in [0, 1) (default 0: undamped).

    Raises
    ------
    ParameterError
        If ``zeta`` is out of range.
    """

    zeta: float = 0.0

    def __post_init__(self):
        MODAL_DAMPING(self.zeta, "damping.zeta")

    def describe(self):
        """The JSON record ``{"model": "modal", "zeta": zeta}`` for result metadata."""
        return {"model": "modal", "zeta": float(self.zeta)}


@dataclass(frozen=True)
class MatrixDamping:
    """Any symmetric positive semi-definite C-hat (mass-level form, nondimensional).

    The damping of M q** + C-hat q* + S(tau) q = 0 (Eq. 30 with damping), in the modal
    coordinates q = (q_gamma, q_w); MuJoCo's joint damping is exported in this form
    (mjcf/chain/damping.py, docs/derivations/model.md section 5).

    Attributes
    ----------
    matrix : tuple of tuple of float
        C-hat, (N_gamma + N_w) square, over m_0 R^3 omega: symmetric (to 1e-10 relative),
        positive semi-definite, entries finite and within +-MAX_ENTRY (1e9).

    Raises
    ------
    ParameterError
        If the matrix is not square, not symmetric, indefinite or out of range. Its size is
        checked against the mode counts by ``WingDefinition``.
    """

    matrix: tuple[tuple[float, ...], ...]

    def __post_init__(self):
        try:
            array = np.asarray(self.matrix, dtype=float)
        except (TypeError, ValueError):
            raise ParameterError(
                "damping.matrix", self.matrix, "must be a square matrix of numbers"
            ) from None
        if array.ndim != 2 or array.shape[0] != array.shape[1] or array.shape[0] == 0:
            raise ParameterError("damping.matrix", self.matrix, "must be a non-empty square matrix")
        if not np.all(np.isfinite(array)) or np.abs(array).max() > MAX_ENTRY:
            raise ParameterError(
                "damping.matrix",
                self.matrix,
                f"entries must be finite and within "
                f"+-{MAX_ENTRY:g} (nondimensional, over m_0 R^3 omega)",
            )
        if not np.allclose(array, array.T, rtol=1e-10, atol=1e-14 * max(1.0, np.abs(array).max())):
            raise ParameterError("damping.matrix", self.matrix, "must be symmetric")
        if np.linalg.eigvalsh(array).min() < -1e-12 * max(1.0, np.abs(array).max()):
            raise ParameterError(
                "damping.matrix",
                self.matrix,
                "must be positive semi-definite (no negative damping)",
            )

    def as_array(self) -> np.ndarray:
        """C-hat as a float array of shape (n, n)."""
        return np.asarray(self.matrix, dtype=float)

    def describe(self):
        """The JSON record ``{"model": "matrix", "matrix": rows}`` for result metadata."""
        return {"model": "matrix", "matrix": [list(row) for row in self.matrix]}


Damping = ModalDamping | MatrixDamping
UNDAMPED = ModalDamping(0.0)
