"""recorder: every topic (or a list, or a regex) of the live graph into one MCAP run file.

Subscriptions are raw (the exact CDR bytes), each with QoS compatible with what its
publishers offer, which is stored as `offered_qos_profiles`. Topics that appear later
are picked up by looking at the graph every `graph_poll_period`; a volatile topic loses
what it publishes before that look, so start the recorder first. SIGINT and SIGTERM
finalise the file; see run_file.writer for what a SIGKILL can lose. A write that fails
(disk full) stops the recorder with status 1 and a one-line error; the chunks written
stay readable. Every `status_period` it reports the messages written per topic on
~/status (recorder_status), which it does not record.
"""

import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from shipsim_common import qos

from shipsim_common.node_main import ConfigurationError, EventsLoop, NodeExit, run_node
from shipsim_common.ros_parameters import declare_parameters


from recording_pkg.run_file import rosbag2_layout
from recording_pkg.run_file import message_types
from recording_pkg.recorder.recorder_status import STATUS_TOPIC, status_values
from recording_pkg.recorder.settings import (
    RECORDER_PARAMETERS,
    TopicSelection,
    recorder_ros_arguments,
    subscription_qos,
)
from recording_pkg.ros_bridge import message_class, offered_profile, qos_from_profile
from recording_pkg.run_file.run_metadata import RECORD_NAME, describe_run
from recording_pkg.run_file.writer import RunWriteError, RunWriter
from recording_pkg.run_file.tf_synthesis import TfSynthesizer

CLOCK_TOPIC = "/clock"


