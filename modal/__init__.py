"""flapwing.modal: the paper's assumed-modes LTP model and its Floquet analysis.

Pure numerical core (numpy, scipy, numba): no mujoco, rerun or matplotlib here. The model
and its repairs are described in docs/derivations/model.md. Subpackages, each a layer that
imports only the ones before it:

definition
    the inputs: quantities (every physical input and its range), errors, distributions,
    kinematics (Eqs. 28-29), damping, wing (``WingDefinition``, Table 2's ``baseline``),
    conditions (``FlightCondition``), medium, fliers (Table 1).
beam
    the modal equations: modes (Eqs. 17-18), quadrature, matrices (Eq. 20 repaired and
    Eq. 36), section_lag, frame_form (Eq. 36 in the feather frame's rates, Magnus), drive_terms,
    buckling, mathieu (Eqs. 37-40), mathieu_duffing (the finite-amplitude anchor).
wingfile
    wings from TOML (config) and in physical units (physical).
solvers
    the vacuum Floquet solvers: stiffness (K(tau) tabulated), splitting (SRKN), kernels,
    lapack, adiabatic and its set-up and kernels, frame_stiffness, multipliers
    (``FloquetResult``, Eq. 43), resolution, extrapolation (Richardson), reference (DOP853).
air
    the wing in air (docs/derivations/air.md): aero_coefficients, blade_element,
    aero_matrices, stiffness and floquet (Floquet with periodic mass and damping), reference,
    still_air, still_air_damping, forced_response.

On top: floquet (monodromy and multipliers, Eqs. 41-43: ``floquet``), diagram (stability
diagrams), response (tip time responses), classification (torsion, bending or coupled),
results (atomic, strict-JSON result files), provenance.

    >>> from flapwing.modal import baseline, FlightCondition, floquet
    >>> result = floquet(baseline(), FlightCondition(150.0, 0.85, 120.0))
    >>> result.max_multiplier, result.stable
"""

from .beam.mathieu import characteristic_values, single_mode_reduction
from .beam.matrices import ModalSystem, modal_matrices, modal_system
from .definition.conditions import INSTABILITY_EPSILON, FlightCondition, SolverSettings
from .definition.damping import MatrixDamping, ModalDamping
from .definition.errors import ParameterError
from .definition.fliers import TABLE_1
from .definition.kinematics import (
    HARMONIC,
    Kinematics,
    rounded_square_shape,
    shape_from_coefficients,
    shape_from_samples,
)
from .definition.medium import AIR, HELIUM, VACUUM, WATER, Medium, parse_medium
from .definition.wing import WingDefinition, baseline
from .diagram import StabilityDiagram, compute_diagram, paper_axes
from .floquet import floquet, max_multipliers
from .response import TimeResponse, tip_response
from .solvers.multipliers import FloquetResult
from .solvers.stiffness import PeriodicStiffness
from .wingfile.config import WingFile, load_wing, load_wing_file, wing_from_mapping
from .wingfile.physical import PhysicalWing

__all__ = [
    "WingFile",
    "load_wing",
    "load_wing_file",
    "AIR",
    "HELIUM",
    "VACUUM",
    "WATER",
    "Medium",
    "parse_medium",
    "PhysicalWing",
    "wing_from_mapping",
    "MatrixDamping",
    "ModalDamping",
    "StabilityDiagram",
    "compute_diagram",
    "paper_axes",
    "ParameterError",
    "TABLE_1",
    "INSTABILITY_EPSILON",
    "FlightCondition",
    "FloquetResult",
    "PeriodicStiffness",
    "SolverSettings",
    "floquet",
    "max_multipliers",
    "HARMONIC",
    "Kinematics",
    "rounded_square_shape",
    "shape_from_coefficients",
    "shape_from_samples",
    "characteristic_values",
    "single_mode_reduction",
    "ModalSystem",
    "modal_matrices",
    "modal_system",
    "TimeResponse",
    "tip_response",
    "WingDefinition",
    "baseline",
]
