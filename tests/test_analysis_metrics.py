"""Analysis: metrics against closed forms of a synthetic run, the analyze command and its report.

The synthetic run (recording_pkg.synthetic_run) has sinusoidal tip error, ship motion and
torques over whole periods, uniformly sampled: the sample mean of sin² is then exactly
1/2, so RMS values equal amplitude/√2 to rounding (tolerance 1e-9 relative).
"""
import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from recording_pkg import cdr, mcap_layout, message_definitions
from recording_pkg.analyze_command import main as analyze_main
from recording_pkg.metrics import METRES_PER_INCH, roll_pitch_yaw, run_metrics, tip_errors
from recording_pkg.run_series import RunSeries, Series, load_run_series
from recording_pkg.run_writer import RunWriter
from recording_pkg.synthetic_run import SyntheticRun, write_synthetic_run

SPEC = SyntheticRun(duration=30.0, rate=100.0)
REL = 1e-9


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    path = tmp_path_factory.mktemp("runs") / "synthetic.mcap"
    counts = write_synthetic_run(path, SPEC)
    return path, counts


@pytest.fixture(scope="module")
def metrics(synthetic):
    return run_metrics(load_run_series(synthetic[0]))


def test_tip_error_in_deck_and_world_equals_closed_form(metrics):
    error = metrics["tip_error"]
    assert error["setpoint"] == "/arm/setpoint"
    for frame in ("deck", "world"):   # heave and yaw keep horizontal and vertical magnitudes
        horizontal, vertical = error[frame]["horizontal"], error[frame]["vertical"]
        assert horizontal["rms_m"] == pytest.approx(SPEC.horizontal_rms(), rel=REL)
        assert horizontal["max_m"] == pytest.approx(SPEC.horizontal_max(), rel=REL)
        assert vertical["rms_m"] == pytest.approx(SPEC.vertical_rms(), rel=REL)
        assert vertical["max_m"] == pytest.approx(SPEC.amplitude[2], rel=REL)
        assert horizontal["rms_in"] == pytest.approx(SPEC.horizontal_rms() / 0.0254, rel=REL)
        assert error[frame]["samples"] == round(SPEC.duration * SPEC.rate)


def test_torque_rms_and_peak(metrics):
    c1, c2 = SPEC.effort
    for joints in (metrics["torque"]["applied"], metrics["torque"]["commands"]["pd"], metrics["torque"]["commands"]["rlc"]):
        assert joints["shoulder"]["rms_Nm"] == pytest.approx(c1 / np.sqrt(2), rel=REL)
        assert joints["shoulder"]["peak_Nm"] == pytest.approx(c1, rel=REL)
        assert joints["elbow"]["rms_Nm"] == pytest.approx(abs(c2), rel=REL)
        assert joints["elbow"]["peak_Nm"] == pytest.approx(abs(c2), rel=REL)


def test_ship_motion_statistics(metrics):
    ship = metrics["ship_motion"]
    assert ship["heave"]["std"] == pytest.approx(SPEC.heave / np.sqrt(2), rel=REL)
    assert ship["heave"]["mean"] == pytest.approx(0.0, abs=1e-12)
    assert ship["heave"]["significant_double_amplitude"] == pytest.approx(4 * SPEC.heave / np.sqrt(2), rel=REL)
    assert ship["yaw"]["std"] == pytest.approx(SPEC.yaw / np.sqrt(2), rel=1e-6)
    assert ship["heave"]["max"] == pytest.approx(SPEC.heave, rel=1e-6)
    for dof in ("surge", "sway", "roll", "pitch"):
        assert ship[dof]["std"] == pytest.approx(0.0, abs=1e-12) and ship[dof]["peak_period_s"] is None
    # One 30 s Welch segment resolves 1/30 Hz; 1/7.5 s is a bin, its neighbours 25 % away.
    period = 2 * np.pi / SPEC.ship_omega
    assert ship["heave"]["peak_period_s"] == pytest.approx(period, rel=0.15)


