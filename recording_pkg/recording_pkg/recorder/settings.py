"""The recorder's parameters, its command line, which topics it takes, and QoS it subscribes with.

The command line `recorder -o run.mcap [--overwrite] [--topics T ...] [--regex R] ...
[--ros-args ...]` is a front for the ROS parameters of the same names (command_line).
"""

import argparse
import re

from shipsim_common.parameter_spec import ParameterError, ParameterSpec

from recording_pkg.command_line import ros_arguments
from recording_pkg.run_file.writer import COMPRESSIONS

RECORDER_PARAMETERS = [
    ParameterSpec("output", "", "MCAP file to write (required); its directory is created if missing"),
    ParameterSpec(
        "overwrite", False, "replace `output` if it exists (otherwise the recorder refuses to start)"
    ),
    ParameterSpec(
        "topics", "", "space-separated topic names to record; empty with an empty regex records every topic"
    ),
    ParameterSpec(
        "regex", "", "also record every topic whose name matches this Python regular expression (re.search)"
    ),
    ParameterSpec(
        "exclude", "", "leave out topics whose name matches this Python regular expression (re.search)"
    ),
    ParameterSpec(
        "chunk_size",
        1 << 20,
        "bytes of messages per MCAP chunk; a crash (SIGKILL) loses at most the open chunk",
        minimum=4096,
        maximum=1 << 30,
    ),
    ParameterSpec(
        "chunk_period",
        1.0,
        "close the open chunk after this many wall-clock seconds (0: only when full), "
        "which bounds in time what a crash can lose",
        minimum=0.0,
        maximum=3600.0,
    ),
    ParameterSpec("compression", "zstd", "chunk compression", choices=COMPRESSIONS),
    ParameterSpec(
        "synthesize_tf", True, "derive /tf from /ship/odom, /joint_states and /robot_description (URDF)"
    ),
    ParameterSpec(
        "tf_rate",
        50.0,
        "/tf messages per second of sim time per source (0: one per source message)",
        minimum=0.0,
        maximum=100000.0,
    ),
    ParameterSpec(
        "graph_poll_period",
        0.2,
        "seconds (wall clock) between looks for topics that appeared",
        minimum=0.01,
        maximum=60.0,
        min_exclusive=False,
    ),
    ParameterSpec(
        "status_period",
        0.5,
        "wall seconds between reports on ~/status (latched DiagnosticArray: the file, the "
        "selection and the messages written per topic), which bringup and shipsim-ctl resume wait on",
        minimum=0.01,
        maximum=3600.0,
    ),
    ParameterSpec(
        "queue_depth",
        10000,
        "history depth of every subscription: at least the deepest transient-local "
        "publisher history (ship motion keeps 4096) so a late start still gets all of it",
        minimum=1,
        maximum=1_000_000,
    ),
]


def command_line_parser():
    """argparse for `recorder`; each dest is the name of a parameter in RECORDER_PARAMETERS."""
    by_name = {spec.name: spec for spec in RECORDER_PARAMETERS}
    parser = argparse.ArgumentParser(
        prog="recorder",
        description="Record ROS 2 topics into one MCAP file laid out like rosbag2's MCAP storage "
        "(readable by ros2 bag, Foxglove, the mcap and rosbags Python readers). SIGINT or SIGTERM "
        "finalise the file; after SIGKILL every closed chunk stays readable.",
        epilog="Each option is also a ROS parameter of the same name (--ros-args -p name:=value or a "
        "--params-file); options given here take precedence. Log time is the receive time in sim "
        "time (the latest /clock) when use_sim_time is true, else wall time; publish time is the "
        "header stamp where the message has one.",
    )
    parser.add_argument("-o", "--output", help=by_name["output"].description)
    parser.add_argument(
        "--overwrite", action="store_true", default=None, help=by_name["overwrite"].description
    )
    parser.add_argument("--topics", nargs="+", metavar="TOPIC", help="topic names to record (default: all)")
    parser.add_argument("--regex", help=by_name["regex"].description)
    parser.add_argument("--exclude", help=by_name["exclude"].description)
    parser.add_argument("--chunk-size", dest="chunk_size", type=int, help=by_name["chunk_size"].description)
    parser.add_argument(
        "--chunk-period", dest="chunk_period", type=float, help=by_name["chunk_period"].description
    )
    parser.add_argument("--compression", choices=COMPRESSIONS, help=by_name["compression"].description)
    parser.add_argument(
        "--no-tf", dest="synthesize_tf", action="store_false", default=None, help="do not synthesise /tf"
    )
    parser.add_argument("--tf-rate", dest="tf_rate", type=float, help=by_name["tf_rate"].description)
    parser.add_argument(
        "--queue-depth", dest="queue_depth", type=int, help=by_name["queue_depth"].description
    )
    return parser


def recorder_ros_arguments(argv):
    """rclpy argv for the recorder's command line `argv` (see command_line)."""
    return ros_arguments(argv, command_line_parser())


class TopicSelection:
    """Which topics to record: the names given, plus regex matches; all when neither; minus exclude."""

    def __init__(self, topics="", regex="", exclude=""):
        self.names = set(topics.split())
        self.regex = _compile("regex", regex)
        self.exclude = _compile("exclude", exclude)

    def wants(self, topic):
        if self.exclude is not None and self.exclude.search(topic):
            return False
        if not self.names and self.regex is None:
            return True
        return topic in self.names or (self.regex is not None and self.regex.search(topic) is not None)


def _compile(name, pattern):
    if not pattern:
        return None
    try:
        return re.compile(pattern)
    except re.error as error:
        raise ParameterError(name, f"{pattern!r} is not a regular expression: {error}") from None


def subscription_qos(offered, depth):
    """QoS (a `rosbag2_layout.qos_profile` dict) that receives from every offered profile.

    Reliable and transient local only when every publisher offers them (a reliable or
    transient-local subscription does not match a best-effort or volatile publisher);
    keep-last `depth`, since DDS does not tell a subscriber the publishers' depth.
    """
    reliable = bool(offered) and all(p["reliability"] == "reliable" for p in offered)
    transient = bool(offered) and all(p["durability"] == "transient_local" for p in offered)
    return {
        "history": "keep_last",
        "depth": depth,
        "reliability": "reliable" if reliable else "best_effort",
        "durability": "transient_local" if transient else "volatile",
    }
