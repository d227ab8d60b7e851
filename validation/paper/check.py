"""The paper's stability diagrams judged against the section-rigid beam and the MuJoCo chain.

Per feathering stroke Theta, on one (Phi, s) mesh (modal.diagram.paper_axes):

* the paper's model as printed: one bending mode (Fig. 11) and 2 + 1 modes (Fig. 15), with
  its own k_A^2 = 0.068c^2 and e_A = -0.1c and v = 0 lag kinematics (Eqs. 20, 36);
* the same with converged modes (``printed-converged``), then like with like (k_A = 0,
  tension through the mass centre, e_A = e; docs/derivations/model.md, section 5) with the paper's
  lag kinematics (``paper``) and with section-rigid lag kinematics (``section``,
  docs/derivations/lag_kinematics.md), each also at more modes to measure their convergence; and the
  paper's own wing with section-rigid kinematics (``section-printed``);
* the chain (mjcf/diagrams/ladder.py), N = 20/40/80 extrapolated per point, at every point or
  (``adaptive``) on an adaptive mesh (mjcf/diagrams/adaptive.py).

Every diagram is a file in OUT/theta<T>/ (a modal.diagram file, or a chain diagram folder),
reused when its inputs match and resumed from its checkpoint otherwise. The verdicts are
compared by validation/paper/agreement.py; the chain diagrams are spot-checked against
the whole chain (validation/paper/spot_checks.py); Table 1's fliers and the hawkmoth example are
judged on the same models (validation/paper/fliers.py).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from flapwing.mjcf.diagrams.adaptive_mesh import AdaptiveMesh
from flapwing.mjcf.diagrams.ladder import SEGMENT_LADDER, compute_chain_diagram
from flapwing.mjcf.diagrams.sweep import ChainShortcuts
from flapwing.modal.definition.wing import WingDefinition, baseline
from flapwing.modal.diagram import StabilityDiagram, compute_diagram, paper_axes, run_locally
from flapwing.modal.results import to_json
from flapwing.validation.crosscheck.cases import ModalVariant
from flapwing.validation.paper import agreement, spot_checks, spot_records
from flapwing.validation.paper import fliers as flier_check
from flapwing.validation.paper.check_records import (
    CauseCount,
    ModelSummary,
    PaperCheckReport,
    ThetaCheck,
)
from flapwing.validation.paper.fliers import HawkmothCheck

THETAS = (0.0, 60.0, 120.0, 150.0)
DEFAULT_GRID = 121
# 12 + 10 against 16 + 12 on the 121 x 121 mesh: verdicts differ on at most a few points,
# all at tongue edges (docs/derivations/where_the_paper_is_wrong.md, section 3)
MODES = (12, 10)
CHECK_MODES = (16, 12)
CHAIN = "chain"
# The ladder from the paper as printed to the chain's continuum, one change per step
LADDER = ("printed", "printed-converged", "paper", "section")
CAUSES = {
    1: "modes (2+1 -> converged)",
    2: "trapeze term and tension line (k_A = 0, e_A = e)",
    3: "lag kinematics (v = 0 -> section-rigid)",
    4: "residual (section-rigid beam against the chain)",
}
COMPARED = ("single-mode", "printed", "printed-converged", "paper", "section", "section-printed")
# Judged in the thin-tongue band s > 1.5 by tongue: Fig. 11 (one mode), Figs. 14-15 (2 + 1)
# and the converged models; and the paper's own claim there, 2 + 1 against 12 + 10 modes
THIN_TONGUE_MODELS = ("single-mode", "printed", "printed-converged", "paper", "section")


@dataclass(frozen=True)
class PaperCheckSettings:
    """What a paper check computes.

    Attributes
    ----------
    thetas : tuple of float
        Theta, deg.
    grid : int
        Mesh points per side.
    segments : tuple of int
        The chain's N ladder.
    modes, check_modes : (int, int)
        N_w, N_gamma of the converged modal models and of their convergence check.
    spot : SpotPlan
        The spot checks per Theta.
    hawkmoth : Path or None
        The hawkmoth wing file (None: not judged).
    adaptive : AdaptiveMesh or None
        The chain diagrams of the paper's mesh on an adaptive mesh (mjcf/diagrams/adaptive_mesh.py;
        the spot checks then sample computed points only); None: every point.
    """

    thetas: tuple = THETAS
    grid: int = DEFAULT_GRID
    segments: tuple = SEGMENT_LADDER
    modes: tuple = MODES
    check_modes: tuple = CHECK_MODES
    spot: spot_checks.SpotPlan = field(default_factory=spot_checks.SpotPlan)
    hawkmoth: Path | None = None
    adaptive: AdaptiveMesh | None = None


@dataclass
class Progress:
    """Callbacks of a long run: a message per stage, rows of a diagram, sweep items.

    Attributes
    ----------
    stage : callable
        ``stage(message)``, or None.
    rows, items : callable or None
        ``rows(done, total)`` for a diagram's rows, ``items(done, total)`` for the spot
        checks.
    """

    stage: Callable[[str], None] | None = None
    rows: Callable[[int, int], None] | None = None
    items: Callable[[int, int], None] | None = None

    def say(self, message: str) -> None:
        """Report a stage (nothing when ``stage`` is None)."""
        if self.stage is not None:
            self.stage(message)


def modal_models(modes=MODES, check_modes=CHECK_MODES) -> tuple[ModalVariant, ...]:
    """The modal models of a paper check (module docstring), keyed.

    Parameters
    ----------
    modes, check_modes : (int, int)

    Returns
    -------
    tuple of ModalVariant
    """
    nw, ng = modes
    cw, cg = check_modes
    like = dict(area_gyration2=0.0)  # baseline e_A = e = -0.1c: the tension through the CG
    return (
        ModalVariant(
            "single-mode",
            "paper, 1 bending mode (Fig. 11)",
            baseline(bending_modes=1, torsion_modes=0),
        ),
        ModalVariant("printed", "paper as printed, 2+1 modes (Fig. 15)", baseline()),
        ModalVariant(
            "printed-converged",
            f"paper's settings, {nw}+{ng} modes",
            baseline(bending_modes=nw, torsion_modes=ng),
        ),
        ModalVariant(
            "paper",
            f"paper's v = 0, like with like, {nw}+{ng}",
            baseline(bending_modes=nw, torsion_modes=ng, **like),
        ),
        ModalVariant(
            "section",
            f"section-rigid, like with like, {nw}+{ng}",
            baseline(bending_modes=nw, torsion_modes=ng, lag_kinematics="section", **like),
        ),
        ModalVariant(
            "section-printed",
            f"section-rigid, paper's k_A and e_A, {nw}+{ng}",
            baseline(bending_modes=nw, torsion_modes=ng, lag_kinematics="section"),
        ),
        ModalVariant(
            "paper-check",
            f"paper's v = 0, like with like, {cw}+{cg}",
            baseline(bending_modes=cw, torsion_modes=cg, **like),
        ),
        ModalVariant(
            "section-check",
            f"section-rigid, like with like, {cw}+{cg}",
            baseline(bending_modes=cw, torsion_modes=cg, lag_kinematics="section", **like),
        ),
    )


def _normalised(data):
    return json.loads(to_json(data))


def _expected(wing: WingDefinition, theta: float, strokes, ratios, air=None) -> dict:
    def axis(values):
        return {"min": float(values[0]), "max": float(values[-1]), "count": len(values)}

    expected = {
        "wing": wing.describe(),
        "feather_stroke_deg": float(theta),
        "flap_strokes_deg": axis(strokes),
        "ratios": axis(ratios),
    }
    # vacuum files carry no "air" record: None matches them and refuses a diagram in air
    expected["air"] = None if air is None or air.is_vacuum else air.describe()
    return _normalised(expected)


def modal_diagram(
    path: Path,
    wing: WingDefinition,
    theta: float,
    strokes: np.ndarray,
    ratios: np.ndarray,
    runner=run_locally,
    rows=None,
    air=None,
) -> StabilityDiagram:
    """The modal diagram kept at ``path``: reused if its inputs match, else (re)computed.

    The sweep resumes from ``path`` with suffix ``.partial.npz`` (modal.diagram's
    checkpoint contract: one of other settings is refused, never overwritten).

    Parameters
    ----------
    path : Path
        The .npz file.
    wing : WingDefinition
    theta : float
        Theta, deg.
    strokes, ratios : ndarray
        The mesh.
    runner : callable
        The block runner.
    rows : callable, optional
        ``rows(done, total)``.
    air : AirCondition, optional
        The air around the wing (modal.air.stiffness); default vacuum.

    Returns
    -------
    StabilityDiagram
    """
    path = Path(path)
    expected = _expected(wing, theta, strokes, ratios, air)
    if path.exists():
        done = StabilityDiagram.load(path)
        if all(done.metadata.get(k) == v for k, v in expected.items()):
            return done
    partial = path.with_name(f"{path.stem}.partial.npz")
    diagram = compute_diagram(
        wing, theta, strokes, ratios, checkpoint=partial, progress=rows, runner=runner, air=air
    )
    diagram.save(path)
    partial.unlink(missing_ok=True)
    return diagram


def theta_folder(out: Path, theta: float) -> Path:
    """OUT/theta<T>: the diagrams of one Theta.

    Parameters
    ----------
    out : Path
    theta : float
    """
    return Path(out) / f"theta{theta:g}"


class _ChainStage:
    """compute_chain_diagram's progress: a message per N, rows through ``.rows``."""

    def __init__(self, progress: Progress, prefix: str):
        self.progress, self.prefix, self.rows = progress, prefix, progress.rows

    def __call__(self, message: str) -> None:
        self.progress.say(f"{self.prefix}{message}")


