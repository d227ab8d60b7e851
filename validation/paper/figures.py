"""Regenerate Figs. 8-18 and Table 1 of the paper: PNG, data and a Markdown note each.

Every note states what the paper says and what this run measured on the same mesh. Each
``figure_NN`` (and ``table_01``) takes the :class:`FigureRun` (the output folder, the (Phi, s)
mesh and the diagram cache), writes its PNG, data and note into the run's folder, and returns
the :class:`Note`; ``FIGURES`` maps the keys of ``flapwing figures --only`` to them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from flapwing.modal.beam import mathieu
from flapwing.modal.classification import classify_instabilities
from flapwing.modal.definition.conditions import FlightCondition
from flapwing.modal.definition.damping import ModalDamping
from flapwing.modal.definition.fliers import TABLE_1
from flapwing.modal.definition.wing import WingDefinition, baseline
from flapwing.modal.diagram import StabilityDiagram, compute_diagram, near_boundary, paper_axes
from flapwing.modal.floquet import floquet
from flapwing.modal.provenance import markdown_footer
from flapwing.modal.response import tip_response
from flapwing.modal.results import (
    write_json_atomic,
    write_npz_atomic,
    write_text_atomic,
)
from flapwing.validation import plotting
from flapwing.validation.text import percent

SINGLE_MODE = dict(bending_modes=1, torsion_modes=0)
TWO_MODES = dict(bending_modes=1, torsion_modes=1)
THREE_MODES = dict(bending_modes=2, torsion_modes=1)
FEATHER_STROKES = (0.0, 60.0, 120.0, 150.0)


@dataclass
class Note:
    """The Markdown note of one figure: the paper's statement and this run's numbers.

    Attributes
    ----------
    name : str
        E.g. ``"Fig. 8"``.
    title : str
        What the figure shows.
    paper : str
        What the paper says about it.
    measured : list of str
        This run's measurements, one bullet each.
    files : list of str
        The files written for the figure.
    """

    name: str
    title: str
    paper: str
    measured: list[str] = field(default_factory=list)
    files: list[str] = field(default_factory=list)

    def markdown(self) -> str:
        """The note as Markdown: heading, the paper's statement, this run, the files."""
        lines = [
            f"# {self.name}: {self.title}",
            "",
            f"**Paper:** {self.paper}",
            "",
            "**This run:**",
            "",
        ]
        lines += [f"- {item}" for item in self.measured]
        lines += ["", "Files: " + ", ".join(f"`{f}`" for f in self.files), ""]
        return "\n".join(lines)


class FigureRun:
    """Output folder, mesh and a cache of diagrams shared between figures.

    Parameters
    ----------
    out : Path
        The output folder (created).
    grid : int
        Mesh points per side of the (Phi, s) mesh, 0 <= Phi <= 180 deg, 0 <= s <= 4
        (modal.diagram.paper_axes).
    progress : callable, optional
        ``progress(message)`` before each diagram is computed.
    """

    def __init__(self, out: Path, grid: int, progress: Callable[[str], None] | None = None):
        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.grid = grid
        self.strokes, self.ratios = paper_axes(grid)
        self.progress = progress or (lambda _message: None)
        self._diagrams: dict[tuple, StabilityDiagram] = {}

    def diagram(self, wing: WingDefinition, feather_stroke_deg: float) -> StabilityDiagram:
        """The diagram of ``wing`` at Theta on the run's mesh, computed once per pair.

        Parameters
        ----------
        wing : WingDefinition
        feather_stroke_deg : float
            Theta, in degrees.

        Returns
        -------
        StabilityDiagram
        """
        key = (wing, feather_stroke_deg)
        if key not in self._diagrams:
            self.progress(
                f"diagram N_w={wing.bending_modes} N_g={wing.torsion_modes} "
                f"Theta={feather_stroke_deg:g}"
            )
            self._diagrams[key] = compute_diagram(
                wing, feather_stroke_deg, self.strokes, self.ratios
            )
        return self._diagrams[key]

    def save_diagram(self, diagram: StabilityDiagram, stem: str) -> str:
        """Save a diagram as ``<stem>.npz`` in the output folder.

        Parameters
        ----------
        diagram : StabilityDiagram
        stem : str
            The file name without suffix.

        Returns
        -------
        str
            The file name written.
        """
        return diagram.save(self.out / f"{stem}.npz").name

    def finish(self, note: Note, fig, stem: str) -> Note:
        """Write ``<stem>.png`` and ``<stem>.md`` and list both in the note's files.

        Parameters
        ----------
        note : Note
            Changed in place.
        fig : matplotlib.figure.Figure
            Saved and closed.
        stem : str
            The file name without suffix.

        Returns
        -------
        Note
            ``note``.
        """
        plotting.save_figure(fig, self.out / f"{stem}.png")
        note.files.insert(0, f"{stem}.png")
        write_text_atomic(self.out / f"{stem}.md", note.markdown())
        note.files.append(f"{stem}.md")
        return note