class RecorderNode(Node):
    """Records the selected topics; log time is sim time (latest /clock) under use_sim_time."""

    def __init__(self):
        super().__init__("recorder")
        self.settings = declare_parameters(self, RECORDER_PARAMETERS)
        if not self.settings["output"]:
            raise ConfigurationError(
                "parameter 'output': required, the MCAP file to write (recorder -o run.mcap)"
            )
        self.selection = TopicSelection(
            self.settings["topics"], self.settings["regex"], self.settings["exclude"]
        )
        self.sim_time = self.get_parameter("use_sim_time").value
        self.tf = TfSynthesizer(self.settings["tf_rate"]) if self.settings["synthesize_tf"] else None
        try:
            self.writer = RunWriter(
                self.settings["output"],
                overwrite=self.settings["overwrite"],
                metadata={RECORD_NAME: describe_run(self.settings, sys.argv)},
                chunk_size=self.settings["chunk_size"],
                compression=self.settings["compression"],
                tf=self.tf,
            )
        except RunWriteError as error:
            raise ConfigurationError(str(error)) from None
        self.now_ns = 0
        self.subscribed = {}
        self.skipped = set()
        self.malformed = {}
        self.failure = None
        self.pending_exit = None  # a failed write ends the node with status 1 (EventsLoop)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(self.settings["graph_poll_period"], self.poll_graph, clock=steady)
        if self.settings["chunk_period"] > 0:
            self.create_timer(min(0.1, self.settings["chunk_period"] / 2), self.close_old_chunk, clock=steady)
        self.status_pub = self.create_publisher(DiagnosticArray, f"~/{STATUS_TOPIC}", qos.LATCHED)
        self.status_topic = self.status_pub.topic_name
        if self.settings["status_period"] > 0:
            self.create_timer(self.settings["status_period"], self.report_status, clock=steady)
        self.poll_graph()
        self.get_logger().info(f"recording into {self.writer.path}")

    def poll_graph(self):
        """Subscribe to every wanted topic that has a publisher and no subscription yet."""
        if self.failure is not None:
            return
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subscribed or topic in self.skipped:
                continue
            record = self.records(topic)
            if not record and not self.feeds_timing_or_tf(topic):
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue  # QoS is not known before a publisher exists
            self.subscribe(topic, types[0], publishers, record)

    def records(self, topic):
        if topic == self.status_topic:
            return False  # its own reports
        return self.selection.wants(topic) or (self.tf is not None and topic == self.tf.description_topic)

    def report_status(self):
        status = DiagnosticStatus(name=self.get_name(), hardware_id=str(self.writer.path))
        if self.failure is not None:
            status.level, status.message = DiagnosticStatus.ERROR, self.failure
        else:
            status.level, status.message = DiagnosticStatus.OK, f"recording into {self.writer.path}"
        counts = {topic: n for topic, (_, n) in self.writer.topics().items()}
        selection = {name: self.settings[name] for name in ("topics", "regex", "exclude")}
        values = status_values(str(self.writer.path), counts, selection)
        status.values = [KeyValue(key=k, value=v) for k, v in values]
        message = DiagnosticArray(status=[status])
        message.header.stamp = self.get_clock().now().to_msg()
        self.status_pub.publish(message)

    def feeds_timing_or_tf(self, topic):
        return (self.sim_time and topic == CLOCK_TOPIC) or (
            self.tf is not None and topic in self.tf.source_topics
        )

    def subscribe(self, topic, type_name, publishers, record):
        message_type = message_class(type_name)
        if message_type is None:
            self.skip(topic, f"type {type_name} is not installed")
            return
        try:
            stamped = message_types.has_header(type_name)
        except message_types.DefinitionError as error:
            self.skip(topic, str(error))
            return
        offered = [offered_profile(p.qos_profile) for p in publishers]
        if record:
            announced = publishers[0].topic_type_hash  # version -1: the publisher did not say
            try:
                self.writer.add_topic(
                    topic,
                    type_name,
                    rosbag2_layout.qos_profiles_yaml(offered),
                    str(announced) if announced.version >= 0 else None,
                )
            except RunWriteError as error:  # the channel record can close a full chunk
                self._fail(str(error))
                return
        tick = topic == CLOCK_TOPIC and self.sim_time
        source = self.tf is not None and topic in self.tf.source_topics and not record
        callback = self.make_callback(topic, stamped, record, tick, source)
        qos = qos_from_profile(subscription_qos(offered, self.settings["queue_depth"]))
        self.subscribed[topic] = self.create_subscription(message_type, topic, callback, qos, raw=True)
        self.get_logger().info(f"{'recording' if record else 'following'} {topic} [{type_name}]")

    def skip(self, topic, reason):
        self.skipped.add(topic)
        self.get_logger().warning(f"not recording {topic}: {reason}")

    def make_callback(self, topic, stamped, record, tick, source):
        writer = self.writer
        wall = not self.sim_time

        def on_message(data):
            try:
                if tick:
                    self.now_ns = message_types.stamp_ns(data)
                log_time = time.time_ns() if wall else self.now_ns
                if record:
                    writer.write(topic, data, log_time, message_types.stamp_ns(data) if stamped else log_time)
                elif source:
                    writer.offer_tf_source(topic, data, log_time)
            except RunWriteError as error:
                self._fail(str(error))
            except ValueError as error:  # a stamped message too short to hold its stamp
                self.count_malformed(topic, error)

        return on_message

    def count_malformed(self, topic, error):
        count = self.malformed.get(topic, 0) + 1
        self.malformed[topic] = count
        if count == 1:
            self.get_logger().warning(
                f"{topic}: malformed message not recorded ({error}); further ones are counted"
            )

    def close_old_chunk(self):
        if self.failure is None and self.writer.chunk_age >= self.settings["chunk_period"]:
            try:
                self.writer.close_chunk()
            except RunWriteError as error:
                self._fail(str(error))

    def _fail(self, reason):
        self.failure = reason
        self.pending_exit = NodeExit(1, reason)
        self.report_status()  # the loop ends before the next report

    def destroy_node(self):
        writer = getattr(self, "writer", None)
        if writer is not None:
            try:
                writer.close()
                if not writer.failed:
                    counts = ", ".join(f"{t} {n}" for t, (_, n) in sorted(writer.topics().items()))
                    print(f"recorder: wrote {writer.path}: {counts or 'no messages'}", file=sys.stderr)
            except RunWriteError as error:
                print(f"recorder: {error}", file=sys.stderr)
        super().destroy_node()


def main(args=None):
    return run_node(
        RecorderNode, recorder_ros_arguments(sys.argv if args is None else args), executor=EventsLoop()
    )


if __name__ == "__main__":
    sys.exit(main())
