"""bringup_scripts/launch/shipsim.launch.py, installed to share/bringup_scripts/launch and
run with the kit's stock `ros2 launch` (skipped without the kit)."""

import subprocess
import sys
from pathlib import Path

import pytest

from bringup_helpers import distinct_steps, install_kit, last_stamp, recording_summary, ros2_env


@pytest.fixture(scope="module")
def ros2(tmp_path_factory):
    return install_kit(tmp_path_factory)


def test_launch_file_is_installed_where_ros2_launch_looks():
    assert (Path(sys.prefix) / "share" / "bringup_scripts" / "launch" / "shipsim.launch.py").is_file()


def test_ros2_launch_runs_the_graph_to_its_duration_with_a_recording(ros2, spawn, tmp_path):
    recording = tmp_path / "launch.mcap"
    proc = spawn(
        [
            ros2,
            "launch",
            "bringup_scripts",
            "shipsim.launch.py",
            "scenario:=calm",
            "controllers:=pd ship_ff",
            f"record:={recording}",
            "duration:=3",
        ],
        name="launch",
        env=ros2_env(),
        cwd=tmp_path,
    )
    assert proc.wait(timeout=240) == 0, proc.output()[-3000:]
    output = proc.output()
    for name in ("recorder", "sea_state", "pd", "ship_ff", "simulator"):
        assert f"[{name}-" in output, name
    assert "reached duration" in output
    counts = recording_summary(recording)
    # paused until the recorder has the state and both controllers' answers: every step
    # from t = 0 (distinct stamps: the paused re-sends repeat t = 0)
    for topic in ("/joint_states", "/controllers/pd/joint_torque", "/controllers/ship_ff/joint_torque"):
        assert distinct_steps(recording, topic) == list(range(301)), (topic, counts)
    assert "[resume-" in output and "resumed at t = 0.000000 s" in output, output[-3000:]
    assert abs(last_stamp(recording) - 3.0) < 1e-9


def test_ros2_launch_refuses_an_unknown_controller(ros2, tmp_path):
    result = subprocess.run(
        [
            str(ros2),
            "launch",
            "bringup_scripts",
            "shipsim.launch.py",
            "scenario:=calm",
            "controllers:=pd,pid",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env=ros2_env(),
        cwd=tmp_path,
    )
    assert result.returncode != 0
    assert "unknown controller 'pid'" in result.stdout + result.stderr, result.stdout + result.stderr
