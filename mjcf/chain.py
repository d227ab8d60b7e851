"""MJCF generator: the wing as a chain of rigid segments on the elastic axis (SPEC 2.1).

Layout (rigid finite elements): the span is cut into N elements of length D = R/N; the
springs sit at the element midpoints x_j = (j - 1/2) D with stiffness EI(x_j)/D (bending)
and GJ(x_j)/D (torsion); the rigid bodies lie between springs, so the clamped root piece
[0, D/2] is half an element (part of the driven hub) and the tip body is half-length.
Springs at midpoints make the discrete curvature a midpoint rule: second-order
convergence, where a root spring of EI/D at x = 0 converges at first order (SPEC 2.1).

Frames: world z = k0 (flap axis); the flap body's x = i_phi (span); the feather body is
turned by theta about x, its y = j (chord, forward) and z = k (normal); the EA runs along
x at y = e_O. Each segment body has, on the EA at its root, a bending hinge about y and a
torsion hinge about x, in the order given by ``hinge_order``; the bending axis is -y so that a
positive bend angle moves the tip along +k (positive w, as in the paper). Segment mass m D sits at the
CG offset e, with the thin-section inertia of SPEC 2.1 about the CG: I_x = m (k_m^2 - e^2) D,
I_y = m L^2/12 (spanwise rod), I_z = I_x + I_y.

Nondimensional realisation: R = 1, m_0 = 1, omega = 1 (so t = tau). EI_0 and GJ_0 are set
by ``calibrate`` so that the model's own nonrotating uncoupled first bending and torsion
frequencies are s omega and (omega_g1/omega_w1) s omega.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from flapwing.modal.errors import ParameterError
from flapwing.modal.wing import WingDefinition

HINGE_ORDERS = ("bend-twist", "twist-bend")
DRIVE_ARMATURE = 1e10  # drive joints follow their torque to ~1e-10 of the wing's inertia: SPEC 2.2


@dataclass(frozen=True)
class ChainLayout:
    segments: int
    hinge_order: str = "bend-twist"

    def __post_init__(self):
        if isinstance(self.segments, bool) or not isinstance(self.segments, int) or not 2 <= self.segments <= 200:
            raise ParameterError("segments", self.segments, "must be an integer in 2..200")
        if self.hinge_order not in HINGE_ORDERS:
            raise ParameterError("hinge_order", self.hinge_order, f"must be one of {', '.join(HINGE_ORDERS)}")

    @property
    def element(self) -> float:
        return 1.0 / self.segments

    def spring_stations(self) -> np.ndarray:
        """x_j = (j - 1/2) D, j = 1..N."""
        return (np.arange(self.segments) + 0.5) * self.element

    def body_lengths(self) -> np.ndarray:
        lengths = np.full(self.segments, self.element)
        lengths[-1] = 0.5 * self.element
        return lengths


@dataclass
class SectionProperties:
    """Per segment: mass, CG offset, inertia about the CG; per spring: unit stiffnesses."""

    mass: np.ndarray
    cg_offset: np.ndarray
    inertia: np.ndarray          # (N, 3): I_x, I_y, I_z about the CG
    bending_stiffness: np.ndarray   # EI(x_j)/D for EI_0 = 1
    torsion_stiffness: np.ndarray
    axis_offset: float


def section_properties(wing: WingDefinition, layout: ChainLayout) -> SectionProperties:
    """Segment properties sampled at each body's spanwise midpoint (non-uniform wings)."""
    lengths = layout.body_lengths()
    starts = layout.spring_stations()
    middles = starts + 0.5 * lengths
    chord = wing.chord(middles)
    mass = wing.mass(middles) * lengths
    e = wing.cg_offset(middles) * chord
    k_m2 = wing.mass_gyration2(middles) * chord**2
    polar_about_cg = mass * (k_m2 - e**2)
    rod = mass * lengths**2 / 12.0
    inertia = np.column_stack([polar_about_cg, rod, polar_about_cg + rod])
    stations = layout.spring_stations()
    axis = wing.axis_offset(np.array([0.0]))[0] * wing.chord(np.array([0.0]))[0]
    return SectionProperties(mass, e, inertia, wing.bending_stiffness(stations) / layout.element,
                             wing.torsion_stiffness(stations) / layout.element, float(axis))


