"""Analysis: metrics against closed forms of a synthetic run, the analyze command and its report.

The synthetic run (recording_pkg.run_file.synthetic_run) has sinusoidal tip error, ship motion and
torques over whole periods, uniformly sampled: the sample mean of sin² is then exactly
1/2, so RMS values equal amplitude/√2 to rounding (tolerance 1e-9 relative).
"""

import json

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from recording_pkg.run_file import rosbag2_layout
from recording_pkg.run_file import message_types
from recording_pkg.analysis.command import main as analyze_main
from recording_pkg.analysis.metrics import (
    METRES_PER_INCH,
    missing_states_text,
    roll_pitch_yaw,
    run_metrics,
    tip_errors,
)
from recording_pkg.analysis.run_series import RunSeries, Series, load_run_series
from recording_pkg.run_file.writer import RunWriter
from recording_pkg.run_file.synthetic_run import SyntheticRun, write_synthetic_run
from recording_pkg.analysis.tip_reference import controller_piece
from recording_pkg.run_file.columns import load_topics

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
    for frame in ("deck", "world"):  # heave and yaw keep horizontal and vertical magnitudes
        horizontal, vertical = error[frame]["horizontal"], error[frame]["vertical"]
        assert horizontal["rms_m"] == pytest.approx(SPEC.horizontal_rms(), rel=REL)
        assert horizontal["max_m"] == pytest.approx(SPEC.horizontal_max(), rel=REL)
        assert vertical["rms_m"] == pytest.approx(SPEC.vertical_rms(), rel=REL)
        assert vertical["max_m"] == pytest.approx(SPEC.amplitude[2], rel=REL)
        assert horizontal["rms_in"] == pytest.approx(SPEC.horizontal_rms() / 0.0254, rel=REL)
        assert error[frame]["samples"] == round(SPEC.duration * SPEC.rate)


def test_torque_rms_and_peak(metrics):
    c1, c2 = SPEC.effort
    for joints in (
        metrics["torque"]["applied"],
        metrics["torque"]["commands"]["pd"],
        metrics["torque"]["commands"]["rlc"],
    ):
        assert joints["shoulder"]["rms_Nm"] == pytest.approx(c1 / np.sqrt(2), rel=REL)
        assert joints["shoulder"]["peak_Nm"] == pytest.approx(c1, rel=REL)
        assert joints["elbow"]["rms_Nm"] == pytest.approx(abs(c2), rel=REL)
        assert joints["elbow"]["peak_Nm"] == pytest.approx(abs(c2), rel=REL)


def test_ship_motion_statistics(metrics):
    ship = metrics["ship_motion"]
    assert ship["heave"]["std"] == pytest.approx(SPEC.heave / np.sqrt(2), rel=REL)
    assert ship["heave"]["mean"] == pytest.approx(0.0, abs=1e-12)
    assert ship["heave"]["significant_double_amplitude"] == pytest.approx(
        4 * SPEC.heave / np.sqrt(2), rel=REL
    )
    assert ship["yaw"]["std"] == pytest.approx(SPEC.yaw / np.sqrt(2), rel=1e-6)
    assert ship["heave"]["max"] == pytest.approx(SPEC.heave, rel=1e-6)
    for dof in ("surge", "sway", "roll", "pitch"):
        assert ship[dof]["std"] == pytest.approx(0.0, abs=1e-12) and ship[dof]["peak_period_s"] is None
    # One 30 s Welch segment resolves 1/30 Hz; 1/7.5 s is a bin, its neighbours 25 % away.
    period = 2 * np.pi / SPEC.ship_omega
    assert ship["heave"]["peak_period_s"] == pytest.approx(period, rel=0.15)


