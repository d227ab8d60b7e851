"""Table 1: nondimensional flapping parameters of biological fliers and mechanisms.

Ranges are (low, high); None where the paper gives no value. "much greater than 1"
(>> 1) is held as the open range (4, None): above the plotted ratios.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Flier:
    """One row of Table 1.

    Attributes
    ----------
    name : str
        The flier or mechanism.
    reference : str
        The paper's reference numbers, e.g. ``"[25,49]"``.
    flap_stroke_deg : tuple of (float, float)
        (low, high) of Phi, peak to peak, in degrees.
    cantilever_frequency_ratio : tuple of (float, float or None), or None
        (low, high) of s = omega_w1/omega; high None for ">> 1" (held as (4, None)); None
        where the paper gives no value.
    note : str
        What the paper says beyond the numbers (default empty).
    """

    name: str
    reference: str
    flap_stroke_deg: tuple[float, float]
    cantilever_frequency_ratio: tuple[float, float | None] | None
    note: str = ""


TABLE_1 = (
    Flier("Insects", "[48]", (110.0, 180.0), None),
    Flier("Manduca sexta", "[25,49]", (115.0, 120.0), (1.15, 1.55)),
    Flier("Hummingbirds", "[50]", (120.0, 190.0), None),
    Flier("Mentor MAV", "[37]", (60.0, 75.0), None),
    Flier(
        "Microrobotic Fly",
        "[38]",
        (100.0, 180.0),
        (4.0, None),
        "stroke 100+ deg; omega_w1/omega >> 1",
    ),
    Flier("Robofly test bed", "[30,51]", (60.0, 180.0), (4.0, None), "omega_w1/omega >> 1"),
    Flier("University of Maryland test bed", "[33]", (80.0, 80.0), (0.8, 5.2)),
    Flier("Cranfield University test bed", "[36]", (90.0, 90.0), None),
    Flier("NASA Langley test bed", "[32]", (45.0, 45.0), (1.0, 1.0), "omega_w1/omega ~ 1"),
)
