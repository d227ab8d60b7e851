"""Spanwise distributions on xi = x/R in [0, 1]: constants, callables or tables.

Every nondimensional section property of the wing (m-hat, EI-hat, GJ-hat, c-hat, the
offsets and radii of gyration, Eqs. 1-5 and 24-27) is one of these.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError

# Points at which callables and tables are checked for finiteness and sign.
_CHECK_POINTS = np.linspace(0.0, 1.0, 257)


@dataclass(frozen=True)
class Constant:
    """A property that does not vary along the span.

    Calling it with xi (any shape) gives ``value`` in that shape.

    Attributes
    ----------
    value : float
        The nondimensional value (its range is checked by ``WingDefinition``).
    """

    value: float

    def __call__(self, xi):
        """``value`` at every xi, as a float array of the shape of xi."""
        return np.full(np.shape(xi), self.value, dtype=float)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """No quadrature breakpoints: the property is smooth."""
        return ()

    def describe(self):
        """The value itself, for result metadata."""
        return self.value


@dataclass(frozen=True)
class Table:
    """A tabulated property, linearly interpolated between the given stations.

    Attributes
    ----------
    xi : tuple of float
        Stations x/R, strictly increasing from 0 to 1 (at least two).
    values : tuple of float
        The property at each station.
    """

    xi: tuple[float, ...]
    values: tuple[float, ...]

    def __call__(self, xi):
        """The table linearly interpolated at xi (held constant beyond the ends)."""
        return np.interp(xi, self.xi, self.values)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """The stations, where the interpolant has kinks (quadrature panels end there)."""
        # Quadrature panels end at the stations, where the interpolant has kinks.
        return self.xi

    def describe(self):
        """The table as ``{"xi": [...], "values": [...]}``, for result metadata."""
        return {"xi": list(self.xi), "values": list(self.values)}


@dataclass(frozen=True)
class Function:
    """A property given as a vectorised callable of xi.

    Attributes
    ----------
    function : callable
        ``function(xi) -> values`` for an array xi = x/R in [0, 1]; a scalar result is
        broadcast to the shape of xi.
    label : str
        The name shown in metadata and messages (default ``"callable"``).
    """

    function: Callable
    label: str = "callable"

    def __call__(self, xi):
        """``function(xi)`` as a float array broadcast to the shape of xi."""
        xi = np.asarray(xi, dtype=float)
        return np.broadcast_to(np.asarray(self.function(xi), dtype=float), xi.shape)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """No quadrature breakpoints (a callable is taken as smooth)."""
        return ()

    def describe(self):
        """``{"function": label}``, for result metadata (the callable is not serialised)."""
        return {"function": self.label}


Distribution = Constant | Table | Function


def as_distribution(field: str, value) -> Distribution:
    """Turn a float, a callable, a {xi, values} mapping or a Distribution into one.

    Parameters
    ----------
    field : str
        The input's name in messages, e.g. ``"wing.chord"``.
    value : float, callable, dict or Distribution
        A constant; a vectorised callable of xi = x/R; a table ``{"xi": [...], "values":
        [...]}`` with stations rising strictly from 0 to 1; or a ready distribution.

    Returns
    -------
    Constant, Table or Function

    Raises
    ------
    ParameterError
        If the value has another type, the table is malformed, or the distribution is not
        finite (or cannot be evaluated) on 257 points of [0, 1]. Physical ranges are
        checked by ``WingDefinition``.
    """
    if isinstance(value, (Constant, Table, Function)):
        distribution = value
    elif isinstance(value, bool):
        raise ParameterError(field, value, "must be a number, a table {xi, values} or a callable")
    elif isinstance(value, (int, float)):
        distribution = Constant(float(value))
    elif isinstance(value, dict):
        distribution = _table(field, value)
    elif callable(value):
        distribution = Function(value, getattr(value, "__name__", "callable"))
    else:
        raise ParameterError(field, value, "must be a number, a table {xi, values} or a callable")
    _check_finite(field, distribution)
    return distribution


def _table(field: str, mapping: dict) -> Table:
    unknown = set(mapping) - {"xi", "values"}
    if unknown or not {"xi", "values"} <= set(mapping):
        raise ParameterError(field, mapping, "a table needs exactly the keys 'xi' and 'values'")
    try:
        xi = tuple(float(v) for v in mapping["xi"])
        values = tuple(float(v) for v in mapping["values"])
    except (TypeError, ValueError):
        raise ParameterError(
            field, mapping, "table 'xi' and 'values' must be lists of numbers"
        ) from None
    if len(xi) != len(values) or len(xi) < 2:
        raise ParameterError(
            field, mapping, "table needs >= 2 stations and as many values as stations"
        )
    if not all(math.isfinite(v) for v in xi + values):
        raise ParameterError(field, mapping, "table entries must be finite")
    if xi[0] != 0.0 or xi[-1] != 1.0 or any(b <= a for a, b in zip(xi, xi[1:])):
        raise ParameterError(f"{field}.xi", list(xi), "must increase strictly from 0 to 1")
    return Table(xi, values)


def _check_finite(field: str, distribution: Distribution) -> None:
    try:
        sampled = distribution(_CHECK_POINTS)
    except Exception as exc:  # a user callable may fail in any way
        raise ParameterError(
            field, distribution.describe(), f"could not be evaluated on [0, 1]: {exc}"
        ) from None
    if sampled.shape != _CHECK_POINTS.shape or not np.all(np.isfinite(sampled)):
        raise ParameterError(field, distribution.describe(), "must be finite on 0 <= xi <= 1")


def check_points() -> np.ndarray:
    """The 257 equally spaced points of [0, 1] at which distributions are checked."""
    return _CHECK_POINTS
