"""The amplitude-dependent damping of the wing's still-air modes (harmonic balance).

At rest the linear quasi-steady damping is zero: the strip loads are quadratic in the velocity
(docs/derivations/air.md section 3.3). A free-decay measurement at a finite amplitude sees
their equivalent linear damping: with the mode oscillating as q(t) = a phi sin(omega t), the
energy W the nonlinear strip loads (modal.air.blade_element, translational and rotational; the
added mass does no net work over a cycle) take out over a cycle equals that of a linear damper
of ratio

    zeta_eq = W / (2 pi omega^2 a^2 phi^T (M + M_a) phi),

(the definition mjcf.air.still_modes.equivalent_damping uses for the chain). For a quadratic
drag zeta_eq grows in proportion to the amplitude. The amplitude is the tip's: w/R for a
bending mode, the twist in radians for a torsion mode.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import scipy.linalg

from ..beam.matrices import modal_system
from ..beam.modes import bending_modes, torsion_modes
from ..beam.quadrature import span_quadrature
from ..definition.medium import Medium
from ..wingfile.physical import PhysicalWing
from .aero_matrices import aerodynamic_matrices
from .blade_element import Deformation, QuasiSteadyModel, RigidMotion, section, strip_loads
from .still_air import _family

CYCLE_SAMPLES = 64  # Gauss-Legendre nodes per cycle, as the chain's (mjcf.air.still_modes)


def still_mode_shapes(physical: PhysicalWing, medium: Medium, model=QuasiSteadyModel()):
    """The undamped still-fluid modes: (frequencies over omega, shapes, total mass, families).

    Parameters
    ----------
    physical : PhysicalWing
    medium : Medium
    model : QuasiSteadyModel, optional
        Its added mass (the only load at rest to first order).

    Returns
    -------
    frequencies : ndarray, shape (n,)
        Ascending, in units of the flap frequency (times f for Hz).
    shapes : ndarray, shape (n, n)
        Columns q = (q_gamma, q_w), (M + M_a)-normalised.
    mass : ndarray, shape (n, n)
        M + M_a.
    families : list of str
    """
    wing = physical.wing()
    system = modal_system(wing)
    mass = system.mass.copy()
    density_ratio = physical.density_ratio(medium)
    if density_ratio > 0.0:
        mass += aerodynamic_matrices(wing, model, density_ratio).added_mass
    stiffness = physical.cantilever_frequency_ratio() ** 2 * system.strain
    squares, shapes = scipy.linalg.eigh(stiffness, mass)
    families = [_family(shape, mass, wing.torsion_modes) for shape in shapes.T]
    return np.sqrt(np.clip(squares, 0.0, None)), shapes, mass, families


def equivalent_damping(
    physical: PhysicalWing,
    medium: Medium,
    family: str,
    amplitude: float,
    model: QuasiSteadyModel = QuasiSteadyModel(),
    samples: int = CYCLE_SAMPLES,
) -> float:
    """zeta_eq of the first still-fluid mode of ``family`` at the tip ``amplitude``.

    Parameters
    ----------
    physical : PhysicalWing
    medium : Medium
    family : {"bending", "torsion"}
    amplitude : float
        Tip deflection over R (bending) or tip twist in radians (torsion), > 0.
    model : QuasiSteadyModel, optional
        The loads; only its translational and rotational terms dissipate.
    samples : int, optional
        Gauss-Legendre nodes over the cycle (default 64).

    Returns
    -------
    float
        0 in a vacuum.
    """
    if medium.is_vacuum:
        return 0.0
    frequencies, shapes, mass, families = still_mode_shapes(physical, medium, model)
    index = families.index(family)
    omega, shape = float(frequencies[index]), shapes[:, index]
    wing = physical.wing()
    n_g = wing.torsion_modes
    system = modal_system(wing)
    tip = (
        shape[n_g:] @ system.tip_bending
        if family == "bending"
        else shape[:n_g] @ system.tip_torsion
    )
    shape = amplitude * shape / abs(tip)
    dissipative = replace(model, added_mass=False)
    power = _cycle_power(wing, dissipative, physical.density_ratio(medium), shape, omega, samples)
    kinetic = omega**2 * float(shape @ mass @ shape)
    return -power / (2.0 * math.pi * kinetic)


def _cycle_power(wing, model, density_ratio, shape, omega, samples) -> float:
    """The work of the strip loads on q = shape sin(omega t) over one cycle (negative: loss)."""
    rule = span_quadrature(wing.breakpoints())
    xi = rule.nodes
    chi_g, chi_w = torsion_modes(wing.torsion_modes, xi), bending_modes(wing.bending_modes, xi)
    n_g = wing.torsion_modes
    twist, deflection = shape[:n_g] @ chi_g, shape[n_g:] @ chi_w
    nodes, weights = np.polynomial.legendre.leggauss(samples)
    phase = math.pi * (nodes + 1.0)  # omega t over [0, 2 pi]
    sin, cos = np.sin(phase)[:, None], np.cos(phase)[:, None]
    zero = np.zeros(samples)
    rest = RigidMotion(zero, zero, zero, np.full(samples, 0.5 * math.pi), zero, zero)
    deformation = Deformation(
        w=sin * deflection,
        w_rate=omega * cos * deflection,
        w_acceleration=-(omega**2) * sin * deflection,
        twist=sin * twist,
        twist_rate=omega * cos * twist,
        twist_acceleration=-(omega**2) * sin * twist,
    )
    loads = strip_loads(model, density_ratio, section(wing, model, xi), rest, deformation)
    # generalised force times the modal velocity, integrated over the span and the cycle
    rate = omega * cos
    integrand = (loads.lift * deflection + loads.moment * twist) * rate
    per_time = integrand @ rule.weights
    return float(per_time @ weights) * math.pi / omega
