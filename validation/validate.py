"""``flapwing validate`` and ``flapwing demo``: modal Floquet against the MuJoCo chain.

Every chain multiplier is a work item of a resumable sweep (local processes or Dask); the
modal values are cheap and computed in-process. Per case and point:

* the chain's continuous-time linearised monodromy (mjcf.continuous) for each N, doubling,
  extrapolated with the observed order (the case's measured order when not asymptotic);
* MuJoCo's own time-stepped map at the first N for three time steps (linearised monodromy
  by finite differences of rollouts), converging to the continuous value, and the
  rollout-fit estimator at the default step against it;
* max|mu| of each modal variant, its convergence in modes, the relative difference in
  growth on unstable points; verdict confusion counts on the grid (points within one
  cell of a modal boundary counted apart).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.ndimage import maximum_filter, minimum_filter

from flapwing.mjcf.calibration import DEFAULT_H_OMEGA_MAX, build_chain
from flapwing.mjcf.continuous import continuous_monodromy
from flapwing.mjcf.damping import damping_ratio_to_beta, equivalent_modal_damping
from flapwing.mjcf.growth import linearized_monodromy, rollout_growth
from flapwing.mjcf.motion import PrescribedMotion
from flapwing.modal.diagram import compute_diagram
from flapwing.modal.floquet import INSTABILITY_EPSILON, FlightCondition, floquet
from flapwing.modal.results import write_json_atomic, write_text_atomic

from . import plotting
from .cases import SPEC_POINT, ValidationCase, named_cases
from .extrapolation import observed_order, richardson
from .sweep import ResultStore, WorkItem, run_sweep

QUICK_SEGMENTS, FULL_SEGMENTS, GRID_SEGMENTS = (10, 20, 40), (20, 40, 80), 8


def chain_multiplier(wing, flap_stroke_deg: float, ratio: float, feather_stroke_deg: float, segments: int,
                     zeta: float, hinge_order: str = "bend-twist", h_omega_max: float | None = None) -> float:
    """max|mu| of the chain's linearised one-period map.

    h_omega_max None: the continuous-time map (mjcf.continuous); a number: MuJoCo's
    time-stepped map at that h omega_max, by forward differences of whole-period rollouts.
    """
    beta = damping_ratio_to_beta(zeta, ratio) if zeta else 0.0
    chain = build_chain(wing, segments, ratio, hinge_order, joint_damping_ratio=beta, h_omega_max=h_omega_max)
    condition = FlightCondition(flap_stroke_deg, ratio, feather_stroke_deg)
    if h_omega_max is None:
        return continuous_monodromy(chain, condition, wing.kinematics).max_multiplier
    return linearized_monodromy(PrescribedMotion(chain, condition, wing.kinematics), scheme="forward").max_multiplier


def rollout_fit(wing, flap_stroke_deg: float, ratio: float, feather_stroke_deg: float, segments: int, zeta: float) -> dict:
    """The second MuJoCo estimator: growth per period from restarted rollouts (subspace iteration), with its uncertainty."""
    beta = damping_ratio_to_beta(zeta, ratio) if zeta else 0.0
    chain = build_chain(wing, segments, ratio, joint_damping_ratio=beta)
    motion = PrescribedMotion(chain, FlightCondition(flap_stroke_deg, ratio, feather_stroke_deg), wing.kinematics)
    fit = rollout_growth(motion)
    return {"growth_per_period": fit.extra["growth_per_period"], "uncertainty": fit.extra["growth_uncertainty"],
            "periods_run": fit.extra["periods_run"]}


def _with_case_damping(wing, case: ValidationCase, ratio: float):
    """The modal wing with the case's joint damping, exported for its own mode count (SPEC 2.5)."""
    if not case.zeta:
        return wing
    return replace(wing, damping=equivalent_modal_damping(wing, ratio, damping_ratio_to_beta(case.zeta, ratio)))


def _modal_wing(case: ValidationCase, variant: str, ratio: float):
    """A case's modal variant with the case's damping (used by validate and record)."""
    return _with_case_damping(case.modal_variants[variant], case, ratio)


STEP_LADDER = (DEFAULT_H_OMEGA_MAX, 0.75, 0.375)  # h omega_max of MuJoCo's time-stepped map
MODE_LADDER = ((2, 1), (4, 2), (8, 4), (12, 6), (12, 10), (16, 12), (20, 16))


