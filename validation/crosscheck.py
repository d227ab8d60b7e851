"""The baseline cross-check (``flapwing demo``): modal Floquet against the MuJoCo chain.

A first slice of the validation suite (issue 4): two SPEC 3.1 cases at the SPEC point,
a coarse verdict comparison over the (Phi, s) plane, a report (JSON + Markdown), the
overlay and scatter figures, and a Rerun recording of the chain.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from flapwing.mjcf.calibration import build_chain
from flapwing.mjcf.growth import linearized_monodromy
from flapwing.mjcf.motion import PrescribedMotion
from flapwing.modal.diagram import compute_diagram
from flapwing.modal.floquet import INSTABILITY_EPSILON, FlightCondition, floquet
from flapwing.modal.results import write_json_atomic, write_text_atomic
from flapwing.modal.wing import WingDefinition, baseline

from . import plotting
from .recording import record

SPEC_POINT = FlightCondition(180.0, 0.873, 0.0)


@dataclass(frozen=True)
class Case:
    name: str
    description: str
    chain_wing: WingDefinition
    modal_variants: dict          # label -> modal wing (converged modes)
    like_with_like: str           # the variant the chain should match
    tolerance: float | None       # relative tolerance on max|mu| (None: reported, not asserted)
    order: float = 2.0            # measured convergence order in N (docs/chain_convergence.md)


CASES = {
    "bending-lag": Case("bending-lag", "single bending family, Theta = 0, e = e_A = 0 (lag-like, theta = pi/2)",
                        baseline(cg_offset=0.0, centroid_offset=0.0),
                        {"modal, 6 bending modes": baseline(cg_offset=0.0, centroid_offset=0.0, bending_modes=6, torsion_modes=0)},
                        "modal, 6 bending modes", 5e-3),
    "uncoupled": Case("uncoupled", "e = e_A = 0, k_A = 0, Theta = 0: bending and torsion families, each a Mathieu equation",
                      baseline(cg_offset=0.0, centroid_offset=0.0),
                      {"modal, 6 + 4 modes, k_A = 0": baseline(cg_offset=0.0, centroid_offset=0.0, area_gyration2=0.0,
                                                               bending_modes=6, torsion_modes=4)},
                      "modal, 6 + 4 modes, k_A = 0", 5e-3),
    "coupled": Case("coupled", "baseline CG offset e = -0.1c, Theta = 0 (SPEC 2.4)", baseline(),
                    {"modal as printed (k_A^2 = 0.068c^2, e_A = -0.1c), 12+10 modes": baseline(bending_modes=12, torsion_modes=10),
                     "modal like-with-like (e_A = e, k_A = 0), 12+10 modes": baseline(area_gyration2=0.0, bending_modes=12, torsion_modes=10),
                     "modal, paper's 2+1 modes as printed": baseline()},
                    "modal like-with-like (e_A = e, k_A = 0), 12+10 modes", None, order=1.0),
}


def chain_multiplier(wing: WingDefinition, condition: FlightCondition, segments: int) -> float:
    chain = build_chain(wing, segments, condition.cantilever_frequency_ratio)
    return linearized_monodromy(PrescribedMotion(chain, condition, wing.kinematics), scheme="forward").max_multiplier


def compare_case(case: Case, condition: FlightCondition, segments=(10, 20)) -> dict:
    """max|mu| of every modal variant and of the chain (N ladder + Richardson, order 2)."""
    modal = {label: floquet(wing, condition).max_multiplier for label, wing in case.modal_variants.items()}
    chain = [chain_multiplier(case.chain_wing, condition, n) for n in segments]
    richardson = chain[-1] + (chain[-1] - chain[-2]) / (2.0**case.order - 1.0)
    reference = modal[case.like_with_like]
    record = {"case": case.name, "description": case.description, "condition": condition.__dict__,
              "modal": modal, "chain": dict(zip(map(str, segments), chain)), "chain_richardson": richardson,
              "richardson_order": case.order,
              "relative_difference_to_like_with_like": richardson / reference - 1.0,
              "relative_difference_by_variant": {label: richardson / value - 1.0 for label, value in modal.items()},
              "growth_per_period": {"chain": math.log(richardson), "like_with_like": math.log(reference)}}
    if case.tolerance is not None:
        record["tolerance"] = case.tolerance
        record["agrees"] = abs(record["relative_difference_to_like_with_like"]) <= case.tolerance
    return record


def verdict_grid(case: Case, strokes, ratios, segments: int, boundary_cells: int = 1) -> dict:
    """MuJoCo verdicts at coarse points against the modal diagram, near-boundary points apart."""
    modal_wing = case.modal_variants[case.like_with_like]
    fine = compute_diagram(modal_wing, 0.0, np.linspace(0, 180, 181), np.linspace(0, 4, 201))
    from scipy.ndimage import maximum_filter, minimum_filter

    as_int = fine.unstable.astype(np.int8)
    window = 2 * boundary_cells + 1
    near = maximum_filter(as_int, size=window) != minimum_filter(as_int, size=window)
    rows = []
    for stroke in strokes:
        for ratio in ratios:
            condition = FlightCondition(stroke, ratio)
            modal_value = floquet(modal_wing, condition).max_multiplier
            chain_value = chain_multiplier(case.chain_wing, condition, segments)
            i, j = int(np.argmin(np.abs(fine.ratios - ratio))), int(np.argmin(np.abs(fine.flap_strokes_deg - stroke)))
            rows.append({"flap_stroke_deg": stroke, "ratio": ratio, "modal": modal_value, "chain": chain_value,
                         "near_boundary": bool(near[i, j])})
    confusion = {"far": {}, "near": {}}
    for row in rows:
        key = f"modal {'unstable' if row['modal'] > 1 + INSTABILITY_EPSILON else 'stable'} / mujoco " \
              f"{'unstable' if row['chain'] > 1 + INSTABILITY_EPSILON else 'stable'}"
        bucket = confusion["near" if row["near_boundary"] else "far"]
        bucket[key] = bucket.get(key, 0) + 1
    far = [r for r in rows if not r["near_boundary"]]
    agreement = sum((r["modal"] > 1 + INSTABILITY_EPSILON) == (r["chain"] > 1 + INSTABILITY_EPSILON) for r in far)
    return {"segments": segments, "points": rows, "confusion": confusion,
            "far_from_boundary_agreement": agreement / max(len(far), 1), "diagram": fine}


def run_demo(out, quick: bool = False) -> dict:
    """The baseline cross-check: report.json, report.md, overlay.png, scatter.png, recording.rrd."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    segments = (8, 16) if quick else (10, 20)
    comparisons = [compare_case(CASES[name], SPEC_POINT, segments) for name in ("bending-lag", "uncoupled", "coupled")]
    grid = verdict_grid(CASES["uncoupled"], (60.0, 120.0, 180.0) if quick else (60.0, 100.0, 140.0, 180.0),
                        (0.5, 0.9, 1.5) if quick else (0.4, 0.8, 0.9, 1.2, 2.0), segments=8)
    diagram = grid.pop("diagram")
    _overlay(out / "overlay.png", diagram, grid)
    _scatter(out / "scatter.png", grid, comparisons)
    recording = record(out / "recording.rrd", CASES["bending-lag"].chain_wing, SPEC_POINT, segments=8 if quick else 10,
                       periods=4, modal_wing=CASES["bending-lag"].modal_variants["modal, 6 bending modes"])
    report = {"comparisons": comparisons, "verdict_grid": grid, "recording": {
        "path": recording.path.name, "frames": int(recording.tau.size), "deformation_scale": recording.scale,
        "entities": list(recording.entities), "fitted_growth_per_period": recording.growth_per_period},
        "elapsed_seconds": time.perf_counter() - started, "quick": quick}
    report["passed"] = all(c.get("agrees", True) for c in comparisons) and grid["far_from_boundary_agreement"] == 1.0
    write_json_atomic(out / "report.json", report)
    write_text_atomic(out / "report.md", _markdown(report))
    return report


