"""Table 1's fliers and the hawkmoth example judged by the paper's model, the section-rigid
beam and the chain.

Table 1 (modal/definition/fliers.py) gives Phi and, for some fliers, s = omega_w1/omega. A flier
with both is judged on every diagram of a Theta by the fraction of its box's mesh points that
are unstable (a single value of Phi or s takes the nearest mesh line; s beyond the mesh is
cut at its top; ">> 1" lies above the plotted ratios and is not judged). Fliers with Phi
only are listed as not judged.

The hawkmoth example (examples/hawkmoth.toml: a tapered wing, rounded-square feathering,
zeta = 0.02) is judged on Manduca sexta's box (Phi 115-120 deg, s 1.15-1.55) on its own
small mesh: as the file gives it (4 + 2 modes, the paper's lag kinematics, damped); like
with like (k_A = 0, e_A = e) with section-rigid lag kinematics at converged modes, undamped
and damped; and the chain, undamped, because the chain has joint damping only and refuses
a wing whose definition carries the paper's 2 zeta I (mjcf/chain/damping.py).

The verdicts are typed records: :class:`FlierVerdict` per flier, :class:`HawkmothVerdict` per
model of a :class:`HawkmothCheck`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from flapwing.modal.definition.damping import ModalDamping
from flapwing.modal.definition.fliers import TABLE_1, Flier
from flapwing.modal.definition.wing import WingDefinition
from flapwing.validation.crosscheck.cases import ModalVariant

MANDUCA = next(f for f in TABLE_1 if f.name == "Manduca sexta")
HAWKMOTH_MESH = (11, 9)  # Phi and s points over Manduca's box: 0.5 deg and 0.05 apart


@dataclass(frozen=True)
class FlierVerdict:
    """One flier of Table 1 on the diagrams of one Theta.

    Attributes
    ----------
    name : str
    phi_deg : list of float
        Its range of Phi.
    s : list or None
        Its range of s (None where Table 1 gives none).
    points : int
        Mesh points in its box (0: not judged).
    unstable : dict of str to float or None
        By model key, the unstable fraction of the box (None: not judged).
    note : str
        Why it was not judged, or empty.
    """

    name: str
    phi_deg: list[float]
    s: list | None
    points: int
    unstable: dict[str, float | None]
    note: str


@dataclass(frozen=True)
class HawkmothVerdict:
    """One model over Manduca's box.

    Attributes
    ----------
    unstable : float
        The unstable fraction of the box.
    max_multiplier : list of float
        The smallest and largest max|mu| over the box.
    """

    unstable: float
    max_multiplier: list[float]


@dataclass(frozen=True)
class HawkmothCheck:
    """The hawkmoth example at one Theta.

    Attributes
    ----------
    models : dict of str to str
        Model key to label.
    verdicts : dict of str to HawkmothVerdict
    """

    models: dict[str, str]
    verdicts: dict[str, HawkmothVerdict]


def flier_box(flier: Flier, strokes: np.ndarray, ratios: np.ndarray) -> np.ndarray | None:
    """The mesh points of a flier's (Phi, s) box, or None when it cannot be judged.

    Parameters
    ----------
    flier : Flier
    strokes, ratios : ndarray
        The mesh columns (Phi, deg) and rows (s).

    Returns
    -------
    ndarray of bool, shape (rows, columns), or None
        None when s is not given or lies above the mesh (">> 1").
    """
    if flier.cantilever_frequency_ratio is None:
        return None
    s_low, s_high = flier.cantilever_frequency_ratio
    if s_high is None or s_low > ratios[-1]:
        return None
    columns = _band(strokes, *flier.flap_stroke_deg)
    rows = _band(ratios, s_low, min(s_high, ratios[-1]))
    return np.outer(rows, columns)


def _band(axis: np.ndarray, low: float, high: float) -> np.ndarray:
    """Mesh lines within [low, high]; the nearest one when none is."""
    inside = (axis >= low) & (axis <= high)
    if not inside.any():
        inside = np.zeros(axis.size, dtype=bool)
        inside[np.argmin(np.abs(axis - 0.5 * (low + high)))] = True
    return inside


def judge_fliers(diagrams: dict) -> list[FlierVerdict]:
    """Every flier of Table 1 on the diagrams of one Theta.

    Parameters
    ----------
    diagrams : dict of str to StabilityDiagram
        By model key, all on the same mesh.

    Returns
    -------
    list of FlierVerdict
        In Table 1's order.
    """
    first = next(iter(diagrams.values()))
    entries = []
    for flier in TABLE_1:
        box = flier_box(flier, first.flap_strokes_deg, first.ratios)
        ratio = flier.cantilever_frequency_ratio
        entries.append(
            FlierVerdict(
                name=flier.name,
                phi_deg=list(flier.flap_stroke_deg),
                s=None if ratio is None else list(ratio),
                points=0 if box is None else int(box.sum()),
                unstable={
                    key: None if box is None else float(d.unstable[box].mean())
                    for key, d in diagrams.items()
                },
                note="not judged: Table 1 gives no s in the plotted range" if box is None else "",
            )
        )
    return entries


def hawkmoth_variants(wing: WingDefinition, modes: tuple) -> tuple:
    """The hawkmoth's modal models (module docstring), keyed.

    Parameters
    ----------
    wing : WingDefinition
        examples/hawkmoth.toml as loaded.
    modes : (int, int)
        The converged N_w, N_gamma of the section-rigid beam.

    Returns
    -------
    tuple of ModalVariant
        ``as-given``, ``as-given-undamped``, ``section`` (undamped, like with like),
        ``section-damped``.
    """
    undamped = ModalDamping(0.0)
    like = wing.with_modes(*modes).chain_limit()
    described = _damping_label(wing.damping)
    return (
        ModalVariant(
            "as-given",
            f"as given ({wing.bending_modes}+{wing.torsion_modes} modes, v = 0, {described})",
            wing,
        ),
        ModalVariant(
            "as-given-undamped",
            f"as given, undamped ({wing.bending_modes}+{wing.torsion_modes} modes, v = 0)",
            replace(wing, damping=undamped),
        ),
        ModalVariant(
            "section",
            f"section-rigid, k_A = 0, e_A = e, {modes[0]}+{modes[1]}, undamped",
            replace(like, damping=undamped),
        ),
        ModalVariant(
            "section-damped",
            f"section-rigid, k_A = 0, e_A = e, {modes[0]}+{modes[1]}, {described}",
            like,
        ),
    )


def _damping_label(damping) -> str:
    if isinstance(damping, ModalDamping):
        return f"2ζI, ζ = {damping.zeta:g}" if damping.zeta else "undamped"
    return "damping matrix"


def hawkmoth_mesh() -> tuple[np.ndarray, np.ndarray]:
    """Phi (deg) and s over Manduca sexta's box of Table 1.

    Returns
    -------
    strokes, ratios : ndarray
    """
    (phi_low, phi_high), (s_low, s_high) = (
        MANDUCA.flap_stroke_deg,
        MANDUCA.cantilever_frequency_ratio,
    )
    return np.linspace(phi_low, phi_high, HAWKMOTH_MESH[0]), np.linspace(
        s_low, s_high, HAWKMOTH_MESH[1]
    )


def judge_hawkmoth(diagrams: dict) -> dict[str, HawkmothVerdict]:
    """The hawkmoth's verdicts over Manduca's box, by model key.

    Parameters
    ----------
    diagrams : dict of str to StabilityDiagram
        On :func:`hawkmoth_mesh`.

    Returns
    -------
    dict of str to HawkmothVerdict
        By model key.
    """
    return {
        key: HawkmothVerdict(
            unstable=float(d.unstable.mean()),
            max_multiplier=[float(d.max_multiplier.min()), float(d.max_multiplier.max())],
        )
        for key, d in diagrams.items()
    }


def hawkmoth_path(out: Path, theta: float, key: str) -> Path:
    """Where a hawkmoth diagram is kept.

    Parameters
    ----------
    out : Path
    theta : float
    key : str
    """
    return Path(out) / "hawkmoth" / f"theta{theta:g}" / f"{key}.npz"