def _key(case, stroke, ratio, segments, hinge_order="bend-twist", h_omega_max=None):
    suffix = "" if hinge_order == "bend-twist" else f"/{hinge_order}"
    suffix += "" if h_omega_max is None else f"/h{h_omega_max:g}"
    return f"{case.name}/Phi{stroke:g}/s{ratio:g}/Theta{case.feather_stroke_deg:g}/N{segments}{suffix}"


def _runs(case, segments):
    """(stroke, ratio, N, hinge order, h omega_max) of every chain value a case needs."""
    runs = [(p, s, n, order, None) for p, s in case.points for n in segments for order in case.hinge_orders]
    runs += [(p, s, segments[0], case.hinge_orders[0], step) for p, s in case.points for step in STEP_LADDER]
    if case.grid:
        runs += [(p, s, GRID_SEGMENTS, case.hinge_orders[0], None) for p in case.grid[0] for s in case.grid[1]]
    return runs


def work_items(cases, segments) -> list[WorkItem]:
    items = {}
    for case in cases:
        for stroke, ratio, count, order, step in _runs(case, segments):
            key = _key(case, stroke, ratio, count, order, step)
            items[key] = WorkItem(key, chain_multiplier, (case.chain_wing, stroke, ratio, case.feather_stroke_deg, count,
                                                          case.zeta, order, step))
        for stroke, ratio in case.points:  # the rollout estimator against MuJoCo's linearised map, same N and h
            key = _key(case, stroke, ratio, segments[0]) + "/rollout-subspace"
            items[key] = WorkItem(key, rollout_fit, (case.chain_wing, stroke, ratio, case.feather_stroke_deg,
                                                     segments[0], case.zeta))
    return list(items.values())


def _value(results, case, stroke, ratio, count, hinge_order="bend-twist", h_omega_max=None):
    key = _key(case, stroke, ratio, count, hinge_order, h_omega_max)
    if "error" in results[key]:
        raise RuntimeError(f"{key} failed: {results[key]['error']}")
    return results[key]["value"]


def _mode_convergence(case, condition, ratio) -> dict:
    """max|mu| of the like-with-like modal variant against N_w + N_gamma, up to its own counts."""
    undamped = case.modal_variants[case.like_with_like]
    ladder = dict.fromkeys((b, t if undamped.torsion_modes else 0) for b, t in MODE_LADDER
                           if b <= max(undamped.bending_modes, 12) and t <= max(undamped.torsion_modes, 10))
    return {f"{b}+{t}": floquet(_with_case_damping(undamped.with_modes(b, t), case, ratio), condition).max_multiplier
            for b, t in ladder}


def _timestep_study(case, results, stroke, ratio, segments, continuous) -> dict:
    """MuJoCo's time-stepped map at the first N, extrapolated in h on its own, against the continuous one."""
    stepped = [_value(results, case, stroke, ratio, segments[0], case.hinge_orders[0], step) for step in STEP_LADDER]
    order = observed_order(stepped)
    limit = richardson(stepped, 1.0)[0] if order is not None and order > 0.3 else None
    errors = [value - continuous for value in stepped]
    return {"segments": segments[0], "h_omega_max": list(STEP_LADDER), "max_multiplier": stepped,
            "observed_order": order, "extrapolated": limit, "continuous": continuous,
            "extrapolated_vs_continuous": None if limit is None else limit / continuous - 1.0,
            "error_orders": [math.log2(abs(a / b)) if b != 0.0 else None for a, b in zip(errors, errors[1:])]}