def _uncoupled_wing(**modes) -> WingDefinition:
    return baseline(cg_offset=0.0, centroid_offset=0.0, **modes)


# --- Fig. 8 ---------------------------------------------------------------------------
def _strutt_panel(ax, q_axis: np.ndarray, a_axis: np.ndarray, title: str) -> np.ndarray:
    """Shade the unstable (q, a) of the Mathieu equation on ``ax``; return the verdicts."""
    unstable = np.array([mathieu.mathieu_unstable(a_axis, q) for q in q_axis]).T
    shaded = np.where(unstable, 1.0, np.nan)
    ax.pcolormesh(q_axis, a_axis, shaded, shading="nearest", cmap="Greys", vmin=0, vmax=2.5)
    ax.set(xlabel="q", ylabel="a", title=title)
    return unstable


def figure_08(run: FigureRun) -> Note:
    """Fig. 8: the Strutt diagram, its region of interest, and the exact single-mode diagram.

    (a) the Strutt diagram, (b) the (q, a) region that 0 <= Phi <= 180 deg maps to, (c) the
    single bending mode at Theta = 0 from the Mathieu reduction with its tongue boundaries.
    Writes fig08.png, fig08.npz and fig08.md.
    """
    reduction = mathieu.single_mode_reduction(baseline(**SINGLE_MODE))
    fig, axes = plotting.figure_grid(1, 3)
    q_axis, a_axis = np.linspace(0.0, 6.0, 301), np.linspace(-6.0, 20.0, 521)
    strutt = _strutt_panel(axes[0, 0], q_axis, a_axis, "(a) Strutt diagram")
    q_max = math.pi**2 * (reduction.coefficient - 0.25) / 4.0
    q_zoom = np.linspace(0.0, 1.2 * q_max, 121)
    _strutt_panel(
        axes[0, 1], q_zoom, np.linspace(-1.0, 17.0, 721), "(b) region of interest (dashed)"
    )
    region_q = np.array([0.0, q_max, q_max, 0.0, 0.0])
    region_a = np.array([0.0, 2 * q_max, 16.0 + 2 * q_max, 16.0, 0.0])
    axes[0, 1].plot(region_q, region_a, "k--", linewidth=1.0)
    exact = reduction.unstable(run.strokes, run.ratios)
    plotting.shade_unstable(axes[0, 2], run.strokes, run.ratios, exact)
    plotting.draw_boundaries(axes[0, 2], run.strokes, reduction.boundaries(run.strokes, 4.0))
    axes[0, 2].set_title(r"(c) flapping stability, $\Theta$ = 0", fontsize=10)
    write_npz_atomic(
        run.out / "fig08.npz",
        flap_strokes_deg=run.strokes,
        ratios=run.ratios,
        unstable=exact,
        q=q_axis,
        a=a_axis,
        strutt_unstable=strutt,
    )
    note = Note(
        "Fig. 8",
        "Strutt diagram mapped onto (Phi, omega_w1/omega), single bending mode, Theta = 0",
        "Only the lowest Mathieu tongue encloses a significant unstable region; higher ones are "
        "near-zero-width lines; the boundaries change little with Phi. K = P11/(4 C11) = 0.29834.",
        [
            f"K_phi*2 = P11/(4 C11) = {reduction.coefficient:.5f} (Southwell coefficient 4K = "
            f"{4 * reduction.coefficient:.5f})",
            f"q ranges over [0, {q_max:.4f}] for 0 <= Phi <= 180 deg: a small-q Strutt region",
            f"unstable fraction of the (Phi, s) mesh: {percent(exact.mean())}; "
            "of that, s < 1.2 holds "
            f"{percent(exact[run.ratios < 1.2].sum() / max(exact.sum(), 1))}",
        ],
        ["fig08.npz"],
    )
    return run.finish(note, fig, "fig08")


