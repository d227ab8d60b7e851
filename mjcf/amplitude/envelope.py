"""Reading a finite-amplitude response: envelope, linear growth, response period, steadiness.

Pure functions of signals sampled ``per_period`` times per flap period (docs/
finite_amplitude.md, section 3), so that they are tested on signals whose answers are
known in closed form:

* the envelope of a period is the largest |x| in it, refined by the parabola through the
  three samples around it where that sample is a local extreme (error 3 h^4/128 at most for
  a sinusoid, h = 2 pi/per_period);
* the linear growth is the least-squares slope of ln(envelope) over the periods before the
  envelope first reaches LINEAR_LIMIT (1 % of span): for a start on a Floquet vector of a
  real multiplier mu the envelope is A mu^k exactly, so the slope is ln mu;
* the response frequency is the strongest line of the Hann-windowed spectrum of the last
  whole periods, refined on the log magnitude; a Floquet solution e^(sigma + i theta) t/2pi
  p(t), p 2pi-periodic, has its lines at theta/2pi + n cycles per flap period: integers
  for a positive real multiplier (period 1), half-integers for a negative one (period 2),
  anything else for a complex pair (quasi-periodic).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

LINEAR_LIMIT = 0.01  # the linear phase: tip deflection below 1 % of span
DEPARTURE = 0.10  # "where linear stops": the growth 10 % off the Floquet rate
PERIOD_TOLERANCE = 0.05  # cycles per flap period: a line within this of n or n + 1/2
SPECTRUM_PERIODS = 16  # whole periods in the spectrum's window (resolution 1/16)


@dataclass(frozen=True)
class ResponsePeriod:
    """The response's strongest frequency and what it says about its period.

    Attributes
    ----------
    frequency : float
        Cycles per flap period of the strongest spectral line.
    kind : {"periodic", "period-2", "quasi-periodic"}
    period_flaps : float or None
        1 or 2 flap periods; None for a quasi-periodic response.
    """

    frequency: float
    kind: str
    period_flaps: float | None


def period_envelope(samples: np.ndarray, per_period: int) -> np.ndarray:
    """The largest |x| of each whole flap period, each peak refined by a parabola.

    Parameters
    ----------
    samples : ndarray, shape (P * per_period,)
        x at t = 2 pi (k + 1) / per_period, k = 0.. (the start is not included).
    per_period : int

    Returns
    -------
    ndarray, shape (P,)
    """
    samples = np.asarray(samples, dtype=float)
    periods = samples.size // per_period
    magnitude = np.abs(samples[: periods * per_period]).reshape(periods, per_period)
    index = magnitude.argmax(axis=1) + per_period * np.arange(periods)
    before = samples[np.maximum(index - 1, 0)]
    after = samples[np.minimum(index + 1, samples.size - 1)]
    middle = samples[index]
    curvature = before - 2.0 * middle + after  # the parabola's extreme: y0 - b^2 / (2 y'')
    # refined only at a local extreme of |x|: a period's largest sample at its end, with the
    # signal still rising into the next, is the period's maximum as it stands
    extreme = (np.abs(middle) >= np.abs(before)) & (np.abs(middle) >= np.abs(after))
    safe = np.where(extreme & (curvature != 0.0), curvature, np.inf)
    peak = middle - 0.125 * (after - before) ** 2 / safe
    return np.maximum(np.abs(peak), magnitude.max(axis=1))


def linear_growth(envelope: np.ndarray, limit: float = LINEAR_LIMIT) -> float | None:
    """Growth per flap period of the linear phase: the slope of ln(envelope) below ``limit``.

    Parameters
    ----------
    envelope : ndarray
        Per-period envelope (:func:`period_envelope`).
    limit : float, optional
        The periods before the envelope first reaches it are fitted (default 1 % of span).

    Returns
    -------
    float or None
        The least-squares slope, or None with fewer than three such periods.
    """
    envelope = np.asarray(envelope, dtype=float)
    reached = np.flatnonzero(envelope >= limit)
    count = int(reached[0]) if reached.size else envelope.size
    if count < 3:
        return None
    return float(np.polyfit(np.arange(count), np.log(envelope[:count]), 1)[0])


def departure_deflection(
    envelope: np.ndarray, floquet_growth: float, window: int = 1, departure: float = DEPARTURE
) -> float | None:
    """The envelope where the local growth first departs by ``departure`` from the Floquet rate.

    The local growth at period k is the least-squares slope of ln(envelope) over periods
    k .. k + window (``window`` > 1 averages the wobble of a complex pair's envelope); the
    value returned is the envelope at the middle of that window, interpolated on ln.

    Parameters
    ----------
    envelope : ndarray
    floquet_growth : float
        sigma = ln max|mu| > 0.
    window : int, optional
        Periods per local fit (default 1: ln(E_(k+1)/E_k)).
    departure : float, optional
        The relative departure (default 10 %).

    Returns
    -------
    float or None
        The tip deflection where linear stops; None if the growth never departs.
    """
    logs = np.log(np.asarray(envelope, dtype=float))
    x = np.arange(window + 1)
    for k in range(logs.size - window):
        slope = np.polyfit(x, logs[k : k + window + 1], 1)[0]
        if abs(slope - floquet_growth) > departure * floquet_growth:
            return float(math.exp(logs[k : k + window + 1].mean()))
    return None


def response_period(
    samples: np.ndarray, per_period: int, tolerance: float = PERIOD_TOLERANCE
) -> ResponsePeriod:
    """The strongest frequency of ``samples`` and the period it implies (module docstring).

    Parameters
    ----------
    samples : ndarray
        At least two whole periods; all of them are used (callers pass the window).
    per_period : int
    tolerance : float, optional
        How close to n or n + 1/2 cycles per period a line must be (default 0.05).

    Returns
    -------
    ResponsePeriod
    """
    samples = np.asarray(samples, dtype=float)
    samples = samples[: (samples.size // per_period) * per_period]
    window = np.hanning(samples.size)
    magnitude = np.abs(np.fft.rfft((samples - samples.mean()) * window))
    top = int(np.argmax(magnitude[1:-1])) + 1
    low, middle, high = np.log(magnitude[top - 1 : top + 2] + 1e-300)
    shift = 0.5 * (low - high) / (low - 2.0 * middle + high) if low - 2 * middle + high else 0.0
    frequency = (top + shift) * per_period / samples.size
    fraction = frequency - math.floor(frequency)
    if min(fraction, 1.0 - fraction) <= tolerance:
        return ResponsePeriod(float(frequency), "periodic", 1.0)
    if abs(fraction - 0.5) <= tolerance:
        return ResponsePeriod(float(frequency), "period-2", 2.0)
    return ResponsePeriod(float(frequency), "quasi-periodic", None)


def multiplier_kind(multiplier: complex, tolerance: float = PERIOD_TOLERANCE) -> str:
    """The response a multiplier implies: "periodic", "period-2" or "quasi-periodic".

    Parameters
    ----------
    multiplier : complex
        A Floquet multiplier over one flap period.
    tolerance : float, optional
        In cycles per period, as :func:`response_period` (default 0.05).

    Returns
    -------
    str
    """
    fraction = abs(math.atan2(multiplier.imag, multiplier.real)) / (2.0 * math.pi)
    if fraction <= tolerance:
        return "periodic"
    if abs(fraction - 0.5) <= tolerance:
        return "period-2"
    return "quasi-periodic"
