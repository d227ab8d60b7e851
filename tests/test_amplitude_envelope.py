"""Reading finite-amplitude responses (mjcf/amplitude/envelope.py) on signals with known answers."""

import math

import numpy as np
import pytest
from flapwing.mjcf.amplitude.envelope import (
    departure_deflection,
    linear_growth,
    multiplier_kind,
    period_envelope,
    response_period,
)

PER = 32  # samples per flap period, as the runs use


def _times(periods: int) -> np.ndarray:
    """The sample times of a run: 2 pi (k + 1) / PER, the start not included."""
    return 2.0 * math.pi * np.arange(1, periods * PER + 1) / PER


@pytest.mark.parametrize("offset", [0.0, 0.2, 0.4, 0.5])
def test_the_envelope_refines_a_sampled_peak(offset):
    # one cycle per period, its peak ``offset`` samples from one: the parabola through three
    # samples misses the peak by at most 3 h^4/128 = 3.5e-5 relative (h = 2 pi/PER: the
    # Taylor remainder of cos at samples -h/2, h/2, 3h/2 about the peak); the largest sample
    # alone is up to 1 - cos(h/2) = 4.8e-3 low
    t = _times(6)
    envelope = period_envelope(0.3 * np.cos(t + offset * 2.0 * math.pi / PER), PER)
    assert np.allclose(envelope, 0.3, rtol=3.6e-5, atol=0.0)
    if offset == 0.5:
        assert not np.allclose(envelope, 0.3, rtol=3.3e-5, atol=0.0)  # the bound is reached


def test_the_linear_growth_of_a_floquet_solution_is_ln_mu():
    # a start on the Floquet vector of a real multiplier: x = mu^(t/2pi) p(t) with p
    # 2pi-periodic, so the envelope is A mu^k and its slope is ln mu to round-off
    mu = 1.37
    t = _times(30)
    signal = 1e-4 * mu ** (t / (2.0 * math.pi)) * (np.cos(t) + 0.3 * np.sin(3.0 * t))
    envelope = period_envelope(signal, PER)
    growth = linear_growth(envelope)
    assert growth == pytest.approx(math.log(mu), rel=1e-9)
    # fitted only below 1 % of span: 1e-4 x 1.37^k reaches 0.01 after ~14.6 periods
    assert linear_growth(envelope[:2]) is None


def test_the_growth_departs_where_the_signal_was_made_to_depart():
    # dE/dk = sigma E (1 - (E/E_s)^2): the local growth is sigma (1 - (E/E_s)^2), 10 % below
    # sigma where E = E_s sqrt(0.1); the per-period estimate averages over one period, so the
    # returned envelope lies within one period's growth of it
    sigma, saturation = 0.3, 0.05
    k = np.arange(80)
    start = 1e-4
    ratio = (start / saturation) ** 2
    envelope = saturation / np.sqrt(1.0 + (1.0 / ratio - 1.0) * np.exp(-2.0 * sigma * k))
    found = departure_deflection(envelope, sigma)
    expected = saturation * math.sqrt(0.1)
    assert expected * math.exp(-sigma) < found < expected * math.exp(sigma)
    assert departure_deflection(start * np.exp(sigma * k[:20]), sigma) is None  # never departs


@pytest.mark.parametrize(
    "frequency, kind, period",
    [
        (1.0, "periodic", 1.0),
        (2.0, "periodic", 1.0),
        (0.5, "period-2", 2.0),
        (1.5, "period-2", 2.0),
        (0.27, "quasi-periodic", None),
        (1.3, "quasi-periodic", None),
    ],
)
def test_the_response_period_follows_the_strongest_line(frequency, kind, period):
    # a beating carrier (slow envelope, as a saturating response has) plus a weaker line at
    # the flap frequency's third harmonic: the strongest line is read to within the 0.05
    # tolerance on 16 periods (Hann window, log-parabolic peak)
    t = _times(16)
    carrier = (1.0 + 0.5 * np.sin(t / 16.0)) * np.cos(frequency * t + 0.4)
    signal = carrier + 0.2 * np.cos(3.0 * t)
    found = response_period(signal, PER)
    assert found.kind == kind and found.period_flaps == period
    assert found.frequency == pytest.approx(frequency, abs=0.02)


@pytest.mark.parametrize(
    "multiplier, kind",
    [
        (1.2, "periodic"),
        (-1.2, "period-2"),
        (1.3 * complex(math.cos(0.7), math.sin(0.7)), "quasi-periodic"),
        (complex(-1.1, 0.01), "period-2"),
    ],
)
def test_the_multiplier_says_which_response_to_expect(multiplier, kind):
    # mu = |mu| e^(i theta): the lines of the Floquet solution are at theta/2pi + n
    assert multiplier_kind(complex(multiplier)) == kind


def test_a_maximum_at_the_end_of_a_period_is_not_extrapolated():
    # a period whose largest sample is its last, the signal still rising into the next: the
    # envelope is that sample (a parabola through three rising samples would overshoot)
    t = _times(2)
    signal = 1e-3 * t
    envelope = period_envelope(signal, PER)
    assert envelope[0] == pytest.approx(2.0 * math.pi * 1e-3, rel=1e-12)
