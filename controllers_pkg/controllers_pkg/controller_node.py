"""Every controller node (pd, rlc, adaptive_rlc, ship_ff, gravity_hold): a law around a ControllerCore.

Answers every /joint_states message with the law's torque command on
/controllers/<name>/joint_torque, stamped with that state's stamp, whether or not it is the
active controller, so the simulator can switch to it at any step (bumpless: an inactive
controller's law is restarted at each measured state). The active one is the simulator's
confirmed selection on /arm/active_controller_state (latched) once one has come, else the
one requested on /arm/active_controller (latched).

Setpoints: the parameters setpoint_frame and setpoint from the start, then /arm/setpoint
(PointStamped, frame deck or world) and /arm/setpoint_joints (JointState); a refused one is
logged and reported, and the previous target stays.

Deck motion: /ship/odom + /ship/accel (ship_source odom_accel) or /ship/imu (imu), subscribed
only while the controller uses it: a law that needs it, or a world setpoint pending or in
force; a pd or rlc holding a joint or deck setpoint deserialises no ship motion. Those topics
keep their history for late joiners (TRANSIENT_LOCAL), so a late subscription still gets the
deck sample of the present state. A state whose own deck sample has not come yet waits for
it up to DECK_MOTION_WAIT (0.25 s wall), so in lockstep the answer does not depend on
delivery timing; after that it is answered with the newest earlier sample.

Publishes /diagnostics: each problem (a refused input, a safe command on NaN input, a setpoint
out of reach), the same one at most once per `DIAGNOSTICS_PERIOD` (1 s wall) while it lasts,
and "normal operation" when it ends; its values count the input refused by kind
(`rejected.<kind>`, ControllerCore.rejected). The behaviour is controller_core's (the in-process
runner drives the same core); this module declares the parameters and wires the topics.
"""

import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import AccelStamped, PointStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState
from shipsim_common import qos
from shipsim_common.node_main import EventsLoop, run_node
from shipsim_common.ros_parameters import declare_parameters
from shipsim_common.stamps import ns_to_time, time_to_ns
from std_msgs.msg import String

from controllers_pkg.controller_core import ControllerCore, controller_parameters

DIAGNOSTICS_PERIOD = 1.0  # [s] wall, between reports of a lasting problem
# [s] wall a state waits for its own deck sample before it is answered with the newest
# earlier one: sea_state publishes ahead, so it only waits when the sample is in flight
# (a loaded machine) or sea_state is not running; well below the simulator's command_timeout.
DECK_MOTION_WAIT = 0.25


