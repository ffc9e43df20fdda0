"""Whether a paused simulator may resume: graph_listeners' rule, watched on an rclpy node.

`missing()` is '' once every listener subscribes (as the graph shows it) and the paused
state is seen to arrive: on the recorder's ~/status (within the topics its selection
takes), or as each controller's answer; `ready()` says whether, keeping the reason
in `why_not`. `close()` drops the subscriptions it made.
"""

from diagnostic_msgs.msg import DiagnosticArray
from recording_pkg.recorder import STATUS_TOPIC, recorded_counts, recorded_selection
from sensor_msgs.msg import JointState
from shipsim_common import qos

from bringup_scripts.graph_listeners import (
    describe_missing,
    graph_listeners,
    missing_subscribers,
    node_subscribers,
    recorded_first,
    torque_topic,
    unwritten,
)


class ResumeReadiness:
    """Watches, on `node` (spun by its owner), the `controllers` and the `recorder` node."""

    def __init__(self, node, controllers, recorder=None):
        self.node, self.controllers, self.recorder = node, list(controllers), recorder
        self.counts = None  # the recorder's latest {topic: messages written}
        self.records = None  # and its selection's `wants`
        self.answered = set()
        self.why_not = ""
        self.subscriptions = []
        if recorder is not None:
            self.subscriptions.append(
                node.create_subscription(
                    DiagnosticArray, f"/{recorder}/{STATUS_TOPIC}", self._on_status, qos.LATCHED
                )
            )
        else:
            for name in self.controllers:
                self.subscriptions.append(
                    node.create_subscription(
                        JointState,
                        torque_topic(name),
                        lambda _, name=name: self.answered.add(name),
                        qos.STATE,
                    )
                )

    def _on_status(self, message):
        for status in message.status:
            if status.name == self.recorder:
                values = [(kv.key, kv.value) for kv in status.values]
                self.counts, self.records = recorded_counts(values), recorded_selection(values).wants

    def missing(self) -> str:
        """'' when the simulator may resume, else what is still missing (one line)."""
        if self.recorder is not None and self.counts is None:
            return f"no status from /{self.recorder}/{STATUS_TOPIC} yet"
        wanted = graph_listeners(self.controllers, self.recorder, self.records)
        unsubscribed = missing_subscribers(node_subscribers(self.node), wanted)
        if unsubscribed:
            return f"not subscribed: {describe_missing(unsubscribed)}"
        if self.recorder is not None:
            lacking = unwritten(self.counts, recorded_first(self.controllers, self.records))
            return f"{self.recorder} has not written {', '.join(lacking)} yet" if lacking else ""
        silent = [name for name in self.controllers if name not in self.answered]
        return f"no answer yet from {', '.join(silent)}" if silent else ""

    def ready(self) -> bool:
        """Whether the simulator may resume now; what is missing stays in `why_not`."""
        self.why_not = self.missing()
        return not self.why_not

    def close(self):
        for subscription in self.subscriptions:
            self.node.destroy_subscription(subscription)
        self.subscriptions = []