def _overlay(path, diagram, grid):
    fig, axes = plotting.figure_grid(1, 1, width=5.5, height=4.5)
    ax = axes[0, 0]
    plotting.draw_diagram(ax, diagram, "uncoupled: modal diagram, MuJoCo verdicts (N = 8)")
    for row in grid["points"]:
        unstable = row["chain"] > 1 + INSTABILITY_EPSILON
        ax.plot(row["flap_stroke_deg"], row["ratio"], "x" if unstable else "o", color="tab:red" if unstable else "tab:blue",
                markersize=8, markerfacecolor="none")
    ax.plot([], [], "x", color="tab:red", label="MuJoCo unstable")
    ax.plot([], [], "o", color="tab:blue", markerfacecolor="none", label="MuJoCo stable")
    ax.legend(fontsize=7, loc="upper right")
    plotting.save_figure(fig, path)


def _scatter(path, grid, comparisons):
    fig, axes = plotting.figure_grid(1, 1, width=4.5, height=4.2)
    ax = axes[0, 0]
    modal = np.log([r["modal"] for r in grid["points"]])
    chain = np.log([r["chain"] for r in grid["points"]])
    ax.plot(modal, chain, "o", label="verdict grid (N = 8)")
    for c in comparisons:
        ax.plot(math.log(c["modal"][CASES[c["case"]].like_with_like]), math.log(c["chain_richardson"]), "s", label=f"{c['case']} (Richardson)")
    top = max(modal.max(), chain.max(), 0.05) * 1.1
    ax.plot([0, top], [0, top], "k--", linewidth=0.8)
    ax.set(xlabel="modal growth per period ln max|μ|", ylabel="MuJoCo growth per period")
    ax.legend(fontsize=7)
    plotting.save_figure(fig, path)


