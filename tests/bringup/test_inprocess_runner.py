"""The in-process runner: bad input, determinism, switching, the run file.

The graph equivalence itself is tests/bringup/test_graph_equivalence.py.
"""

import copy

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from arm_dynamics_pkg import load_arm
from bringup_scripts.inprocess_runner import main, run_scenario, sea_state_feed
from bringup_scripts.scenario import load_scenario
from controllers_pkg.laws import make_law
from recording_pkg.run_file.reader import iter_messages, open_run
from shipsim_common.node_main import ConfigurationError

SCENARIO = "sea_state_5_irregular"


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(SCENARIO)


def changed(scenario, section, **values):
    result = copy.deepcopy(scenario)
    result.setdefault(section, {}).update(values)
    return result


# --- bad input -----------------------------------------------------------------------------


def test_unknown_scenario_names_the_packaged_ones():
    with pytest.raises(ConfigurationError, match="neither a YAML file nor one of: .*sea_state_5_irregular"):
        run_scenario("sea_state_9", 1.0)


def test_bad_parameter_is_refused_naming_section_parameter_and_range(scenario):
    with pytest.raises(ConfigurationError, match=r"section 'simulator': parameter 'dt': .*\[1e-05, 1\]"):
        run_scenario(changed(scenario, "simulator", dt=-0.01), 1.0)
    with pytest.raises(ConfigurationError, match=r"section 'pd': parameter 'phase_margin'.*\[20, 85\]"):
        run_scenario(changed(scenario, "pd", phase_margin=90.0), 1.0)
    with pytest.raises(ConfigurationError, match="section 'sea_state': parameter 'publish_rat': unknown"):
        run_scenario(changed(scenario, "sea_state", publish_rat=100.0), 1.0)
    # as the sea_state node refuses it (ship_motion_pkg.lookahead)
    with pytest.raises(
        ConfigurationError, match=r"section 'sea_state': parameter 'lookahead': 0 s is shorter"
    ):
        run_scenario(changed(scenario, "sea_state", lookahead=0.0), 1.0)


def test_near_miss_of_a_shared_key_is_warned_as_each_node_would(scenario):
    # Under /** a key no node has is shared, not refused; a near miss of one of a node's
    # names is what that node warns about at start in the graph.
    events = run_scenario(changed(scenario, "/**", payload_mas=100.0), 0.02).events
    warnings = [(e.node, e.text) for e in events if e.level == "warning"]
    text = "parameter 'payload_mas' is not one of this node's and is ignored; did you mean 'payload_mass'?"
    assert warnings == [("simulator", text), ("pd", text)]  # pd's arm model has a payload too; sea_state none


def test_a_start_up_warning_of_the_simulation_is_an_event_at_t_0(scenario):
    weak = changed(scenario, "simulator", actuator="hydraulic", hydraulic_supply_pressure=20e5)
    events = run_scenario(weak, 0.02).events
    held = [e for e in events if e.node == "simulator" and "cannot hold its initial load" in e.text]
    assert [(e.t, e.level) for e in held] == [(0.0, "warning")], events


def test_unknown_or_unheard_controllers_and_bad_schedules_are_refused(scenario):
    with pytest.raises(ConfigurationError, match="unknown controller 'lqr'; known: pd, rlc"):
        run_scenario(scenario, 1.0, schedule=[(0.5, "lqr")])
    with pytest.raises(ConfigurationError, match="unknown controller 'lqr'"):
        run_scenario(scenario, 1.0, controllers=["pd", "lqr"])
    with pytest.raises(ConfigurationError, match="'rlc' is applied .* not among the running ones \\(pd\\)"):
        run_scenario(scenario, 1.0, schedule=[(0.5, "rlc")], controllers=["pd"])
    with pytest.raises(ConfigurationError, match="'pd' is applied .*'active_controller'"):
        run_scenario(scenario, 1.0, controllers=["rlc"])
    with pytest.raises(ConfigurationError, match="not in the simulator's parameter 'controllers'"):
        run_scenario(changed(scenario, "simulator", controllers="pd, rlc"), 1.0, schedule=[(0.5, "ship_ff")])
    with pytest.raises(ConfigurationError, match="switch time must be a finite number >= 0"):
        run_scenario(scenario, 1.0, schedule=[(-1.0, "rlc")])
    with pytest.raises(ConfigurationError, match="duration 0.0 must be a positive number"):
        run_scenario(scenario, 0.0)


