"""Still-air modes at rest (`flapwing modes`): strip theory, damping, the command's record."""

import json
import math

import pytest
from flapwing.modal.air.still_air import still_air_modes
from flapwing.modal.definition.damping import ModalDamping
from flapwing.modal.definition.medium import AIR, HELIUM, VACUUM, WATER
from flapwing.modal.wingfile.physical import PhysicalWing, table2_physical
from flapwing.validation.cli import main

UNIFORM = dict(
    span_m=0.05,
    chord_m=0.0125,
    mass_per_length_kg_m=1e-3,
    bending_stiffness_n_m2=2e-5,
    torsion_stiffness_n_m2=4e-6,
    flap_frequency_hz=25.0,
    cg_offset=0.0,
    centroid_offset=0.0,
    axis_offset=0.0,
)


@pytest.mark.parametrize("medium", [AIR, HELIUM, WATER])
def test_bending_frequencies_drop_as_strip_theory(medium):
    # uniform wing, bending only: 1/sqrt(1 + rho pi c^2/(4 m)) for every mode
    # (docs/derivations/air.md 3.3)
    wing = PhysicalWing(**UNIFORM, bending_modes=3, torsion_modes=0)
    vacuum = still_air_modes(wing, VACUUM)
    fluid = still_air_modes(wing, medium)
    drop = 1.0 / math.sqrt(1.0 + medium.density_kg_m3 * math.pi * 0.0125**2 / (4 * 1e-3))
    for a, b in zip(vacuum, fluid):
        assert b.frequency_hz / a.frequency_hz == pytest.approx(drop, rel=1e-12)
        assert (a.family, b.family, b.damping_ratio) == ("bending", "bending", 0.0)
    # the first is the uniform cantilever's beta_1^2 sqrt(EI/(m R^4)) (Blevins 1979, 8-1)
    assert vacuum[0].frequency_hz == pytest.approx(wing.bending_frequency_hz(), rel=1e-12)


def test_torsion_drops_with_the_added_inertia_about_the_axis():
    # a uniform wing with its CG on the EA and the mid-chord ahead of it by eta: torsion and
    # bending couple only through the added mass; the torsion mode's own drop is
    # 1/sqrt(1 + rho pi b^2 (b^2/8 + eta^2)/(m k_m^2)) to first order in the coupling
    wing = PhysicalWing(**UNIFORM, bending_modes=1, torsion_modes=1)
    chord, b = 0.0125, 0.0125 / 2
    eta = (0.21 - 0.5) * chord  # default leading edge 0.21 c ahead of the EA
    inertia = AIR.density_kg_m3 * math.pi * b**2 * (b**2 / 8 + eta**2)
    own = 1e-3 * 0.068 * chord**2
    vacuum = {m.family: m for m in still_air_modes(wing, VACUUM)}
    air = {m.family: m for m in still_air_modes(wing, AIR)}
    ratio = air["torsion"].frequency_hz / vacuum["torsion"].frequency_hz
    assert ratio == pytest.approx(1.0 / math.sqrt(1.0 + inertia / own), rel=0.03)


def test_structural_damping_ratio():
    # one mode: m_tot x** + 2 zeta m x* + k x = 0 in flap time: damping ratio
    # zeta m / (m_tot omega_n), omega_n = sqrt(k/m_tot) over the flap frequency
    wing = PhysicalWing(**UNIFORM, bending_modes=1, torsion_modes=0, damping=ModalDamping(0.05))
    undamped = PhysicalWing(**UNIFORM, bending_modes=1, torsion_modes=0)
    added = AIR.density_kg_m3 * math.pi * 0.0125**2 / 4 / 1e-3  # M_a / M
    mode = still_air_modes(wing, AIR)[0]
    natural = still_air_modes(undamped, AIR)[0].frequency_hz / 25.0
    assert mode.frequency_hz == pytest.approx(natural * 25.0, rel=1e-12)
    assert mode.damping_ratio == pytest.approx(0.05 / ((1 + added) * natural), rel=1e-12)


def test_modes_command_record(capsys):
    assert main(["modes", "--medium", "air", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    expected = still_air_modes(table2_physical(), AIR)
    assert [m["frequency_hz"] for m in record["modes"]] == [m.frequency_hz for m in expected]
    assert [m["family"] for m in record["modes"]] == ["bending", "torsion", "bending"]
    assert set(record["modes"][0]) == {"family", "frequency_hz", "damping_ratio"}
    assert list(record) == ["modes"]  # exactly the documented record
    assert main(["modes", "--medium", "air"]) == 0  # the text names the medium, rho-hat 3.917757
    assert "air: rho-hat = 3.91776" in capsys.readouterr().out
    assert main(["modes", "--json"]) == 0  # vacuum by default
    vacuum = json.loads(capsys.readouterr().out)["modes"]
    assert [m["frequency_hz"] for m in vacuum] == [
        m.frequency_hz for m in still_air_modes(table2_physical(), VACUUM)
    ]


def test_medium_option_changes_floquet_and_the_default_is_vacuum(capsys):
    point = ["floquet", "--phi", "150", "--ratio", "0.85", "--theta", "120", "--json"]
    assert main(point) == 0
    vacuum = json.loads(capsys.readouterr().out)
    assert main([*point, "--medium", "vacuum"]) == 0
    assert json.loads(capsys.readouterr().out) == vacuum
    assert main([*point, "--medium", "air"]) == 0
    air = json.loads(capsys.readouterr().out)
    assert air["air"]["density_ratio"] == pytest.approx(3.917757, rel=1e-6)
    assert air["max_multiplier"] < vacuum["max_multiplier"]