def test_switches_and_watchdog_events(metrics):
    assert metrics["controller_switches"] == [
        {"time_s": 0.0, "controller": "pd"},
        {"time_s": SPEC.duration / 2, "controller": "rlc"},
    ]
    assert len(metrics["watchdog_events"]) == 1
    event = metrics["watchdog_events"][0]
    assert event["time_s"] == pytest.approx(SPEC.duration / 4) and event["level"] == "WARN"
    assert event["values"] == {"step": "1000"}
    assert metrics["diagnostic_events"] == metrics["watchdog_events"]  # the OK statuses are not events
    assert metrics["seed"] == "7"


def test_without_setpoint_the_first_tip_position_is_held_in_deck(tmp_path):
    path = tmp_path / "run.mcap"
    z = [0.5, 0.52, 0.47, 0.5]
    with RunWriter(path) as writer:
        writer.add_topic(
            "/arm/tip_pose", "geometry_msgs/msg/PoseStamped", rosbag2_layout.qos_profiles_yaml([])
        )
        for k, height in enumerate(z):
            pose = {
                "header": {"stamp": {"sec": 0, "nanosec": k * 10_000_000}},
                "pose": {"position": {"x": 1.0, "y": 0.0, "z": height}},
            }
            writer.write(
                "/arm/tip_pose",
                message_types.serialize(message_types.build("geometry_msgs/msg/PoseStamped", pose)),
                k * 10_000_000,
            )
    result = run_metrics(load_run_series(path))["tip_error"]
    assert result["setpoint"].startswith("first tip position")
    errors = np.array(z) - z[0]
    assert result["deck"]["vertical"]["max_m"] == pytest.approx(0.03)
    assert result["deck"]["vertical"]["rms_m"] == pytest.approx(np.sqrt(np.mean(errors**2)))
    assert "world" not in result


def test_world_held_setpoint_seen_from_the_moving_deck():
    """Deck yawing by ψ(t) and heaving: a world target seen from the deck is R(ψ)ᵀ(target − origin)."""
    t = np.linspace(0, 2, 201)
    psi, heave = 0.3 * np.sin(t), 0.2 * np.cos(t)
    target = np.array([2.0, 1.0, 0.5])
    offset = np.array([0.01, -0.02, 0.005])  # the tip misses the target by this, in world
    tip_world = np.repeat((target + offset)[None], len(t), axis=0)
    origin = np.column_stack([np.zeros_like(t), np.zeros_like(t), heave])
    # Built from the angle (not quaternions): R(ψ)ᵀ v for each sample.
    rel = tip_world - origin
    tip_deck = np.column_stack(
        [
            np.cos(psi) * rel[:, 0] + np.sin(psi) * rel[:, 1],
            -np.sin(psi) * rel[:, 0] + np.cos(psi) * rel[:, 1],
            rel[:, 2],
        ]
    )
    quaternions = Rotation.from_euler("z", psi[:, None]).as_quat()  # x, y, z, w
    run = RunSeries(
        path="x",
        truncated=None,
        metadata={},
        counts={},
        tip_deck=Series(t, tip_deck),
        tip_world=Series(t, tip_world),
        setpoint=Series(np.array([0.0]), target[None, :], ["world"]),
        deck_position=Series(t, origin),
        deck_orientation=Series(t, quaternions),
    )
    errors, _ = tip_errors(run)
    assert np.allclose(errors["world"][1], offset, atol=1e-12)
    expected_deck = np.column_stack(
        [
            np.cos(psi) * offset[0] + np.sin(psi) * offset[1],
            -np.sin(psi) * offset[0] + np.cos(psi) * offset[1],
            np.full_like(t, offset[2]),
        ]
    )
    assert np.allclose(errors["deck"][1], expected_deck, atol=1e-9)