def chain_diagram(
    wing: WingDefinition,
    theta: float,
    segments: tuple,
    folder: Path,
    strokes: np.ndarray,
    ratios: np.ndarray,
    runner=run_locally,
    progress: Progress | None = None,
    prefix: str = "",
    adaptive: AdaptiveMesh | None = None,
) -> StabilityDiagram:
    """The chain's extrapolated diagram in ``folder`` (per-N files reused or resumed).

    Parameters
    ----------
    wing : WingDefinition
        Undamped.
    theta : float
    segments : tuple of int
    folder : Path
        Holds chain_N<N>.npz and the extrapolated diagram.npz.
    strokes, ratios : ndarray
    runner : callable
    progress : Progress, optional
    prefix : str, optional
        Put before each stage message.
    adaptive : AdaptiveMesh, optional
        Compute only near the boundaries (mjcf/diagrams/adaptive.py); default every point.

    Returns
    -------
    StabilityDiagram
    """
    progress = progress or Progress()
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    diagram = compute_chain_diagram(
        wing,
        theta,
        segments,
        folder,
        strokes,
        ratios,
        progress=_ChainStage(progress, prefix),
        runner=runner,
        shortcuts=ChainShortcuts(adaptive=adaptive),
    )
    diagram.save(folder / "diagram.npz")
    return diagram


