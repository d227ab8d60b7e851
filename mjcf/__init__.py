"""flapwing.mjcf: the wing as a MuJoCo chain of rigid segments, and its Floquet multipliers.

chain (the MjSpec builder and ``build_chain``), calibration (EI_0, GJ_0 from the model's
own matrices), timestep (MuJoCo's step per flight condition), motion (prescribed drive and
homogenisation), rollouts (batched rollouts with divergence detection), estimators (the
registry of growth-rate estimators: continuous, linearized, rollout), results (their
common result, ``MujocoFloquet``), continuous (the
continuous-time linearised map), stepped (MuJoCo's time-stepped map), subspace (restarted
rollouts), linear (rotating frequencies), damping (joint damping and its modal
equivalent), reduced (the chain on its lowest modes), diagram (the chain's own stability
diagrams), chain_sweep (their staged sweep and its shortcuts), adaptive_mesh and
adaptive_diagram (a diagram computed only near its boundaries), buckling (lateral buckling
of the chain), messages (MuJoCo's warnings routed into Python logging).

In a fluid (docs/derivations/air_chain.md): fluid (MuJoCo's ellipsoid model on one plate per
segment, its coefficients, the strip-theory added mass), plate_kinematics (the plates'
Jacobians and their rates), added_mass (the acceleration reaction MuJoCo leaves out),
air_stepping (time steps with the added mass solved implicitly), plate_forces (drag and lift
linearised plate by plate), air_map (the continuous-time map in air), air_reduced (diagram
columns in air), air_modes (still-air modes and the equivalent damping of the drag). No rerun
or matplotlib.

    >>> from flapwing.mjcf import chain_floquet
    >>> from flapwing.modal import FlightCondition, baseline
    >>> chain = chain_floquet(baseline(), FlightCondition(180.0, 0.873), segments=20)
    >>> chain.max_multiplier, chain.stable
"""

from . import messages

messages.install()

from .adaptive_mesh import AdaptiveMesh  # noqa: E402
from .buckling import ChainBuckling, chain_critical_load  # noqa: E402
from .chain import HINGE_ORDERS, ChainLayout, ChainModel, build_chain  # noqa: E402
from .chain_sweep import ChainShortcuts  # noqa: E402
from .continuous import continuous_monodromy, identify  # noqa: E402
from .diagram import compute_chain_diagram  # noqa: E402
from .estimators import ESTIMATORS, chain_floquet  # noqa: E402
from .motion import PrescribedMotion  # noqa: E402
from .reduced import ChainModes, chain_modes  # noqa: E402
from .results import MujocoFloquet  # noqa: E402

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