def _point_report(case: ValidationCase, results: dict, segments, stroke: float, ratio: float) -> dict:
    condition = FlightCondition(stroke, ratio, case.feather_stroke_deg)
    modal = {label: floquet(_modal_wing(case, label, ratio), condition).max_multiplier for label in case.modal_variants}
    chain = [_value(results, case, stroke, ratio, n) for n in segments]
    extrapolated, order, observed = richardson(chain, case.order)
    reference = modal[case.like_with_like]
    unstable = reference > 1 + INSTABILITY_EPSILON
    growth_error = (math.log(extrapolated) / math.log(reference) - 1.0) if unstable and extrapolated > 1 else None
    other_orders = {order_name: dict(zip(map(str, segments), [_value(results, case, stroke, ratio, n, order_name)
                                                              for n in segments]))
                    for order_name in case.hinge_orders[1:]}
    timestep = _timestep_study(case, results, stroke, ratio, segments, chain[0])
    fit = results[_key(case, stroke, ratio, segments[0]) + "/rollout-subspace"]
    fit = fit.get("value", {"error": fit.get("error")})
    entry = {"flap_stroke_deg": stroke, "ratio": ratio, "feather_stroke_deg": case.feather_stroke_deg,
             "modal": modal, "chain": dict(zip(map(str, segments), chain)), "chain_extrapolated": extrapolated,
             "chain_other_hinge_orders": other_orders,
             "rollout_estimator": {"segments": segments[0], "h_omega_max": DEFAULT_H_OMEGA_MAX, **fit,
                                   "linearized_growth_per_period": math.log(timestep["max_multiplier"][0])},
             "timestep_study": timestep, "mode_convergence": _mode_convergence(case, condition, ratio),
             "extrapolation_order": order, "order_observed": observed, "observed_order": observed_order(chain),
             "relative_difference": {label: extrapolated / value - 1.0 for label, value in modal.items()},
             "growth_relative_error": growth_error}
    if case.tolerance is not None:
        entry["agrees"] = (abs(extrapolated / reference - 1.0) <= case.tolerance
                           and (growth_error is None or abs(growth_error) <= case.growth_tolerance))
    return entry


def case_report(case: ValidationCase, results: dict, segments) -> dict:
    points = [_point_report(case, results, segments, stroke, ratio) for stroke, ratio in case.points]
    report = {"case": case.name, "description": case.description, "tolerance": case.tolerance,
              "growth_tolerance": case.growth_tolerance, "zeta": case.zeta,
              "like_with_like": case.like_with_like, "points": points, "notes": list(case.notes)}
    if case.grid:
        report["grid"] = grid_report(case, results)
    report["passed"] = all(p.get("agrees", True) for p in points) and report.get("grid", {}).get("far_agreement", 1.0) == 1.0
    return report


def grid_report(case: ValidationCase, results: dict) -> dict:
    modal_wing = case.modal_variants[case.like_with_like]
    # 2 deg x 0.04 cells: the overlay and the one-cell boundary band (181 x 201 took 42 s at 6 + 4 modes)
    diagram = compute_diagram(modal_wing, case.feather_stroke_deg, np.linspace(0, 180, 91), np.linspace(0, 4, 101))
    as_int = diagram.unstable.astype(np.int8)
    near = maximum_filter(as_int, size=3) != minimum_filter(as_int, size=3)
    rows, confusion = [], {"far": {}, "near": {}}
    for stroke in case.grid[0]:
        for ratio in case.grid[1]:
            modal_value = floquet(modal_wing, FlightCondition(stroke, ratio, case.feather_stroke_deg)).max_multiplier
            chain_value = _value(results, case, stroke, ratio, GRID_SEGMENTS)
            i, j = int(np.argmin(np.abs(diagram.ratios - ratio))), int(np.argmin(np.abs(diagram.flap_strokes_deg - stroke)))
            is_near = bool(near[i, j])
            label = (f"modal {'unstable' if modal_value > 1 + INSTABILITY_EPSILON else 'stable'} / MuJoCo "
                     f"{'unstable' if chain_value > 1 + INSTABILITY_EPSILON else 'stable'}")
            bucket = confusion["near" if is_near else "far"]
            bucket[label] = bucket.get(label, 0) + 1
            rows.append({"flap_stroke_deg": stroke, "ratio": ratio, "modal": modal_value, "chain": chain_value,
                         "near_boundary": is_near})
    far = [r for r in rows if not r["near_boundary"]]
    agree = sum((r["modal"] > 1 + INSTABILITY_EPSILON) == (r["chain"] > 1 + INSTABILITY_EPSILON) for r in far)
    return {"segments": GRID_SEGMENTS, "points": rows, "confusion": confusion,
            "far_agreement": agree / max(len(far), 1), "diagram": diagram}


def run_validation(out, case_names=None, quick: bool = False, scheduler: str | None = None, extra_cases=None,
                   progress=None) -> dict:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    available = {**named_cases(), **(extra_cases or {})}
    cases = [available[name] for name in (case_names or list(available))]
    segments = QUICK_SEGMENTS if quick else FULL_SEGMENTS
    results = run_sweep(work_items(cases, segments), ResultStore(out / "points.jsonl"), scheduler, progress=progress)
    reports = [case_report(case, results, segments) for case in cases]
    figures = _figures(out, reports)
    for report in reports:
        report.get("grid", {}).pop("diagram", None)
    summary = {"cases": reports, "segments": list(segments), "quick": quick, "scheduler": scheduler, "figures": figures,
               "elapsed_seconds": time.perf_counter() - started}
    summary["passed"] = all(r["passed"] for r in reports)
    write_json_atomic(out / "report.json", summary)
    write_text_atomic(out / "report.md", _markdown(summary))
    return summary