def theta_diagrams(
    theta: float,
    settings: PaperCheckSettings,
    out: Path,
    runner=run_locally,
    progress: Progress | None = None,
) -> dict[str, StabilityDiagram]:
    """Every diagram of one Theta, by model key (``chain`` for the chain).

    Parameters
    ----------
    theta : float
    settings : PaperCheckSettings
    out : Path
    runner : callable
    progress : Progress, optional

    Returns
    -------
    dict of str to StabilityDiagram
    """
    progress = progress or Progress()
    strokes, ratios = paper_axes(settings.grid)
    folder = theta_folder(out, theta)
    diagrams = {}
    for variant in modal_models(settings.modes, settings.check_modes):
        progress.say(f"Θ = {theta:g}°: {variant.label}")
        diagrams[variant.key] = modal_diagram(
            folder / f"{variant.key}.npz",
            variant.wing,
            theta,
            strokes,
            ratios,
            runner,
            progress.rows,
        )
    diagrams[CHAIN] = chain_diagram(
        baseline(),
        theta,
        settings.segments,
        folder / CHAIN,
        strokes,
        ratios,
        runner,
        progress,
        f"Θ = {theta:g}°: ",
        settings.adaptive,
    )
    return diagrams


def segment_diagrams(out: Path, theta: float, segments: tuple) -> dict[int, StabilityDiagram]:
    """The reduced chain's diagram per N of one Theta (chain_N<N>.npz).

    Parameters
    ----------
    out : Path
    theta : float
    segments : tuple of int
    """
    folder = theta_folder(out, theta) / CHAIN
    return {n: StabilityDiagram.load(folder / f"chain_N{n}.npz") for n in segments}


def attribution(diagrams: dict) -> dict[str, CauseCount]:
    """Why the paper's verdict (2 + 1 modes as printed) differs from the chain's.

    Parameters
    ----------
    diagrams : dict of str to StabilityDiagram
        With the LADDER models and ``chain``.

    Returns
    -------
    dict of str to CauseCount
        Per cause of CAUSES (by its text): the point counts far from and near (within one
        cell of) a boundary of the paper's or the chain's diagram.
    """
    from flapwing.modal.diagram import near_boundary

    reference = diagrams[CHAIN].unstable
    cause = agreement.attribute_steps([diagrams[k].unstable for k in LADDER], reference)
    near = near_boundary(diagrams["printed"].unstable) | near_boundary(reference)
    return {
        text: CauseCount(
            far=int(((cause == k) & ~near).sum()), near=int(((cause == k) & near).sum())
        )
        for k, text in CAUSES.items()
    }


