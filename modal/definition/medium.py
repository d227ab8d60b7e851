"""The fluid the wing flaps in: vacuum (the paper's model), air, helium, water or any density.

The aerodynamic loads scale with the fluid's density through one nondimensional group, the
density ratio rho_hat = rho R^2 / m_0 (docs/derivations/air.md section 1); the viscosity only enters
the reported Reynolds number. ``VACUUM`` is the default everywhere, and with it every result is
the paper's, unchanged to the bit.

Reference values (each at the stated state):

* air, ISA sea level (15 C, 101,325 Pa): 1.225 kg/m^3, 1.7894e-5 Pa s (ISO 2533:1975,
  Standard Atmosphere);
* helium, 1 atm and 20 C: 0.1664 kg/m^3 (ideal gas, p M / (R T) with M = 4.002602 g/mol;
  the compressibility of helium there is 1.0005), 1.96e-5 Pa s (Lide (ed.) 2004, CRC Handbook
  of Chemistry and Physics, 85th ed., "Viscosity of gases": 19.6 uPa s at 20 C);
* water, 20 C: 998.2 kg/m^3 and 1.002e-3 Pa s (CRC Handbook, "Properties of water in the
  range 0-100 C": 0.99820 g/cm^3, 1.0016 mPa s).
"""

from __future__ import annotations

from dataclasses import dataclass

from . import quantities as qty
from .errors import ParameterError


@dataclass(frozen=True)
class Medium:
    """A fluid at rest around the wing, by its density and dynamic viscosity.

    Attributes
    ----------
    name : str
        A label for reports: ``"vacuum"``, ``"air"``, ... or the density as given.
    density_kg_m3 : float
        rho, in [0, 2e4] kg/m^3 (modal.definition.quantities.FLUID_DENSITY); 0 is vacuum.
    viscosity_pa_s : float
        mu, in [0, 100] Pa s (modal.definition.quantities.FLUID_VISCOSITY); only the Reynolds number
        uses it.

    Raises
    ------
    ParameterError
        If a value is out of range.
    """

    name: str
    density_kg_m3: float
    viscosity_pa_s: float

    def __post_init__(self):
        object.__setattr__(
            self, "density_kg_m3", qty.FLUID_DENSITY(self.density_kg_m3, "medium.density_kg_m3")
        )
        object.__setattr__(
            self,
            "viscosity_pa_s",
            qty.FLUID_VISCOSITY(self.viscosity_pa_s, "medium.viscosity_pa_s"),
        )

    @property
    def is_vacuum(self) -> bool:
        """True when the density is exactly zero: no aerodynamic term is built at all."""
        return self.density_kg_m3 == 0.0

    def kinematic_viscosity_m2_s(self) -> float | None:
        """nu = mu / rho in m^2/s, or None for a vacuum (no Reynolds number exists).

        Returns
        -------
        float or None
        """
        if self.is_vacuum:
            return None
        return self.viscosity_pa_s / self.density_kg_m3

    def describe(self) -> dict:
        """The medium as a JSON-serialisable record, for result metadata."""
        return {
            "name": self.name,
            "density_kg_m3": self.density_kg_m3,
            "viscosity_pa_s": self.viscosity_pa_s,
        }


VACUUM = Medium("vacuum", 0.0, 0.0)
AIR = Medium("air", 1.225, 1.7894e-5)
HELIUM = Medium("helium", 0.1664, 1.96e-5)
WATER = Medium("water", 998.2, 1.002e-3)

NAMED_MEDIA = {medium.name: medium for medium in (VACUUM, AIR, HELIUM, WATER)}


def parse_medium(text: str, field: str = "--medium") -> Medium:
    """A medium from its name or a density in kg/m^3 (with air's viscosity).

    Parameters
    ----------
    text : str
        ``vacuum``, ``air``, ``helium``, ``water`` (case-insensitive) or a number, the
        density in kg/m^3 in [0, 2e4]; a number is given air's viscosity (ISO 2533:1975),
        which only the reported Reynolds number uses.
    field : str, optional
        The input's name in messages (default ``"--medium"``).

    Returns
    -------
    Medium

    Raises
    ------
    ParameterError
        If the text is neither a known name nor a finite density in range.
    """
    key = str(text).strip().lower()
    if key in NAMED_MEDIA:
        return NAMED_MEDIA[key]
    try:
        density = float(key)
    except ValueError:
        raise ParameterError(
            field,
            text,
            f"must be one of {', '.join(NAMED_MEDIA)} or a density in kg/m^3 in "
            f"{qty.FLUID_DENSITY.allowed}",
        ) from None
    density = qty.FLUID_DENSITY(density, field)
    if density == 0.0:
        return VACUUM
    return Medium(f"{density:g} kg/m^3", density, AIR.viscosity_pa_s)


def medium_from_mapping(section: dict, field: str = "medium") -> Medium:
    """The [medium] table of a wing file: ``density_kg_m3`` and ``viscosity_pa_s``.

    Parameters
    ----------
    section : dict
        The table; ``density_kg_m3`` is required, ``viscosity_pa_s`` defaults to air's
        (ISO 2533:1975).
    field : str, optional
        The table's name in messages (default ``"medium"``).

    Returns
    -------
    Medium

    Raises
    ------
    ParameterError
        On an unknown key, a missing density, a wrong type or a value out of range.
    """
    if not isinstance(section, dict):
        raise ParameterError(field, section, "must be a TOML table [medium]")
    allowed = {"density_kg_m3", "viscosity_pa_s"}
    for key in section:
        if key not in allowed:
            raise ParameterError(
                f"{field}.{key}",
                section[key],
                f"unknown key; allowed: {', '.join(sorted(allowed))}",
            )
    if "density_kg_m3" not in section:
        raise ParameterError(f"{field}.density_kg_m3", "missing", f"[{field}] needs density_kg_m3")
    density = qty.FLUID_DENSITY(section["density_kg_m3"], f"{field}.density_kg_m3")
    viscosity = qty.FLUID_VISCOSITY(
        section.get("viscosity_pa_s", AIR.viscosity_pa_s), f"{field}.viscosity_pa_s"
    )
    if density == 0.0 and viscosity == 0.0:
        return VACUUM
    return Medium(f"{density:g} kg/m^3", density, viscosity)