def _figures(out: Path, reports) -> list[str]:
    names = []
    for report in reports:
        grid = report.get("grid")
        if grid:
            fig, axes = plotting.figure_grid(1, 1, width=5.5, height=4.5)
            ax = axes[0, 0]
            plotting.draw_diagram(ax, grid["diagram"], f"{report['case']}: modal diagram, MuJoCo verdicts (N = {grid['segments']})")
            for row in grid["points"]:
                unstable = row["chain"] > 1 + INSTABILITY_EPSILON
                ax.plot(row["flap_stroke_deg"], row["ratio"], "x" if unstable else "o",
                        color="tab:red" if unstable else "tab:blue", markersize=8, markerfacecolor="none")
            ax.plot([], [], "x", color="tab:red", label="MuJoCo unstable")
            ax.plot([], [], "o", color="tab:blue", markerfacecolor="none", label="MuJoCo stable")
            ax.legend(fontsize=7, loc="upper right")
            name = f"overlay_{report['case']}.png"
            plotting.save_figure(fig, out / name)
            names.append(name)
    fig, axes = plotting.figure_grid(1, 2, width=4.6, height=4.2)
    scatter, convergence = axes[0, 0], axes[0, 1]
    for report in reports:
        for point in report["points"]:
            modal = point["modal"][report["like_with_like"]]
            scatter.plot(math.log(modal), math.log(max(point["chain_extrapolated"], 1e-300)), "o",
                         label=f"{report['case']} Φ={point['flap_stroke_deg']:g}, s={point['ratio']:g}")
            counts = [int(n) for n in point["chain"]]
            errors = [abs(v / modal - 1.0) for v in point["chain"].values()]
            convergence.loglog(counts, np.maximum(errors, 1e-8), "o-",
                               label=f"{report['case']} Φ={point['flap_stroke_deg']:g}, s={point['ratio']:g}")
        for row in report.get("grid", {}).get("points", []):
            scatter.plot(math.log(row["modal"]), math.log(row["chain"]), ".", color="0.5")
    top = max(scatter.get_xlim()[1], scatter.get_ylim()[1])
    scatter.plot([0, top], [0, top], "k--", linewidth=0.8)
    scatter.set(xlabel="modal ln max|μ| (like with like)", ylabel="MuJoCo ln max|μ| (extrapolated; grid: N = 8)")
    counts = sorted({int(n) for report in reports for point in report["points"] for n in point["chain"]})
    if len(counts) > 1:   # guides: first and second order in N, from the top left
        top_error = convergence.get_ylim()[1] / 2
        for order, style in ((1, ":"), (2, "--")):
            convergence.loglog(counts, [top_error * (counts[0] / n) ** order for n in counts], style, color="0.4",
                               linewidth=0.8, label=f"order {order}")
    convergence.set(xlabel="segments N", ylabel="|max|μ|_chain / modal - 1|")
    scatter.legend(fontsize=6)
    convergence.legend(fontsize=6)
    plotting.save_figure(fig, out / "scatter_convergence.png")
    return names + ["scatter_convergence.png"]


