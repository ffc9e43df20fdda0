"""replay: republish an MCAP run with its recorded timing and QoS (see replay_settings).

Messages go out as the recorded CDR bytes on publishers with the reliability and
durability stored in the file's `offered_qos_profiles`; a worker thread paces them
while the executor serves the live /clock (follow_clock). `clock` publishes /clock
from the log so that nodes with use_sim_time follow the replay. The node ends when the
window has been played (never with `loop`), with status 0; a start offset past the end
of the file is refused (status 2); a failure while playing ends it with one line and
status 1.
"""

import sys
import threading
import time

from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from shipsim_common.node_main import ConfigurationError, NodeExit, run_node
from shipsim_common.qos import CLOCK
from shipsim_common.ros_parameters import declare_parameters
from shipsim_common.stamps import ns_to_time

from recording_pkg.run_file import message_types, rosbag2_layout
from recording_pkg.replay.settings import (
    REPLAY_PARAMETERS,
    check_combination,
    due_wall_time,
    log_position,
    replay_ros_arguments,
    selected_topics,
    window,
)
from recording_pkg.ros_bridge import message_class, qos_from_profile
from recording_pkg.run_file.reader import RunFileError, iter_messages, open_run

CLOCK_TOPIC = "/clock"
ACK_TIMEOUT_S = 2.0  # per publisher, after the window: long enough on a loaded machine


class ReplayNode(Node):
    """Plays the window of the file once (or in a loop), then shuts the context down."""

    def __init__(self):
        super().__init__("replay")
        self.settings = settings = declare_parameters(self, REPLAY_PARAMETERS)
        check_combination(settings)
        try:
            self.run = open_run(settings["file"])
        except RunFileError as error:
            raise ConfigurationError(str(error)) from None
        if self.run.truncated:
            self.get_logger().warning(self.run.truncated)
        file_topics = self.run.topics()
        self.topics = selected_topics(
            list(file_topics), settings["topics"], settings["exclude"], settings["clock"] > 0
        )
        self.publishers_by_channel = {}
        for channel in self.run.channels.values():
            if channel.topic in self.topics:
                self.add_publisher(channel, file_topics[channel.topic])
        first, last = self.run.time_range()
        if first is None:
            raise ConfigurationError(f"{settings['file']}: holds no messages to replay")
        self.window = window(first, last, settings["start_offset"], settings["duration"])
        self.clock_publisher = (
            self.create_publisher(Clock, CLOCK_TOPIC, CLOCK) if settings["clock"] > 0 else None
        )
        self.live_clock_ns = -1
        if settings["follow_clock"]:
            self.create_subscription(Clock, CLOCK_TOPIC, self.on_live_clock, CLOCK, raw=True)
        self.counts = {topic: 0 for topic in self.topics}
        self.failure = None
        self.failed = self.create_guard_condition(self.on_failure)
        self.stopping = threading.Event()
        self.worker = threading.Thread(target=self.play, name="replay", daemon=True)
        self.worker.start()

    def add_publisher(self, channel, type_name):
        message_type = message_class(type_name)
        if message_type is None:
            self.get_logger().warning(f"not replaying {channel.topic}: type {type_name} is not installed")
            return
        try:
            offered = rosbag2_layout.parse_qos_profiles(channel.metadata.get("offered_qos_profiles", ""))
        except ValueError as error:
            self.get_logger().warning(f"{channel.topic}: {error}; replaying it reliable and volatile")
            offered = []
        profile = dict(offered[0]) if offered else {"reliability": "reliable", "durability": "volatile"}
        profile.update(history="keep_last", depth=self.settings["queue_depth"])
        self.publishers_by_channel[channel.id] = self.create_publisher(
            message_type, channel.topic, qos_from_profile(profile)
        )

    def on_live_clock(self, data):
        try:
            self.live_clock_ns = message_types.stamp_ns(data)
        except ValueError:
            pass  # a malformed /clock from another publisher: keep the last good one

    # ---- worker thread ------------------------------------------------------------------

    def play(self):
        """The worker: the window once (or in a loop); a failure ends the node with status 1
        and one line (raised in the executor by `on_failure`), never a silent exit 0."""
        try:
            self.play_all()
        except Exception as error:  # whatever stops the playback must reach the exit status
            played = sum(self.counts.values())
            self.failure = NodeExit(
                1,
                f"{self.settings['file']}: replay stopped after {played} messages: "
                f"{type(error).__name__}: {error}",
            )
            self.failed.trigger()
            return
        if not self.stopping.is_set():
            self.context.try_shutdown()

    def play_all(self):
        noted = self.run.truncated
        if self.stopping.wait(self.settings["delay"]):
            return
        while not self.stopping.is_set():
            self.play_window()
            if not self.settings["loop"]:
                break
        if self.run.truncated != noted:  # damage found while reading the chunks
            self.get_logger().warning(self.run.truncated)
        total = ", ".join(f"{t} {n}" for t, n in self.counts.items())
        print(f"replay: published {total or 'nothing'}", file=sys.stderr, flush=True)

    def on_failure(self):
        raise self.failure

    def play_window(self):
        start_ns, end_ns = self.window
        rate = self.settings["rate"]
        clock_period = 1.0 / self.settings["clock"] if self.clock_publisher else None
        wall_start = time.monotonic()
        next_tick = wall_start
        for channel, log_ns, _, data in iter_messages(self.run, self.topics, start_ns, end_ns):
            publisher = self.publishers_by_channel.get(channel.id)
            if publisher is None:
                continue
            if self.settings["follow_clock"]:
                while self.live_clock_ns < log_ns:
                    if self.stopping.wait(0.0005):
                        return
            else:
                due = due_wall_time(log_ns, start_ns, wall_start, rate)
                while True:
                    now = time.monotonic()
                    if clock_period is not None and now >= next_tick:
                        self.publish_clock(log_position(now, start_ns, wall_start, rate, end_ns))
                        next_tick += clock_period * max(1, int((now - next_tick) / clock_period) + 1)
                    wake = due if clock_period is None else min(due, next_tick)
                    if now >= due:
                        break
                    if self.stopping.wait(wake - now):
                        return
            publisher.publish(data)
            self.counts[channel.topic] += 1
        if clock_period is not None:
            self.publish_clock(end_ns - 1)
        # Reliable samples still in flight when the process ends would be lost.
        for publisher in [*self.publishers_by_channel.values(), self.clock_publisher]:
            if publisher is not None and not self.stopping.is_set():
                publisher.wait_for_all_acked(Duration(seconds=ACK_TIMEOUT_S))

    def publish_clock(self, log_ns):
        self.clock_publisher.publish(Clock(clock=ns_to_time(max(0, log_ns))))

    def destroy_node(self):
        stopping = getattr(self, "stopping", None)
        if stopping is not None:
            stopping.set()
            self.worker.join(timeout=2.0)
        super().destroy_node()


def main(args=None):
    return run_node(ReplayNode, replay_ros_arguments(sys.argv if args is None else args))


if __name__ == "__main__":
    sys.exit(main())
