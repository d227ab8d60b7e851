"""Joint damping of the chain and its modal equivalent (docs/derivations/model.md, section 5).

MuJoCo joint damping is set proportional to joint stiffness, c_j = beta k_j. The joint
springs converge to the beam's strain energy (tested: second-order frequencies), so the
joint dampers converge to beta times the strain stiffness: in Eq. (30)'s mass-level form,
C-hat = beta omega s^2 S_omega (omega = 1 here). That matrix is exported as MatrixDamping so
that both sides use the same, stiffness-proportional model; the paper's 2 zeta I is
mass-proportional and is not what joint damping produces, so a wing whose definition
carries damping is refused by the chain (:func:`require_undamped`) rather than silently
simulated undamped.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from flapwing.modal.beam.matrices import modal_system
from flapwing.modal.definition import quantities as qty
from flapwing.modal.definition.damping import MatrixDamping, ModalDamping
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.wing import WingDefinition


def damping_ratio_to_beta(zeta: float, ratio: float) -> float:
    """beta giving damping ratio zeta to the first bending mode: zeta = beta omega_w1 / 2.

    Parameters
    ----------
    zeta : float
        zeta_w1, in [0, 1).
    ratio : float
        s = omega_w1/omega > 0 (omega = 1, so omega_w1 = s).

    Returns
    -------
    float
        beta = 2 zeta / s, in units of time (c_j = beta k_j).
    """
    return (
        2.0 * qty.JOINT_DAMPING(zeta, "joint damping") / qty.CHAIN_FREQUENCY_RATIO(ratio, "ratio")
    )


JOINT_DAMPING_INSTEAD = (
    "the MuJoCo chain has stiffness-proportional joint damping only; remove [damping] from the "
    "wing and give the joint damping ratio instead (--joint-damping ZETA_W1)"
)
UNDAMPED_ONLY = (
    "the chain's frame-rate identification (chain diagrams) is undamped; remove [damping] "
    "from the wing"
)


def require_undamped(wing: WingDefinition, remedy: str = JOINT_DAMPING_INSTEAD) -> None:
    """Refuse a wing whose definition carries damping: the chain has joint damping only.

    Parameters
    ----------
    wing : WingDefinition
    remedy : str, optional
        The allowed-range part of the message: what to do instead.

    Raises
    ------
    ParameterError
        If ``wing.damping`` is a non-zero ``ModalDamping`` or ``MatrixDamping``.
    """
    damping = wing.damping
    if isinstance(damping, ModalDamping) and damping.zeta == 0.0:
        return
    if isinstance(damping, MatrixDamping) and not np.any(damping.as_array()):
        return
    raise ParameterError("wing damping", damping.describe(), remedy)


def equivalent_modal_damping(wing: WingDefinition, ratio: float, beta: float) -> MatrixDamping:
    """The modal equivalent C-hat = beta s^2 S_omega of the chain's joint damping.

    Parameters
    ----------
    wing : WingDefinition
        The modal wing; its own damping is ignored, its mode counts set the size.
    ratio : float
        s = omega_w1/omega.
    beta : float
        The joint damping factor c_j = beta k_j (:func:`damping_ratio_to_beta`).

    Returns
    -------
    MatrixDamping
        (N_gamma + N_w) square, symmetrised, for ``replace(wing, damping=...)``.
    """
    system = modal_system(
        replace(wing, damping=MatrixDamping(((0.0,) * wing.mode_count,) * wing.mode_count))
    )
    matrix = beta * ratio**2 * system.strain
    return MatrixDamping(tuple(tuple(float(v) for v in row) for row in 0.5 * (matrix + matrix.T)))
