"""MSS vessel files: axis, heading and phase conversion to the contract, interpolation,
out-of-table frequencies and speeds, and refusals — on a file the test writes with known
contents, and on the S175 and supply files of MSS when they are present."""

import math

import numpy as np
import pytest
import scipy.io
from conftest import MSS_DATA
from shipsim_common.node_main import ConfigurationError
from shipsim_common.parameter_spec import ParameterError

from ship_motion_pkg.response.mss import load_mss_response
from ship_motion_pkg.response import load_ship_response

G = 9.80665
S175 = MSS_DATA / "s175.mat"
SUPPLY = MSS_DATA / "supply.mat"
needs_mss = pytest.mark.skipif(
    not (S175.is_file() and SUPPLY.is_file()), reason=f"MSS vessel files not found in {MSS_DATA}"
)

# A small vessel in MSS form: 3 frequencies, β = 0/90/180/270°, speeds 0 and 4 m/s,
# and a third, padding speed slice (as MSS files have) filled with junk.
FREQS = np.array([0.2, 0.4, 0.8])
BETA_DEG = np.array([0.0, 90.0, 180.0, 270.0])
SPEEDS = np.array([0.0, 4.0])
PADDING = 1


def mss_axes_values():
    """amp, phase [rad] per DOF in MSS axes (x fwd, y stbd, z down, pitch bow up),
    written so that each has a known meaning in the contract."""
    shape = (FREQS.size, BETA_DEG.size, SPEEDS.size + PADDING)
    amp = [np.zeros(shape) for _ in range(6)]
    phase = [np.zeros(shape) for _ in range(6)]
    k = FREQS**2 / G
    for dof in range(6):
        amp[dof][:, :, -1] = 99.0  # padding: must be ignored
    speed_factor = 1.0 + SPEEDS / 4.0
    amp[0][:, 2, :2] = 1.0 * speed_factor  # surge, β=180 (head): +i in both axes
    phase[0][:, 2, :2] = math.pi / 2
    amp[1][:, 1, :2] = 1.0  # sway to starboard at β=90 (waves travel to stbd)
    phase[1][:, 1, :2] = -math.pi / 2
    amp[2][:, :, :2] = 1.0  # heave down = −ζ: z-down heave of a ship riding the wave
    phase[2][:, :, :2] = math.pi
    amp[3][:, 1, :2] = k[:, None]  # roll stbd-down for waves travelling to starboard
    phase[3][:, 1, :2] = math.pi / 2
    amp[4][:, 2, :2] = k[:, None]  # pitch bow-up leads in head seas
    phase[4][:, 2, :2] = math.pi / 2
    amp[5][:, 3, :2] = 0.01  # yaw (bow to stbd), arbitrary
    phase[5][:, 3, :2] = 0.3
    return amp, phase


def cells(arrays):
    cell = np.empty((1, len(arrays)), dtype=object)
    for i, a in enumerate(arrays):
        cell[0, i] = a
    return cell


def write_vessel(
    path, amp=None, phase=None, w=FREQS, headings=np.radians(BETA_DEG), velocities=SPEEDS, drop=None
):
    default_amp, default_phase = mss_axes_values()
    vessel = {
        "headings": headings,
        "velocities": velocities,
        "motionRAO": {
            "w": w,
            "amp": cells(default_amp if amp is None else amp),
            "phase": cells(default_phase if phase is None else phase),
        },
    }
    if drop:
        vessel.pop(drop)
    scipy.io.savemat(str(path), {"vessel": vessel})
    return path


@pytest.fixture
def small_vessel(tmp_path):
    return load_mss_response(write_vessel(tmp_path / "small.mat"))