# --- Figs. 9, 10, 13: time responses ----------------------------------------------------
def _response_figure(
    run: FigureRun,
    stem: str,
    cases: list[tuple[str, FlightCondition, str]],
    wing: WingDefinition,
    title: str,
    paper: str,
    columns: int,
) -> Note:
    rows = math.ceil(len(cases) / columns)
    fig, axes = plotting.figure_grid(rows, columns, width=3.4, height=2.4)
    measured, arrays = [], {}
    for index, (label, condition, perturb) in enumerate(cases):
        response = tip_response(wing, condition, perturb, 0.01, periods=10.0)
        result = floquet(wing, condition)
        verdict = "stable" if result.stable else "unstable"
        ax = axes.flat[index]
        plotting.draw_response(
            ax,
            response,
            show_torsion=wing.torsion_modes > 0,
            title=f"{label}: Φ={condition.flap_stroke_deg:g}°, "
            f"s={condition.cantilever_frequency_ratio:g}, "
            f"init {perturb[0]}: {verdict}",
        )
        peak = float(np.max(np.abs(response.tip_bending)))
        measured.append(
            f"case {label} (Phi = {condition.flap_stroke_deg:g} deg, s = "
            f"{condition.cantilever_frequency_ratio:g}, "
            f"initial tip {'w' if perturb == 'bending' else 'gamma'} = 0.01): max|mu| = "
            f"{result.max_multiplier:.6f} "
            f"({verdict}); peak |w-hat| over 10 periods = {peak:.4g}"
        )
        arrays[f"{label}_tau"], arrays[f"{label}_w"], arrays[f"{label}_gamma"] = (
            response.tau,
            response.tip_bending,
            response.tip_torsion,
        )
    for ax in list(axes.flat)[len(cases) :]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7)
    write_npz_atomic(run.out / f"{stem}.npz", **arrays)
    note = Note(stem.replace("fig", "Fig. "), title, paper, measured, [f"{stem}.npz"])
    return run.finish(note, fig, stem)


def figure_09(run: FigureRun) -> Note:
    """Fig. 9: tip responses of the single mode at s = 0.85, Phi = 90..170 deg.

    Initial w-hat(1) = 0.01, ten flap periods each. Writes fig09.png, .npz and .md.
    """
    cases = [
        (label, FlightCondition(stroke, 0.85), "bending")
        for label, stroke in zip("ABCDE", (90, 110, 130, 150, 170))
    ]
    return _response_figure(
        run,
        "fig09",
        cases,
        baseline(**SINGLE_MODE),
        "tip perturbation w-hat = 0.01, single mode, s = 0.85, Phi = 90..170 deg",
        "The rotating frequency rises with Phi; case E is parametrically unstable; case D is near "
        "but not in the unstable region (grows at first, stable overall).",
        3,
    )


def figure_10(run: FigureRun) -> Note:
    """Fig. 10: tip responses of the single mode at Phi = 150 deg, s = 0.5..1.3.

    Initial w-hat(1) = 0.01, ten flap periods each. Writes fig10.png, .npz and .md.
    """
    cases = [
        (label, FlightCondition(150, ratio), "bending")
        for label, ratio in zip("ABCDE", (0.5, 0.7, 0.9, 1.1, 1.3))
    ]
    return _response_figure(
        run,
        "fig10",
        cases,
        baseline(**SINGLE_MODE),
        "tip perturbation w-hat = 0.01, single mode, Phi = 150 deg, s = 0.5..1.3",
        "Instability where the rotating frequency nears a harmonic of the flapping frequency; "
        "the single mode is more sensitive to s than to Phi.",
        3,
    )


