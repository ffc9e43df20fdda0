"""The sea_state parameters: one table read by the node and by `deck_motion(params, t)`.

Angles in rad, lengths in m, times in s (SI, as on every topic). The wave heading is the
predominant wave direction relative to the ship: π = head seas, 0 = following seas,
π/2 = beam seas travelling toward port (from starboard).
"""

import math

from shipsim_common.parameter_spec import ParameterSpec

from ship_motion_pkg.waves.sea_states import SEA_STATE_NUMBERS
from ship_motion_pkg.response import RESPONSE_PARAMETERS
from ship_motion_pkg.waves.spectra import PERIOD_KINDS

MOTION_MODELS = ("irregular", "regular")
SPECTRA = ("bretschneider", "pierson_moskowitz", "jonswap")

WAVE_PARAMETERS = [
    ParameterSpec(
        "motion_model",
        "irregular",
        "irregular: waves from a spectrum through the ship's RAOs; regular: one sinusoid per DOF "
        "(regular_amplitudes, regular_periods, regular_phases), the paper's first experiment",
        choices=MOTION_MODELS,
    ),
    ParameterSpec(
        "sea_state",
        5,
        "sea state of the paper's Table 1 (midpoints of its ranges) setting significant_wave_height, "
        "wave_period (mean) and wind_speed; -1 uses those three parameters as given",
        minimum=-1,
        maximum=SEA_STATE_NUMBERS[-1],
    ),
    ParameterSpec(
        "spectrum",
        "bretschneider",
        "wave spectrum: bretschneider (Eq. 1, from height and period), pierson_moskowitz (from wind_speed), "
        "jonswap (height, period and jonswap_gamma)",
        choices=SPECTRA,
    ),
    ParameterSpec(
        "significant_wave_height",
        2.134,
        "significant wave height H1/3 [m] (used when sea_state = -1)",
        minimum=0.0,
        maximum=30.0,
        min_exclusive=True,
    ),
    ParameterSpec(
        "wave_period",
        6.0,
        "wave period [s] of the kind period_kind (used when sea_state = -1)",
        minimum=0.0,
        maximum=30.0,
        min_exclusive=True,
    ),
    ParameterSpec(
        "period_kind",
        "mean",
        "what wave_period is: mean (T1, Eq. 1's 173/691), peak (modal Tp), zero_crossing (Tz)",
        choices=PERIOD_KINDS,
    ),
    ParameterSpec(
        "wind_speed",
        11.8,
        "wind speed at 19.5 m [m/s] for pierson_moskowitz (used when sea_state = -1)",
        minimum=0.0,
        maximum=60.0,
        min_exclusive=True,
    ),
    ParameterSpec("jonswap_gamma", 3.3, "JONSWAP peak enhancement factor gamma", minimum=1.0, maximum=10.0),
    ParameterSpec(
        "direction_count",
        1,
        "wave directions: 1 = long-crested; more = short-crested, cos^2 spreading of Eq. 2 over +-90 deg",
        minimum=1,
        maximum=180,
    ),
    ParameterSpec(
        "wave_heading",
        math.pi,
        "predominant wave heading relative to the ship [rad]: pi head seas, 0 following, pi/2 beam",
        minimum=-2.0 * math.pi,
        maximum=2.0 * math.pi,
    ),
    ParameterSpec("ship_speed", 0.0, "ship forward speed [m/s]", minimum=0.0, maximum=25.0),
    ParameterSpec(
        "component_count", 200, "number of frequency components N (per direction)", minimum=1, maximum=5000
    ),
    ParameterSpec(
        "seed",
        1,
        "random seed of phases and frequencies: the same seed gives the same sea bit for bit",
        minimum=0,
        maximum=2**31 - 1,
    ),
    ParameterSpec(
        "gravity",
        9.80665,
        "gravitational acceleration g [m/s^2]",
        minimum=0.0,
        maximum=30.0,
        min_exclusive=True,
    ),
    ParameterSpec(
        "mount_offset",
        [0.0, 0.0, 0.0],
        "robot mount (frame deck) relative to the ship motion reference point, ship axes x bow, y port, "
        "z up [m]",
        minimum=-500.0,
        maximum=500.0,
        length=3,
    ),
    ParameterSpec(
        "regular_amplitudes",
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        "regular mode amplitudes: surge, sway, heave [m], roll, pitch, yaw [rad]",
        minimum=-50.0,
        maximum=50.0,
        length=6,
    ),
    ParameterSpec(
        "regular_periods",
        [6.0, 6.0, 6.0, 6.0, 6.0, 6.0],
        "regular mode periods per DOF [s]",
        minimum=0.0,
        maximum=1000.0,
        min_exclusive=True,
        length=6,
    ),
    ParameterSpec(
        "regular_phases",
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        "regular mode phases per DOF [rad]: x_j = a_j sin(2 pi t / T_j + phase_j)",
        minimum=-2.0 * math.pi,
        maximum=2.0 * math.pi,
        length=6,
    ),
]

IMU_PARAMETERS = [
    ParameterSpec(
        "imu_accel_noise",
        0.0,
        "standard deviation of the specific-force noise per IMU sample [m/s^2]",
        minimum=0.0,
        maximum=10.0,
    ),
    ParameterSpec(
        "imu_gyro_noise",
        0.0,
        "standard deviation of the angular-rate noise per IMU sample [rad/s]",
        minimum=0.0,
        maximum=1.0,
    ),
    ParameterSpec(
        "imu_accel_bias",
        [0.0, 0.0, 0.0],
        "constant specific-force bias, deck axes [m/s^2]",
        minimum=-10.0,
        maximum=10.0,
        length=3,
    ),
    ParameterSpec(
        "imu_gyro_bias",
        [0.0, 0.0, 0.0],
        "constant angular-rate bias, deck axes [rad/s]",
        minimum=-1.0,
        maximum=1.0,
        length=3,
    ),
    ParameterSpec(
        "imu_latency",
        0.0,
        "IMU latency [s]: the reading stamped t is the motion at t - latency",
        minimum=0.0,
        maximum=1.0,
    ),
]

PUBLISHING_PARAMETERS = [
    ParameterSpec(
        "publish_rate",
        200.0,
        "deck motion samples per second of sim time (default 2/dt for dt = 0.01 s: the RK4 stages fall "
        "on the grid)",
        minimum=1.0,
        maximum=10000.0,
    ),
    ParameterSpec(
        "lookahead",
        1.0,
        "how far ahead of the newest /clock samples are published [s]; at least max(4 dt, 2 dt + "
        "1/publish_rate) (refused below: the simulator's next step would never get its ship motion), "
        "since it is topped up only on /clock, when half of it is left",
        minimum=0.0,
        maximum=60.0,
    ),
    ParameterSpec(
        "dt",
        0.01,
        "the simulator's integration step [s] (scenarios set it for every node under /**); "
        "only bounds lookahead from below",
        minimum=1e-5,
        maximum=1.0,
    ),
]

MOTION_PARAMETERS = WAVE_PARAMETERS + RESPONSE_PARAMETERS
SEA_STATE_PARAMETERS = MOTION_PARAMETERS + IMU_PARAMETERS + PUBLISHING_PARAMETERS