def test_generated_file_converts_axes_headings_and_phases(small_vessel):
    """Each MSS value has one contract reading (see the module docstring of response.mss):
    heave down with phase 180° → heave up in phase with ζ; pitch bow-up leading by 90°
    in head seas → bow-down pitch −i k; β = 90° (waves travelling to starboard) →
    μ = 270°, where sway to starboard −i becomes sway to port +i and roll keeps its sign."""
    k = FREQS**2 / G
    head = small_vessel.transfer(FREQS, math.pi, 0.0)
    np.testing.assert_allclose(head[:, 2], 1.0, atol=1e-12)
    np.testing.assert_allclose(head[:, 4], -1j * k, atol=1e-12)
    np.testing.assert_allclose(head[:, 0], 1j, atol=1e-12)
    starboard_travel = small_vessel.transfer(FREQS, math.radians(270), 0.0)
    np.testing.assert_allclose(starboard_travel[:, 1], 1j, atol=1e-12)
    np.testing.assert_allclose(starboard_travel[:, 3], 1j * k, atol=1e-12)
    port_travel = small_vessel.transfer(FREQS, math.radians(90), 0.0)  # MSS β = 270
    np.testing.assert_allclose(port_travel[:, 5], -0.01 * np.exp(0.3j), atol=1e-12)
    assert np.all(np.abs(port_travel[:, 1]) < 1e-12)


def test_generated_file_matches_the_wave_field_in_head_and_beam_seas(small_vessel):
    """The converted values against the wave field ζ = cos(ω t − k·r) itself: heave = ζ,
    bow-down pitch = −∂ζ/∂x, port-up roll = +∂ζ/∂y, sway = orbital displacement."""
    omega = FREQS[:1]
    k = omega[0] ** 2 / G
    t = np.linspace(0.0, 2 * math.pi / omega[0], 50)
    for mu in (math.pi, 1.5 * math.pi):
        h = small_vessel.transfer(omega, mu, 0.0)[0]
        motion = np.real(h[:, None] * np.exp(1j * omega[0] * t))
        kx, ky = k * math.cos(mu), k * math.sin(mu)
        np.testing.assert_allclose(motion[2], np.cos(omega[0] * t), atol=1e-12)
        np.testing.assert_allclose(motion[4], -kx * np.sin(omega[0] * t), atol=1e-12)
        np.testing.assert_allclose(motion[3], ky * np.sin(omega[0] * t), atol=1e-12)
        np.testing.assert_allclose(motion[1], math.sin(mu) * np.sin(omega[0] * t), atol=1e-12)


def test_generated_file_interpolates_linearly_and_ignores_padding(small_vessel):
    surge = small_vessel.transfer(FREQS, math.pi, 2.0)[:, 0]  # amp 1 at 0 m/s, 2 at 4 m/s
    np.testing.assert_allclose(surge, 1.5j, atol=1e-12)
    # Halfway between μ = 180° (heave 1, pitch −ik) and μ = 270° (pitch 0).
    k = FREQS**2 / G
    oblique = small_vessel.transfer(FREQS, math.radians(225), 0.0)
    np.testing.assert_allclose(oblique[:, 4], -0.5j * k, atol=1e-12)
    # Halfway between tabulated frequencies 0.2 and 0.4 (pitch −ik is linear in between).
    mid = small_vessel.transfer(np.array([0.3]), math.pi, 0.0)[0, 4]
    assert mid == pytest.approx(-0.5j * (k[0] + k[1]), abs=1e-12)
    # Heading wrap: 359° lies between 270° and 360° = 0° where heave is 1 throughout.
    assert small_vessel.transfer(np.array([0.4]), math.radians(359), 0.0)[0, 2] == pytest.approx(1.0)
    # No value of the junk (99) speed slice reaches any result.
    grid = small_vessel.transfer(np.repeat(FREQS, 8), np.tile(np.radians(np.arange(0, 360, 45)), 3), 4.0)
    assert np.abs(grid).max() <= 2.0 + 1e-12