def figure_13(run: FigureRun) -> Note:
    """Fig. 13: coupled two-mode tip responses at Phi = 150 deg.

    At the most unstable s of each kind (torsion, coupled, bending) on 0.3 <= s <= 0.9
    (modal.classification), each from a bending and a torsion tip perturbation. Writes
    fig13.png, .npz and .md.
    """
    wing = baseline(**TWO_MODES)
    kinds = classify_instabilities(wing, 150.0, np.linspace(0.3, 0.9, 121))
    cases, letters = [], iter("ABCDEF")
    for kind in ("torsion", "coupled", "bending"):
        if kind in kinds:
            for perturb in ("bending", "torsion"):
                cases.append(
                    (next(letters), FlightCondition(150.0, round(kinds[kind][0], 4)), perturb)
                )
    note = _response_figure(
        run,
        "fig13",
        cases,
        wing,
        "coupled two-mode tip responses, Phi = 150 deg, 0.3 <= s <= 0.9 (w-hat black, gamma-hat "
        "gray)",
        "A/B unstable in torsion, C/D coupled bending-torsion, E/F bending; bending affects "
        "torsion more than torsion affects bending.",
        2,
    )
    summary = ", ".join(
        f"{kind} at s = {s:.3f} (max|mu| = {m:.4f})" for kind, (s, m) in kinds.items()
    )
    note.measured.insert(
        0,
        f"most unstable point of each kind on 0.3 <= s <= 0.9 (energy share of the critical "
        f"Floquet vector): {summary or 'none unstable'}",
    )
    write_text_atomic(run.out / "fig13.md", note.markdown())
    return note


# --- diagram figures ------------------------------------------------------------------
def _diagram_panels(run: FigureRun, panels: list[tuple[str, WingDefinition, float]]):
    fig, axes = plotting.figure_grid(1, len(panels))
    diagrams = []
    for ax, (label, wing, theta) in zip(axes.flat, panels):
        diagram = run.diagram(wing, theta)
        plotting.draw_diagram(ax, diagram, label)
        diagrams.append(diagram)
    return fig, axes, diagrams


def figure_11(run: FigureRun) -> Note:
    """Fig. 11: single-mode diagrams at Theta = 0, 60, 120 and 150 deg.

    With the exact Mathieu boundaries on the Theta = 0 panel, and the count of points where
    Floquet and Strutt verdicts differ. Writes fig11.png, one .npz per Theta and fig11.md.
    """
    wing = baseline(**SINGLE_MODE)
    panels = [
        (f"({chr(97 + i)}) Θ = {theta:g}°", wing, theta) for i, theta in enumerate(FEATHER_STROKES)
    ]
    fig, axes, diagrams = _diagram_panels(run, panels)
    reduction = mathieu.single_mode_reduction(wing)
    plotting.draw_boundaries(axes[0, 0], run.strokes, reduction.boundaries(run.strokes, 4.0))
    files = [run.save_diagram(d, f"fig11_theta{int(t)}") for d, t in zip(diagrams, FEATHER_STROKES)]
    measured = [
        f"Theta = {t:g} deg: unstable {percent(d.unstable_fraction())} of the mesh, "
        f"{percent(d.unstable_fraction(1.5))} of s <= 1.5"
        for d, t in zip(diagrams, FEATHER_STROKES)
    ]
    exact = reduction.unstable(run.strokes, run.ratios)
    mismatch = exact != diagrams[0].unstable
    measured.append(
        f"Theta = 0: Floquet and exact Strutt verdicts differ on {int(mismatch.sum())} of "
        f"{exact.size} points, "
        f"{int((mismatch & near_boundary(exact)).sum())} of them within one cell of an exact "
        "boundary"
    )
    note = Note(
        "Fig. 11",
        "single-mode diagrams for several feathering strokes",
        "Unstable regions grow with Theta, extend to higher Phi and s; a region grows from the "
        "origin; "
        "at Theta = 150 deg much of s < 1.5 is unstable.",
        measured,
        files,
    )
    return run.finish(note, fig, "fig11")