def thin_tongues(diagrams: dict, chain, ratios) -> dict[str, agreement.TongueAgreement]:
    """THIN_TONGUE_MODELS against the chain, and 2 + 1 against its converged modes, by tongue.

    Parameters
    ----------
    diagrams : dict of str to StabilityDiagram
        The models of :func:`theta_report`.
    chain : StabilityDiagram
        The reference.
    ratios : ndarray
        The mesh rows.

    Returns
    -------
    dict of str to TongueAgreement
        agreement.tongue_agreement per model, and ``printed-vs-converged``.
    """
    report = {
        key: agreement.tongue_agreement(diagrams[key].unstable, chain.unstable, ratios)
        for key in THIN_TONGUE_MODELS
    }
    report["printed-vs-converged"] = agreement.tongue_agreement(
        diagrams["printed"].unstable, diagrams["printed-converged"].unstable, ratios
    )
    return report


def theta_report(theta: float, diagrams: dict, settings: PaperCheckSettings) -> ThetaCheck:
    """The measured numbers of one Theta (no spot checks, no fliers).

    Parameters
    ----------
    theta : float
    diagrams : dict of str to StabilityDiagram
        :func:`theta_diagrams`.
    settings : PaperCheckSettings

    Returns
    -------
    ThetaCheck
        Without ``spot_checks``, ``fliers`` and ``hawkmoth`` (run_paper_check adds them).
    """
    chain = diagrams[CHAIN]
    strokes, ratios = chain.flap_strokes_deg, chain.ratios

    def regions(key, reference=CHAIN):
        return agreement.disagreement_regions(
            diagrams[key].unstable, diagrams[reference].unstable, strokes, ratios
        )

    def agree(key, reference):
        return agreement.verdict_agreement(diagrams[key].unstable, diagrams[reference].unstable)

    return ThetaCheck(
        theta_deg=float(theta),
        models=_model_summaries(diagrams, settings),
        agreement={key: agree(key, CHAIN) for key in COMPARED},
        mode_convergence={key: agree(key, f"{key}-check") for key in ("paper", "section")},
        thin_tongues=thin_tongues(diagrams, chain, ratios),
        paper_wrong=regions("printed"),
        paper_wrong_causes=attribution(diagrams),
        lag_kinematics=regions("paper"),
        section_residual=regions("section"),
        own_wing_corrected=agree("printed", "section-printed"),
        own_wing_corrected_regions=regions("printed", "section-printed"),
    )


def _model_summaries(diagrams: dict, settings: PaperCheckSettings) -> dict[str, ModelSummary]:
    """Each diagram's label, unstable fraction and time; the chain's extrapolation shares."""
    chain = diagrams[CHAIN]
    labels = {v.key: v.label for v in modal_models(settings.modes, settings.check_modes)}
    labels[CHAIN] = f"chain, N = {'/'.join(str(n) for n in settings.segments)} extrapolated"
    models = {
        key: ModelSummary(
            label=labels[key],
            unstable_fraction=float(d.unstable.mean()),
            seconds=float(d.metadata.get("elapsed_seconds", 0.0)),
        )
        for key, d in diagrams.items()
    }
    models[CHAIN] = replace(
        models[CHAIN],
        observed_order_fraction=chain.metadata["extrapolation"]["observed_fraction"],
        computed_fraction=chain.metadata.get("computed_fraction", 1.0),
    )
    return models


