"""Still-fluid modes of the chain (mjcf.air.still_modes) against strip theory and a free decay.

rho_hat = 3.918: Table 2 at its physical size in air (docs/derivations/air.md section 1.2).
"""

import math
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pytest
from flapwing.mjcf.air.plate_law import plate_law
from flapwing.mjcf.air.stepping import AirStepper
from flapwing.mjcf.air.still_modes import (
    equivalent_damping,
    physical_still_modes,
    rest_matrices,
    still_modes,
    tip_amplitude,
)
from flapwing.mjcf.chain.fluid import ChainFluid
from flapwing.mjcf.chain.model import build_chain, with_timestep
from flapwing.modal.air.blade_element import QuasiSteadyModel
from flapwing.modal.air.still_air import still_air_modes
from flapwing.modal.definition.medium import AIR as AIR_MEDIUM
from flapwing.modal.definition.medium import HELIUM, VACUUM
from flapwing.modal.definition.wing import baseline
from flapwing.modal.wingfile.config import load_wing_file

AIR = ChainFluid(3.918)
HALF_CHORD = 0.125  # Table 2: c = R/4
EXAMPLES = Path(__file__).parent.parent / "examples"


def _first(modes, family):
    return next(mode for mode in modes if mode.family == family)


def test_added_mass_lowers_a_symmetric_wing_exactly_as_strip_theory():
    # with the CG and the plates' mid-chord on the EA (e = 0, leading edge c/2 ahead) the
    # plates' added mass is
    # rho pi b^2 / m times the segments' own bending inertia (translation and the rod term
    # alike) and rho pi b^4 / (8 m k_m^2) times their twist inertia, so every bending
    # frequency falls by 1/sqrt(1 + rho pi c^2/(4 m)) and every torsion one by
    # 1/sqrt(1 + rho pi b^4/(8 m k_m^2)), for any N: to round-off (measured 3e-13)
    wing = baseline(cg_offset=0.0, centroid_offset=0.0)
    # the mid-chord on the EA
    centred = ChainFluid(AIR.density_ratio, QuasiSteadyModel(leading_edge=0.5))
    vacuum, air = still_modes(wing, None, 12), still_modes(wing, centred, 12)
    rho = AIR.density_ratio
    bending = 1.0 / math.sqrt(1.0 + rho * math.pi * HALF_CHORD**2)
    torsion = 1.0 / math.sqrt(1.0 + rho * math.pi * HALF_CHORD**4 / (8.0 * 0.068 * 0.25**2))
    for family, ratio in (("bending", bending), ("torsion", torsion)):
        pairs = [(v, a) for v, a in zip(vacuum, air) if v.family == family][:3]
        for vac, wet in pairs:
            assert wet.family == family
            assert wet.frequency_ratio / vac.frequency_ratio == pytest.approx(ratio, rel=1e-10)
    assert _first(vacuum, "bending").frequency_ratio == pytest.approx(1.0, rel=1e-12)
    assert all(mode.damping_ratio == 0.0 for mode in air)  # no linear damping at rest


def test_table_2_wing_in_air_against_the_strip_estimate():
    # the CG 0.1c and the plates' mid-chord 0.29c behind the EA (leading edge 0.21c ahead)
    # couple bending to torsion: the first bending frequency falls to 0.909861 of its vacuum
    # value (N = 20) against the uncoupled strip estimate's 0.915805, 0.65 % lower; the
    # shared target is 3 %
    vacuum, air = still_modes(baseline(), None, 20), still_modes(baseline(), AIR, 20)
    estimate = 1.0 / math.sqrt(1.0 + AIR.density_ratio * math.pi * HALF_CHORD**2)
    drop = _first(air, "bending").frequency_ratio / _first(vacuum, "bending").frequency_ratio
    assert drop == pytest.approx(estimate, rel=3e-2)
    assert drop == pytest.approx(0.909861, rel=1e-5)  # measured at N = 20


def test_joint_damping_gives_its_stiffness_proportional_ratio_in_air():
    # c_j = beta k_j: zeta = beta omega / 2 at each mode's own (lowered) frequency
    beta = 0.02
    modes = still_modes(baseline(), AIR, 8, joint_damping_ratio=beta)
    for mode in modes[:4]:
        assert mode.damping_ratio == pytest.approx(0.5 * beta * mode.frequency_ratio, rel=1e-8)