def _markdown(summary: dict) -> str:
    lines = ["# flapwing validation: modal Floquet vs MuJoCo chain", "",
             f"Chain: continuous-time linearised monodromy (mjcf.continuous), N = {summary['segments']}, extrapolated "
             "with the observed order (the case's measured order where the values are not yet asymptotic); MuJoCo's "
             "time-stepped map at the first N for three time steps. "
             f"Overall: **{'passed' if summary['passed'] else 'FAILED'}** in {summary['elapsed_seconds']:.0f} s.", ""]
    for report in summary["cases"]:
        lines += [f"## {report['case']}: {report['description']}", ""]
        lines += [f"_{note}_" for note in report["notes"]]
        for point in report["points"]:
            lines += ["", f"Phi = {point['flap_stroke_deg']:g} deg, s = {point['ratio']:g}, Theta = {point['feather_stroke_deg']:g} deg",
                      "", "| model | max\\|mu\\| | chain vs it |", "|---|---|---|"]
            lines += [f"| {label} | {value:.5f} | {100 * point['relative_difference'][label]:+.2f} % |"
                      for label, value in point["modal"].items()]
            lines += [f"| MuJoCo chain N = {n} | {v:.5f} | |" for n, v in point["chain"].items()]
            if point["extrapolation_order"] is None:
                how = "converged in N to 1e-9"
            else:
                how = f"{'observed' if point['order_observed'] else 'measured'} order {point['extrapolation_order']:.2f}"
            lines += [f"| MuJoCo chain, extrapolated ({how}) | {point['chain_extrapolated']:.5f} | |", ""]
            for order, values in point["chain_other_hinge_orders"].items():
                limit, used, observed = richardson(list(values.values()), 1.0)
                order_text = "converged" if used is None else f"order {used:.2f}"
                tail = f"; extrapolated ({order_text}) {limit:.5f}" if observed else "; not monotone in N"
                lines.append(f"- chain with {order} hinges: " + ", ".join(f"N = {n}: {v:.5f}" for n, v in values.items()) + tail)
            fit = point["rollout_estimator"]
            if "growth_per_period" in fit:
                lines.append(f"- MuJoCo estimators at N = {fit['segments']}, h omega_max = {fit['h_omega_max']:g}: rollouts "
                             f"{fit['growth_per_period']:.6f} +- {fit['uncertainty']:.1e} per period "
                             f"({fit['periods_run']} periods) vs linearised {fit['linearized_growth_per_period']:.6f}")
            else:
                lines.append(f"- rollout estimator failed: {fit.get('error')}")
            study = point["timestep_study"]
            limit = ("" if study["extrapolated"] is None else f", observed order {study['observed_order']:.2f}, "
                     f"extrapolated {study['extrapolated']:.7f} ({study['extrapolated_vs_continuous']:+.1e} relative "
                     "from the continuous map)")
            lines.append(f"- MuJoCo time-stepped map (N = {study['segments']}, h omega_max "
                         + " / ".join(f"{h:g}" for h in study["h_omega_max"]) + "): "
                         + " / ".join(f"{v:.7f}" for v in study["max_multiplier"])
                         + f"{limit}; continuous-time map {study['continuous']:.7f}")
            lines.append("- modes (like-with-like): " + ", ".join(f"{k}: {v:.5f}" for k, v in point["mode_convergence"].items()))
            if point["growth_relative_error"] is not None:
                lines.append(f"- growth per period, chain vs like-with-like: {100 * point['growth_relative_error']:+.2f} %")
            if "agrees" in point:
                lines.append(f"- tolerance {100 * report['tolerance']:.1f} % on max|mu| and {100 * report['growth_tolerance']:.0f} % on the "
                             f"growth: {'agrees' if point['agrees'] else 'DISAGREES'}")
        if "grid" in report:
            grid = report["grid"]
            lines += ["", f"Verdicts (chain N = {grid['segments']}): agreement away from boundaries "
                      f"{100 * grid['far_agreement']:.0f} %; confusion {grid['confusion']}", "",
                      f"![overlay](overlay_{report['case']}.png)"]
        lines.append("")
    lines += ["![scatter and convergence](scatter_convergence.png)", ""]
    return "\n".join(lines)


def run_demo(out, quick: bool = False) -> dict:
    """The baseline cross-check: four cases (quick N ladder), report, figures and a recording."""
    from .recording import record

    summary = run_validation(out, ["bending-lag", "uncoupled", "coupled", "feathering"], quick=True)
    lag = named_cases()["bending-lag"]
    recording = record(Path(out) / "recording.rrd", lag.chain_wing, FlightCondition(*SPEC_POINT), segments=8 if quick else 10,
                       periods=4, modal_wing=lag.modal_variants["modal, 6 bending modes"])
    summary["recording"] = {"path": recording.path.name, "frames": int(recording.tau.size), "deformation_scale": recording.scale,
                            "entities": list(recording.entities), "fitted_growth_per_period": recording.growth_per_period}
    write_json_atomic(Path(out) / "report.json", summary)
    text = _markdown(summary) + (f"Recording: `{recording.path.name}` ({recording.tau.size} frames, deformation scale "
                                 f"{recording.scale:.3g}); open with `rerun {recording.path.name}`.\n")
    write_text_atomic(Path(out) / "report.md", text)
    return summary
