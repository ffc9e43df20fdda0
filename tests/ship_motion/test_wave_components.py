"""Discretisation (Eq. 2, 5), frequency range, seeds; long records meet Hs and Tp."""

import math

import numpy as np
import pytest
from shipsim_common.parameter_spec import resolve

from ship_motion_pkg import deck_motion
from ship_motion_pkg.waves.directions import spreading_directions
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS
from ship_motion_pkg.record_statistics import peak_period, significant_height
from ship_motion_pkg.waves.sea_states import sea_state
from ship_motion_pkg.ship_motion import wave_spectrum
from ship_motion_pkg.waves.spectra import bretschneider_spectrum, jonswap_spectrum
from ship_motion_pkg.waves.components import frequency_range, wave_components


def test_range_holds_at_least_99_5_percent_of_m0():
    spectrum = bretschneider_spectrum(2.5, 6.0, "mean")
    low, high = frequency_range(spectrum)
    m0 = 2.5**2 / 16
    inside = spectrum.cumulative(high) - spectrum.cumulative(low)  # closed form
    assert 0.995 * m0 * (1 - 1e-6) <= inside < 0.996 * m0
    assert spectrum.cumulative(low) == pytest.approx(0.0025 * m0, rel=1e-4)


def test_amplitudes_are_eq_5_bin_integrals():
    spectrum = bretschneider_spectrum(2.5, 6.0, "mean")
    count = 50
    components = wave_components(spectrum, count, math.pi, 1, seed=3)
    low, high = frequency_range(spectrum)
    edges = np.linspace(low, high, count + 1)
    exact = np.diff(spectrum.cumulative(edges))  # ∫ S over each bin, closed form
    np.testing.assert_allclose(components.amplitude, np.sqrt(2 * exact), rtol=1e-10)
    # one random frequency inside each bin, not the bin centre
    assert np.all((components.frequency > edges[:-1]) & (components.frequency < edges[1:]))
    assert np.std(components.frequency - 0.5 * (edges[:-1] + edges[1:])) > 0.1 * (edges[1] - edges[0])
    assert np.all((components.phase >= 0) & (components.phase < 2 * math.pi))


def test_cos2_spreading_weights_are_eq_2_integrated_over_bins():
    headings, weights = spreading_directions(1.0, 5)
    edges = 1.0 + np.linspace(-math.pi / 2, math.pi / 2, 6)
    expected = [
        (2 / math.pi) * (0.5 * (b - a) + 0.25 * (math.sin(2 * (b - 1)) - math.sin(2 * (a - 1))))
        for a, b in zip(edges[:-1], edges[1:])
    ]
    np.testing.assert_allclose(weights, expected, rtol=1e-12)
    np.testing.assert_allclose(headings, 0.5 * (edges[:-1] + edges[1:]))
    assert weights.sum() == pytest.approx(1.0, abs=1e-15)
    assert spreading_directions(0.3, 1)[0].tolist() == [0.3]
    # many directions: the discrete weights follow (2/π) cos² Δν
    headings, weights = spreading_directions(0.0, 90)
    np.testing.assert_allclose(weights / (math.pi / 90), 2 / math.pi * np.cos(headings) ** 2, atol=1e-3)


def test_short_crested_energy_is_split_over_directions():
    spectrum = bretschneider_spectrum(2.0, 7.0, "mean")
    long = wave_components(spectrum, 30, 2.0, 1, seed=1)
    short = wave_components(spectrum, 30, 2.0, 12, seed=1)
    assert short.amplitude.shape == (360,)
    # the energy Σ a²/2 is the same; only its direction changes
    assert np.sum(short.amplitude**2) == pytest.approx(np.sum(long.amplitude**2), rel=1e-12)
    assert np.all(np.abs(short.heading - 2.0) < math.pi / 2)


def test_seed_gives_bit_identical_components_and_other_seeds_differ():
    spectrum = jonswap_spectrum(3.0, 9.0)
    a, b = wave_components(spectrum, 100, 0.5, 4, seed=11), wave_components(spectrum, 100, 0.5, 4, seed=11)
    c = wave_components(spectrum, 100, 0.5, 4, seed=12)
    for name in ("frequency", "heading", "amplitude", "phase"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.any(a.phase == c.phase)
    assert not np.any(a.frequency == c.frequency)


def test_bad_counts_are_refused():
    spectrum = bretschneider_spectrum(2.0, 7.0)
    with pytest.raises(ValueError, match="component count"):
        wave_components(spectrum, 0, 0.0)
    with pytest.raises(ValueError, match="direction count"):
        wave_components(spectrum, 10, 0.0, 0)


LONG_RECORD = 3 * 3600.0  # s: the usual 3-hour sea-keeping record


@pytest.mark.parametrize(
    "params",
    [{"sea_state": n} for n in (3, 4, 5, 6, 7)]
    + [
        {
            "sea_state": -1,
            "spectrum": "jonswap",
            "significant_wave_height": 4.0,
            "wave_period": 10.0,
            "period_kind": "peak",
            "jonswap_gamma": 3.3,
        }
    ],
)
def test_long_records_meet_hs_and_tp(params):
    values = resolve(SEA_STATE_PARAMETERS, params)
    spectrum = wave_spectrum(values)
    dt = spectrum.peak_period / 30.0
    t = np.arange(0.0, LONG_RECORD, dt)
    elevation = deck_motion({**params, "seed": 5}, t).wave_elevation
    # The required tolerances: Hs within 3 %, Tp within 5 %. Hm0 of a 3-hour record is within
    # ~0.5 % of the discretised energy, itself 99.5 % of m0; the Tp estimator is within
    # ~2.5 % (record_statistics) for these records.
    assert significant_height(elevation) == pytest.approx(spectrum.significant_height, rel=0.03)
    assert peak_period(elevation, dt) == pytest.approx(spectrum.peak_period, rel=0.05)
    if params["sea_state"] >= 0:
        assert spectrum.significant_height == pytest.approx(sea_state(params["sea_state"]).significant_height)
