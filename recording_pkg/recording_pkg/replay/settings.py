"""The replay's parameters, command line and timing (pure: no rclpy).

Timing: message i is due at wall time  start + (log_time_i - window_start) / rate, so
the recorded gaps are kept (scaled by 1/rate). With `follow_clock` the live graph's
/clock paces instead: a message is due once the live clock reaches its log time, which
repeats the recorded relation between sim time and arrival (e.g. ship motion that was
published ahead of the clock), as a lockstep simulator needs.
"""

import argparse

from shipsim_common.parameter_spec import ParameterError, ParameterSpec

from recording_pkg.command_line import ros_arguments

REPLAY_PARAMETERS = [
    ParameterSpec("file", "", "the MCAP run to replay (required)"),
    ParameterSpec(
        "rate",
        1.0,
        "playback speed factor (2: twice as fast)",
        minimum=0.0,
        maximum=1000.0,
        min_exclusive=True,
    ),
    ParameterSpec("loop", False, "start again at the window's start after its end"),
    ParameterSpec("start_offset", 0.0, "seconds of log time to skip from the start of the file", minimum=0.0),
    ParameterSpec(
        "duration", 0.0, "seconds of log time to replay from the start offset (0: to the end)", minimum=0.0
    ),
    ParameterSpec("topics", "", "space-separated topics to replay (empty: every topic in the file)"),
    ParameterSpec("exclude", "", "space-separated topics not to replay"),
    ParameterSpec(
        "clock",
        0.0,
        "publish /clock from the log at this rate in Hz of wall time (0: off); the "
        "recorded /clock is then not replayed",
        minimum=0.0,
        maximum=10000.0,
    ),
    ParameterSpec("follow_clock", False, "pace by the live graph's /clock instead of the wall clock"),
    ParameterSpec(
        "queue_depth",
        4096,
        "history depth of every publisher (the file stores reliability and "
        "durability; DDS does not report depth): enough for transient-local ship motion",
        minimum=1,
        maximum=1_000_000,
    ),
    ParameterSpec(
        "delay",
        0.5,
        "wall-clock seconds to wait before the first message, for discovery",
        minimum=0.0,
        maximum=3600.0,
    ),
]

CLOCK_DEFAULT_HZ = 100.0


def command_line_parser():
    """argparse for `replay`; each dest is the name of a parameter in REPLAY_PARAMETERS."""
    by_name = {spec.name: spec for spec in REPLAY_PARAMETERS}
    parser = argparse.ArgumentParser(
        prog="replay",
        description="Republish the messages of an MCAP run with their recorded timing and QoS "
        "(e.g. recorded ship motion into a live graph, to re-run a controller on the same sea).",
        epilog="Each option is also a ROS parameter of the same name (--ros-args -p name:=value). "
        "A truncated file is replayed up to its last complete chunk.",
    )
    parser.add_argument("file", nargs="?", help=by_name["file"].description)
    parser.add_argument("--rate", type=float, help=by_name["rate"].description)
    parser.add_argument("--loop", action="store_true", default=None, help=by_name["loop"].description)
    parser.add_argument(
        "--start-offset",
        dest="start_offset",
        type=float,
        metavar="S",
        help=by_name["start_offset"].description,
    )
    parser.add_argument("--duration", type=float, metavar="D", help=by_name["duration"].description)
    parser.add_argument("--topics", nargs="+", metavar="TOPIC", help=by_name["topics"].description)
    parser.add_argument("--exclude", nargs="+", metavar="TOPIC", help=by_name["exclude"].description)
    parser.add_argument(
        "--clock",
        type=float,
        nargs="?",
        const=CLOCK_DEFAULT_HZ,
        metavar="HZ",
        help=f"publish /clock from the log (default {CLOCK_DEFAULT_HZ:g} Hz when no rate is given)",
    )
    parser.add_argument(
        "--follow-clock",
        dest="follow_clock",
        action="store_true",
        default=None,
        help=by_name["follow_clock"].description,
    )
    parser.add_argument(
        "--queue-depth", dest="queue_depth", type=int, help=by_name["queue_depth"].description
    )
    parser.add_argument("--delay", type=float, help=by_name["delay"].description)
    return parser


def replay_ros_arguments(argv):
    """rclpy argv for the replay's command line `argv` (see command_line)."""
    return ros_arguments(argv, command_line_parser())


def check_combination(settings):
    """One-line refusal of settings that contradict each other."""
    if not settings["file"]:
        raise ParameterError("file", "required: the MCAP run to replay (replay RUN.mcap)")
    if settings["follow_clock"] and settings["clock"] > 0:
        raise ParameterError("clock", "cannot publish /clock while following the live /clock (follow_clock)")


def selected_topics(file_topics, topics="", exclude="", clock=False):
    """The topics of the file to replay, in file order; the recorded /clock not when publishing one."""
    wanted = set(topics.split())
    unknown = sorted(wanted - set(file_topics))
    if unknown:
        raise ParameterError(
            "topics", f"{', '.join(unknown)} not in the file (it has {', '.join(sorted(file_topics))})"
        )
    left_out = set(exclude.split()) | ({"/clock"} if clock else set())
    return [t for t in file_topics if (not wanted or t in wanted) and t not in left_out]


def window(first_log_ns, last_log_ns, start_offset, duration):
    """[start, end) of log time to replay; end is past the last message when duration is 0.
    ParameterError (start_offset) when the window starts after the last message."""
    start = first_log_ns + round(start_offset * 1e9)
    if start > last_log_ns:
        span = (last_log_ns - first_log_ns) / 1e9
        raise ParameterError(
            "start_offset",
            f"{start_offset:g} s is past the end of the file, whose messages span "
            f"{span:.3f} s of log time ({first_log_ns / 1e9:.3f} s to "
            f"{last_log_ns / 1e9:.3f} s); give at most {span:.3f}",
        )
    end = last_log_ns + 1 if duration == 0 else start + round(duration * 1e9)
    return start, end


def due_wall_time(log_ns, window_start_ns, wall_start, rate):
    """Wall time (the clock of `wall_start`, s) at which a message logged at `log_ns` is due."""
    return wall_start + (log_ns - window_start_ns) / (rate * 1e9)


def log_position(wall_now, window_start_ns, wall_start, rate, window_end_ns):
    """Log time (ns) that playback has reached at `wall_now`, clamped to the window."""
    return min(window_end_ns, window_start_ns + int((wall_now - wall_start) * rate * 1e9))
