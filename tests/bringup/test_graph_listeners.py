"""The rule for who must listen before a paused simulator resumes (ROS-free)."""

from bringup_scripts.graph_listeners import (
    describe_missing,
    graph_listeners,
    missing_subscribers,
    recorded_first,
    unwritten,
)
from recording_pkg.recorder import recorded_counts, recorded_selection, status_values


def test_controllers_listen_to_the_states_and_a_recorder_to_every_controllers_torques():
    wanted = graph_listeners(["pd", "ship_ff"], "recorder")
    assert wanted["/joint_states"] == {"pd", "ship_ff", "recorder"}
    # the recorder polls the graph: following /joint_states does not mean it follows these
    assert wanted["/controllers/pd/joint_torque"] == {"recorder"}
    assert wanted["/controllers/ship_ff/joint_torque"] == {"recorder"}
    for topic in ("/clock", "/arm/tip_pose", "/arm/tip_pose_world", "/robot_description"):
        assert wanted[topic] == {"recorder"}


def test_without_a_recorder_only_the_controllers_are_waited_for():
    assert graph_listeners(["pd"]) == {"/joint_states": {"pd"}}
    assert graph_listeners([]) == {}


def test_missing_names_each_topic_and_the_nodes_it_lacks():
    subscribed = {
        "/joint_states": ["pd", "recorder", "ship_ff"],
        "/controllers/pd/joint_torque": ["recorder"],
    }
    wanted = graph_listeners(["pd", "ship_ff"], "recorder")
    missing = missing_subscribers(lambda topic: subscribed.get(topic, []), wanted)
    assert "/joint_states" not in missing and "/controllers/pd/joint_torque" not in missing
    assert missing["/controllers/ship_ff/joint_torque"] == ["recorder"]
    assert "/controllers/ship_ff/joint_torque lacks recorder" in describe_missing(missing)
    assert describe_missing({}) == ""


def test_a_recorder_must_have_written_the_paused_state_and_every_controllers_answer():
    first = recorded_first(["pd", "ship_ff"])
    assert {
        "/clock",
        "/joint_states",
        "/controllers/pd/joint_torque",
        "/controllers/ship_ff/joint_torque",
    } <= set(first)
    # as the launch's recording had it when pd never got a state before resuming
    counts = {"/clock": 4, "/joint_states": 4, "/arm/tip_pose": 4, "/arm/tip_pose_world": 4}
    counts["/controllers/ship_ff/joint_torque"] = 4
    assert unwritten(counts, first) == ["/controllers/pd/joint_torque"]
    assert unwritten({**counts, "/controllers/pd/joint_torque": 1}, first) == []


def test_the_recorder_status_reads_back_its_counts():
    values = status_values("/tmp/run.mcap", {"/joint_states": 12, "/clock": 3})
    assert ("file", "/tmp/run.mcap") in values
    assert recorded_counts(values + [("messages /x", "not a number")]) == {"/joint_states": 12, "/clock": 3}


def test_the_rule_waits_only_for_what_the_recorders_selection_takes():
    values = status_values(
        "/tmp/run.mcap", {"/joint_states": 2}, {"exclude": "tip_pose", "topics": "", "regex": ""}
    )
    records = recorded_selection(values).wants
    first = recorded_first(["pd"], records)
    assert "/arm/tip_pose" not in first and "/arm/tip_pose_world" not in first and "/joint_states" in first
    wanted = graph_listeners(["pd"], "recorder", records)
    assert "/arm/tip_pose" not in wanted and wanted["/controllers/pd/joint_torque"] == {"recorder"}
    only_states = recorded_selection(status_values("/tmp/run.mcap", {}, {"topics": "/joint_states"})).wants
    assert recorded_first(["pd"], only_states) == ["/joint_states"]