def figure_12(run: FigureRun) -> Note:
    """Fig. 12: one bending and one torsion mode at Theta = 0.

    (a) the exact union of the two uncoupled Mathieu equations (e = e_A = 0), (b) the
    Floquet diagram of the uncoupled wing, (c) of the coupled baseline. Writes fig12.png,
    fig12a/b/c data and fig12.md.
    """
    uncoupled, coupled = _uncoupled_wing(**TWO_MODES), baseline(**TWO_MODES)
    bending, torsion = (
        mathieu.single_mode_reduction(uncoupled, family) for family in ("bending", "torsion")
    )
    exact_bending = bending.unstable(run.strokes, run.ratios)
    exact_torsion = torsion.unstable(run.strokes, run.ratios)
    fig, axes = plotting.figure_grid(1, 3)
    plotting.shade_unstable(axes[0, 0], run.strokes, run.ratios, exact_bending)
    plotting.draw_boundaries(axes[0, 0], run.strokes, torsion.boundaries(run.strokes, 4.0))
    axes[0, 0].set_title("(a) exact, uncoupled", fontsize=10)
    floquet_uncoupled = run.diagram(uncoupled, 0.0)
    floquet_coupled = run.diagram(coupled, 0.0)
    plotting.draw_diagram(axes[0, 1], floquet_uncoupled, "(b) Floquet, uncoupled")
    plotting.draw_diagram(axes[0, 2], floquet_coupled, "(c) Floquet, coupled")
    exact_union = exact_bending | exact_torsion
    coupled_only = floquet_coupled.unstable & ~floquet_uncoupled.unstable
    low_rows = run.ratios < 0.8  # the coupled spike lies below the first bending tongue
    row_counts = np.where(low_rows, coupled_only.sum(axis=1), 0)
    densest = int(np.argmax(row_counts))
    files = [
        run.save_diagram(floquet_uncoupled, "fig12b"),
        run.save_diagram(floquet_coupled, "fig12c"),
    ]
    write_npz_atomic(
        run.out / "fig12a.npz",
        flap_strokes_deg=run.strokes,
        ratios=run.ratios,
        bending_unstable=exact_bending,
        torsion_unstable=exact_torsion,
    )
    files.append("fig12a.npz")
    measured = [
        f"torsion Mathieu coefficient K = L11/(4 A11) = {torsion.coefficient:.5f}, "
        f"(omega_g1/omega_w1)^2 = {torsion.frequency_ratio2:.4f}",
        "(a) vs (b): exact union and Floquet verdicts differ on "
        f"{int((exact_union != floquet_uncoupled.unstable).sum())} "
        f"of {exact_union.size} points",
        f"(c) adds {int(coupled_only.sum())} unstable points ({percent(coupled_only.mean())}) "
        "absent from (b); "
        + (
            f"below s = 0.8 the row with most of them is s = {run.ratios[densest]:.3f} "
            f"({int(row_counts[densest])} of "
            f"{run.strokes.size} strokes unstable there)"
            if row_counts.max()
            else "none below s = 0.8"
        ),
        _band_report(run, coupled_only, 0.40, 0.50),
    ]
    note = Note(
        "Fig. 12",
        "two modes (1 bending + 1 torsion), Theta = 0",
        "(a) and (b) agree (uncoupled Mathieu equations); coupling adds regions, e.g. a "
        "horizontal spike near s = 0.45.",
        measured,
        files,
    )
    return run.finish(note, fig, "fig12")


def figure_14(run: FigureRun) -> Note:
    """Fig. 14: one, two and three modes at Theta = 0.

    Writes fig14.png, one .npz per mode count and fig14.md.
    """
    one = baseline(**SINGLE_MODE)
    panels = [
        ("(a) 1 mode", one, 0.0),
        ("(b) 2 modes", baseline(**TWO_MODES), 0.0),
        ("(c) 3 modes", baseline(**THREE_MODES), 0.0),
    ]
    fig, axes, diagrams = _diagram_panels(run, panels)
    plotting.draw_boundaries(
        axes[0, 0], run.strokes, mathieu.single_mode_reduction(one).boundaries(run.strokes, 4.0)
    )
    files = [run.save_diagram(d, f"fig14_{i + 1}modes") for i, d in enumerate(diagrams)]
    high = run.ratios > 1.5
    measured = [
        f"{i + 1} mode(s): unstable {percent(d.unstable_fraction())}"
        for i, d in enumerate(diagrams)
    ]
    measured.append(
        "share of unstable points at s < 1: "
        + ", ".join(
            percent(d.unstable[run.ratios < 1.0].sum() / max(d.unstable.sum(), 1)) for d in diagrams
        )
    )
    measured.append(
        "3 vs 1 modes differ on "
        f"{percent((diagrams[2].unstable != diagrams[0].unstable)[high].mean())} of s > 1.5"
    )
    note = Note(
        "Fig. 14",
        "one, two and three modes, Theta = 0 (omega_w2/omega_w1 = 6.27)",
        "Higher-mode instability regions appear mainly at low s, where the first bending mode "
        "already "
        "dominates.",
        measured,
        files,
    )
    return run.finish(note, fig, "fig14")