def test_without_setpoint_the_first_deck_tip_is_held_and_seen_in_world_too():
    """No /arm/setpoint, a heaving deck: the deck-held first tip position in world moves with the deck."""
    t = np.linspace(0, 2, 201)
    heave = 0.2 * np.sin(t)
    tip_deck = np.repeat(np.array([[1.0, 0.0, 0.5]]), len(t), axis=0)
    tip_deck[:, 2] += 0.001 * np.sin(3 * t)  # the arm's own error, in deck
    origin = np.column_stack([np.zeros_like(t), np.zeros_like(t), heave])
    run = RunSeries(
        path="x",
        truncated=None,
        metadata={},
        counts={},
        tip_deck=Series(t, tip_deck),
        tip_world=Series(t, tip_deck + origin),
        setpoint=None,
        deck_position=Series(t, origin),
        deck_orientation=Series(t, np.tile([0.0, 0.0, 0.0, 1.0], (len(t), 1))),
    )
    errors, note = tip_errors(run)
    assert note.startswith("first tip position")
    expected = np.column_stack([np.zeros_like(t), np.zeros_like(t), 0.001 * np.sin(3 * t)])
    assert np.allclose(errors["deck"][1], expected, atol=1e-12)
    assert np.allclose(errors["world"][1], expected, atol=1e-12)