def _markdown(report: dict) -> str:
    lines = ["# flapwing baseline cross-check", "", f"Point: Phi = {SPEC_POINT.flap_stroke_deg:g} deg, s = "
             f"{SPEC_POINT.cantilever_frequency_ratio}, Theta = 0. Chain: linearised monodromy (forward differences), "
             "Richardson in N with each case's measured order (2 uncoupled, 1 coupled: docs/chain_convergence.md).", ""]
    for c in report["comparisons"]:
        lines += [f"## {c['case']}: {c['description']}", "", "| model | max\\|mu\\| |", "|---|---|"]
        lines += [f"| {label} | {value:.5f} |" for label, value in c["modal"].items()]
        lines += [f"| MuJoCo chain N = {n} | {value:.5f} |" for n, value in c["chain"].items()]
        lines += [f"| MuJoCo chain, Richardson (order {c['richardson_order']:g}) | {c['chain_richardson']:.5f} |", ""]
        lines += [f"- chain vs {label}: {100 * d:+.2f} %" for label, d in c["relative_difference_by_variant"].items()]
        if "agrees" in c:
            lines.append(f"- tolerance {100 * c['tolerance']:.1f} %: {'agrees' if c['agrees'] else 'DISAGREES'}")
        lines.append("")
    grid = report["verdict_grid"]
    lines += ["## Verdicts on a coarse grid (uncoupled, chain N = 8)", "",
              f"Agreement away from boundaries: {100 * grid['far_from_boundary_agreement']:.0f} %. Confusion counts: "
              f"{grid['confusion']}", "", "![overlay](overlay.png) ![scatter](scatter.png)", "",
              f"Recording: `{report['recording']['path']}` ({report['recording']['frames']} frames, deformation scale "
              f"{report['recording']['deformation_scale']:.3g}); open with `rerun {report['recording']['path']}`.", ""]
    return "\n".join(lines)
