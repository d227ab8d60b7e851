"""Wing definitions from TOML files (sections [wing], [modes], [kinematics], [damping]).

    [wing]                        # Table 2 defaults; offsets in chords, + = ahead of the EA
    chord = 0.25                  # c/R, or a table: { xi = [0, 1], values = [0.3, 0.1] }
    cg_offset = -0.10             # e/c
    torsion_bending_ratio = 2.84  # omega_gamma1/omega_w1
    [modes]
    bending = 2
    torsion = 1
    [kinematics]
    flap = "harmonic"             # or { cos = [...], sin = [...] } or { samples = [...] }
    feather = { rounded_square = 3.0 }
    [damping]
    zeta = 0.02                   # or matrix = [[...], ...]

A wing in SI units gives [physical] instead of [wing] (modal/wingfile/physical.py,
docs/derivations/air.md):

    [physical]
    span_m = 0.0522               # R
    chord_m = 0.01305             # or { xi = [...], values = [...] } in m
    mass_per_length_kg_m = 8.52e-4
    bending_stiffness_n_m2 = 2.0e-5
    torsion_stiffness_n_m2 = 1.0e-5
    flap_frequency_hz = 25.0
    cg_offset = -0.10             # offsets and radii of gyration in chords, as in [wing]
    [medium]                      # optional: the wing's fluid when no --medium is given
    density_kg_m3 = 1.225
    viscosity_pa_s = 1.7894e-5

Every unknown key, wrong type and out-of-range value is rejected with its name.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..definition import kinematics as kin
from ..definition.damping import MatrixDamping, ModalDamping
from ..definition.errors import ParameterError
from ..definition.medium import Medium, medium_from_mapping
from ..definition.wing import WingDefinition
from .physical import CHORD_FRACTIONS, PhysicalWing

_WING_KEYS = {
    "mass",
    "bending_stiffness",
    "torsion_stiffness",
    "chord",
    "cg_offset",
    "centroid_offset",
    "axis_offset",
    "mass_gyration2",
    "area_gyration2",
    "torsion_bending_ratio",
    "lag_kinematics",
}
_SECTIONS = {"wing", "physical", "medium", "modes", "kinematics", "damping"}
_PHYSICAL_REQUIRED = (
    "span_m",
    "chord_m",
    "mass_per_length_kg_m",
    "bending_stiffness_n_m2",
    "torsion_stiffness_n_m2",
    "flap_frequency_hz",
)
_PHYSICAL_NUMBERS = {
    "span_m",
    "flap_frequency_hz",
    "flap_stroke_deg",
    "feather_stroke_deg",
    "body_mass_kg",
}
_PHYSICAL_KEYS = (
    set(_PHYSICAL_REQUIRED) | _PHYSICAL_NUMBERS | set(CHORD_FRACTIONS) | {"lag_kinematics"}
)


@dataclass(frozen=True)
class WingFile:
    """Everything a wing file holds: the model's wing, its SI form and its medium.

    Attributes
    ----------
    wing : WingDefinition
        The nondimensional wing (from [wing], or converted from [physical]).
    physical : PhysicalWing or None
        The [physical] table, when the file gives one.
    medium : Medium or None
        The [medium] table, when the file gives one (commands use it when no ``--medium``
        is given).
    """

    wing: WingDefinition
    physical: PhysicalWing | None = None
    medium: Medium | None = None


def load_wing(path: str | Path) -> WingDefinition:
    """Read a wing definition from a TOML file (sections as in the module docstring).

    Parameters
    ----------
    path : str or Path
        A UTF-8 TOML file with the optional tables [wing] or [physical], [medium],
        [modes], [kinematics] and [damping].

    Returns
    -------
    WingDefinition
        The nondimensional wing ([physical] converted, docs/derivations/air.md section 1).

    Raises
    ------
    ParameterError
        If the file cannot be read, is not UTF-8 or not TOML, or any entry is refused
        (see :func:`wing_from_mapping`).
    """
    return load_wing_file(path).wing


def load_wing_file(path: str | Path) -> WingFile:
    """Read a wing file with its [physical] and [medium] tables, when it has them.

    Parameters
    ----------
    path : str or Path
        A UTF-8 TOML file (sections as in the module docstring).

    Returns
    -------
    WingFile

    Raises
    ------
    ParameterError
        If the file cannot be read, is not UTF-8 or not TOML, or any entry is refused.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError("wing file", str(path), f"could not be read: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ParameterError(
            "wing file",
            str(path),
            f"is not UTF-8 text (byte {exc.start}); TOML files must be UTF-8",
        ) from None
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("wing file", str(path), f"is not valid TOML: {exc}") from None
    return wing_file_from_mapping(document)


def wing_from_mapping(document: dict) -> WingDefinition:
    """Build a wing from a parsed TOML document (or any mapping of the same shape).

    Parameters
    ----------
    document : dict
        Tables ``wing`` (the section properties of :class:`WingDefinition`: numbers, or
        ``{xi, values}`` tables for the distributions; offsets in chords), ``modes``
        (``bending``, ``torsion``: integers in 0..24), ``kinematics`` (``flap``, ``feather``:
        ``"harmonic"``, ``{cos, sin}``, ``{samples}``, or for feathering only
        ``{rounded_square = k}``) and ``damping`` (``zeta`` or ``matrix``). Missing entries
        take the Table 2 defaults.

    Returns
    -------
    WingDefinition

    Raises
    ------
    ParameterError
        On an unknown key, a wrong type or an out-of-range value, naming the key.
    """
    return wing_file_from_mapping(document).wing


