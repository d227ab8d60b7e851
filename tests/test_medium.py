"""The medium: named fluids at their handbook states, densities, and refused values."""

import math

import pytest
from flapwing.modal.definition.errors import ParameterError
from flapwing.modal.definition.medium import (
    AIR,
    HELIUM,
    VACUUM,
    WATER,
    Medium,
    medium_from_mapping,
    parse_medium,
)


def test_named_media_are_the_handbook_values():
    assert (AIR.density_kg_m3, AIR.viscosity_pa_s) == (1.225, 1.7894e-5)  # ISO 2533:1975
    assert (WATER.density_kg_m3, WATER.viscosity_pa_s) == (998.2, 1.002e-3)  # CRC, 20 C
    assert VACUUM.is_vacuum and not AIR.is_vacuum
    # helium at 1 atm, 20 C as an ideal gas: p M / (R T), M = 4.002602 g/mol (CRC), R the
    # 2019 SI gas constant; the stated 0.1664 is this to its 4 digits
    ideal = 101325.0 * 4.002602e-3 / (8.314462618 * 293.15)
    assert HELIUM.density_kg_m3 == pytest.approx(ideal, abs=5e-5)
    # Combes & Daniel (2003): helium at "about 15 % of air's density"
    assert HELIUM.density_kg_m3 / AIR.density_kg_m3 == pytest.approx(0.136, abs=0.005)


@pytest.mark.parametrize(
    "text, expected",
    [("vacuum", VACUUM), ("Air", AIR), (" helium ", HELIUM), ("WATER", WATER), ("0", VACUUM)],
)
def test_parse_named_media(text, expected):
    assert parse_medium(text) is expected


def test_a_number_is_a_density_with_airs_viscosity():
    medium = parse_medium("2.5")
    assert medium.density_kg_m3 == 2.5
    assert medium.viscosity_pa_s == AIR.viscosity_pa_s
    assert medium.kinematic_viscosity_m2_s() == pytest.approx(1.7894e-5 / 2.5, rel=1e-15)
    assert VACUUM.kinematic_viscosity_m2_s() is None


@pytest.mark.parametrize("text", ["-1", "nan", "inf", "3e4", "mercury", ""])
def test_bad_media_are_refused_with_the_allowed_range(text):
    with pytest.raises(ParameterError) as error:
        parse_medium(text)
    assert error.value.field == "--medium"
    message = str(error.value)
    assert "[0, 20000]" in message
    assert "\n" not in message


def test_medium_table():
    medium = medium_from_mapping({"density_kg_m3": 1.2, "viscosity_pa_s": 1.8e-5})
    assert (medium.density_kg_m3, medium.viscosity_pa_s) == (1.2, 1.8e-5)
    assert medium_from_mapping({"density_kg_m3": 0.5}).viscosity_pa_s == AIR.viscosity_pa_s
    assert medium_from_mapping({"density_kg_m3": 0, "viscosity_pa_s": 0}) is VACUUM
    with pytest.raises(ParameterError, match="medium.density"):
        medium_from_mapping({"viscosity_pa_s": 1e-5})
    with pytest.raises(ParameterError, match="medium.temperature"):
        medium_from_mapping({"density_kg_m3": 1.0, "temperature": 20})
    with pytest.raises(ParameterError, match="medium.viscosity_pa_s"):
        medium_from_mapping({"density_kg_m3": 1.0, "viscosity_pa_s": -1.0})
    with pytest.raises(ParameterError, match="medium.density_kg_m3"):
        medium_from_mapping({"density_kg_m3": math.inf})


def test_medium_checks_its_values():
    with pytest.raises(ParameterError, match="medium.density_kg_m3"):
        Medium("bad", -1.0, 0.0)
    assert Medium("x", 1.0, 1e-5).describe() == {
        "name": "x",
        "density_kg_m3": 1.0,
        "viscosity_pa_s": 1e-5,
    }
