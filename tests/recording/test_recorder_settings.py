"""Recorder and replay settings: topic selection, QoS matching, command line, replay window."""

import pytest
import rclpy
from rclpy.context import Context
from shipsim_common.parameter_spec import ParameterError

from recording_pkg.recorder.settings import TopicSelection, recorder_ros_arguments, subscription_qos
from recording_pkg.replay.settings import (
    check_combination,
    due_wall_time,
    log_position,
    replay_ros_arguments,
    selected_topics,
    window,
)


def test_topic_selection():
    everything = TopicSelection()
    assert everything.wants("/anything") and everything.wants("/rosout")
    chosen = TopicSelection(topics="/a /b", regex="^/ship/", exclude="imu")
    assert [t for t in ("/a", "/b", "/c", "/ship/odom", "/ship/imu") if chosen.wants(t)] == [
        "/a",
        "/b",
        "/ship/odom",
    ]
    assert not TopicSelection(exclude="^/tf").wants("/tf") and TopicSelection(exclude="^/tf").wants("/x")
    with pytest.raises(ParameterError, match="parameter 'regex': '\\(' is not a regular expression"):
        TopicSelection(regex="(")


def test_subscription_qos_matches_every_publisher():
    reliable_latched = {"reliability": "reliable", "durability": "transient_local"}
    best_effort = {"reliability": "best_effort", "durability": "volatile"}
    assert subscription_qos([reliable_latched], 50) == {
        "history": "keep_last",
        "depth": 50,
        "reliability": "reliable",
        "durability": "transient_local",
    }
    # One best-effort volatile publisher forces the weaker policies (else it would not match).
    mixed = subscription_qos([reliable_latched, best_effort], 50)
    assert (mixed["reliability"], mixed["durability"]) == ("best_effort", "volatile")


def parsed_parameters(argv, defaults):
    """What rclpy itself makes of the arguments: the values of parameters declared with `defaults`."""
    context = Context()
    rclpy.init(args=argv, context=context)
    try:
        node = rclpy.create_node("recorder", context=context)
        values = {name: node.declare_parameter(name, default).value for name, default in defaults.items()}
        node.destroy_node()
        return values
    finally:
        rclpy.shutdown(context=context)


def test_command_line_flags_become_parameters_that_win(tmp_path):
    params = tmp_path / "scenario.yaml"
    params.write_text("/**:\n  ros__parameters:\n    chunk_size: 99999\n    regex: from_file\n")
    argv = recorder_ros_arguments(
        [
            "recorder",
            "-o",
            "runs/it's a run.mcap",
            "--regex",
            "^/ship/(odom|imu)$",
            "--topics",
            "/a",
            "/b",
            "--no-tf",
            "--chunk-size",
            "8192",
            "--ros-args",
            "--params-file",
            str(params),
        ]
    )
    values = parsed_parameters(
        argv, {"output": "", "regex": "", "topics": "", "synthesize_tf": True, "chunk_size": 0}
    )
    assert values == {
        "output": "runs/it's a run.mcap",
        "regex": "^/ship/(odom|imu)$",
        "topics": "/a /b",
        "synthesize_tf": False,
        "chunk_size": 8192,
    }
    # Without the flag, the params file sets the parameter.
    values = parsed_parameters(
        recorder_ros_arguments(["recorder", "--ros-args", "--params-file", str(params)]),
        {"regex": "", "chunk_size": 0},
    )
    assert values == {"regex": "from_file", "chunk_size": 99999}


def test_replay_command_line():
    argv = replay_ros_arguments(["replay", "run.mcap", "--clock", "--loop", "--exclude", "/a", "/b"])
    values = parsed_parameters(argv, {"file": "", "exclude": "", "clock": 0.0, "loop": False, "rate": 1.0})
    # --clock without a number publishes at the default 100 Hz; unset flags keep their defaults.
    assert values == {"file": "run.mcap", "exclude": "/a /b", "clock": 100.0, "loop": True, "rate": 1.0}


def test_replay_selection_and_combinations():
    topics = ["/clock", "/a", "/b"]
    assert selected_topics(topics) == topics
    assert selected_topics(topics, exclude="/b") == ["/clock", "/a"]
    assert selected_topics(topics, clock=True) == ["/a", "/b"]  # our /clock replaces the recorded one
    assert selected_topics(topics, topics="/b /clock", clock=True) == ["/b"]
    with pytest.raises(ParameterError, match="/zzz not in the file"):
        selected_topics(topics, topics="/zzz")
    with pytest.raises(ParameterError, match="parameter 'file': required"):
        check_combination({"file": "", "follow_clock": False, "clock": 0.0})


def test_replay_window_and_pacing():
    assert window(1_000, 9_000, 0.0, 0.0) == (1_000, 9_001)
    assert window(1_000, 9_000_000_000, 2.5, 1.0) == (2_500_001_000, 3_500_001_000)
    # At rate 2 a message 1 s of log time after the window start is due 0.5 s after it.
    assert due_wall_time(3_000_000_000, 2_000_000_000, 100.0, 2.0) == pytest.approx(100.5)
    assert log_position(100.5, 2_000_000_000, 100.0, 2.0, 10**12) == 3_000_000_000
    assert log_position(1e6, 0, 0.0, 1.0, 5) == 5
