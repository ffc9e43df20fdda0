"""The ship-response interface: parameters, source dispatch, refusals, and the contract's
sign and phase conventions checked against the wave field itself."""

import math

import numpy as np
import pytest
from shipsim_common.node_main import ConfigurationError
from shipsim_common.parameter_spec import ParameterError, resolve

from ship_motion_pkg.response.parametric import ParametricResponse
from ship_motion_pkg.response import DOF_NAMES, RESPONSE_PARAMETERS, load_ship_response
from ship_motion_pkg.vessels import VESSELS

G = 9.80665


def test_parameter_table_is_complete_and_has_no_wave_parameters():
    names = [spec.name for spec in RESPONSE_PARAMETERS]
    assert len(names) == len(set(names))
    # Speed and heading belong to the wave half; transfer() receives them as arguments.
    assert not {"ship_speed", "wave_heading"} & set(names)
    for spec in RESPONSE_PARAMETERS:
        assert len(spec.description) > 20, spec.name
    vessel = next(s for s in RESPONSE_PARAMETERS if s.name == "vessel")
    assert set(vessel.choices) == set(VESSELS) | {"custom"}
    defaults = resolve(RESPONSE_PARAMETERS)
    assert isinstance(load_ship_response(defaults), ParametricResponse)


def test_transfer_shape_and_dof_order():
    response = load_ship_response({"vessel": "frigate"})
    omega = np.linspace(0.2, 2.0, 7)
    headings = np.linspace(0.0, 2 * math.pi, 7)
    result = response.transfer(omega, headings, 5.0)
    assert result.shape == (7, 6) and np.iscomplexobj(result)
    assert DOF_NAMES == ("surge", "sway", "heave", "roll", "pitch", "yaw")
    # A scalar heading broadcasts like an array of it.
    np.testing.assert_array_equal(
        response.transfer(omega, 1.0, 5.0), response.transfer(omega, np.full(7, 1.0), 5.0)
    )


def one_line(error):
    message = str(error.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize(
    "params, name",
    [
        ({"vessel": "titanic"}, "vessel"),
        ({"vessel": "custom"}, "ship_length"),
        ({"vessel": "custom", "ship_length": 100.0}, "ship_beam"),
        ({"rao_source": "wamit"}, "rao_source"),
        ({"rao_source": "mss"}, "rao_file"),
        ({"rao_source": "table", "rao_file": ""}, "rao_file"),
        ({"ship_beam": -3.0}, "ship_beam"),
        ({"roll_damping_ratio": 0.0}, "roll_damping_ratio"),
        ({"roll_damping_ratio": float("nan")}, "roll_damping_ratio"),
        ({"vessel": "frigate", "waterplane_coefficient": 0.3}, "waterplane_coefficient"),
    ],
)
def test_bad_parameters_are_refused_naming_the_parameter(params, name):
    with pytest.raises(ParameterError) as error:
        load_ship_response(params)
    assert error.value.name == name
    assert f"'{name}'" in one_line(error)


def test_unknown_vessel_error_lists_the_presets():
    with pytest.raises(ParameterError) as error:
        load_ship_response({"vessel": "titanic"})
    assert "coastal_patrol" in one_line(error) and "custom" in one_line(error)


@pytest.mark.parametrize("source", ["mss", "table"])
def test_missing_rao_file_is_refused_naming_the_file(tmp_path, source):
    path = tmp_path / "nowhere.dat"
    with pytest.raises(ConfigurationError) as error:
        load_ship_response({"rao_source": source, "rao_file": str(path)})
    assert str(path) in one_line(error)


def test_hull_overrides_change_the_preset():
    omega = np.array([0.8])
    base = load_ship_response({"vessel": "frigate"}).transfer(omega, math.pi, 0.0)
    longer = load_ship_response({"vessel": "frigate", "ship_length": 200.0}).transfer(omega, math.pi, 0.0)
    assert abs(longer[0, 4]) < abs(base[0, 4])  # a longer hull bridges more of the wave


def long_wave_motion(response, heading, omega=0.015, speed=0.0):
    """The contract phase convention made concrete: motions and the wave field over a
    period at the reference point, with ζ(x, y, t) = cos(ω_e t − k_x x − k_y y)."""
    k = omega**2 / G
    omega_e = omega - k * speed * math.cos(heading)
    t = np.linspace(0.0, 2 * math.pi / omega_e, 64)
    h = response.transfer(np.array([omega]), heading, speed)[0]
    motion = np.real(h[:, None] * np.exp(1j * omega_e * t))
    kx, ky = k * math.cos(heading), k * math.sin(heading)
    elevation = np.cos(omega_e * t)
    # The surface slope straight from the wave field (derivatives of cos(ω_e t − k·r) at r = 0):
    slope_x = kx * np.sin(omega_e * t)
    slope_y = ky * np.sin(omega_e * t)
    return motion, elevation, slope_x, slope_y, k


@pytest.mark.parametrize("heading_deg", [0, 30, 90, 150, 180, 225, 270, 330])
@pytest.mark.parametrize("speed", [0.0, 8.0])
def test_parametric_long_waves_follow_the_surface(heading_deg, speed):
    """Long waves (λ = 270 km): the ship rides the surface. Heave = ζ, the deck tilts with
    the surface: bow-down pitch = −∂ζ/∂x, port-up roll = +∂ζ/∂y (right-hand rule about
    x fwd / y port), and the hull moves with the water's orbital displacement along the
    travel direction, ξ = sin(ω_e t) (a quarter period behind the elevation).
    Tolerance 1 % of the amplitude: the residual dynamics, largest in roll, whose damping
    shifts the phase by 2ζ·ω_e/ω_φ ≈ 0.2·0.015/0.55 = 0.55 %."""
    response = load_ship_response({"vessel": "cruiser_destroyer"})
    mu = math.radians(heading_deg)
    motion, elevation, slope_x, slope_y, k = long_wave_motion(response, mu, speed=speed)
    surge, sway, heave, roll, pitch, _ = motion
    orbital = np.sin(2 * math.pi * np.arange(64) / 63)
    np.testing.assert_allclose(heave, elevation, atol=0.01)
    np.testing.assert_allclose(pitch, -slope_x, atol=0.01 * k)
    np.testing.assert_allclose(roll, slope_y, atol=0.01 * k)
    np.testing.assert_allclose(surge, math.cos(mu) * orbital, atol=0.01)
    np.testing.assert_allclose(sway, math.sin(mu) * orbital, atol=0.01)


def test_head_seas_pitch_is_bow_down_a_quarter_period_after_the_crest():
    """Head seas: the crest passes the reference point at t = 0 going aft, so a quarter
    period later the bow sits on the back slope of the crest, facing the trough ahead:
    bow down, pitch > 0 at its maximum."""
    response = load_ship_response({"vessel": "frigate"})
    omega = 0.1
    h = response.transfer(np.array([omega]), math.pi, 0.0)[0]
    quarter = math.pi / 2
    pitch = np.real(h[4] * np.exp(1j * quarter))
    assert pitch == pytest.approx(omega**2 / G, rel=0.01)
