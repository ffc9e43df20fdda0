"""The node shared by every controller: /joint_states → its law → its command.

For every /joint_states the node publishes /controllers/<name>/joint_torque stamped with
that state's stamp, whether or not it is active, so the simulator can switch to it at
any step. An inactive controller is held at its start: before each of its updates the
law is started at the measured state, so what it publishes is what it would command if
it became active at that state, and whichever step the switch takes effect at, the
first applied command is a bumpless start (an RLC's memory is empty then, see
learning_laws).

Which controller is active: the simulator's confirmed selection on
/arm/active_controller_state once one has come (a switch it refuses leaves the old
controller active), else the requested one on /arm/active_controller (both latched).

Deck motion: /ship/odom + /ship/accel paired by stamp (ship_source odom_accel) or /ship/imu
through ImuDeckEstimator (imu), in a stamp-keyed buffer; a state is answered with the
sample stamped at it or the newest before it, never a later one (sea_state runs ahead of
/clock in lockstep). Setpoints: the parameters `setpoint_frame`/`setpoint` from the start,
then /arm/setpoint (PointStamped, frame deck or world) and /arm/setpoint_joints
(JointState), see controller_messages; a refused one is logged and reported on
/diagnostics, and the previous target stays. /diagnostics also reports each use of the
safe command (NaN input), at most once per `DIAGNOSTICS_PERIOD` while it lasts.
"""
import time

import numpy as np
from arm_dynamics_pkg.arm import load_arm
from arm_dynamics_pkg.parameters import ARM_PARAMETERS
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import AccelStamped, PointStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Imu, JointState
from ship_motion_pkg.deck_messages import messages_to_sample
from shipsim_common import qos
from shipsim_common.node_main import ConfigurationError
from shipsim_common.ros_parameters import declare_parameters
from shipsim_common.stamps import NS_PER_S, ns_to_time, time_to_ns
from std_msgs.msg import String

from controllers_pkg.controller_messages import joint_setpoint, joint_state_values, point_setpoint, torque_message
from controllers_pkg.deck_estimation import ImuDeckEstimator
from controllers_pkg.deck_sample_buffer import DeckSampleBuffer, MessagePairs
from controllers_pkg.laws import law_parameters, make_law
from controllers_pkg.parameters import NODE_PARAMETERS
from controllers_pkg.setpoints import Setpoint, SetpointRefused, SetpointResolver

DIAGNOSTICS_PERIOD = 1.0  # [s] wall, between reports of a lasting problem