def test_one_sided_file_is_completed_by_port_starboard_symmetry(tmp_path):
    """MSS β = 0, 90, 180° only (waves travelling to starboard): the waves travelling to
    port (μ = 90°) get H_j(−μ) = s_j H_j(μ), sway and roll (and yaw) changing sign."""
    amp, phase = mss_axes_values()
    three = write_vessel(
        tmp_path / "half.mat",
        amp=[a[:, :3] for a in amp],
        phase=[p[:, :3] for p in phase],
        headings=np.radians(BETA_DEG[:3]),
    )
    response = load_mss_response(three)
    starboard = response.transfer(FREQS, math.radians(270), 0.0)
    port = response.transfer(FREQS, math.radians(90), 0.0)
    np.testing.assert_allclose(port, starboard * np.array([1, -1, 1, -1, 1, -1]), atol=1e-12)
    assert np.abs(port[:, 1]).min() == pytest.approx(1.0)


def test_frequencies_outside_the_table(small_vessel):
    """Below the lowest frequency the long-wave asymptote (translations constant,
    rotations ∝ wave slope ∝ ω²); above the highest, zero."""
    low = small_vessel.transfer(np.array([0.1, 0.2]), math.pi, 0.0)
    assert low[0, 2] == pytest.approx(low[1, 2])
    assert low[0, 4] == pytest.approx(low[1, 4] / 4.0)
    assert low[0, 4] == pytest.approx(-1j * 0.1**2 / G)  # still exactly the wave slope
    high = small_vessel.transfer(np.array([0.81, 5.0]), math.pi, 0.0)
    assert np.all(high == 0)


@pytest.mark.parametrize("speed", [-0.5, 4.5])
def test_speeds_outside_the_table_are_refused(small_vessel, speed):
    with pytest.raises(ParameterError) as error:
        small_vessel.transfer(FREQS, math.pi, speed)
    assert error.value.name == "ship_speed"
    assert "[0, 4] m/s" in str(error.value) and "small.mat" in str(error.value)


def write_bytes(path, data):
    path.write_bytes(data)
    return path


@pytest.mark.parametrize(
    "make, expected",
    [
        (lambda p: write_bytes(p, b"this is not a mat file\n"), "not a readable .mat file"),
        (lambda p: write_bytes(p, b""), "not a readable .mat file"),
        (lambda p: (scipy.io.savemat(str(p), {"boat": np.zeros(3)}), p)[1], "no variable 'vessel'"),
        (lambda p: write_vessel(p, drop="motionRAO"), "no field 'motionRAO'"),
        (lambda p: write_vessel(p, drop="headings"), "no field 'headings'"),
        (lambda p: write_vessel(p, w=np.array([0.2, 0.8, 0.4])), "motionRAO.w is not strictly increasing"),
        (lambda p: write_vessel(p, w=np.array([0.2, np.nan, 0.8])), "motionRAO.w is empty or not finite"),
        (lambda p: write_vessel(p, amp=[a[:2] for a in mss_axes_values()[0]]), "shape (2, 4, 3)"),
        (
            lambda p: write_vessel(
                p, amp=[np.where(np.arange(3)[:, None, None] == 1, np.nan, a) for a in mss_axes_values()[0]]
            ),
            "NaN or inf",
        ),
        (lambda p: write_vessel(p, amp=mss_axes_values()[0][:5]), "motionRAO.amp holds 5 arrays"),
        (
            lambda p: write_vessel(p, headings=np.radians([0.0, 90.0, 180.0, 360.0])),
            "headings repeat modulo 360",
        ),
    ],
)
def test_malformed_files_are_refused_in_one_line_naming_the_file(tmp_path, make, expected):
    path = make(tmp_path / "bad.mat")
    with pytest.raises(ConfigurationError) as error:
        load_ship_response({"rao_source": "mss", "rao_file": str(path)})
    message = str(error.value)
    assert "\n" not in message and str(path) in message and expected in message