def figure_15(run: FigureRun) -> Note:
    """Fig. 15: three modes at Theta = 0, 60, 120 and 150 deg, against the single mode.

    Writes fig15.png, one .npz per Theta and fig15.md.
    """
    wing = baseline(**THREE_MODES)
    panels = [(f"({chr(97 + i)}) Θ = {t:g}°", wing, t) for i, t in enumerate(FEATHER_STROKES)]
    fig, axes, diagrams = _diagram_panels(run, panels)
    single = [run.diagram(baseline(**SINGLE_MODE), t) for t in FEATHER_STROKES]
    high = run.ratios > 1.5
    files = [run.save_diagram(d, f"fig15_theta{int(t)}") for d, t in zip(diagrams, FEATHER_STROKES)]
    measured = [
        f"Theta = {t:g} deg: unstable {percent(d.unstable_fraction())}; differs from the "
        "single-mode "
        f"diagram on {percent((d.unstable != s.unstable)[high].mean())} of s > 1.5"
        for d, s, t in zip(diagrams, single, FEATHER_STROKES)
    ]
    low = (run.ratios > 0.5) & (run.ratios < 0.7)
    extra = diagrams[2].unstable & ~single[2].unstable
    measured.append(
        "Theta = 120 deg: three-mode-only unstable points with 0.5 < s < 0.7: "
        f"{int(extra[low].sum())} "
        f"({percent(extra[low].mean())} of that band)"
    )
    measured.append(
        f"Theta = 150 deg: {percent(diagrams[3].unstable_fraction(1.5))} of s <= 1.5 unstable"
    )
    note = Note(
        "Fig. 15",
        "three modes, several feathering strokes",
        "Practically identical to the single-mode diagrams for s > 1.5; higher-mode regions grow "
        "and "
        "coalesce at low s (a nearly horizontal torsion spike near s = 0.6).",
        measured,
        files,
    )
    return run.finish(note, fig, "fig15")


def figure_16(run: FigureRun) -> Note:
    """Fig. 16: the paper's damping zeta = 0, 0.02, 0.10, three modes, Theta = 120 deg.

    Writes fig16.png, one .npz per zeta and fig16.md.
    """
    zetas = (0.0, 0.02, 0.10)
    panels = [
        (f"ζ = {z:g}", baseline(**THREE_MODES, damping=ModalDamping(z)), 120.0) for z in zetas
    ]
    fig, axes, diagrams = _diagram_panels(run, panels)
    files = [run.save_diagram(d, f"fig16_zeta{z:g}") for d, z in zip(diagrams, zetas)]
    low = run.ratios < 1.0
    measured = [
        f"zeta = {z:g}: unstable {percent(d.unstable_fraction())}; of s < 1: "
        f"{percent(d.unstable[low].mean())}; "
        f"of s >= 1: {percent(d.unstable[~low].mean())}"
        for d, z in zip(diagrams, zetas)
    ]
    removed = diagrams[0].unstable & ~diagrams[2].unstable
    measured.append(
        f"zeta = 0.10 removes {percent(removed.sum() / max(diagrams[0].unstable.sum(), 1))} of "
        "the undamped "
        f"unstable points; {percent(removed[~low].sum() / max(removed.sum(), 1))} of the removed "
        "lie at s >= 1"
    )
    note = Note(
        "Fig. 16",
        "damping zeta = 0, 0.02, 0.10, three modes, Theta = 120 deg",
        "Damping removes thin outlying regions and slightly shrinks the large ones; even zeta = "
        "0.10 leaves "
        "the low-s regions unchanged in shape and size.",
        measured,
        files,
    )
    return run.finish(note, fig, "fig16")


