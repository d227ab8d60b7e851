"""Joint damping of the chain and its equivalent on the modal side (SPEC 2.5).

MuJoCo joint damping is set proportional to joint stiffness, c_j = beta k_j. The joint
springs converge to the beam's strain energy (tested: second-order frequencies), so the
joint dampers converge to beta times the strain stiffness: in Eq. (30)'s mass-level form,
C-hat = beta omega s^2 S_omega (omega = 1 here). That matrix is exported as MatrixDamping so
that both sides use the same, stiffness-proportional model; the paper's 2 zeta I is
mass-proportional and is not what joint damping produces.
"""

from __future__ import annotations

from dataclasses import replace

from flapwing.modal.damping import MatrixDamping
from flapwing.modal.matrices import modal_system
from flapwing.modal.wing import WingDefinition


def damping_ratio_to_beta(zeta: float, ratio: float) -> float:
    """beta giving damping ratio zeta to the first bending mode: zeta = beta omega_w1 / 2."""
    return 2.0 * zeta / ratio


def equivalent_modal_damping(wing: WingDefinition, ratio: float, beta: float) -> MatrixDamping:
    system = modal_system(replace(wing, damping=MatrixDamping(((0.0,) * wing.mode_count,) * wing.mode_count)))
    matrix = beta * ratio**2 * system.strain
    return MatrixDamping(tuple(tuple(float(v) for v in row) for row in 0.5 * (matrix + matrix.T)))
