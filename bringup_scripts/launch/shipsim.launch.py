"""The whole graph for `ros2 launch` on a full ROS 2 install (or with a ros2 that has launch):

    ros2 launch bringup_scripts shipsim.launch.py scenario:=sea_state_5_irregular \
        controllers:="pd ship_ff" active:=pd record:=runs/mine.mcap real_time:=false duration:=0

Arguments as `bringup`'s options (the same plan and merged params file, written to a
temporary folder): scenario a packaged name or a YAML file; controllers separated by
spaces or commas; record an MCAP file that must not exist (empty: no recorder); duration
in simulated seconds (0: until Ctrl-C), after which the simulator exits and the launch
shuts down. With a recording the simulator starts paused and `shipsim-ctl resume --recorder
recorder --after <controllers>` resumes it once the recorder has written the paused
state and every controller's answer. Ctrl-C reaches every node at once
(the recorder finalises its file on it); `bringup` stops them in order instead.
"""

import sys
import tempfile
from pathlib import Path

from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    EmitEvent,
    ExecuteProcess,
    OpaqueFunction,
    RegisterEventHandler,
)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

ARGUMENTS = (
    ("scenario", "sea_state_5_irregular", "a packaged scenario name or a scenario YAML file"),
    (
        "controllers",
        "",
        "controller nodes, separated by spaces or commas (default: the scenario's active one)",
    ),
    ("active", "", "the controller active from t = 0 (default: the scenario's, else the first)"),
    ("record", "", "record to this MCAP file (must not exist); empty: no recorder"),
    ("real_time", "false", "true: the simulator in real_time mode instead of lockstep"),
    ("duration", "0", "simulated seconds after which the simulator stops and the launch ends (0: no end)"),
)


def _graph(context):
    from bringup_scripts.bringup_command import UsageError, build_parser, make_plan, write_params

    value = {name: LaunchConfiguration(name).perform(context).strip() for name, _, _ in ARGUMENTS}
    argv = [value["scenario"]]
    controllers = value["controllers"].replace(",", " ").split()
    if controllers:
        argv += ["--controllers", *controllers]
    if value["active"]:
        argv += ["--active", value["active"]]
    if value["record"]:
        argv += ["--record", value["record"]]
    if value["real_time"].lower() in ("true", "1", "yes"):
        argv.append("--real-time")
    if float(value["duration"] or 0) > 0:
        argv += ["--duration", value["duration"]]
    try:
        plan = make_plan(build_parser().parse_args(argv))
    except UsageError as error:
        raise RuntimeError(f"shipsim.launch.py: {error}") from None
    # With a recorder, the simulator starts paused and is resumed once the recorder has the
    # paused state and every controller's answer (launch starts all at once: a slow
    # recorder or a late DDS match missed the start of a short run).
    paused = plan.record is not None
    params = write_params(
        plan, Path(tempfile.mkdtemp(prefix="shipsim-launch-")) / "params.yaml", start_paused=paused
    )
    actions = []
    if paused:
        actions.append(
            ExecuteProcess(
                cmd=[
                    sys.executable,
                    "-m",
                    "bringup_scripts.ctl_command",
                    "--timeout",
                    "120",
                    "resume",
                    "--recorder",
                    "recorder",
                    "--after",
                    *plan.controllers,
                ],
                name="resume",
                output="screen",
            )
        )
    for spec in plan.nodes:
        node = Node(
            package=spec.package,
            executable=spec.executable,
            name=spec.name,
            arguments=spec.arguments,
            parameters=[str(params)],
            output="screen",
            emulate_tty=False,
        )
        actions.append(node)
        if spec.name == "simulator":  # it exits at `duration`: the run is over
            actions.append(
                RegisterEventHandler(
                    OnProcessExit(
                        target_action=node, on_exit=[EmitEvent(event=Shutdown(reason="the simulator exited"))]
                    )
                )
            )
    return actions


def generate_launch_description():
    return LaunchDescription(
        [
            DeclareLaunchArgument(name, default_value=default, description=text)
            for name, default, text in ARGUMENTS
        ]
        + [OpaqueFunction(function=_graph)]
    )