def test_switches_and_watchdog_events(metrics):
    assert metrics["controller_switches"] == [{"time_s": 0.0, "controller": "pd"},
                                              {"time_s": SPEC.duration / 2, "controller": "rlc"}]
    assert len(metrics["watchdog_events"]) == 1
    event = metrics["watchdog_events"][0]
    assert event["time_s"] == pytest.approx(SPEC.duration / 4) and event["level"] == "WARN"
    assert event["values"] == {"step": "1000"}
    assert metrics["diagnostic_events"] == metrics["watchdog_events"]   # the OK statuses are not events
    assert metrics["seed"] == "7"


def test_without_setpoint_the_first_tip_position_is_held_in_deck(tmp_path):
    path = tmp_path / "run.mcap"
    table = message_definitions.parse_schema("geometry_msgs/msg/PoseStamped",
                                             message_definitions.schema_text("geometry_msgs/msg/PoseStamped"))
    z = [0.5, 0.52, 0.47, 0.5]
    with RunWriter(path) as writer:
        writer.add_topic("/arm/tip_pose", "geometry_msgs/msg/PoseStamped", mcap_layout.qos_profiles_yaml([]))
        for k, height in enumerate(z):
            pose = cdr.default_value(table, "geometry_msgs/PoseStamped")
            pose["header"]["stamp"] = cdr.time_value(k * 10_000_000)
            pose["pose"]["position"] = {"x": 1.0, "y": 0.0, "z": height}
            writer.write("/arm/tip_pose", cdr.encode(pose, table, "geometry_msgs/PoseStamped"), k * 10_000_000)
    result = run_metrics(load_run_series(path))["tip_error"]
    assert result["setpoint"].startswith("first tip position")
    errors = np.array(z) - z[0]
    assert result["deck"]["vertical"]["max_m"] == pytest.approx(0.03)
    assert result["deck"]["vertical"]["rms_m"] == pytest.approx(np.sqrt(np.mean(errors ** 2)))
    assert "world" not in result


def test_world_held_setpoint_seen_from_the_moving_deck():
    """Deck yawing by ψ(t) and heaving: a world target seen from the deck is R(ψ)ᵀ(target − origin)."""
    t = np.linspace(0, 2, 201)
    psi, heave = 0.3 * np.sin(t), 0.2 * np.cos(t)
    target = np.array([2.0, 1.0, 0.5])
    offset = np.array([0.01, -0.02, 0.005])     # the tip misses the target by this, in world
    tip_world = np.repeat((target + offset)[None], len(t), axis=0)
    origin = np.column_stack([np.zeros_like(t), np.zeros_like(t), heave])
    # Built from the angle (not quaternions): R(ψ)ᵀ v for each sample.
    rel = tip_world - origin
    tip_deck = np.column_stack([np.cos(psi) * rel[:, 0] + np.sin(psi) * rel[:, 1],
                                -np.sin(psi) * rel[:, 0] + np.cos(psi) * rel[:, 1], rel[:, 2]])
    quaternions = Rotation.from_euler("z", psi[:, None]).as_quat()      # x, y, z, w
    run = RunSeries(path="x", truncated=None, metadata={}, counts={},
                    tip_deck=Series(t, tip_deck), tip_world=Series(t, tip_world),
                    setpoint=Series(np.array([0.0]), target[None, :], ["world"]),
                    deck_position=Series(t, origin), deck_orientation=Series(t, quaternions))
    errors, _ = tip_errors(run)
    assert np.allclose(errors["world"][1], offset, atol=1e-12)
    expected_deck = np.column_stack([np.cos(psi) * offset[0] + np.sin(psi) * offset[1],
                                     -np.sin(psi) * offset[0] + np.cos(psi) * offset[1], np.full_like(t, offset[2])])
    assert np.allclose(errors["deck"][1], expected_deck, atol=1e-9)


def test_without_setpoint_the_first_deck_tip_is_held_and_seen_in_world_too():
    """No /arm/setpoint, a heaving deck: the deck-held first tip position in world moves with the deck."""
    t = np.linspace(0, 2, 201)
    heave = 0.2 * np.sin(t)
    tip_deck = np.repeat(np.array([[1.0, 0.0, 0.5]]), len(t), axis=0)
    tip_deck[:, 2] += 0.001 * np.sin(3 * t)                    # the arm's own error, in deck
    origin = np.column_stack([np.zeros_like(t), np.zeros_like(t), heave])
    run = RunSeries(path="x", truncated=None, metadata={}, counts={},
                    tip_deck=Series(t, tip_deck), tip_world=Series(t, tip_deck + origin), setpoint=None,
                    deck_position=Series(t, origin), deck_orientation=Series(t, np.tile([0.0, 0.0, 0.0, 1.0], (len(t), 1))))
    errors, note = tip_errors(run)
    assert note.startswith("first tip position")
    expected = np.column_stack([np.zeros_like(t), np.zeros_like(t), 0.001 * np.sin(3 * t)])
    assert np.allclose(errors["deck"][1], expected, atol=1e-12)
    assert np.allclose(errors["world"][1], expected, atol=1e-12)