@needs_mss
@pytest.mark.parametrize("speed", [0.0, 5.1444])
def test_s175_long_head_waves_heave_one_pitch_wave_slope(speed):
    """Strip theory for the S175 at its two lowest frequencies (λ = 5.6 and 1.4 km, 32 and
    8 ship lengths): heave → 1 within 1 % and 2 % (the departure grows like (kL)²: 1.3 %
    at 8 L), pitch → k within 5 % (the S175's own long-wave values are 1.02–1.05 k)."""
    response = load_ship_response({"rao_source": "mss", "rao_file": str(S175)})
    omega = np.array([0.1047, 0.2094])
    h = response.transfer(omega, math.pi, speed)
    assert np.all(np.abs(np.abs(h[:, 2]) - 1.0) < [0.01, 0.02])
    np.testing.assert_allclose(np.abs(h[:, 4]) / (omega**2 / G), 1.0, atol=0.05)


@needs_mss
@pytest.mark.parametrize("heading_deg", [0, 45, 90, 135, 180, 225, 270, 315])
def test_s175_signs_after_conversion_follow_the_wave_field(heading_deg):
    """Long waves (ω = 0.1047 rad/s, λ = 5.6 km): after z-down → z-up the S175 heaves with
    ζ (1 %), pitches bow-down with −∂ζ/∂x (5 % of k), moves with the orbital displacement
    (1 %) and rolls port-up with +∂ζ/∂y: roll is amplified up to 1.4× by its resonance at
    0.31 rad/s, so only its phase is checked (within 10° of the slope's)."""
    response = load_ship_response({"rao_source": "mss", "rao_file": str(S175)})
    mu = math.radians(heading_deg)
    omega = 0.1047
    k = omega**2 / G
    h = response.transfer(np.array([omega]), mu, 0.0)[0]
    t = np.linspace(0.0, 2 * math.pi / omega, 50)
    motion = np.real(h[:, None] * np.exp(1j * omega * t))
    orbital = np.sin(omega * t)
    np.testing.assert_allclose(motion[2], np.cos(omega * t), atol=0.01)
    np.testing.assert_allclose(motion[4], -k * math.cos(mu) * orbital, atol=0.05 * k)
    np.testing.assert_allclose(motion[0], math.cos(mu) * orbital, atol=0.01)
    np.testing.assert_allclose(motion[1], math.sin(mu) * orbital, atol=0.01)
    if abs(math.sin(mu)) > 0.5:
        expected_roll = -1j * k * math.sin(mu)
        assert abs(np.degrees(np.angle(h[3] / expected_roll))) < 10


@needs_mss
def test_s175_tabulated_points_are_the_file_values_converted():
    """At a tabulated (ω, β, V) the RAO is the file's amp·e^{i·phase} with the axis sign,
    at μ = −β; read here straight from the file."""
    raw = scipy.io.loadmat(str(S175), squeeze_me=True, struct_as_record=False)["vessel"]
    response = load_ship_response({"rao_source": "mss", "rao_file": str(S175)})
    signs = [1, -1, -1, 1, -1, -1]
    for i_w, i_b, i_v in [(5, 3, 0), (12, 18, 2), (20, 27, 4), (30, 9, 1)]:
        omega = raw.motionRAO.w[i_w]
        beta = raw.headings[i_b]
        speed = raw.velocities[i_v]
        h = response.transfer(np.array([omega]), -beta, speed)[0]
        for dof in range(6):
            expected = (
                signs[dof]
                * raw.motionRAO.amp[dof][i_w, i_b, i_v]
                * np.exp(1j * raw.motionRAO.phase[dof][i_w, i_b, i_v])
            )
            assert h[dof] == pytest.approx(expected, abs=1e-9)


@needs_mss
def test_supply_vessel_has_one_speed():
    response = load_ship_response({"rao_source": "mss", "rao_file": str(SUPPLY)})
    h = response.transfer(np.array([0.1047]), math.pi, 0.0)
    assert abs(h[0, 2]) == pytest.approx(1.0, abs=0.01)
    with pytest.raises(ParameterError) as error:
        response.transfer(np.array([0.5]), math.pi, 1.0)
    assert "[0, 0] m/s" in str(error.value)
