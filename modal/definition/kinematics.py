"""Prescribed flapping and feathering: nondimensional shapes phi-hat(tau), theta-hat(tau).

Eqs. (28-29): phi = (Phi/2) phi-hat, theta = (Theta/2) theta-hat + pi/2, tau = omega t.
Table 2's baseline is harmonic, phi-hat = cos tau, theta-hat = sin tau. Any periodic shape
is held as a Fourier series (a sampled shape is turned into one exactly by the FFT), so
the derivatives phi-hat*, phi-hat** (stars: d/dtau) are analytic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError
from .quantities import Quantity

# A coefficient smaller than this (relative to the largest) counts as zero when the
# half-wave symmetry that makes the system pi-periodic is detected.
_SYMMETRY_TOLERANCE = 1e-12
MAX_HARMONICS = 256  # Fourier coefficients per shape (2 x this many samples)
SHAPE_VALUE = 1e6  # largest |coefficient| or |sample| before normalisation
# beyond 100, tanh(k sin tau)/tanh(k) is a square wave to 1e-43: nothing left to sharpen
SHARPNESS = Quantity("rounded-square sharpness k", 0.0, 100.0, low_open=True)


@dataclass(frozen=True)
class FourierShape:
    """One periodic shape f(tau) = sum_k cos_k cos(k tau) + sin_k sin(k tau), k = 0, 1, ...

    Build shapes with :func:`shape_from_coefficients`, :func:`shape_from_samples` or
    :func:`rounded_square_shape`, which normalise them to unit half-range; constructing one
    directly keeps the coefficients as given.

    Attributes
    ----------
    cos, sin : tuple of float
        The coefficients of harmonics k = 0, 1, ..., equal in length; ``sin[0]`` must be 0.

    Raises
    ------
    ParameterError
        If the lengths differ, a coefficient is not finite or ``sin[0]`` is not 0.
    """

    cos: tuple[float, ...]
    sin: tuple[float, ...]

    def __post_init__(self):
        if len(self.cos) != len(self.sin):
            raise ParameterError(
                "kinematics.cos/sin", (len(self.cos), len(self.sin)), "need equal lengths"
            )
        if not all(math.isfinite(v) for v in self.cos + self.sin):
            raise ParameterError(
                "kinematics", self.describe(), "Fourier coefficients must be finite"
            )
        if len(self.sin) > 0 and self.sin[0] != 0.0:
            raise ParameterError("kinematics.sin[0]", self.sin[0], "must be 0 (sin 0 tau vanishes)")

    def _harmonics(self):
        k = np.arange(len(self.cos), dtype=float)
        return k, np.asarray(self.cos, dtype=float), np.asarray(self.sin, dtype=float)

    def derivative(self, tau, order: int):
        """d^order f / d tau^order at tau (vectorised over tau).

        Parameters
        ----------
        tau : float or array_like
            tau = omega t, in radians of flap phase.
        order : int
            The derivative order, >= 0 (0: the shape itself).

        Returns
        -------
        ndarray
            Of the shape of ``tau``.
        """
        k, a, b = self._harmonics()
        arg = np.multiply.outer(np.asarray(tau, dtype=float), k)
        # d^n/dtau^n of cos(k tau) = k^n cos(k tau + n pi/2); same shift for sin.
        shift = order * math.pi / 2.0
        scale = k**order
        return (np.cos(arg + shift) * (a * scale) + np.sin(arg + shift) * (b * scale)).sum(axis=-1)

    def is_half_wave_symmetric(self, include_mean: bool) -> bool:
        """f(tau + pi) = -f(tau): only odd harmonics (the mean only if include_mean).

        Parameters
        ----------
        include_mean : bool
            Whether the mean (k = 0) must vanish too; when False a constant offset is
            allowed. Coefficients below 1e-12 of the largest count as zero.

        Returns
        -------
        bool
        """
        k, a, b = self._harmonics()
        size = max(np.max(np.abs(a)), np.max(np.abs(b)), 1e-300)
        even = (k % 2 == 0) & ((k > 0) | include_mean)
        return bool(
            np.all(np.abs(a[even]) <= _SYMMETRY_TOLERANCE * size)
            and np.all(np.abs(b[even]) <= _SYMMETRY_TOLERANCE * size)
        )

    def describe(self):
        """The coefficients as ``{"cos": [...], "sin": [...]}``, for result metadata."""
        return {"cos": list(self.cos), "sin": list(self.sin)}


def _unit_half_range(field: str, shape: FourierShape) -> FourierShape:
    """Scale a shape so that (max - min)/2 = 1: Phi and Theta are peak-to-peak strokes."""
    tau = np.linspace(0.0, 2.0 * math.pi, 4097)
    values = shape.derivative(tau, 0)
    half_range = 0.5 * (values.max() - values.min())
    if not half_range > 1e-12:
        raise ParameterError(field, shape.describe(), "shape must not be constant")
    return FourierShape(
        tuple(c / half_range for c in shape.cos), tuple(s / half_range for s in shape.sin)
    )


def _numbers(field: str, values, what: str, limit: int) -> np.ndarray:
    """A 1-D list of at most ``limit`` finite numbers of magnitude <= SHAPE_VALUE."""
    if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
        raise ParameterError(field, values, f"{what} must be a list of numbers")
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(field, values, f"{what} must be a list of numbers") from None
    if array.ndim != 1 or array.size > limit:
        raise ParameterError(
            field, f"{array.size} values", f"{what} must be a list of at most {limit} numbers"
        )
    if not np.all(np.isfinite(array)) or np.any(np.abs(array) > SHAPE_VALUE):
        raise ParameterError(
            field,
            values,
            f"{what} must be finite and within +-{SHAPE_VALUE:g} "
            "(the shape is normalised to unit half-range, so its scale is free)",
        )
    return array


def shape_from_coefficients(field: str, cos=(), sin=()) -> FourierShape:
    """A Fourier shape from its coefficients, normalised to unit half-range.

    Parameters
    ----------
    field : str
        The input's name in messages, e.g. ``"kinematics.flap"``.
    cos, sin : sequence of float, optional
        Coefficients of harmonics k = 0, 1, ... (at most 256 each, |value| <= 1e6); the
        shorter list is padded with zeros. ``sin[0]`` must be 0.

    Returns
    -------
    FourierShape
        Scaled so that (max - min)/2 = 1, so Phi and Theta stay peak-to-peak strokes.

    Raises
    ------
    ParameterError
        If a list is malformed or the shape is constant.
    """
    cos = _numbers(field, cos, "coefficients", MAX_HARMONICS)
    sin = _numbers(field, sin, "coefficients", MAX_HARMONICS)
    n = max(cos.size, sin.size)
    cos = tuple(cos.tolist()) + (0.0,) * (n - cos.size)
    sin = tuple(sin.tolist()) + (0.0,) * (n - sin.size)
    return _unit_half_range(field, FourierShape(cos, sin))


def shape_from_samples(field: str, samples) -> FourierShape:
    """Trigonometric interpolation of samples at tau_j = 2 pi j / n, j = 0..n-1.

    Parameters
    ----------
    field : str
        The input's name in messages.
    samples : sequence of float
        n values over one period, 4 <= n <= 512, |value| <= 1e6.

    Returns
    -------
    FourierShape
        The interpolant (exact at the samples, via the FFT), normalised to unit half-range.

    Raises
    ------
    ParameterError
        If there are fewer than 4 or more than 512 samples, or the shape is constant.
    """
    values = _numbers(field, samples, "samples", 2 * MAX_HARMONICS)
    if values.size < 4:
        raise ParameterError(field, "samples", "need >= 4 finite samples over one period")
    n = values.size
    spectrum = np.fft.rfft(values) / n
    cos = 2.0 * spectrum.real
    sin = -2.0 * spectrum.imag
    cos[0] /= 2.0
    sin[0] = 0.0
    if n % 2 == 0:  # the Nyquist term is shared by +-k and only its cosine is defined
        cos[-1] /= 2.0
        sin[-1] = 0.0
    return _unit_half_range(field, FourierShape(tuple(cos), tuple(sin)))


def rounded_square_shape(sharpness: float, samples: int = 256) -> FourierShape:
    """theta-hat = tanh(k sin tau)/tanh(k): the rounded square wave of insect feathering.

    Parameters
    ----------
    sharpness : float
        k, in (0, 100]: small k approaches sin tau, large k a square wave.
    samples : int, optional
        Samples per period from which the Fourier series is taken (default 256, at most
        512).

    Returns
    -------
    FourierShape
        Normalised to unit half-range.
    """
    SHARPNESS(sharpness, "kinematics.feather.rounded_square")
    tau = 2.0 * math.pi * np.arange(samples) / samples
    return shape_from_samples(
        "kinematics.feather", np.tanh(sharpness * np.sin(tau)) / math.tanh(sharpness)
    )


_HARMONIC_FLAP = FourierShape((0.0, 1.0), (0.0, 0.0))
_HARMONIC_FEATHER = FourierShape((0.0, 0.0), (0.0, 1.0))


@dataclass(frozen=True)
class Kinematics:
    """Flapping and feathering shapes; the strokes Phi and Theta are given per analysis.

    phi = (Phi/2) phi-hat(tau), theta = (Theta/2) theta-hat(tau) + pi/2 (Eqs. 28-29).

    Attributes
    ----------
    flap : FourierShape
        phi-hat (default cos tau, Table 2).
    feather : FourierShape
        theta-hat (default sin tau, Table 2).
    """

    flap: FourierShape = _HARMONIC_FLAP
    feather: FourierShape = _HARMONIC_FEATHER

    def flap_rate(self, tau):
        """phi-hat*(tau) = d phi-hat / d tau, vectorised over tau (tau = omega t, rad)."""
        return self.flap.derivative(tau, 1)

    def flap_acceleration(self, tau):
        """phi-hat**(tau) = d^2 phi-hat / d tau^2, vectorised over tau."""
        return self.flap.derivative(tau, 2)

    def feather_shape(self, tau):
        """theta-hat(tau), vectorised over tau."""
        return self.feather.derivative(tau, 0)

    def feather_rate(self, tau):
        """theta-hat*(tau) = d theta-hat / d tau, vectorised over tau."""
        return self.feather.derivative(tau, 1)

    def scalar_state(self, tau: float) -> tuple[float, float, float, float]:
        """(phi-hat*, phi-hat**, theta-hat, theta-hat*) at one tau, cheaply (for ODE RHS).

        Parameters
        ----------
        tau : float
            One time tau = omega t.

        Returns
        -------
        tuple of 4 float
        """
        if self.is_harmonic():
            c, s = math.cos(tau), math.sin(tau)
            return -s, -c, s, c
        return (
            float(self.flap.derivative(tau, 1)),
            float(self.flap.derivative(tau, 2)),
            float(self.feather.derivative(tau, 0)),
            float(self.feather.derivative(tau, 1)),
        )

    def period(self, flap_stroke: float, feather_stroke: float) -> float:
        """Shortest period of the stiffness K(tau) of Eq. (36): pi or 2 pi.

        With half-wave symmetric shapes (odd harmonics only) every product in Eq. (36) is
        invariant under tau -> tau + pi (docs/derivations/model.md, section 4). phi-hat itself
        never enters Eq. (36), so the flap mean is irrelevant; a shape whose stroke is zero is
        irrelevant too.

        Parameters
        ----------
        flap_stroke, feather_stroke : float
            Phi and Theta; only whether each is zero matters (any unit).

        Returns
        -------
        float
            pi or 2 pi, in units of tau.
        """
        flap_ok = flap_stroke == 0.0 or self.flap.is_half_wave_symmetric(include_mean=False)
        feather_ok = feather_stroke == 0.0 or self.feather.is_half_wave_symmetric(include_mean=True)
        return math.pi if (flap_ok and feather_ok) else 2.0 * math.pi

    def is_harmonic(self) -> bool:
        """Whether the shapes are exactly Table 2's phi-hat = cos tau, theta-hat = sin tau."""
        return self._harmonic

    def __post_init__(self):
        # cached: equality of the Fourier tuples is too slow for an ODE right-hand side
        object.__setattr__(
            self, "_harmonic", self.flap == _HARMONIC_FLAP and self.feather == _HARMONIC_FEATHER
        )

    def describe(self):
        """``"harmonic"``, or both shapes' coefficients, for result metadata."""
        if self.is_harmonic():
            return "harmonic"
        return {"flap": self.flap.describe(), "feather": self.feather.describe()}


HARMONIC = Kinematics()