def wing_file_from_mapping(document: dict) -> WingFile:
    """A :class:`WingFile` from a parsed TOML document: [wing] or [physical], and [medium].

    Parameters
    ----------
    document : dict
        As for :func:`wing_from_mapping`, with [physical] (SI: the keys of
        :class:`PhysicalWing`) in place of [wing], and an optional [medium]
        (``density_kg_m3``, ``viscosity_pa_s``).

    Returns
    -------
    WingFile

    Raises
    ------
    ParameterError
        On an unknown key, both [wing] and [physical], a missing [physical] key, a wrong
        type or an out-of-range value, naming the key.
    """
    _reject_unknown("", document, _SECTIONS)
    if "physical" not in document:
        section = _wing_arguments(_section(document, "wing"))
        wing = WingDefinition(**section, **_common_arguments(document))
        return WingFile(wing=wing, medium=_medium(document))
    if "wing" in document:
        raise ParameterError("wing", document["wing"], "give either [wing] or [physical], not both")
    section = _physical_arguments(_section(document, "physical"))
    physical = PhysicalWing(**section, **_common_arguments(document))
    return WingFile(wing=physical.wing(), physical=physical, medium=_medium(document))


def _medium(document: dict) -> Medium | None:
    return medium_from_mapping(document["medium"]) if "medium" in document else None


def _physical_arguments(section: dict) -> dict:
    _reject_unknown("physical.", section, _PHYSICAL_KEYS)
    for key in _PHYSICAL_REQUIRED:
        if key not in section:
            raise ParameterError(
                f"physical.{key}", "missing", f"[physical] needs {', '.join(_PHYSICAL_REQUIRED)}"
            )
    arguments = {}
    for key, value in section.items():
        if key in _PHYSICAL_NUMBERS:
            arguments[key] = _number(f"physical.{key}", value)
        elif key == "lag_kinematics":
            arguments[key] = value  # checked by WingDefinition
        else:
            arguments[key] = _distribution_value(f"physical.{key}", value)
    return arguments


def _wing_arguments(wing: dict) -> dict:
    arguments = {}
    _reject_unknown("wing.", wing, _WING_KEYS)
    for key, value in wing.items():
        if key == "torsion_bending_ratio":
            arguments[key] = _number(f"wing.{key}", value)
        elif key == "lag_kinematics":
            arguments[key] = value  # checked by WingDefinition
        else:
            arguments[key] = _distribution_value(f"wing.{key}", value)
    return arguments


def _common_arguments(document: dict) -> dict:
    arguments = {}
    modes = _section(document, "modes")
    _reject_unknown("modes.", modes, {"bending", "torsion"})
    for key, target in (("bending", "bending_modes"), ("torsion", "torsion_modes")):
        if key in modes:
            if isinstance(modes[key], bool) or not isinstance(modes[key], int):
                raise ParameterError(f"modes.{key}", modes[key], "must be an integer")
            arguments[target] = modes[key]
    if "kinematics" in document:
        arguments["kinematics"] = _kinematics(_section(document, "kinematics"))
    if "damping" in document:
        arguments["damping"] = _damping(_section(document, "damping"))
    return arguments


def _section(document: dict, name: str) -> dict:
    value = document.get(name, {})
    if not isinstance(value, dict):
        raise ParameterError(name, value, "must be a TOML table [" + name + "]")
    return value


def _reject_unknown(prefix: str, mapping: dict, allowed: set[str]) -> None:
    for key in mapping:
        if key not in allowed:
            raise ParameterError(
                f"{prefix}{key}",
                mapping[key],
                f"unknown key; allowed: {', '.join(sorted(allowed))}",
            )


def _number(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, value, "must be a number")
    if not math.isfinite(value):
        raise ParameterError(name, value, "must be finite")
    return float(value)


def _distribution_value(name: str, value):
    if isinstance(value, dict):
        return value  # a {xi, values} table, checked by distributions.as_distribution
    return _number(name, value)


def _kinematics(section: dict) -> kin.Kinematics:
    _reject_unknown("kinematics.", section, {"flap", "feather"})
    default = kin.HARMONIC
    flap = _shape("kinematics.flap", section.get("flap", "harmonic"), default.flap)
    feather = _shape("kinematics.feather", section.get("feather", "harmonic"), default.feather)
    return kin.Kinematics(flap=flap, feather=feather)


def _shape(name: str, value, harmonic: kin.FourierShape) -> kin.FourierShape:
    if value == "harmonic":
        return harmonic
    if not isinstance(value, dict):
        raise ParameterError(
            name, value, 'must be "harmonic" or a table {cos, sin} | {samples} | {rounded_square}'
        )
    keys = set(value)
    if keys <= {"cos", "sin"} and keys:
        return kin.shape_from_coefficients(name, value.get("cos", ()), value.get("sin", ()))
    if keys == {"samples"}:
        return kin.shape_from_samples(name, value["samples"])
    if keys == {"rounded_square"} and name.endswith("feather"):
        return kin.rounded_square_shape(_number(f"{name}.rounded_square", value["rounded_square"]))
    raise ParameterError(
        name, value, "must be {cos, sin}, {samples} or (feather only) {rounded_square}"
    )


def _damping(section: dict):
    _reject_unknown("damping.", section, {"zeta", "matrix"})
    if "zeta" in section and "matrix" in section:
        raise ParameterError("damping", section, "give either zeta or matrix, not both")
    if "matrix" in section:
        matrix = section["matrix"]
        if not isinstance(matrix, list) or not all(isinstance(row, list) for row in matrix):
            raise ParameterError(
                "damping.matrix",
                matrix,
                "must be a square matrix: a list of rows, e.g. [[0.1, 0], [0, 0.1]]",
            )
        return MatrixDamping(tuple(tuple(row) for row in matrix))
    return ModalDamping(_number("damping.zeta", section.get("zeta", 0.0)))