def test_roll_pitch_yaw_against_scipy():
    rng = np.random.default_rng(3)
    angles = rng.uniform([-0.5, -0.5, -3], [0.5, 0.5, 3], size=(50, 3))  # roll, pitch, yaw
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
    # Both synthetic runs switch pd -> rlc: each has its own response figures; one sea (S1).
    for figure in (
        "fig1_wave_spectra.png",
        "S1_deck_spectra.png",
        "PD_horizontal.png",
        "PD_vertical.png",
        "RLC_horizontal.png",
        "RLC_vertical.png",
    ):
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
    cut.write_bytes(data[: len(data) // 2])
    assert analyze_main([str(cut), "-o", str(tmp_path / "out")]) == 0
    assert f"analyze: warning: {cut}: truncated" in capsys.readouterr().err
    run = json.loads((tmp_path / "out" / "metrics.json").read_text())["runs"][0]
    assert 0 < run["duration_s"] < SPEC.duration and run["truncated"]


def test_welch_psd_equals_scipy():
    from scipy.signal import welch
    from recording_pkg.analysis.metrics import welch_psd

    rng = np.random.default_rng(5)
    for n, segment in ((4000, 400), (4001, 333), (500, 500)):
        x = rng.normal(size=n) + np.sin(0.2 * np.arange(n))
        f, psd = welch_psd(x, 0.02, segment)
        f_ref, psd_ref = welch(x, fs=50.0, nperseg=segment)
        assert np.array_equal(f, f_ref) and np.allclose(psd, psd_ref, rtol=1e-12, atol=0)


def test_plot_decimation_keeps_the_envelope():
    from recording_pkg.analysis.report import PLOT_BUCKETS, decimated

    t = np.linspace(0, 100, 200_001)
    y = np.sin(7 * t) * np.exp(-t / 50) + (t == t[123_457]) * 3.0  # one spike must survive
    td, yd = decimated(t, y)
    assert len(td) == 2 * PLOT_BUCKETS and yd.max() == y.max() and yd.min() == y.min()


# ---- the reference: controller setpoints from the run's metadata --------------------------------


def _with_scenario(run, sections):
    run.metadata = {"shipsim_run": {"parameters": yaml.safe_dump(sections)}}
    return run


def _still_deck(t):
    return (Series(t, np.zeros((len(t), 3))), Series(t, np.tile([0.0, 0.0, 0.0, 1.0], (len(t), 1))))


def test_reference_follows_the_active_controller_of_an_inprocess_run(tmp_path):
    """run_inprocess records no /arm/setpoint: pd holds a joint setpoint (its tip by
    arm_dynamics_pkg's own model: an independent forward kinematics), then from 1.5 s
    ship_ff a world point (the review's case: before, both were measured from the first
    tip position). Expected errors from the recorded tips and deck poses by scipy."""
    from types import SimpleNamespace

    from arm_dynamics_pkg.arm import load_arm
    from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS
    from bringup_scripts.inprocess_runner import run_scenario
    from bringup_scripts.scenario import load_scenario, node_parameters

    scenario = load_scenario("sea_state_5_irregular")
    joint_setpoint = [0.05, 0.35, 0.25]  # the run starts at (0, 0.3, 0.2)
    world_point = np.array([0.8826, 0.306, 2.875])  # near the tip at t = 0 in this sea
    scenario["pd"] = {"setpoint_frame": "joint", "setpoint": joint_setpoint}
    scenario["ship_ff"] = {"setpoint_frame": "world", "setpoint": world_point.tolist()}
    path = tmp_path / "run.mcap"
    run_scenario(scenario, 3.0, schedule=[(0.0, "pd"), (1.5, "ship_ff")], record=path)

    arm = load_arm(node_parameters(scenario, "simulator", {spec.name for spec in SIMULATOR_PARAMETERS}))
    at_rest = SimpleNamespace(
        **{
            name: np.zeros(3)
            for name in (
                "position",
                "orientation_rpy",
                "linear_velocity",
                "angular_velocity",
                "linear_acceleration",
                "angular_acceleration",
            )
        }
    )
    deck_point = arm.tip_position(joint_setpoint, at_rest)
    run = load_run_series(path)
    tip = load_topics(
        path,
        {
            "/arm/tip_pose": ["pose.position"],
            "/arm/tip_pose_world": ["pose.position"],
            "/ship/odom": ["pose.pose.position", "pose.pose.orientation"],
        },
    )
    odom = tip["/ship/odom"]
    stamps, first = np.unique(odom["publish_time"], return_index=True)
    at = np.searchsorted(
        stamps, tip["/arm/tip_pose"]["publish_time"]
    )  # the tips' stamps are on the odom grid
    origin = odom["pose.pose.position"][first][at]
    rotation = Rotation.from_quat(odom["pose.pose.orientation"][first][at])
    t = tip["/arm/tip_pose"]["publish_time"] / 1e9
    later = (t >= 1.5)[:, None]
    expected_deck = tip["/arm/tip_pose"]["pose.position"] - np.where(
        later, rotation.inv().apply(world_point - origin), deck_point
    )
    expected_world = tip["/arm/tip_pose_world"]["pose.position"] - np.where(
        later, world_point, origin + rotation.apply(deck_point)
    )

    errors, note = tip_errors(run)
    # 1e-9 m: the same float64 numbers through two rotation codes (~1e-15 m apart) and the
    # two forward kinematics (Pinocchio both, ~1e-15 m); a wrong reference is >= 1 mm off.
    assert np.allclose(errors["deck"][1], expected_deck, rtol=0, atol=1e-9)
    assert np.allclose(errors["world"][1], expected_world, rtol=0, atol=1e-9)
    assert np.allclose(errors["deck"][0], t)
    assert (
        note.startswith("pd: joint setpoint [0.05, 0.35, 0.25] rad")
        and "from 1.500 s: ship_ff: world setpoint" in note
    )
    result = run_metrics(run)["tip_error"]
    assert [(p["start_s"], p["frame"]) for p in result["reference"]] == [(None, "deck"), (1.5, "world")]
    assert result["reference"][1]["point_m"] == world_point.tolist()
    assert np.allclose(result["reference"][0]["point_m"], deck_point, atol=1e-12)
    assert result["world"]["vertical"]["rms_m"] == pytest.approx(
        np.sqrt(np.mean(expected_world[:, 2] ** 2)), rel=1e-9
    )


def test_setpoint_frame_none_holds_the_tip_of_each_activation():
    """pd then rlc, both without a setpoint: each holds the deck tip of its activation."""
    t = np.linspace(0.0, 2.0, 201)
    tip_deck = np.column_stack([1.0 + 0.01 * t, np.zeros_like(t), 0.5 + 0.002 * np.sin(5 * t)])
    run = _with_scenario(
        RunSeries(
            path="x",
            truncated=None,
            metadata={},
            counts={},
            tip_deck=Series(t, tip_deck),
            active_controller=Series(np.array([0.0, 1.0]), np.array(["pd", "rlc"], object)),
        ),
        {"/**": {"dt": 0.01}, "simulator": {"active_controller": "pd"}},
    )
    errors, note = tip_errors(run)
    switch = int(np.searchsorted(t, 1.0))
    expected = tip_deck - np.where((t >= 1.0)[:, None], tip_deck[switch], tip_deck[0])
    assert np.allclose(errors["deck"][1], expected, rtol=0, atol=1e-15)
    assert "pd: holds its position at activation" in note and "from 1.000 s: rlc: holds" in note
    assert "world" not in errors  # no /ship/odom: no world tip


def test_setpoint_message_takes_over_and_a_joint_setpoint_without_urdf_is_a_stand_in():
    """pd holds a joint setpoint, but no /robot_description was recorded: the first tip
    stands in (and the note says so) until /arm/setpoint (deck) arrives at 1 s."""
    t = np.linspace(0.0, 2.0, 201)
    tip_deck = np.column_stack([1.0 + 0.01 * t, np.zeros_like(t), 0.5 + 0.002 * np.sin(5 * t)])
    target = np.array([1.02, 0.0, 0.5])
    run = _with_scenario(
        RunSeries(
            path="x",
            truncated=None,
            metadata={},
            counts={},
            tip_deck=Series(t, tip_deck),
            setpoint=Series(np.array([1.0]), target[None, :], ["deck"]),
        ),
        {
            "/**": {"setpoint_frame": "joint", "setpoint": [0.0, 0.3, 0.2]},
            "simulator": {"active_controller": "pd"},
        },
    )
    errors, note = tip_errors(run)
    expected = tip_deck - np.where((t >= 1.0)[:, None], target, tip_deck[0])
    assert np.allclose(errors["deck"][1], expected, rtol=0, atol=1e-15)
    assert note == (
        "first tip position in deck (a stand-in: pd holds a joint setpoint, and no /robot_description "
        "recorded for its forward kinematics); from 1.000 s: /arm/setpoint"
    )


def test_deck_setpoint_from_the_params_file_a_graph_recorder_stores():
    """The node graph's recorder keeps its own parameters and the --params-file it was given."""
    from recording_pkg.run_file.run_metadata import describe_run, scenario_sections

    t = np.linspace(0.0, 1.0, 101)
    point = np.array([1.0, 0.2, 0.6])
    tip_deck = point + np.column_stack([0.003 * np.sin(3 * t), np.zeros_like(t), 0.001 * np.cos(3 * t)])
    text = (
        "/**:\n  ros__parameters:\n    setpoint_frame: joint\n    setpoint: [0.0, 0.3, 0.2]\n"
        "rlc:\n  ros__parameters:\n    setpoint_frame: deck\n    setpoint: [1.0, 0.2, 0.6]\n"
    )
    entries = {
        "parameters": yaml.safe_dump({"output": "run.mcap", "topics": ""}),
        "params_files": yaml.safe_dump({"scenario.yaml": text}),
    }
    assert scenario_sections(entries)["rlc"] == {"setpoint_frame": "deck", "setpoint": [1.0, 0.2, 0.6]}
    assert scenario_sections({"parameters": describe_run({"output": "run.mcap"})["parameters"]}) == {}
    run = RunSeries(
        path="x",
        truncated=None,
        metadata={"shipsim_run": entries},
        counts={},
        tip_deck=Series(t, tip_deck),
        active_controller=Series(np.array([0.0]), np.array(["rlc"], object)),
    )
    errors, note = tip_errors(run)
    assert np.allclose(errors["deck"][1], tip_deck - point, rtol=0, atol=1e-15)
    assert note == "rlc: deck setpoint [1.0000, 0.2000, 0.6000] m (run metadata)"


def test_deck_tip_derived_from_the_world_tip_and_the_deck_pose():
    """Only /arm/tip_pose_world and /ship/odom recorded: the deck tip is Rᵀ(p − o), so the
    first-tip reference and both frames' errors are known (deck: e(t); world: R e(t))."""
    t = np.linspace(0, 2, 201)
    psi, heave = 0.3 * np.sin(t), 0.2 * np.cos(t)
    held = np.array([1.5, 0.4, 0.9])
    own = np.column_stack([0.002 * np.sin(4 * t), 0.001 * t, -0.003 * np.sin(2 * t)])  # e(0) = 0
    tip_deck = held + own
    origin = np.column_stack([np.zeros_like(t), np.zeros_like(t), heave])
    rotation = Rotation.from_euler("z", psi[:, None])
    run = RunSeries(
        path="x",
        truncated=None,
        metadata={},
        counts={},
        tip_world=Series(t, origin + rotation.apply(tip_deck)),
        deck_position=Series(t, origin),
        deck_orientation=Series(t, rotation.as_quat()),
    )
    errors, note = tip_errors(run)
    assert note.startswith("first tip position in deck (a stand-in: no /arm/setpoint")
    # 1e-12 m: rotations of metre-sized vectors by two codes.
    assert np.allclose(errors["deck"][1], own, rtol=0, atol=1e-12)
    assert np.allclose(errors["world"][1], rotation.apply(own), rtol=0, atol=1e-12)
    assert run_metrics(run)["tip_error"]["tip_source"] == {
        "world": "/arm/tip_pose_world",
        "deck": "/arm/tip_pose_world and /ship/odom",
    }
    alone = RunSeries(path="x", truncated=None, metadata={}, counts={}, tip_world=run.tip_world)
    assert (
        run_metrics(alone)["tip_error"]["left_out"]["deck"]
        == "no /arm/tip_pose recorded, and /arm/tip_pose_world cannot be carried over without /ship/odom"
    )


def test_readme_names_python_functions_that_exist():
    import importlib
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    named = set(re.findall(r"`(recording_pkg(?:\.\w+)+)\(", readme))
    assert "recording_pkg.load_topics" in named
    for dotted in named:
        module, _, name = dotted.rpartition(".")
        assert callable(getattr(importlib.import_module(module), name, None)), f"README names {dotted}"


def test_a_setpoint_frame_without_its_numbers_is_the_controllers_default_point():
    # The controller node takes setpoint [0, 0, 0] when the scenario names only the frame.
    piece = controller_piece(0.0, "ship_ff", {"setpoint_frame": "world"}, None, None)
    assert piece.frame == "world" and np.array_equal(piece.point, [0.0, 0.0, 0.0])


def test_states_the_recording_lacks_are_counted_and_named_in_the_report(synthetic, tmp_path):
    assert run_metrics(load_run_series(synthetic[0]))["missing_states"] == {
        "count": 0,
        "largest_gap_s": pytest.approx(1.0 / SPEC.rate, rel=1e-6),
        "at_s": None,
    }
    t = np.round(np.arange(0, 1001) * 0.01, 9)
    kept = np.ones(len(t), dtype=bool)
    kept[[300, 301, 302, 640]] = False  # three states lost after 2.99 s, one after 6.39 s
    run = RunSeries(
        path="gappy.mcap",
        truncated=None,
        metadata={},
        counts={},
        joint_position=Series(t[kept], np.zeros((kept.sum(), 2)), ["a", "b"]),
    )
    missing = run_metrics(run)["missing_states"]
    assert missing["count"] == 4
    assert missing["largest_gap_s"] == pytest.approx(0.04) and missing["at_s"] == pytest.approx(2.99)
    assert (
        missing_states_text(missing)
        == "4 states missing from /joint_states (widest gap 0.040 s after t = 2.990 s)"
    )