def test_equivalent_damping_matches_a_free_decay():
    # harmonic balance of MuJoCo's quadratic drag against
    # a free decay stepped with the implicit added mass (N = 4, 2000 steps per period):
    # the first-cycle decrement at the cycle's mean amplitude, to 2 % (measured 1.2 %
    # bending, zeta ~ 0.04, where the O(zeta) change over the cycle enters; 0.16 % torsion)
    chain = build_chain(baseline(), 4, 1.0, fluid=AIR)
    modes = still_modes(baseline(), AIR, 4)
    mass = rest_matrices(chain)[0]
    stepped = with_timestep(chain, 2.0 * math.pi / 2000)
    for mode, amplitude in ((_first(modes, "bending"), 0.1), (_first(modes, "torsion"), 0.2)):
        # quadratic drag: zeta in proportion to the amplitude while the angles are small
        # (to the order of the amplitude: the plates' incidence moves with their small
        # chordwise velocity, measured 1.7e-5 relative at 2e-3)
        assert equivalent_damping(chain, mode, 2e-3) == pytest.approx(
            2 * equivalent_damping(chain, mode, 1e-3), rel=1e-4
        )
        stepper = AirStepper(stepped.model, plate_law(stepped))
        data = mujoco.MjData(stepped.model)
        data.qpos[stepped.drive_dofs[1]] = 0.5 * math.pi
        start = amplitude * mode.shape / tip_amplitude(chain, mode)
        data.qpos[stepped.elastic_dofs] = start
        period = 2.0 * math.pi / mode.frequency_ratio
        count = int(1.5 * period / stepped.timestep)
        modal = np.empty(count)
        for k in range(count):
            stepper.step(data, np.zeros(stepped.model.nv))
            modal[k] = mode.shape @ mass @ data.qpos[stepped.elastic_dofs]
        first = mode.shape @ mass @ start
        later = modal[count // 3 :].max()
        measured = math.log(first / later) / (2.0 * math.pi)
        predicted = equivalent_damping(chain, mode, amplitude * 0.5 * (1.0 + later / first))
        assert measured == pytest.approx(predicted, rel=2e-2)
    assert equivalent_damping(build_chain(baseline(), 4, 1.0), modes[0], 0.1) == 0.0


def test_physical_wing_modes_in_hertz():
    # Table 2 at its physical size (examples/table2_physical.toml): the chain is calibrated so
    # that its uncoupled first bending frequency is the wing's f_w1, so in vacuum the coupled
    # first bending mode is 0.9907 f_w1 (the CG 0.1c behind the EA, measured at N = 20), and in
    # air it is the nondimensional air mode times f_w1; helium lies between
    physical = load_wing_file(EXAMPLES / "table2_physical.toml").physical
    f_w1 = physical.bending_frequency_hz()
    vacuum = physical_still_modes(physical, VACUUM, 20, count=4)
    air = physical_still_modes(physical, AIR_MEDIUM, 20, count=4)
    helium = physical_still_modes(physical, HELIUM, 20, count=4)
    assert [m.family for m in vacuum] == ["bending", "torsion", "bending", "torsion"]
    nondimensional = still_modes(
        physical.wing(), ChainFluid(physical.density_ratio(AIR_MEDIUM)), 20
    )
    assert air[0].frequency_hz == pytest.approx(nondimensional[0].frequency_ratio * f_w1, rel=1e-12)
    assert vacuum[0].frequency_hz == pytest.approx(0.9907 * f_w1, rel=1e-4)
    for v, a, h in zip(vacuum, air, helium):
        assert a.frequency_hz < h.frequency_hz < v.frequency_hz
        assert a.to_dict()["damping_ratio"] == 0.0


@pytest.mark.parametrize("medium", [VACUUM, AIR_MEDIUM, HELIUM], ids=lambda m: m.name)
def test_chain_and_modal_still_air_modes_agree(medium):
    # the shared cross-check: the first bending and torsion modes of Table 2 at its physical
    # size, the chain (N = 20, MuJoCo's plates with the strip-theory added mass) against the
    # modal model (12 + 10 modes, the blade-element added mass, modal.air.still_air) on the same
    # plate (leading edge 0.21c ahead of the EA): 2e-4 allowed (measured 1.1e-4 torsion in air,
    # the chain's O(1/N^2); 2.7e-5 at N = 40); the target is 1 %
    physical = replace(
        load_wing_file(EXAMPLES / "table2_physical.toml").physical,
        bending_modes=12,
        torsion_modes=10,
    )
    modal = still_air_modes(physical, medium)
    chain = physical_still_modes(physical, medium, 20, count=4)
    for family in ("bending", "torsion"):
        expected = next(m for m in modal if m.family == family).frequency_hz
        found = next(m for m in chain if m.family == family).frequency_hz
        assert found == pytest.approx(expected, rel=2e-4)