def figure_17(run: FigureRun) -> Note:
    """Fig. 17: CG offset e = -0.1c, 0, +0.1c, three modes, Theta = 120 deg.

    e_O and e_A keep their Table 2 values. Writes fig17.png, one .npz per offset and
    fig17.md.
    """
    offsets = (-0.10, 0.0, 0.10)
    panels = [(f"e = {e:+.1f}c", baseline(**THREE_MODES, cg_offset=e), 120.0) for e in offsets]
    fig, axes, diagrams = _diagram_panels(run, panels)
    files = [run.save_diagram(d, f"fig17_cg{e:+.1f}") for d, e in zip(diagrams, offsets)]
    band = (run.ratios < 2 / 3)[:, None] & ((run.strokes >= 60) & (run.strokes <= 150))[None, :]
    measured = [
        f"e = {e:+.1f}c: unstable {percent(d.unstable_fraction())}; in 60 <= Phi <= 150, s < 2/3: "
        f"{percent(d.unstable[band].mean())}"
        for d, e in zip(diagrams, offsets)
    ]
    measured.append(
        "differs from the baseline (e = -0.1c) on "
        + ", ".join(percent((d.unstable != diagrams[0].unstable).mean()) for d in diagrams[1:])
        + " of the mesh (e = 0, +0.1c); "
        "e_O stays 0.10c and e_A stays -0.10c"
    )
    note = Note(
        "Fig. 17",
        "CG at -0.1c, 0, +0.1c, three modes, Theta = 120 deg",
        "The CG barely affects the dominant first-bending regions; it changes the higher-mode "
        "regions in "
        "60 <= Phi <= 150, s < 2/3.",
        measured,
        files,
    )
    return run.finish(note, fig, "fig17")


def figure_18(run: FigureRun) -> Note:
    """Fig. 18: feathering axis offset e_O = 0, 0.1c, 0.2c, three modes, Theta = 120 deg.

    Compared with the baseline e_O = 0.1c. Writes fig18.png, one .npz per offset and
    fig18.md.
    """
    axes_offsets = (
        0.0,
        0.10,
        0.20,
    )  # feathering axis (at -e_O) 0.1c ahead of / at / 0.1c behind the CG (e = -0.1c)
    panels = [
        (f"e_O = {o:.1f}c", baseline(**THREE_MODES, axis_offset=o), 120.0) for o in axes_offsets
    ]
    fig, axes, diagrams = _diagram_panels(run, panels)
    files = [run.save_diagram(d, f"fig18_axis{o:.1f}") for d, o in zip(diagrams, axes_offsets)]
    base = diagrams[1].unstable
    edge = near_boundary(base)
    measured = []
    for diagram, offset in zip(diagrams, axes_offsets):
        if diagram is diagrams[1]:
            continue
        differ = diagram.unstable != base
        measured.append(
            f"e_O = {offset:.1f}c differs from the baseline (e_O = 0.1c) on "
            f"{percent(differ.mean())} of the mesh; "
            f"{percent(differ[edge].sum() / max(differ.sum(), 1))} of those points lie within "
            "one mesh cell "
            "of a baseline stability boundary (shifted tongue edges)"
        )
    note = Note(
        "Fig. 18",
        "feathering axis +-0.1c from the CG, three modes, Theta = 120 deg",
        "Figs. 18a and 18c each differ from the baseline over only ~0.2 % of the plotted range.",
        measured,
        files,
    )
    return run.finish(note, fig, "fig18")


