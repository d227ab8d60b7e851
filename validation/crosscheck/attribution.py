"""Term-by-term attribution of chain-modal differences (docs/derivations/lag_kinematics.md).

Both models are put in the same frame-rate form (modal.beam.frame_form): the chain's matrices
are identified from MuJoCo (mjcf.linear.continuous), Eq. (36)'s are mapped onto the same terms.
Each row of the attribution switches one inertial term off on *both* sides and integrates
both with the same Magnus method; the chain is run at several N (continuous time, so
there is no time-step error) and extrapolated with its observed order. A term whose
removal closes the gap carries the difference; the terms with no time function at the
point (e.g. everything but w_y^2 at Theta = 0) are skipped.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np
from flapwing.mjcf.chain.model import BEND_TWIST, build_chain
from flapwing.mjcf.diagrams.ladder import SEGMENT_LADDER
from flapwing.mjcf.linear.continuous import identify
from flapwing.modal.beam.frame_form import (
    PAIRS,
    TERM_LABELS,
    FrameRateSystem,
    drive_states,
    frame_rates,
    magnus_monodromy,
    modal_frame_system,
)
from flapwing.modal.beam.modes import bending_modes, torsion_modes
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.solvers.extrapolation import observed_order, richardson
from flapwing.validation.crosscheck.cases import ValidationCase

MAGNUS_STEPS = 128  # measured Magnus error at N = 40, feathering: 3e-5 relative
SHARED_TERMS = (
    "Q_xx",
    "Q_yy",
    "Q_zz",
    "Q_xy",
    "L_z",
)  # the terms both models carry (the chain's others vanish)


def active_terms(condition: FlightCondition, kinematics) -> tuple[str, ...]:
    """The shared terms whose time function is not identically zero at this point.

    Parameters
    ----------
    condition : FlightCondition
        Phi and Theta of the drive.
    kinematics : Kinematics

    Returns
    -------
    tuple of str
        Keys of ``SHARED_TERMS`` whose w_i w_j or a_z exceeds 1e-12 somewhere on 64
        samples of the period.
    """
    samples = [
        frame_rates(drive)
        for drive in drive_states(condition, kinematics, np.linspace(0.0, 2.0 * math.pi, 64))
    ]
    velocity = np.array([w for w, _ in samples])
    acceleration = np.array([a for _, a in samples])
    functions = {
        "Q_xx": velocity[:, 0] ** 2,
        "Q_yy": velocity[:, 1] ** 2,
        "Q_zz": velocity[:, 2] ** 2,
        "Q_xy": velocity[:, 0] * velocity[:, 1],
        "L_z": acceleration[:, 2],
    }
    return tuple(term for term in SHARED_TERMS if np.abs(functions[term]).max() > 1e-12)


def _max_multiplier(system: FrameRateSystem, condition: FlightCondition, kinematics) -> float:
    return float(
        np.max(
            np.abs(np.linalg.eigvals(magnus_monodromy(system, condition, kinematics, MAGNUS_STEPS)))
        )
    )


@dataclass
class AttributionRow:
    """One row of the attribution: max|mu| with one term switched off on both sides.

    Attributes
    ----------
    switched_off : str
        ``"none"`` or a ``TERM_LABELS`` key.
    chain : dict of int to float
        N -> max|mu| of the chain.
    chain_limit : float or None
        Richardson limit in N (None: no asymptotic order observed).
    chain_order : float or None
        The order used (None: converged), or the observed order when not asymptotic.
    modal : dict of str to float
        Modal variant key -> max|mu|.
    """

    switched_off: str  # "none" or a TERM_LABELS key
    chain: dict  # N -> max|mu|
    chain_limit: float | None
    chain_order: float | None
    modal: dict  # variant -> max|mu|

    def gap(self, variant: str) -> float | None:
        """Relative difference chain limit / modal variant - 1.

        Parameters
        ----------
        variant : str
            A key of ``modal``.

        Returns
        -------
        float or None
            None when the chain has no limit.
        """
        return None if self.chain_limit is None else self.chain_limit / self.modal[variant] - 1.0


@dataclass
class Attribution:
    """The attribution table of one case at one point.

    Attributes
    ----------
    case : str
    condition : dict
        The ``FlightCondition`` as a dict (Phi and Theta in degrees, s).
    segments : tuple of int
        The chain's N ladder.
    hinge_order : str
    rows : list of AttributionRow
        First the row with nothing switched off.
    seconds : float
        Wall time of the computation.
    labels : dict of str to str
        Variant key -> display label.
    """

    case: str
    condition: dict
    segments: tuple
    hinge_order: str
    rows: list
    seconds: float
    labels: dict  # variant key -> display label

    def to_dict(self) -> dict:
        """The JSON record, each row with its ``gaps`` per modal variant."""
        return {
            **asdict(self),
            "rows": [
                {**asdict(row), "gaps": {v: row.gap(v) for v in row.modal}} for row in self.rows
            ],
        }


def attribute(
    case: ValidationCase,
    point=None,
    segments=SEGMENT_LADDER,
    hinge_order: str = BEND_TWIST,
    progress=None,
) -> Attribution:
    """The attribution table of one case at one point (default: its first point).

    Parameters
    ----------
    case : ValidationCase
        Its chain wing, variants and Theta.
    point : tuple of (float, float), optional
        (Phi in degrees, s); default the case's first point.
    segments : sequence of int, optional
        The chain's N ladder (default 20, 40, 80).
    hinge_order : {"bend-twist", "twist-bend"}, optional
    progress : callable, optional
        ``progress(message)`` after each chain value.

    Returns
    -------
    Attribution
    """
    started = time.perf_counter()
    stroke, ratio = point or case.points[0]
    condition = FlightCondition(stroke, ratio, case.feather_stroke_deg)
    kinematics = case.chain_wing.kinematics
    terms = active_terms(condition, kinematics)
    variants = ("none", *terms)
    modal_systems = {v.key: modal_frame_system(v.wing, ratio) for v in case.variants}
    chain_values = {variant: {} for variant in variants}
    for count in segments:
        system = identify(build_chain(case.chain_wing, count, ratio, hinge_order))
        for variant in variants:
            switched = system if variant == "none" else system.without(variant)
            chain_values[variant][count] = _max_multiplier(switched, condition, kinematics)
            if progress:
                progress(f"N = {count}, {variant} off")
    rows = []
    for variant in variants:
        values = [chain_values[variant][n] for n in segments]
        limit, order, observed = richardson(values, 1.0)
        limit, order = (limit, order) if observed else (None, observed_order(values))
        modal = {
            label: _max_multiplier(
                system if variant == "none" else system.without(variant), condition, kinematics
            )
            for label, system in modal_systems.items()
        }
        rows.append(AttributionRow(variant, chain_values[variant], limit, order, modal))
    return Attribution(
        case.name,
        asdict(condition),
        tuple(segments),
        hinge_order,
        rows,
        time.perf_counter() - started,
        {v.key: v.label for v in case.variants},
    )


def projection_matrix(layout, wing) -> np.ndarray:
    """Chain hinge angles of the wing's assumed modes: q_chain = T (q_gamma, q_w).

    Each body takes the slope w' and twist gamma of the modes at its spanwise midpoint; a
    hinge angle is the difference between its body and the one inboard (the root piece is
    clamped). The Ritz projection T^T A T of a chain matrix A is then comparable entry by
    entry with the modal one, up to O(D) sampling error.

    Parameters
    ----------
    layout : ChainLayout
    wing : WingDefinition
        Its mode counts (N_gamma, N_w) set the columns.

    Returns
    -------
    ndarray, shape (2N, N_gamma + N_w)
        Rows: the N bending hinges, then the N torsion hinges; columns (q_gamma, q_w).
    """
    starts = layout.spring_stations()
    middles = starts + 0.5 * layout.body_lengths()
    count, n_g = layout.segments, wing.torsion_modes

    def hinge_angles(body_angles):
        return np.diff(
            np.concatenate([np.zeros((body_angles.shape[0], 1)), body_angles], axis=1), axis=1
        ).T

    projection = np.zeros((2 * count, wing.mode_count))
    projection[:count, n_g:] = hinge_angles(bending_modes(wing.bending_modes, middles, 1))
    projection[count:, :n_g] = hinge_angles(torsion_modes(n_g, middles))
    return projection


def projected_differences(chain_wing, modal_wings: dict, ratio: float, segments: int = 80) -> dict:
    """|| T^T A_chain T - A_modal || / || A_modal || per term and block, for each modal wing.

    The modal wings must share their mode counts (they set T). Norms are Frobenius norms of
    the gamma-gamma, gamma-w and w-w blocks; a block that is zero in the modal model is
    measured against the whole modal matrix.

    Parameters
    ----------
    chain_wing : WingDefinition
        The chain's wing.
    modal_wings : dict of str to WingDefinition
        Label -> modal wing; the first one's mode counts set T.
    ratio : float
        s = omega_w1/omega.
    segments : int, optional
        N of the chain (default 80).

    Returns
    -------
    dict
        ``segments``, ``modes`` (``"N_w+N_gamma"``) and ``differences``: label -> term ->
        block -> relative Frobenius difference.
    """
    chain = build_chain(chain_wing, segments, ratio)
    system = identify(chain)
    first = next(iter(modal_wings.values()))
    projection = projection_matrix(chain.layout, first)
    n_g = first.torsion_modes
    blocks = {
        "gamma-gamma": (slice(None, n_g), slice(None, n_g)),
        "gamma-w": (slice(None, n_g), slice(n_g, None)),
        "w-w": (slice(n_g, None), slice(n_g, None)),
    }

    def named(frame: FrameRateSystem) -> dict:
        terms = {"mass": frame.mass, "K_e": frame.elastic_stiffness}
        terms.update(
            {
                term: frame.centrifugal[PAIRS.index(tuple("xyz".index(a) for a in term[2:]))]
                for term in SHARED_TERMS
                if term.startswith("Q_")
            }
        )
        terms["L_z"] = frame.euler[2]
        return terms

    chain_terms = {
        name: projection.T @ matrix @ projection for name, matrix in named(system).items()
    }
    report = {}
    for label, wing in modal_wings.items():
        modal_terms = named(modal_frame_system(wing, ratio))
        report[label] = {}
        for name, modal in modal_terms.items():
            whole = np.linalg.norm(modal)
            report[label][name] = {
                block: float(
                    np.linalg.norm(chain_terms[name][rows, cols] - modal[rows, cols])
                    / (
                        np.linalg.norm(modal[rows, cols])
                        if np.linalg.norm(modal[rows, cols]) > 1e-9 * whole
                        else whole
                    )
                )
                for block, (rows, cols) in blocks.items()
            }
    return {
        "segments": segments,
        "modes": f"{first.bending_modes}+{first.torsion_modes}",
        "differences": report,
    }


def projection_markdown(projected: dict) -> str:
    """Markdown tables of :func:`projected_differences`, in percent.

    Parameters
    ----------
    projected : dict
        The result of :func:`projected_differences`.

    Returns
    -------
    str
    """
    lines = [
        f"Ritz projection of the chain (N = {projected['segments']}) onto {projected['modes']} "
        "assumed modes: "
        "relative difference per term and block (chain projected vs modal).",
        "",
    ]
    for label, terms in projected["differences"].items():
        lines += [f"**{label}**", "", "| term | gamma-gamma | gamma-w | w-w |", "|---|---|---|---|"]
        lines += [
            f"| {name} | " + " | ".join(f"{100 * value:.1f} %" for value in blocks.values()) + " |"
            for name, blocks in terms.items()
        ]
        lines.append("")
    return "\n".join(lines)


def markdown(attribution: Attribution) -> str:
    """The attribution table as Markdown: chain ladder, limit and the gap per variant.

    Parameters
    ----------
    attribution : Attribution

    Returns
    -------
    str
    """
    condition = attribution.condition
    variants = list(attribution.rows[0].modal)
    lines = [
        f"### {attribution.case}: Phi = {condition['flap_stroke_deg']:g} deg, s = "
        f"{condition['cantilever_frequency_ratio']:g}, Theta = "
        f"{condition['feather_stroke_deg']:g} deg "
        f"(chain {attribution.hinge_order}, continuous time, Magnus {MAGNUS_STEPS} steps)",
        "",
        "max|mu| with one inertial term switched off on both sides; the chain extrapolated with "
        "its observed "
        "order in N. Gap = chain limit / modal - 1.",
        "",
        "| term off | "
        + " | ".join(f"chain N = {n}" for n in attribution.segments)
        + " | chain limit (order) | "
        + " | ".join(f"{attribution.labels[v]} (gap)" for v in variants)
        + " |",
        "|---|" + "---|" * (len(attribution.segments) + 1 + len(variants)),
    ]
    for row in attribution.rows:
        label = (
            "none"
            if row.switched_off == "none"
            else f"{row.switched_off}: {TERM_LABELS[row.switched_off]}"
        )
        if row.chain_limit is None:
            limit = "not asymptotic"
        else:
            order = "converged" if row.chain_order is None else f"{row.chain_order:.2f}"
            limit = f"{row.chain_limit:.5f} ({order})"
        gaps = [
            f"{row.modal[v]:.5f} ({'n/a' if row.gap(v) is None else f'{100 * row.gap(v):+.2f} %'})"
            for v in variants
        ]
        lines.append(
            f"| {label} | "
            + " | ".join(f"{row.chain[n]:.5f}" for n in attribution.segments)
            + f" | {limit} | "
            + " | ".join(gaps)
            + " |"
        )
    lines += ["", f"({attribution.seconds:.0f} s)"]
    return "\n".join(lines)


def run_attribution(
    case_names, segments, projection_segments: int, hinge_order: str, out, progress=None
) -> str:
    """The attribution report (Markdown, JSON beside it) for the named cases.

    Parameters
    ----------
    case_names : sequence of str
        Built-in case names (validation.crosscheck.cases.named_cases).
    segments : sequence of int
        The chain's N ladder for :func:`attribute`.
    projection_segments : int
        N of the chain for :func:`projected_differences`.
    hinge_order : {"bend-twist", "twist-bend"}
    out : str or Path
        The Markdown file; the JSON is written beside it with the suffix ``.json``.
    progress : callable, optional
        ``progress(message)`` after each chain value.

    Returns
    -------
    str
        The Markdown text written.

    Raises
    ------
    ParameterError
        If a case name is unknown.
    """
    from pathlib import Path

    from flapwing.modal.definition.errors import ParameterError
    from flapwing.modal.provenance import markdown_footer, provenance
    from flapwing.modal.results import write_json_atomic, write_text_atomic
    from flapwing.validation.crosscheck.cases import named_cases

    cases = named_cases()
    unknown = [name for name in case_names if name not in cases]
    if unknown:
        raise ParameterError("--case", unknown[0], f"unknown case; choose from {', '.join(cases)}")
    sections, records = [], []
    for name in case_names:
        case = cases[name]
        attribution = attribute(case, segments=segments, hinge_order=hinge_order, progress=progress)
        projected = projected_differences(
            case.chain_wing, projection_wings(case), case.points[0][1], projection_segments
        )
        sections += [markdown(attribution), "", projection_markdown(projected)]
        records.append({**attribution.to_dict(), "projection": projected})
    text = "\n".join([HEADER, *sections]) + markdown_footer()
    out = Path(out)
    write_text_atomic(out, text)
    write_json_atomic(out.with_suffix(".json"), {"cases": records, "provenance": provenance()})
    return text


HEADER = (
    "# Term-by-term attribution of chain-modal differences\n\nGenerated by `flapwing attribute`; "
    "the derivation "
    "and the conclusions are in `docs/derivations/lag_kinematics.md`. Both sides use the same Magnus "
    "integration (128 "
    "steps per period; at 20 + 16 modes the modal value is then 4e-5 below the splitting "
    "solver's).\n"
)
PROJECTION_MODES = (3, 2)  # few modes: the Ritz sampling error grows with the mode number


def projection_wings(case: ValidationCase) -> dict:
    """The case's like-with-like wing, paper's and section-rigid lag kinematics, 3+2 modes.

    Parameters
    ----------
    case : ValidationCase

    Returns
    -------
    dict of str to WingDefinition
        Label -> wing with ``lag_kinematics`` "paper" and "section".
    """
    from dataclasses import replace

    wing = case.reference.wing.with_modes(*PROJECTION_MODES)
    return {
        "paper lag kinematics (v = 0)": replace(wing, lag_kinematics="paper"),
        "section-rigid lag kinematics": replace(wing, lag_kinematics="section"),
    }
