"""The wing's natural modes at rest in a still fluid (no flapping): frequencies and damping.

At rest every quasi-steady velocity term vanishes to first order and only the added mass is
left (docs/derivations/air.md section 3.3), so the modes solve (M + M_a) q** + C_s q* + s^2 S_omega
q = 0
(Eq. 30 at Phi = Theta = 0, with the structure's damping C_s: 2 zeta M or a damping matrix).
In the model's time unit 1/omega the eigenvalues lambda of the first-order system give the
natural frequency |lambda| f in Hz and the damping ratio -Re(lambda)/|lambda|; a mode is
"torsion" or "bending" by where its kinetic energy (with the added mass) lies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..beam.matrices import modal_system
from ..definition.damping import MatrixDamping
from ..definition.medium import Medium
from ..wingfile.physical import PhysicalWing
from .aero_matrices import aerodynamic_matrices
from .blade_element import QuasiSteadyModel


@dataclass(frozen=True)
class StillAirMode:
    """One natural mode of the wing at rest.

    Attributes
    ----------
    family : {"bending", "torsion"}
        Where most of the mode's kinetic energy is.
    frequency_hz : float
        The undamped natural frequency |lambda| / (2 pi), in Hz.
    damping_ratio : float
        -Re(lambda) / |lambda|.
    """

    family: str
    frequency_hz: float
    damping_ratio: float

    def to_dict(self) -> dict:
        """The record of ``flapwing modes --json``."""
        return {
            "family": self.family,
            "frequency_hz": self.frequency_hz,
            "damping_ratio": self.damping_ratio,
        }


def still_air_modes(
    physical: PhysicalWing, medium: Medium, model: QuasiSteadyModel = QuasiSteadyModel()
) -> list[StillAirMode]:
    """The modes of the wing at rest in the medium, lowest first (module docstring).

    Parameters
    ----------
    physical : PhysicalWing
        The wing in SI units (its modes, distributions and structural damping).
    medium : Medium
    model : QuasiSteadyModel, optional
        The load model (only its added mass acts at rest).

    Returns
    -------
    list of StillAirMode
        One per modal coordinate, by ascending frequency.
    """
    wing = physical.wing()
    system = modal_system(wing)
    mass = system.mass.copy()
    density_ratio = physical.density_ratio(medium)
    if density_ratio > 0.0:
        mass += aerodynamic_matrices(wing, model, density_ratio).added_mass
    stiffness = physical.cantilever_frequency_ratio() ** 2 * system.strain
    damping = _structural_damping(wing, system.mass)
    n = system.size
    if not np.any(damping):  # undamped: the symmetric problem, real shapes, zeta exactly 0
        squares, shapes = scipy.linalg.eigh(stiffness, mass)
        return sorted(
            (
                StillAirMode(
                    _family(shape, mass, wing.torsion_modes),
                    float(np.sqrt(max(square, 0.0)) * physical.flap_frequency_hz),
                    0.0,
                )
                for square, shape in zip(squares, shapes.T)
            ),
            key=lambda mode: mode.frequency_hz,
        )
    state = np.block(
        [
            [np.zeros((n, n)), np.eye(n)],
            [-np.linalg.solve(mass, stiffness), -np.linalg.solve(mass, damping)],
        ]
    )
    values, vectors = scipy.linalg.eig(state)
    modes = []
    for index in _one_per_mode(values):
        value, shape = values[index], vectors[:n, index]
        modulus = abs(value)
        modes.append(
            StillAirMode(
                family=_family(shape, mass, wing.torsion_modes),
                frequency_hz=float(modulus * physical.flap_frequency_hz),
                damping_ratio=float(-value.real / modulus) if modulus > 0.0 else 1.0,
            )
        )
    return sorted(modes, key=lambda mode: mode.frequency_hz)


def _structural_damping(wing, structural_mass: np.ndarray) -> np.ndarray:
    if isinstance(wing.damping, MatrixDamping):
        return wing.damping.as_array()
    return 2.0 * wing.damping.zeta * structural_mass


def _one_per_mode(values: np.ndarray) -> list[int]:
    """One eigenvalue of each conjugate pair (Im > 0); real (overdamped) roots in pairs."""
    chosen = [int(i) for i in np.flatnonzero(values.imag > 0.0)]
    real = [int(i) for i in np.flatnonzero(values.imag == 0.0)]
    real.sort(key=lambda i: values[i].real)
    # an overdamped mode has two real roots; the one nearer zero sets its slow decay
    chosen += real[len(real) // 2 :]
    return chosen


def _family(shape: np.ndarray, mass: np.ndarray, torsion_modes: int) -> str:
    """ "torsion" or "bending": the block of q = (q_gamma, q_w) with more kinetic energy."""
    g, w = slice(0, torsion_modes), slice(torsion_modes, shape.size)

    def energy(part):
        piece = shape[part]
        return float(abs(np.conj(piece) @ mass[part, part] @ piece)) if piece.size else 0.0

    return "torsion" if energy(g) > energy(w) else "bending"
