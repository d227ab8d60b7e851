"""The air study: every panel, comparison, the mu axis and the margins, one resumable run.

Per wing (wings.WINGS) and Theta: the panels (diagrams.panels), the fraction of the mesh each
finds unstable, the vacuum tongues by family and what each medium leaves of them
(families), the verdict agreement of modal in air against the chain in air, overall, away
from boundaries and near them (validation.paper.agreement), and spot checks of the chain's
reduced diagrams against the whole chain in air (validation.paper.spot_checks, kept in
OUT/spot_checks.jsonl). Per wing the (s, mu) diagram at Phi = Theta = 120 deg
(mass_ratio); for Manduca the margins at its operating point (margins).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from flapwing.modal.definition.conditions import INSTABILITY_EPSILON
from flapwing.modal.diagram import StabilityDiagram, paper_axes, run_locally
from flapwing.validation.paper import agreement, spot_checks
from flapwing.validation.paper.spot_records import SpotChecks
from flapwing.validation.runs.sweep import ResultStore, run_sweep

from . import families, margins, mass_ratio
from .diagrams import CHAIN_PANEL, PanelSettings, panel_folder, panels
from .wings import WINGS, StudyWing

# Spot checks per Theta at N = 20, 40, 80: the whole chain in air costs about 5 s, 20 s and
# 2 min a point (128-1024 Magnus steps); no time-stepped map (spot_checks, fluid)
AIR_SPOT = spot_checks.SpotPlan(counts=(30, 6, 2), stepped=0, deep=0)


@dataclass(frozen=True)
class AirStudySettings:
    """What an air study computes.

    Attributes
    ----------
    wings : tuple of str
        Keys of wings.WINGS.
    thetas : tuple of float
        Theta, deg.
    panels : PanelSettings
    spot : SpotPlan
    mass_ratio : MassRatioSettings or None
        None: no mu axis.
    margins : MarginSettings or None
        None: no margins (they are computed for Manduca only).
    """

    wings: tuple = ("table2", "manduca")
    thetas: tuple = (0.0, 120.0)
    panels: PanelSettings = field(default_factory=PanelSettings)
    spot: spot_checks.SpotPlan = AIR_SPOT
    mass_ratio: mass_ratio.MassRatioSettings | None = field(
        default_factory=mass_ratio.MassRatioSettings
    )
    margins: margins.MarginSettings | None = field(default_factory=margins.MarginSettings)


@dataclass(frozen=True)
class ThetaEntry:
    """The judgements of one wing and Theta.

    Attributes
    ----------
    wing : str
        Its key in wings.WINGS.
    theta_deg : float
    unstable_fraction : dict of str to float
        Per panel (diagrams.PANELS), the fraction of the mesh unstable.
    families : FamilySummary
    tongues : list of Tongue
        The vacuum tongues, largest first.
    modal_air_vs_chain_air : VerdictAgreement
        validation.paper.agreement.verdict_agreement of modal (model) against chain (reference).
    chain_resolved_fraction : float or None
    elapsed_seconds : dict of str to float or None
        Per panel, as its diagram recorded it.
    spot_checks : SpotChecks
        validation.paper.spot_checks.compare of the chain's reduced diagrams in air.
    """

    wing: str
    theta_deg: float
    unstable_fraction: dict[str, float]
    families: families.FamilySummary
    tongues: list[families.Tongue]
    modal_air_vs_chain_air: agreement.VerdictAgreement
    chain_resolved_fraction: float | None
    elapsed_seconds: dict[str, float | None]
    spot_checks: SpotChecks


@dataclass(frozen=True)
class MassRatioSummary:
    """What the (s, mu) diagram of one wing says.

    Attributes
    ----------
    flap_stroke_deg, feather_stroke_deg : float
    media_mass_ratios : dict of str to float
        mu of the wing in each medium of mass_ratio.MEDIA.
    mass_ratios : list of float
        The rows.
    unstable_fraction : list of float
        Per row, the fraction of s unstable.
    vacuum_unstable_fraction : float
    operating_ratio : float
        The wing file's s = f_w1/f.
    chain_agreement : VerdictAgreement
        verdict_agreement of the modal verdicts on the chain's sub-mesh against the chain's.
    """

    flap_stroke_deg: float
    feather_stroke_deg: float
    media_mass_ratios: dict[str, float]
    mass_ratios: list[float]
    unstable_fraction: list[float]
    vacuum_unstable_fraction: float
    operating_ratio: float
    chain_agreement: agreement.VerdictAgreement


@dataclass(frozen=True)
class Margins:
    """A wing's margins at its operating point (margins).

    Attributes
    ----------
    operating_point : OperatingPoint
    modal, chain : dict of str to MediumMargins
        Keyed ``vacuum`` and ``air``.
    damping_modal : list of ModeDamping
    damping_chain : dict of int to list of ModeDamping
        Per N.
    """

    operating_point: margins.OperatingPoint
    modal: dict[str, margins.MediumMargins]
    chain: dict[str, margins.MediumMargins]
    damping_modal: list[margins.ModeDamping]
    damping_chain: dict[int, list[margins.ModeDamping]]


@dataclass(frozen=True)
class AirStudyReport:
    """Everything the air study judged (strict JSON by :meth:`to_data`).

    Attributes
    ----------
    settings : AirStudySettings
    entries : list of ThetaEntry
    mass_ratio : dict of str to MassRatioSummary
        Per wing key.
    margins : Margins or None
        Manduca's.
    """

    settings: AirStudySettings
    entries: list[ThetaEntry]
    mass_ratio: dict[str, MassRatioSummary]
    margins: Margins | None

    def to_data(self) -> dict:
        """JSON-ready (modal.results.to_json): nested dataclasses as dicts."""
        return asdict(self)


@dataclass(frozen=True)
class StudyDiagrams:
    """The diagrams the figures are drawn from.

    Attributes
    ----------
    panels : dict of (str, float) to dict of str to StabilityDiagram
        Per (wing key, Theta), per panel.
    mass_ratio : dict of str to (MassRatioDiagram, MassRatioDiagram or None, dict)
        Per wing key: the modal diagram, the chain's and the media's mass ratios.
    """

    panels: dict
    mass_ratio: dict


def theta_entry(
    wing: StudyWing, theta: float, diagrams: dict, settings: AirStudySettings, spot: SpotChecks
) -> ThetaEntry:
    """The judgements of one wing and Theta (module docstring).

    Parameters
    ----------
    wing : StudyWing
    theta : float
    diagrams : dict of str to StabilityDiagram
        Keyed by diagrams.PANELS.
    settings : AirStudySettings
    spot : SpotChecks
        The spot checks' comparison (validation.paper.spot_checks.compare).

    Returns
    -------
    ThetaEntry
    """
    vacuum = diagrams["vacuum"]
    media = {k: v for k, v in diagrams.items() if k != "vacuum"}
    tongues = families.vacuum_tongues(wing.modal_wing(settings.panels.modes), theta, vacuum, media)
    chain = diagrams[CHAIN_PANEL]
    return ThetaEntry(
        wing=wing.key,
        theta_deg=float(theta),
        unstable_fraction={k: float(d.unstable.mean()) for k, d in diagrams.items()},
        families=families.family_summary(tongues, vacuum, media),
        tongues=tongues,
        modal_air_vs_chain_air=agreement.verdict_agreement(
            diagrams["air"].unstable, chain.unstable
        ),
        chain_resolved_fraction=chain.metadata.get("resolved_fraction"),
        elapsed_seconds={k: d.metadata.get("elapsed_seconds") for k, d in diagrams.items()},
        spot_checks=spot,
    )


def run_study(
    settings: AirStudySettings,
    out: Path,
    runner=run_locally,
    scheduler: str | None = None,
    say=None,
) -> tuple[AirStudyReport, StudyDiagrams]:
    """Every diagram and judgement of the air study.

    Parameters
    ----------
    settings : AirStudySettings
    out : Path
        The output folder (exists).
    runner : callable
        The diagrams' block runner.
    scheduler : str, optional
        A Dask scheduler for the spot checks (default local processes).
    say : callable, optional
        ``say(message)`` per stage.

    Returns
    -------
    report : AirStudyReport
    diagrams : StudyDiagrams
    """
    say = say or (lambda _message: None)
    out = Path(out)
    diagrams = {}
    for key in settings.wings:
        for theta in settings.thetas:
            diagrams[key, theta] = panels(WINGS[key], theta, settings.panels, out, runner, say)
    results = _spot_checks(settings, out, diagrams, scheduler, say)
    entries = []
    for (key, theta), panel in diagrams.items():
        wing = WINGS[key]
        spot = spot_checks.compare(
            results,
            wing.chain_wing(),
            theta,
            _per_segment(out, wing, theta, settings),
            settings.spot,
            fluid=wing.fluid(),
        )
        entries.append(theta_entry(wing, theta, panel, settings, spot))
    figures = StudyDiagrams(panels=diagrams, mass_ratio={})
    summaries = {}
    if settings.mass_ratio is not None:
        for key in settings.wings:
            say(f"{key}: the mass-ratio axis")
            figures.mass_ratio[key], summaries[key] = _mass_ratio(
                WINGS[key], settings.mass_ratio, out
            )
    found = None
    if settings.margins is not None and "manduca" in settings.wings:
        say("manduca: margins at the operating point")
        found = _margins(WINGS["manduca"], settings.margins, out)
    report = AirStudyReport(settings=settings, entries=entries, mass_ratio=summaries, margins=found)
    return report, figures


def _per_segment(out: Path, wing: StudyWing, theta: float, settings: AirStudySettings) -> dict:
    folder = panel_folder(out, wing, theta) / CHAIN_PANEL
    return {n: StabilityDiagram.load(folder / f"chain_N{n}.npz") for n in settings.panels.segments}


def _spot_checks(settings: AirStudySettings, out: Path, diagrams: dict, scheduler, say) -> dict:
    strokes, ratios = paper_axes(settings.panels.grid)
    first = settings.panels.segments[0]
    items = []
    for key, theta in diagrams:
        wing = WINGS[key]
        values = _per_segment(out, wing, theta, settings)[first].max_multiplier
        items += spot_checks.spot_items(
            wing.chain_wing(),
            theta,
            strokes,
            ratios,
            settings.panels.segments,
            settings.spot,
            values,
            wing.fluid(),
        )
    say(f"spot checks: {len(items)} whole-chain values in air ({out / 'spot_checks.jsonl'})")
    return run_sweep(items, ResultStore(out / "spot_checks.jsonl"), scheduler)


def _mass_ratio(wing: StudyWing, settings: mass_ratio.MassRatioSettings, out: Path):
    folder = Path(out) / wing.key / "mass-ratio"
    folder.mkdir(parents=True, exist_ok=True)
    modal = mass_ratio.modal_mass_ratio_diagram(wing, settings, folder / "modal.npz")
    chain = mass_ratio.chain_mass_ratio_diagram(wing, settings, folder / "chain")
    media = mass_ratio.media_mass_ratios(wing)
    summary = MassRatioSummary(
        flap_stroke_deg=settings.flap_stroke_deg,
        feather_stroke_deg=settings.feather_stroke_deg,
        media_mass_ratios=media,
        mass_ratios=[float(mu) for mu in modal.mass_ratios],
        unstable_fraction=[float(row.mean()) for row in modal.unstable],
        vacuum_unstable_fraction=float((modal.vacuum > 1.0 + INSTABILITY_EPSILON).mean()),
        operating_ratio=wing.physical.cantilever_frequency_ratio(),
        chain_agreement=sub_mesh_agreement(modal, chain),
    )
    return (modal, chain, media), summary


def sub_mesh_agreement(
    modal: mass_ratio.MassRatioDiagram, chain: mass_ratio.MassRatioDiagram
) -> agreement.VerdictAgreement:
    """The modal verdicts at the chain's sub-mesh points against the chain's.

    Parameters
    ----------
    modal, chain : MassRatioDiagram
        The chain's axes a subset of the modal's.

    Returns
    -------
    VerdictAgreement
        validation.paper.agreement.verdict_agreement (modal the model).
    """
    rows = [int(np.argmin(np.abs(modal.mass_ratios - mu))) for mu in chain.mass_ratios]
    columns = [int(np.argmin(np.abs(modal.ratios - s))) for s in chain.ratios]
    return agreement.verdict_agreement(modal.unstable[np.ix_(rows, columns)], chain.unstable)


def _margins(wing: StudyWing, settings: margins.MarginSettings, out: Path) -> Margins:
    point = margins.OperatingPoint.of(wing)
    return Margins(
        operating_point=point,
        modal=margins.modal_lines(wing, point, settings),
        chain=margins.chain_lines(wing, point, settings, Path(out) / wing.key / "margins"),
        damping_modal=margins.modal_damping_ratios(wing, point, settings),
        damping_chain={
            n: margins.chain_damping_ratios(wing, point, n, settings.reported_modes)
            for n in settings.segments[:2]
        },
    )