def hawkmoth_report(
    wing: WingDefinition,
    theta: float,
    settings: PaperCheckSettings,
    out: Path,
    runner=run_locally,
    progress: Progress | None = None,
) -> HawkmothCheck:
    """The hawkmoth example over Manduca's box at one Theta (validation/paper/fliers.py).

    Parameters
    ----------
    wing : WingDefinition
        As loaded from its file.
    theta : float
    settings : PaperCheckSettings
    out : Path
    runner : callable
    progress : Progress, optional

    Returns
    -------
    HawkmothCheck
        The models (key to label) and their verdicts (flier_check.judge_hawkmoth).
    """
    from flapwing.modal.definition.damping import ModalDamping

    progress = progress or Progress()
    strokes, ratios = flier_check.hawkmoth_mesh()
    variants = flier_check.hawkmoth_variants(wing, settings.modes)
    diagrams = {}
    for variant in variants:
        path = flier_check.hawkmoth_path(out, theta, variant.key)
        diagrams[variant.key] = modal_diagram(path, variant.wing, theta, strokes, ratios, runner)
    folder = flier_check.hawkmoth_path(out, theta, CHAIN).with_suffix("")
    diagrams[CHAIN] = chain_diagram(
        replace(wing, damping=ModalDamping(0.0)),
        theta,
        settings.segments,
        folder,
        strokes,
        ratios,
        runner,
        Progress(progress.stage),
        f"hawkmoth, Θ = {theta:g}°: ",
    )
    labels = {v.key: v.label for v in variants}
    labels[CHAIN] = "chain, undamped (the chain refuses the wing's 2 zeta I)"
    return HawkmothCheck(models=labels, verdicts=flier_check.judge_hawkmoth(diagrams))


def run_paper_check(
    settings: PaperCheckSettings,
    out: Path,
    runner=run_locally,
    scheduler: str | None = None,
    progress: Progress | None = None,
) -> tuple[PaperCheckReport, dict]:
    """Every diagram, spot check and judgement of a paper check.

    Parameters
    ----------
    settings : PaperCheckSettings
    out : Path
        The output folder (exists).
    runner : callable
        The diagrams' block runner.
    scheduler : str, optional
        A Dask scheduler address for the spot checks (default local processes).
    progress : Progress, optional

    Returns
    -------
    report : PaperCheckReport
        Strict-JSON-serialisable (modal.results.to_json).
    diagrams : dict of float to dict
        The diagrams per Theta, for the figures.
    """
    from flapwing.modal.wingfile.config import load_wing
    from flapwing.validation.runs.sweep import ResultStore, run_sweep

    progress = progress or Progress()
    out = Path(out)
    wing = baseline()
    diagrams = {
        theta: theta_diagrams(theta, settings, out, runner, progress) for theta in settings.thetas
    }
    items = []
    strokes, ratios = paper_axes(settings.grid)
    for theta in settings.thetas:
        first = segment_diagrams(out, theta, settings.segments[:1])[settings.segments[0]]
        items += spot_checks.spot_items(
            wing, theta, strokes, ratios, settings.segments, settings.spot, first.max_multiplier
        )
    progress.say(f"spot checks: {len(items)} chain values (resumable: {out / 'spot_checks.jsonl'})")
    results = run_sweep(
        items, ResultStore(out / "spot_checks.jsonl"), scheduler, progress=progress.items
    )
    hawkmoth = load_wing(settings.hawkmoth) if settings.hawkmoth else None
    entries = []
    for theta in settings.thetas:
        entries.append(
            replace(
                theta_report(theta, diagrams[theta], settings),
                spot_checks=spot_checks.compare(
                    results,
                    wing,
                    theta,
                    segment_diagrams(out, theta, settings.segments),
                    settings.spot,
                ),
                fliers=flier_check.judge_fliers(
                    {k: diagrams[theta][k] for k in (*COMPARED, CHAIN)}
                ),
                hawkmoth=None
                if hawkmoth is None
                else hawkmoth_report(hawkmoth, theta, settings, out, runner, progress),
            )
        )
    return PaperCheckReport(settings=_settings_record(settings), thetas=entries), diagrams


def _settings_record(settings: PaperCheckSettings) -> dict:
    return {
        "thetas_deg": list(settings.thetas),
        "grid": settings.grid,
        "segments": list(settings.segments),
        "modes": list(settings.modes),
        "check_modes": list(settings.check_modes),
        "spot_counts": list(settings.spot.counts),
        "stepped_points": settings.spot.stepped,
        "deep_points": settings.spot.deep,
        "seed": settings.spot.seed,
        "truncation_tolerance": spot_records.TRUNCATION_TOLERANCE,
        "magnus_tolerance": spot_checks.MAGNUS_TOLERANCE,
        "hawkmoth": None if settings.hawkmoth is None else str(settings.hawkmoth),
        "adaptive": None if settings.adaptive is None else settings.adaptive.describe(),
        "models": {
            v.key: {"label": v.label, "wing": v.wing.describe()}
            for v in modal_models(settings.modes, settings.check_modes)
        },
    }