class ControllerNode(Node):
    """A controller node running the law `law_name` (one of laws.CONTROLLER_NAMES)."""

    def __init__(self, law_name):
        super().__init__(law_name)
        self.law_name = law_name
        specs = ARM_PARAMETERS + law_parameters(law_name) + NODE_PARAMETERS
        values = declare_parameters(self, specs)
        self.arm = load_arm({spec.name: values[spec.name] for spec in ARM_PARAMETERS})
        self.law = make_law(law_name, {spec.name: values[spec.name] for spec in law_parameters(law_name)}, self.arm)
        self.joint_names = list(self.arm.joint_names)
        self.resolver = SetpointResolver(self.arm)
        self.ship_source = values["ship_source"]
        self.ships = DeckSampleBuffer()
        self._pending_setpoint = self._start_setpoint(values["setpoint_frame"], values["setpoint"])
        self.active = False
        self._confirmed_selection = False
        self._states = 0
        self._last_state = None  # (q, ship) of the newest state
        self._said_no_ship = False
        self._problem = None  # (text, wall time reported)

        self.command_pub = self.create_publisher(JointState, f"/controllers/{law_name}/joint_torque", qos.STATE)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, "/diagnostics", qos.STATE)
        self.create_subscription(JointState, "/joint_states", self._on_state, qos.STATE)
        self.create_subscription(PointStamped, "/arm/setpoint", self._on_point_setpoint, qos.STATE)
        self.create_subscription(JointState, "/arm/setpoint_joints", self._on_joint_setpoint, qos.STATE)
        self.create_subscription(String, "/arm/active_controller", self._on_request, qos.LATCHED)
        self.create_subscription(String, "/arm/active_controller_state", self._on_confirmed, qos.LATCHED)
        if self.ship_source == "imu":
            self.imu = ImuDeckEstimator(self.arm.gravity, values["imu_rate_cutoff"])
            self.create_subscription(Imu, "/ship/imu", self._on_imu, qos.SHIP_MOTION)
        else:
            self.pairs = MessagePairs()
            self.create_subscription(Odometry, "/ship/odom", lambda m: self._on_ship("odom", m), qos.SHIP_MOTION)
            self.create_subscription(AccelStamped, "/ship/accel", lambda m: self._on_ship("accel", m), qos.SHIP_MOTION)
        self.get_logger().info(f"{law_name}: waiting for /joint_states (the simulator publishes them)")

    def _start_setpoint(self, frame, numbers):
        """The start setpoint, checked now as far as it can be without a state (world: reach needs the deck)."""
        if frame == "none":
            return None
        setpoint = Setpoint(frame, np.array(numbers, dtype=float))
        if frame == "world" and self.ship_source == "imu":
            raise ConfigurationError("parameter 'setpoint_frame': a world setpoint needs the deck pose, which "
                                     "ship_source 'imu' does not give (use odom_accel)")
        if frame != "world":
            try:
                SetpointResolver(self.arm).request(setpoint, 0.5 * (self.resolver.lower + self.resolver.upper))
            except SetpointRefused as error:
                raise ConfigurationError(f"parameter 'setpoint': {error}") from None
        return setpoint

    # Selection -------------------------------------------------------------------------
    def _on_request(self, message):
        if not self._confirmed_selection:
            self._select(message.data.strip())

    def _on_confirmed(self, message):
        self._confirmed_selection = True
        self._select(message.data.strip())

    def _select(self, name):
        active = name == self.law_name
        if active != self.active:
            self.get_logger().info(f"{self.law_name}: {'active' if active else 'inactive'} (selected: {name!r})")
        self.active = active

    # Inputs ----------------------------------------------------------------------------
    def _on_ship(self, kind, message):
        stamp = time_to_ns(message.header.stamp)
        pair = self.pairs.add(kind, stamp, message)
        if pair is None:
            return
        try:
            stamp, sample = messages_to_sample(*pair)
        except ValueError as error:
            self._report(DiagnosticStatus.WARN, f"ship motion refused: {error}", stamp)
            return
        self.ships.add(stamp, sample)

    def _on_imu(self, message):
        stamp = time_to_ns(message.header.stamp)
        o, w, f = message.orientation, message.angular_velocity, message.linear_acceleration
        sample = self.imu.update(stamp / NS_PER_S, (o.x, o.y, o.z, o.w), (w.x, w.y, w.z), (f.x, f.y, f.z))
        self.ships.add(stamp, sample)

    def _deck_pose_sample(self, ship):
        """The deck sample if it carries the deck's pose (not with an IMU), else None."""
        return ship if self.ship_source == "odom_accel" else None

    def _on_point_setpoint(self, message):
        self._take_setpoint(lambda: point_setpoint(message))

    def _on_joint_setpoint(self, message):
        self._take_setpoint(lambda: joint_setpoint(message, self.joint_names))

    def _take_setpoint(self, parse):
        try:
            setpoint = parse()
        except SetpointRefused as error:
            self._refuse(str(error))
            return
        if self._last_state is None or (setpoint.frame == "world" and self._last_state[1] is None):
            self._pending_setpoint = setpoint  # resolved against the first state (with a deck sample)
            return
        self._request(setpoint, *self._last_state)

    def _request(self, setpoint, q, ship):
        try:
            self.resolver.request(setpoint, q, self._deck_pose_sample(ship), self.law.set_target)
        except SetpointRefused as error:
            self._refuse(f"setpoint {setpoint.frame} {np.asarray(setpoint.value).tolist()} refused: {error}; "
                         f"keeping the previous target")
            return
        self.get_logger().info(f"{self.law_name}: holding {setpoint.frame} setpoint "
                               f"{np.asarray(setpoint.value).tolist()}")

    def _refuse(self, text):
        self.get_logger().warning(f"{self.law_name}: {text}")
        self._report(DiagnosticStatus.WARN, text, None)

    # The loop --------------------------------------------------------------------------
    def _on_state(self, message):
        stamp = time_to_ns(message.header.stamp)
        if self._states == 0:
            self.get_logger().info(f"{self.law_name}: first /joint_states at t = {stamp / NS_PER_S:.3f} s")
        self._states += 1
        try:
            q, v = (np.array(values, dtype=float) for values in joint_state_values(message, self.joint_names))
        except ValueError as error:
            self._report(DiagnosticStatus.ERROR, f"state not answered: {error}", stamp)
            return
        found = self.ships.at_or_before(stamp)
        ship = None if found is None else found[1]
        if ship is None and self.law.needs_ship and not self._said_no_ship:
            self._said_no_ship = True
            self.get_logger().warning(f"{self.law_name}: no deck motion at t = {stamp / NS_PER_S:.3f} s yet "
                                      f"(ship_source {self.ship_source}); running without it until it comes")
        self._last_state = (q, ship)
        pending = self._pending_setpoint
        resolvable = pending is not None and (pending.frame != "world" or self._deck_pose_sample(ship) is not None)
        if resolvable and np.all(np.isfinite(q)):
            self._pending_setpoint = None
            self._request(pending, q, ship)
        self._follow_moving_target(ship)
        t = stamp / NS_PER_S
        if not self.active:
            self.law.start(t, q, v)
        torque = self.law.update(t, q, v, ship)
        self.command_pub.publish(torque_message(message.header.stamp, self.joint_names, torque))
        problem = self.law.last_fault or self.resolver.problem
        if problem is not None:
            self._report(DiagnosticStatus.ERROR if self.law.last_fault else DiagnosticStatus.WARN, problem, stamp)
        elif self._problem is not None:
            self._problem = None
            self._publish_status(DiagnosticStatus.OK, "normal operation", stamp)

    def _follow_moving_target(self, ship):
        """A world-frame setpoint: the joint target of this step's deck pose."""
        if self.resolver.setpoint is None or self.resolver.setpoint.frame != "world":
            return
        target, rate = self.resolver.joint_target(self._deck_pose_sample(ship))
        try:
            self.law.set_target(target, rate)
        except ValueError as error:
            self._report(DiagnosticStatus.WARN, f"moving target refused: {error}; keeping the previous one", None)

    # Diagnostics -----------------------------------------------------------------------
    def _report(self, level, text, stamp):
        now = time.monotonic()
        if self._problem is not None and self._problem[0] == text and now - self._problem[1] < DIAGNOSTICS_PERIOD:
            return
        self._problem = (text, now)
        if level == DiagnosticStatus.ERROR:
            self.get_logger().error(f"{self.law_name}: {text}")
        self._publish_status(level, text, stamp)

    def _publish_status(self, level, text, stamp):
        status = DiagnosticStatus(level=level, name=f"controller {self.law_name}", message=text,
                                  hardware_id="arm", values=[KeyValue(key="active", value=str(self.active))])
        message = DiagnosticArray(status=[status])
        if stamp is not None:
            message.header.stamp = ns_to_time(stamp)
        self.diagnostics_pub.publish(message)
