"""flapwing.mjcf: the wing as a MuJoCo chain of rigid segments, and its Floquet multipliers.

Subpackages, each a layer that imports only the ones before it:

* chain: building the chain (its plates in a fluid included) and running it;
* linear: its linearised maps in vacuum, reduced modes, buckling;
* air: the chain in a fluid (docs/derivations/air_chain.md);
* diagrams: its own stability diagrams over the N ladder, adaptive meshes, in air;
* amplitude: the nonlinear chain after an instability starts.

On top, estimators (the registry of growth-rate estimators: continuous, linearized, rollout,
in vacuum or a fluid: ``chain_floquet``) and forced_rollouts (the periodic forced response in a
fluid). No rerun or matplotlib.

    >>> from flapwing.mjcf import chain_floquet
    >>> from flapwing.modal import FlightCondition, baseline
    >>> chain = chain_floquet(baseline(), FlightCondition(180.0, 0.873), segments=20)
    >>> chain.max_multiplier, chain.stable
"""

from .chain import messages

messages.install()

from .chain.model import HINGE_ORDERS, ChainLayout, ChainModel, build_chain  # noqa: E402
from .chain.motion import PrescribedMotion  # noqa: E402
from .diagrams.adaptive_mesh import AdaptiveMesh  # noqa: E402
from .diagrams.ladder import compute_chain_diagram  # noqa: E402
from .diagrams.sweep import ChainShortcuts  # noqa: E402
from .estimators import ESTIMATORS, chain_floquet  # noqa: E402
from .linear.buckling import ChainBuckling, chain_critical_load  # noqa: E402
from .linear.continuous import continuous_monodromy, identify  # noqa: E402
from .linear.reduced import ChainModes, chain_modes  # noqa: E402
from .linear.results import MujocoFloquet  # noqa: E402

__all__ = [
    "ESTIMATORS",
    "HINGE_ORDERS",
    "AdaptiveMesh",
    "ChainBuckling",
    "ChainLayout",
    "ChainModel",
    "ChainModes",
    "ChainShortcuts",
    "MujocoFloquet",
    "PrescribedMotion",
    "build_chain",
    "chain_critical_load",
    "chain_floquet",
    "chain_modes",
    "compute_chain_diagram",
    "continuous_monodromy",
    "identify",
]