def table_01(run: FigureRun) -> Note:
    """Table 1: the fliers and mechanisms on the exact single-mode diagram (Theta = 0).

    Writes table01.png, table01.json and table01.md.
    """
    wing = baseline(**SINGLE_MODE)
    exact = mathieu.single_mode_reduction(wing).unstable(run.strokes, run.ratios)
    fig, axes = plotting.figure_grid(1, 1, width=5.5, height=4.5)
    plotting.shade_unstable(axes[0, 0], run.strokes, run.ratios, exact)
    plotting.draw_fliers(axes[0, 0])
    axes[0, 0].set_title("Table 1 fliers on the single-mode diagram (Θ = 0)", fontsize=10)
    measured = []
    for flier in TABLE_1:
        if flier.cantilever_frequency_ratio is None or flier.cantilever_frequency_ratio[1] is None:
            measured.append(
                f"{flier.name} {flier.reference}: Phi "
                f"{flier.flap_stroke_deg[0]:g}-{flier.flap_stroke_deg[1]:g} deg, "
                f"omega_w1/omega {'>> 1' if flier.cantilever_frequency_ratio else 'unknown'}"
            )
            continue
        s_low, s_high = flier.cantilever_frequency_ratio
        inside = (
            _span(run.ratios, s_low, min(s_high, 4.0))[:, None]
            & _span(run.strokes, *flier.flap_stroke_deg)[None, :]
        )
        measured.append(
            f"{flier.name} {flier.reference}: Phi "
            f"{flier.flap_stroke_deg[0]:g}-{flier.flap_stroke_deg[1]:g} deg, "
            f"s {s_low:g}-{s_high:g}: {percent(exact[inside].mean())} of its box unstable "
            "(single mode, Theta = 0)"
        )
    write_json_atomic(run.out / "table01.json", [flier.__dict__ for flier in TABLE_1])
    note = Note(
        "Table 1",
        "nondimensional flapping parameters of fliers and mechanisms",
        "Only Robofly and the Microrobotic Fly match insect strokes; no MAV or test stand is "
        "structurally "
        "similar to biological fliers.",
        measured,
        ["table01.json"],
    )
    return run.finish(note, fig, "table01")


def _band_report(run: FigureRun, points: np.ndarray, low: float, high: float) -> str:
    rows = (run.ratios >= low) & (run.ratios <= high)
    counts = np.where(rows, points.sum(axis=1), 0)
    if not counts.max():
        return f"no coupling-only unstable points in {low} <= s <= {high}"
    densest = int(np.argmax(counts))
    strokes = run.strokes[points[densest]]
    return (
        f"in {low} <= s <= {high}: {int(points[rows].sum())} coupling-only unstable points; "
        "densest row s = "
        f"{run.ratios[densest]:.3f}, unstable for Phi = {strokes.min():.0f}..{strokes.max():.0f} "
        "deg (a horizontal spike)"
    )


def _span(axis: np.ndarray, low: float, high: float) -> np.ndarray:
    """Mesh points in [low, high], or the nearest one when the interval falls between points."""
    chosen = (axis >= low) & (axis <= high)
    if not chosen.any():
        chosen[np.argmin(np.abs(axis - 0.5 * (low + high)))] = True
    return chosen


FIGURES = {
    "fig08": figure_08,
    "fig09": figure_09,
    "fig10": figure_10,
    "fig11": figure_11,
    "fig12": figure_12,
    "fig13": figure_13,
    "fig14": figure_14,
    "fig15": figure_15,
    "fig16": figure_16,
    "fig17": figure_17,
    "fig18": figure_18,
    "table01": table_01,
}


def regenerate(out, grid: int = 601, only: list[str] | None = None, progress=None) -> list[Note]:
    """Write the chosen (default: all) figures and an index README.md into ``out``.

    Parameters
    ----------
    out : str or Path
        The output folder.
    grid : int, optional
        Mesh points per side (default 601).
    only : list of str, optional
        Keys of ``FIGURES`` (``"fig08"``, ..., ``"table01"``); default all.
    progress : callable, optional
        ``progress(message)`` before each figure and diagram.

    Returns
    -------
    list of Note
        The notes of the figures made; the index lists every figure present in ``out``.

    Raises
    ------
    KeyError
        If a name in ``only`` is not a key of ``FIGURES``.
    """
    run = FigureRun(Path(out), grid, progress)
    names = only or list(FIGURES)
    notes = []
    for name in names:
        if progress:
            progress(name)
        notes.append(FIGURES[name](run))
    # the index lists every figure present in the folder, so a partial rerun keeps the others
    index = [
        "# Paper figures regenerated by flapwing",
        "",
        f"Last mesh: {grid} x {grid} points over 0 <= Phi <= 180 deg, 0 <= omega_w1/omega <= 4.",
        "",
    ]
    for name in FIGURES:
        note_file = run.out / f"{name}.md"
        if note_file.exists():
            text = note_file.read_text()
            index += [
                text.split("\n", 1)[0].replace("# ", "## ", 1),
                "",
                f"![{name}]({name}.png)",
                "",
                text.split("\n", 2)[2],
                "",
            ]
    write_text_atomic(run.out / "README.md", "\n".join(index) + markdown_footer())
    return notes