def test_command_line_errors_are_one_line_with_status_2(capsys, tmp_path):
    assert main(["sea_state_9", "--duration", "1"]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith("run_inprocess: scenario 'sea_state_9'") and "\n" not in error
    for argv, words in (
        (["calm", "--duration", "-1"], "must be a finite number of seconds > 0, got '-1'"),
        (["calm", "--duration", "1", "--switch", "rlc"], "is not TIME:NAME"),
        (["calm", "--duration", "1", "--controller", "lqr"], "invalid choice: 'lqr'"),
        (["calm", "--duration", "1", "--controller", "pd", "--switch", "1:rlc"], "not allowed with"),
    ):
        with pytest.raises(SystemExit) as stop:
            main(argv)
        assert stop.value.code == 2 and words in capsys.readouterr().err, argv
    assert main(["calm"]) == 2
    assert "--duration: needed" in capsys.readouterr().err
    output = tmp_path / "run.mcap"
    output.write_bytes(b"keep me")
    assert main(["calm", "--duration", "0.05", "--output", str(output)]) == 2
    error = capsys.readouterr().err
    assert "exists" in error and "--overwrite" in error and output.read_bytes() == b"keep me"


def test_help_names_every_option(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--help"])
    text = capsys.readouterr().out
    assert stop.value.code == 0
    for option in ("--duration", "--controller", "--switch", "--output", "--overwrite"):
        assert option in text


# --- runs ------------------------------------------------------------------------------------


def recorded(path):
    """[(topic, log time, publish time, bytes)] of a run file, in file order."""
    return [
        (channel.topic, log_time, publish_time, data)
        for channel, log_time, publish_time, data in iter_messages(open_run(path))
    ]


def test_two_runs_are_bit_identical_and_so_are_their_files(scenario, tmp_path):
    first = run_scenario(scenario, 2.0, record=tmp_path / "a.mcap")
    second = run_scenario(scenario, 2.0, record=tmp_path / "b.mcap")
    for name in ("t", "q", "v", "effort", "tip_deck", "tip_world"):
        assert np.array_equal(getattr(first, name), getattr(second, name)), name
    assert recorded(tmp_path / "a.mcap") == recorded(tmp_path / "b.mcap")
    assert first.q.shape == (201, 3) and first.effort.shape == (200, 3) and set(first.source) == {"pd"}
    assert first.stopped is None and not first.saturated.any()


def test_run_file_has_the_recorders_topics_and_the_result_numbers(scenario, tmp_path, capsys):
    path = tmp_path / "run.mcap"
    assert (
        main(
            [SCENARIO, "--duration", "0.5", "--switch", "0:pd", "--switch", "0.25:rlc", "--output", str(path)]
        )
        == 0
    )
    assert "0.5 s simulated" in capsys.readouterr().out
    result = run_scenario(scenario, 0.5, schedule=[(0.0, "pd"), (0.25, "rlc")])
    messages = {}
    with open(path, "rb") as f:  # mcap_ros2: an independent reader of the file and its schemas
        for schema, channel, message, decoded in make_reader(
            f, decoder_factories=[DecoderFactory()]
        ).iter_decoded_messages():
            messages.setdefault(channel.topic, []).append((schema.name, message.log_time, decoded))
    types = {topic: entries[0][0] for topic, entries in messages.items()}
    assert types == {
        "/robot_description": "std_msgs/msg/String",
        "/arm/active_controller_state": "std_msgs/msg/String",
        "/clock": "rosgraph_msgs/msg/Clock",
        "/joint_states": "sensor_msgs/msg/JointState",
        "/arm/tip_pose": "geometry_msgs/msg/PoseStamped",
        "/arm/tip_pose_world": "geometry_msgs/msg/PoseStamped",
        "/ship/odom": "nav_msgs/msg/Odometry",
        "/ship/accel": "geometry_msgs/msg/AccelStamped",
        "/ship/wave_elevation": "geometry_msgs/msg/PointStamped",
        "/controllers/pd/joint_torque": "sensor_msgs/msg/JointState",
        "/controllers/rlc/joint_torque": "sensor_msgs/msg/JointState",
        "/tf": "tf2_msgs/msg/TFMessage",
    }
    states = messages["/joint_states"]
    # Logged at the clock before their own (the simulator publishes /joint_states just
    # before /clock), stamped with their own time.
    stamps = [round(t * 1e9) for t in result.t]
    assert len(states) == 51 and [log for _, log, _ in states] == [0] + stamps[:-1]
    assert [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, _, m in states] == stamps
    assert np.array_equal([list(m.position) for _, _, m in states], result.q)
    assert np.array_equal([list(m.effort) for _, _, m in states][1:], result.effort)
    assert [m.data for _, _, m in messages["/arm/active_controller_state"]] == ["pd", "pd", "rlc"]
    assert len(messages["/controllers/rlc/joint_torque"]) == 51
    # The recorder's tip poses are the simulator's, state by state; the result's are
    # computed for all states at the end: the same kinematics to rounding.
    for topic, points in (("/arm/tip_pose_world", result.tip_world), ("/arm/tip_pose", result.tip_deck)):
        tips = np.array(
            [[m.pose.position.x, m.pose.position.y, m.pose.position.z] for _, _, m in messages[topic]]
        )
        assert np.allclose(tips, points, rtol=0, atol=1e-12)
    odom = [
        (log, m.header.stamp.sec * 10**9 + m.header.stamp.nanosec) for _, log, m in messages["/ship/odom"]
    ]
    # sea_state's 200 Hz grid as it publishes it: ahead of /clock (logged no later than
    # stamped), past the last state by at most its look-ahead.
    lookahead_ns = round(scenario["sea_state"]["lookahead"] * 1e9)
    assert [stamp for _, stamp in odom] == list(range(0, len(odom) * 5_000_000, 5_000_000))
    assert 500_000_000 <= odom[-1][1] <= 500_000_000 + lookahead_ns
    assert all(log <= stamp for log, stamp in odom)
    assert "<robot" in messages["/robot_description"][0][2].data


def test_switch_takes_effect_at_its_state_and_starts_the_new_controller_there(scenario):
    switch = 0.5
    result = run_scenario(scenario, 1.0, schedule=[(switch, "rlc")], controllers=["pd", "rlc"])
    k = int(np.searchsorted(result.t, switch))
    assert result.switches == [(switch, "rlc")]
    # rlc's answer to the state at the switch acts command_delay_steps later.
    delay = scenario["/**"]["command_delay_steps"]
    assert delay == 1
    applied = k + delay
    assert list(result.source[:applied]) == ["pd"] * applied and set(result.source[applied:]) == {"rlc"}
    # The first rlc command is that of a law held at its start while inactive: started at
    # every state before and at the switch, then updated (the controller node's protocol).
    arm = load_arm({"payload_mass": 226.8})
    law = make_law("rlc", {"dt": 0.01}, arm)
    law.set_target(load_scenario("sea_state_5_irregular")["/**"]["setpoint"])  # the scenario's shared target
    for j in range(k + 1):
        law.start(result.t[j], result.q[j], result.v[j])
        command = law.update(result.t[j], result.q[j], result.v[j])
    assert np.array_equal(result.effort[applied], np.clip(command, -arm.effort_limits, arm.effort_limits))
    # Before the switch acts the running rlc changes nothing: the trajectory is pd's alone.
    alone = run_scenario(scenario, switch + 0.01 * delay, controllers=["pd"])
    assert np.array_equal(alone.q, result.q[: applied + 1])


def test_a_kept_sea_state_feed_serves_several_runs_with_the_same_bits(scenario):
    sea = sea_state_feed(scenario, keep=True)
    shared = [run_scenario(scenario, 0.5, schedule=[(0.0, name)], sea=sea) for name in ("pd", "ship_ff")]
    fresh = [run_scenario(scenario, 0.5, schedule=[(0.0, name)]) for name in ("pd", "ship_ff")]
    for a, b in zip(shared, fresh):
        assert np.array_equal(a.q, b.q) and np.array_equal(a.effort, b.effort)
    assert not np.array_equal(shared[0].effort, shared[1].effort)  # two controllers, two trajectories
    with pytest.raises(ConfigurationError, match="built for other sea_state parameters"):
        run_scenario(changed(scenario, "sea_state", seed=2), 0.5, sea=sea)
    streaming = sea_state_feed(scenario)
    run_scenario(scenario, 0.1, sea=streaming)
    with pytest.raises(ValueError, match="keep=True"):
        run_scenario(scenario, 0.1, sea=streaming)


def test_ship_motion_arrives_as_sea_state_publishes_it(scenario, tmp_path):
    """The runner delivers each grid sample at the /clock at which the sea_state node
    publishes it: up to now + lookahead (on or before it: a look-ahead off the sample
    grid publishes the sample before) whenever less than half the look-ahead and a
    sample are left. dt 3 ms on 200 Hz samples with a 0.4985 s look-ahead: off the grid."""
    params = changed(changed(scenario, "/**", dt=0.003), "sea_state", lookahead=0.4985)
    run_scenario(params, 1.2, record=tmp_path / "run.mcap")
    logged = {
        publish: log for topic, log, publish, _ in recorded(tmp_path / "run.mcap") if topic == "/ship/odom"
    }
    period, lookahead = 5_000_000, 498_500_000
    expected, published_to = {}, -period
    for now in range(0, 1_200_000_001, 3_000_000):  # every state's /clock
        if published_to - now < lookahead // 2 + period:
            end = (now + lookahead) // period * period
            expected.update({stamp: now for stamp in range(published_to + period, end + 1, period)})
            published_to = max(published_to, end)
    assert logged == expected