def test_roll_pitch_yaw_against_scipy():
    rng = np.random.default_rng(3)
    angles = rng.uniform([-0.5, -0.5, -3], [0.5, 0.5, 3], size=(50, 3))   # roll, pitch, yaw
    # R = Rz(yaw) Ry(pitch) Rx(roll): scipy's intrinsic "ZYX" with (yaw, pitch, roll).
    quaternions = Rotation.from_euler("ZYX", angles[:, ::-1]).as_quat()
    assert np.allclose(roll_pitch_yaw(quaternions), angles, atol=1e-12)


def test_analyze_command_report_with_runs_side_by_side(synthetic, tmp_path):
    other = tmp_path / "smaller.mcap"
    write_synthetic_run(other, SyntheticRun(duration=30.0, rate=100.0, amplitude=(0.001, 0.002, 0.0005)))
    out = tmp_path / "report"
    assert analyze_main([str(synthetic[0]), str(other), "-o", str(out), "--labels", "PD", "RLC"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert [r["label"] for r in metrics["runs"]] == ["PD", "RLC"]
    rms = [r["tip_error"]["deck"]["vertical"]["rms_m"] for r in metrics["runs"]]
    assert rms[1] == pytest.approx(rms[0] / 10, rel=REL)
    report = (out / "report.md").read_text()
    for figure in ("ship_motion_spectrum.png", "horizontal_response.png", "vertical_response.png"):
        assert f"figures/{figure}" in report
        assert (out / "figures" / figure).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    inches = SPEC.vertical_rms() / METRES_PER_INCH
    assert f"({inches:.3g} in)" in report and "| PD |" in report and "| RLC |" in report


def test_analyze_refuses_a_non_run_with_one_line(tmp_path, capsys):
    bad = tmp_path / "notes.mcap"
    bad.write_text("hello")
    assert analyze_main([str(bad), "-o", str(tmp_path / "out")]) == 2
    error = capsys.readouterr().err.strip()
    assert error == f"analyze: {bad}: not an MCAP file (it does not start with the MCAP magic)"


def test_analyze_reads_what_a_truncated_run_holds(synthetic, tmp_path, capsys):
    cut = tmp_path / "cut.mcap"
    data = synthetic[0].read_bytes()
    cut.write_bytes(data[:len(data) // 2])
    assert analyze_main([str(cut), "-o", str(tmp_path / "out")]) == 0
    assert f"analyze: warning: {cut}: truncated" in capsys.readouterr().err
    run = json.loads((tmp_path / "out" / "metrics.json").read_text())["runs"][0]
    assert 0 < run["duration_s"] < SPEC.duration and run["truncated"]


def test_welch_psd_equals_scipy():
    from scipy.signal import welch
    from recording_pkg.metrics import welch_psd
    rng = np.random.default_rng(5)
    for n, segment in ((4000, 400), (4001, 333), (500, 500)):
        x = rng.normal(size=n) + np.sin(0.2 * np.arange(n))
        f, psd = welch_psd(x, 0.02, segment)
        f_ref, psd_ref = welch(x, fs=50.0, nperseg=segment)
        assert np.array_equal(f, f_ref) and np.allclose(psd, psd_ref, rtol=1e-12, atol=0)


def test_plot_decimation_keeps_the_envelope():
    from recording_pkg.report import PLOT_BUCKETS, decimated
    t = np.linspace(0, 100, 200_001)
    y = np.sin(7 * t) * np.exp(-t / 50) + (t == t[123_457]) * 3.0   # one spike must survive
    td, yd = decimated(t, y)
    assert len(td) == 2 * PLOT_BUCKETS and yd.max() == y.max() and yd.min() == y.min()
