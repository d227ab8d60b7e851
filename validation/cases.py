"""Named validation cases (SPEC 3.1) and user cases from TOML.

Each case is a wing for the chain, the modal variants to compare it with (one of them the
"like with like" model the chain should converge to), the points and an optional verdict
grid, the damping, the measured convergence order of the chain in N used for Richardson
extrapolation, and the agreement tolerance (None: the difference is reported, not asserted).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from flapwing.modal.config import wing_from_mapping
from flapwing.modal.errors import ParameterError
from flapwing.modal.wing import WingDefinition, baseline

SPEC_POINT = (180.0, 0.873)
# (150, 1.3): the paper's model (as printed) is stable there, the chain and the section-rigid
# beam have max|mu| = 5.0 (docs/lag_kinematics.md). (120, 0.8) is left out: both sides are
# still moving at N = 80 and 20 + 16 modes (chain order 0.73), so no tolerance could be honest.
FEATHERING_POINTS = ((150.0, 0.85), (150.0, 1.3))
FEATHERING_REFERENCE = "modal like-with-like, section-rigid lag (the chain's kinematics), 20+16 modes"
# The coupled chains converge at first order in N (second-order kinematics of the hinges),
# so a first-order Richardson step leaves an O(N^-2) remainder. Measured with the quick
# ladder N = 10, 20, 40 (full 20, 40, 80 in docs/validation_full.md): coupled -0.10 % on
# max|mu|, -1.05 % on growth; feathering -1.35 %, -0.55 %. Tolerances 2 % on both.
COUPLED_TOLERANCE, COUPLED_GROWTH_TOLERANCE = 0.02, 0.02
FEATHERING_TOLERANCE, FEATHERING_GROWTH_TOLERANCE = 0.02, 0.02


@dataclass(frozen=True)
class ValidationCase:
    name: str
    description: str
    chain_wing: WingDefinition
    modal_variants: dict
    like_with_like: str
    tolerance: float | None               # on max|mu| (None: reported, not asserted)
    order: float = 2.0
    growth_tolerance: float = 0.01        # on the growth per period, unstable points (issue 4: 1 %)
    feather_stroke_deg: float = 0.0
    zeta: float = 0.0                     # damping ratio of the first bending mode, joint damping on both sides
    points: tuple = (SPEC_POINT,)
    grid: tuple | None = None             # (strokes, ratios) for verdict agreement
    notes: tuple = field(default_factory=tuple)
    hinge_orders: tuple = ("bend-twist",)  # the first is the chain that is compared; others attribute


UNCOUPLED = dict(cg_offset=0.0, centroid_offset=0.0)
COARSE_GRID = ((60.0, 100.0, 140.0, 180.0), (0.4, 0.8, 0.9, 1.2, 2.0))


def named_cases() -> dict[str, ValidationCase]:
    lag_modal = baseline(bending_modes=6, torsion_modes=0, **UNCOUPLED)
    return {case.name: case for case in (
        ValidationCase("bending-lag", "single bending family, Theta = 0, e = e_A = 0 (lag-like, theta = pi/2)",
                       baseline(**UNCOUPLED), {"modal, 6 bending modes": lag_modal}, "modal, 6 bending modes", 5e-3),
        ValidationCase("uncoupled", "e = e_A = 0, k_A = 0, Theta = 0: two families of Mathieu equations",
                       baseline(**UNCOUPLED),
                       {"modal, 6 + 4 modes, k_A = 0": baseline(area_gyration2=0.0, bending_modes=6, torsion_modes=4, **UNCOUPLED)},
                       "modal, 6 + 4 modes, k_A = 0", 5e-3, points=(SPEC_POINT, (180.0, 0.5)), grid=COARSE_GRID),
        ValidationCase("coupled", "baseline CG offset e = -0.1c, Theta = 0 (SPEC 2.4)", baseline(),
                       {"modal as printed, 12+10 modes": baseline(bending_modes=12, torsion_modes=10),
                        "modal like-with-like (e_A = e, k_A = 0), 12+10 modes": baseline(area_gyration2=0.0, bending_modes=12,
                                                                                      torsion_modes=10),
                        "modal, tension at the EA (e_A = 0, k_A = 0), 12+10 modes":
                            baseline(area_gyration2=0.0, centroid_offset=0.0, bending_modes=12, torsion_modes=10),
                        "modal, paper's 2+1 modes": baseline()},
                       "modal like-with-like (e_A = e, k_A = 0), 12+10 modes", COUPLED_TOLERANCE, order=1.0,
                       growth_tolerance=COUPLED_GROWTH_TOLERANCE, hinge_orders=("bend-twist", "twist-bend"),
                       notes=("the chain converges at first order here (docs/lag_kinematics.md)",
                              "attribution: as printed -> k_A = 0 switches the trapeze term off (modal side); "
                              "e_A = e -> 0 moves the tension line from the CG to the EA; twist-bend changes the "
                              "chain's second-order kinematics; at Theta = 0 the section-rigid lag terms vanish "
                              "(a_z = w_x = w_z = 0), so both lag kinematics give the same modal value")),
        ValidationCase("feathering", "baseline CG offset, Theta = 120 deg", baseline(),
                       {"modal as printed, 12+10 modes": baseline(bending_modes=12, torsion_modes=10),
                        "modal like-with-like (e_A = e, k_A = 0), 12+10 modes": baseline(area_gyration2=0.0, bending_modes=12,
                                                                                      torsion_modes=10),
                        FEATHERING_REFERENCE: baseline(area_gyration2=0.0, bending_modes=20, torsion_modes=16,
                                                       lag_kinematics="section")},
                       FEATHERING_REFERENCE, FEATHERING_TOLERANCE, order=1.0, growth_tolerance=FEATHERING_GROWTH_TOLERANCE,
                       feather_stroke_deg=120.0, points=FEATHERING_POINTS, hinge_orders=("bend-twist", "twist-bend"),
                       notes=("the paper's v = 0 lag kinematics drop the in-plane displacement of a bent, twisted "
                              "section; the chain is rigid in its own chord plane (lag_kinematics = 'section', "
                              "docs/lag_kinematics.md)",)),
        ValidationCase("damped", "bending-lag with stiffness-proportional damping, zeta_w1 = 0.02 on both sides",
                       baseline(**UNCOUPLED), {"modal, 6 bending modes, exported joint damping": lag_modal},
                       "modal, 6 bending modes, exported joint damping", 5e-3, zeta=0.02),
        ValidationCase("paper-baseline", "Table 2 as printed (k_A^2 = 0.068c^2, e_A = -0.1c) against the chain", baseline(),
                       {"modal as printed, 2+1 modes": baseline(), "modal as printed, 12+10 modes":
                        baseline(bending_modes=12, torsion_modes=10)},
                       "modal as printed, 12+10 modes", None, order=1.0,
                       notes=("reported, not asserted: the chain has no trapeze term and its tension acts at the CG",)),
    )}


_CASE_KEYS = {"name", "description", "theta", "zeta", "tolerance", "growth_tolerance", "order", "points", "chain", "modal"}


def load_cases(path) -> dict[str, ValidationCase]:
    """User cases: [[case]] tables with name, points = [[Phi, s], ...], chain = {wing TOML}, modal = {wing TOML}."""
    try:
        document = tomllib.loads(Path(path).read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError("cases file", str(path), f"could not be read as TOML: {exc}") from None
    cases = {}
    for index, entry in enumerate(document.get("case", [])):
        unknown = set(entry) - _CASE_KEYS
        if unknown:
            raise ParameterError(f"case[{index}].{sorted(unknown)[0]}", "", f"unknown key; allowed: {', '.join(sorted(_CASE_KEYS))}")
        if "name" not in entry or "points" not in entry:
            raise ParameterError(f"case[{index}]", entry.get("name", "?"), "needs 'name' and 'points'")
        points = tuple((float(p), float(s)) for p, s in entry["points"])
        chain = wing_from_mapping(entry.get("chain", {}))
        modal = wing_from_mapping(entry.get("modal", entry.get("chain", {})))
        tolerance = _positive_or_none(f"case[{index}].tolerance", entry.get("tolerance"))
        growth_tolerance = _positive_or_none(f"case[{index}].growth_tolerance", entry.get("growth_tolerance", 0.01))
        label = "modal (user)"
        cases[entry["name"]] = ValidationCase(entry["name"], entry.get("description", "user case"), chain, {label: modal},
                                              label, tolerance, float(entry.get("order", 2.0)), growth_tolerance,
                                              float(entry.get("theta", 0.0)), float(entry.get("zeta", 0.0)), points)
    if not cases:
        raise ParameterError("cases file", str(path), "defines no [[case]]")
    return cases


def _positive_or_none(field_name: str, value):
    if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                              or not math.isfinite(value) or value <= 0):
        raise ParameterError(field_name, value, "must be a number > 0")
    return value