@dataclass
class ChainModel:
    """A compiled chain and what the rest of mjcf/ needs to know about its indices."""

    model: mujoco.MjModel
    xml: str
    layout: ChainLayout
    properties: SectionProperties
    bending_scale: float          # EI_0
    torsion_scale: float          # GJ_0
    metadata: dict = field(default_factory=dict)

    @property
    def drive_dofs(self) -> np.ndarray:
        return np.array([self.model.joint("flap").dofadr[0], self.model.joint("feather").dofadr[0]])

    @property
    def bending_dofs(self) -> np.ndarray:
        return np.array([self.model.joint(f"bend_{j:02d}").dofadr[0] for j in range(1, self.layout.segments + 1)])

    @property
    def torsion_dofs(self) -> np.ndarray:
        return np.array([self.model.joint(f"twist_{j:02d}").dofadr[0] for j in range(1, self.layout.segments + 1)])

    @property
    def elastic_dofs(self) -> np.ndarray:
        return np.concatenate([self.bending_dofs, self.torsion_dofs])


def _format(values) -> str:
    return " ".join(f"{float(v):.17g}" for v in np.atleast_1d(values))


def chain_xml(wing: WingDefinition, layout: ChainLayout, bending_scale: float, torsion_scale: float,
              timestep: float, integrator: str = "Euler", joint_damping_ratio: float = 0.0,
              metadata: dict | None = None) -> str:
    """The MJCF text. joint_damping_ratio beta gives joint damping beta * joint stiffness."""
    props = section_properties(wing, layout)
    lengths = layout.body_lengths()
    hinge = {
        "bend": lambda j: (f'<joint name="bend_{j:02d}" type="hinge" axis="0 -1 0" '
                           f'stiffness="{props.bending_stiffness[j - 1] * bending_scale:.17g}" '
                           f'damping="{joint_damping_ratio * props.bending_stiffness[j - 1] * bending_scale:.17g}"/>'),
        "twist": lambda j: (f'<joint name="twist_{j:02d}" type="hinge" axis="1 0 0" '
                            f'stiffness="{props.torsion_stiffness[j - 1] * torsion_scale:.17g}" '
                            f'damping="{joint_damping_ratio * props.torsion_stiffness[j - 1] * torsion_scale:.17g}"/>'),
    }
    order = layout.hinge_order.split("-")
    lines = []
    indent = "      "
    for j in range(1, layout.segments + 1):
        position = f"{0.5 * layout.element:.17g} {props.axis_offset:.17g} 0" if j == 1 else f"{layout.element:.17g} 0 0"
        lines.append(f'{indent}<body name="seg_{j:02d}" pos="{position}">')
        lines += [indent + "  " + hinge[name](j) for name in order]
        lines.append(f'{indent}  <inertial pos="{lengths[j - 1] / 2:.17g} {props.cg_offset[j - 1]:.17g} 0" '
                     f'mass="{props.mass[j - 1]:.17g}" diaginertia="{_format(props.inertia[j - 1])}"/>')
        lines.append(f'{indent}  <geom type="capsule" fromto="0 0 0 {lengths[j - 1]:.17g} 0 0" size="0.004" '
                     f'contype="0" conaffinity="0" mass="0"/>')
        indent += "  "
    lines.append(f'{indent}<site name="tip" pos="{lengths[-1]:.17g} 0 0"/>')
    for j in range(layout.segments, 0, -1):
        indent = indent[:-2]
        lines.append(f"{indent}</body>")
    chain = "\n".join(lines)
    notes = "".join(f"\n    {key} = {value}" for key, value in (metadata or {}).items())
    return f"""<mujoco model="flapwing_chain">
  <!-- flapwing generated beam wing (SPEC 2.1). Nondimensional realisation: R = 1, m_0 = 1, omega = 1.{notes}
  -->
  <compiler angle="radian" inertiafromgeom="false" balanceinertia="true"/>
  <option timestep="{timestep:.17g}" integrator="{integrator}" gravity="0 0 0">
    <flag contact="disable" gravity="disable" invdiscrete="enable" autoreset="disable"/>
  </option>
  <worldbody>
    <body name="hub">
      <joint name="flap" type="hinge" axis="0 0 1" armature="{DRIVE_ARMATURE:g}"/>
      <inertial pos="0 0 0" mass="1e-6" diaginertia="1e-9 1e-9 1e-9"/>
      <body name="feather_frame">
        <joint name="feather" type="hinge" axis="1 0 0" armature="{DRIVE_ARMATURE:g}"/>
        <inertial pos="0 0 0" mass="1e-6" diaginertia="1e-9 1e-9 1e-9"/>
{chain}
      </body>
    </body>
  </worldbody>
</mujoco>
"""
