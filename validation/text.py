"""Numbers as the Markdown reports show them: one spelling for every report."""

from __future__ import annotations

MISSING = "–"  # a value that does not exist (no points of that kind, not computed)


def percent(fraction: float | None, signed: bool = False) -> str:
    """A fraction as a percentage to two decimals, e.g. ``30.93 %``; MISSING for None.

    Parameters
    ----------
    fraction : float or None
        The fraction (1 is 100 %).
    signed : bool
        Always show the sign (a relative difference, ``+0.12 %``).

    Returns
    -------
    str
    """
    if fraction is None:
        return MISSING
    return f"{100 * fraction:{'+' if signed else ''}.2f} %"