class ControllerNode(Node):
    """A controller node running the law `law_name` (one of laws.CONTROLLER_NAMES), which
    each controller's subclass sets; `main` runs that subclass."""

    law_name = None

    def __init__(self):
        law_name = self.law_name
        super().__init__(law_name)
        values = declare_parameters(self, controller_parameters(law_name))
        self._problem = None  # (text, wall time reported)
        self._log_limit = {}  # level -> (wall time of its last line, lines held back since)
        self.core = ControllerCore(law_name, values, self._log, self._report)

        self.command_pub = self.create_publisher(
            JointState, f"/controllers/{law_name}/joint_torque", qos.STATE
        )
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, "/diagnostics", qos.STATE)
        self.create_subscription(JointState, "/joint_states", self._on_state, qos.STATE)
        self.create_subscription(PointStamped, "/arm/setpoint", self._on_point_setpoint, qos.STATE)
        self.create_subscription(JointState, "/arm/setpoint_joints", self._on_joint_setpoint, qos.STATE)
        self.create_subscription(
            String, "/arm/active_controller", lambda m: self.core.on_request(m.data), qos.LATCHED
        )
        self.create_subscription(
            String, "/arm/active_controller_state", lambda m: self.core.on_confirmed(m.data), qos.LATCHED
        )
        self._deck_subscriptions = []
        self._waiting = None  # (JointState, wall time): a state waiting for its deck sample
        self.create_timer(
            DECK_MOTION_WAIT / 5, self._on_wait_tick, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )
        self._follow_deck_listening()
        self.get_logger().info(f"{law_name}: waiting for /joint_states (the simulator publishes them)")

    @classmethod
    def main(cls, args=None):
        """The executable's main(): run this controller's node; `--help` lists its parameters."""
        return run_node(cls, args, executor=EventsLoop(), parameters=controller_parameters(cls.law_name))

    def _on_state(self, message):
        if self.core.has_deck_motion_for(time_to_ns(message.header.stamp)):
            self._waiting = None
            self._answer(message)
        else:  # its deck sample, published before it by sea_state, may not be here yet
            self._waiting = (message, time.monotonic())

    def _on_deck_motion(self, add, data):
        add(data)
        if self._waiting is not None and self.core.has_deck_motion_for(
            time_to_ns(self._waiting[0].header.stamp)
        ):
            message, self._waiting = self._waiting[0], None
            self._answer(message)

    def _on_wait_tick(self):
        if self._waiting is not None and time.monotonic() - self._waiting[1] >= DECK_MOTION_WAIT:
            message, self._waiting = self._waiting[0], None
            self._answer(message)  # with the newest earlier sample, or none (the core says so)

    def _answer(self, message):
        command = self.core.answer(message)
        if command is not None:
            self.command_pub.publish(command)
        if self.core.listens_to_deck_motion is not bool(self._deck_subscriptions):
            self._follow_deck_listening()  # a pending setpoint was resolved

    def _on_point_setpoint(self, message):
        self.core.offer_point_setpoint(message)
        self._follow_deck_listening()

    def _on_joint_setpoint(self, message):
        self.core.offer_joint_setpoint(message)
        self._follow_deck_listening()

    def _follow_deck_listening(self):
        """Subscribe the deck motion topics while the core listens to them, else none."""
        listens = self.core.listens_to_deck_motion
        if listens and not self._deck_subscriptions:
            if self.core.ship_source == "imu":
                topics = [(Imu, "/ship/imu", self.core.add_imu)]
            else:
                topics = [
                    (Odometry, "/ship/odom", self.core.add_odom),
                    (AccelStamped, "/ship/accel", self.core.add_accel),
                ]
            raw = self.core.ship_source != "imu"  # the core reads Odometry + AccelStamped bytes (deck_cdr)
            self._deck_subscriptions = [
                self.create_subscription(
                    kind,
                    topic,
                    lambda data, add=add: self._on_deck_motion(add, data),
                    qos.SHIP_MOTION,
                    raw=raw,
                )
                for kind, topic, add in topics
            ]
            self.get_logger().info(f"{self.law_name}: listening to the deck motion")
        elif not listens and self._deck_subscriptions:
            for subscription in self._deck_subscriptions:
                self.destroy_subscription(subscription)
            self._deck_subscriptions = []
            self.get_logger().info(f"{self.law_name}: not using the deck motion: unsubscribed")

    def _log(self, level, text):
        # One call site per severity: rclpy refuses a second severity from the same line.
        if level == "info":
            self.get_logger().info(text)
            return
        # Warnings and errors come from input (a publisher sending garbage at 1 kHz): at
        # most one line per DIAGNOSTICS_PERIOD each, the others counted in the next one
        # (every problem is on /diagnostics, counted in its rejected.<kind> values).
        now = time.monotonic()
        last, quiet = self._log_limit.get(level, (-DIAGNOSTICS_PERIOD, 0))
        if now - last < DIAGNOSTICS_PERIOD:
            self._log_limit[level] = (last, quiet + 1)
            return
        self._log_limit[level] = (now, 0)
        if quiet:
            text += f" ({quiet} more {level}s in the last {now - last:.1f} s: see /diagnostics)"
        if level == "warning":
            self.get_logger().warning(text)
        else:
            self.get_logger().error(text)

    def _report(self, level, text, stamp):
        if level == DiagnosticStatus.OK:
            self._problem = None
        else:
            now = time.monotonic()
            if (
                self._problem is not None
                and self._problem[0] == text
                and now - self._problem[1] < DIAGNOSTICS_PERIOD
            ):
                return
            self._problem = (text, now)
            if level == DiagnosticStatus.ERROR:
                self._log("error", f"{self.law_name}: {text}")
        status = DiagnosticStatus(
            level=level,
            name=f"controller {self.law_name}",
            message=text,
            hardware_id="arm",
            values=[KeyValue(key="active", value=str(self.core.active))]
            + [
                KeyValue(key=f"rejected.{kind}", value=str(n))
                for kind, n in sorted(self.core.rejected.items())
            ],
        )
        message = DiagnosticArray(status=[status])
        if stamp is not None:
            message.header.stamp = ns_to_time(stamp)
        self.diagnostics_pub.publish(message)
