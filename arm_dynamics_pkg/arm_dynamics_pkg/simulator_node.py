"""Node `simulator`: the arm on the moving deck, and the only /clock source.

Lockstep (docs/design.md): once the ship motion covers the next step, publish the state
at t_k (/joint_states first, the controller's input), then /clock, then the tip poses and
markers if anyone subscribes to them; wait for the active controller's command stamped
t_k (re-sending the state every `resend_period`, the watchdog after `command_timeout`),
step. Real time: step k is due at k · dt / real_time_factor of the wall clock and taken
with the command then in force, a late wake-up taking the steps it owes
(arm_dynamics_pkg.real_time_schedule); without fresh ship motion the newest deck sample
is held for `ship_motion_hold` s, then stepping stops until it is back. While a step
waits for ship motion, the last /clock is re-sent every `resend_period` (a restarted
sea_state learns the time). Paused (either mode), the state is re-sent every
`resend_period`. The stepping logic is ArmSimulation's (arm_dynamics_pkg.simulation).

Subscribes /ship/odom + /ship/accel (paired by stamp), /controllers/<name>/joint_torque
(and /controllers/<name>/valve_command with hydraulic joints), /arm/active_controller
(latched), /arm/tip_wrench. Publishes /clock, /joint_states, /arm/tip_pose,
/arm/tip_pose_world, /arm/markers, /robot_description and /arm/active_controller_state
(latched), /diagnostics, and /arm/actuators with hydraulic joints. Services ~/pause, ~/resume,
~/step (one step while paused), ~/reset (initial joint state from the next step on).
Stops with status 1 on a non-finite state or a joint over its speed limit, with 0 at
`duration`.
"""

import math
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import AccelStamped, PoseStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMessage
from sensor_msgs.msg import JointState
from shipsim_common import qos
from shipsim_common.node_main import EventsLoop, NodeExit, run_node
from shipsim_common.ros_parameters import declare_parameters
from shipsim_common.stamps import seconds_to_ns, time_to_ns
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from arm_dynamics_pkg.arm import load_arm
from arm_dynamics_pkg.real_time_schedule import RealTimeSchedule
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS
from arm_dynamics_pkg.simulation import ArmSimulation, SimulationStopped
from arm_dynamics_pkg.simulator_messages import (
    actuator_state_message,
    clock_message,
    diagnostics_message,
    joint_state_message,
    marker_array,
    tip_pose_messages,
)

STOP_STATUS = 1
FLUSH_SECONDS = 0.5  # wall time for the last messages to reach subscribers before exiting
ACK_WAIT_SECONDS = 5.0  # then at most this long per publisher until its reliable readers acknowledged all


class SimulatorNode(Node):
    """Thin shell around ArmSimulation; see the module doc for topics and timing."""

    def __init__(self):
        super().__init__("simulator")
        if self.get_parameter("use_sim_time").value:
            # The clock's source does not listen to itself (a scenario's /** sets it for all).
            self.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, False)])
            self.get_logger().info(
                "use_sim_time set false: the simulator is the /clock source (its messages "
                "carry the simulation time)"
            )
        self.params = declare_parameters(self, SIMULATOR_PARAMETERS)
        self.arm = load_arm(self.params)
        self.sim = ArmSimulation(self.arm, self.params)
        self.lockstep = self.params["mode"] == "lockstep"
        self.duration_ns = seconds_to_ns(self.params["duration"])
        self.marker_every = max(1, round(self.params["marker_period"] / self.sim.dt))
        self.hold_ns = seconds_to_ns(self.params["ship_motion_hold"])
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)

        self._published_ns = None
        self._waiting_since = time.monotonic()  # for ship motion, from the start; then for each command
        self._last_send = 0.0
        self._paused = self.params["start_paused"]
        self._heard_a_command = False
        self._said_waiting = False
        self._stale_since_ns = None  # the step whose ship-motion stall was logged
        self._single_steps = 0
        self._reset_pending = False
        self._stopping = False
        self.pending_exit = None  # the NodeExit EventsLoop raises once the flush time is over
        self._last_problem = ""
        self._rejections_logged = {}  # input kind -> count already logged
        self._rejections_reported = 0
        self._rejection_log_wall = -math.inf
        self._report_wall, self._report_sim_ns = time.monotonic(), 0
        self._real_time_factor = float("nan")
        self.schedule = RealTimeSchedule(self.sim.dt / self.params["real_time_factor"])

        self.clock_pub = self.create_publisher(ClockMessage, "/clock", qos.CLOCK)
        self.joint_pub = self.create_publisher(JointState, "/joint_states", qos.STATE)
        self.tip_pub = self.create_publisher(PoseStamped, "/arm/tip_pose", qos.STATE)
        self.tip_world_pub = self.create_publisher(PoseStamped, "/arm/tip_pose_world", qos.STATE)
        self.marker_pub = self.create_publisher(MarkerArray, "/arm/markers", qos.STATE)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, "/diagnostics", qos.STATE)
        self.description_pub = self.create_publisher(String, "/robot_description", qos.LATCHED)
        self.active_pub = self.create_publisher(String, "/arm/active_controller_state", qos.LATCHED)
        self.actuator_pub = (
            None
            if self.sim.hydraulics is None
            else self.create_publisher(JointState, "/arm/actuators", qos.STATE)
        )
        self.description_pub.publish(String(data=self.arm.urdf))
        self.active_pub.publish(String(data=self.sim.commands.active))

        # Serialized (deck_cdr): rclpy's conversion of an Odometry to Python costs more than a step.
        self.create_subscription(
            Odometry, "/ship/odom", lambda data: self._on_ship_motion("odom", data), qos.SHIP_MOTION, raw=True
        )
        self.create_subscription(
            AccelStamped,
            "/ship/accel",
            lambda data: self._on_ship_motion("accel", data),
            qos.SHIP_MOTION,
            raw=True,
        )
        for name in self.sim.commands.controllers:
            self.create_subscription(
                JointState,
                f"/controllers/{name}/joint_torque",
                lambda message, name=name: self._on_command(name, message),
                qos.STATE,
            )
            if self.sim.hydraulics is not None:
                self.create_subscription(
                    JointState,
                    f"/controllers/{name}/valve_command",
                    lambda message, name=name: self._on_valve_command(name, message),
                    qos.STATE,
                )
        self.create_subscription(String, "/arm/active_controller", self._on_select, qos.LATCHED)
        self.create_subscription(WrenchStamped, "/arm/tip_wrench", self._on_wrench, qos.STATE)
        for service, handler in (
            ("pause", self._on_pause),
            ("resume", self._on_resume),
            ("step", self._on_step),
            ("reset", self._on_reset),
        ):
            self.create_service(Trigger, f"~/{service}", handler)

        if self.lockstep:
            tick = max(0.001, min(self.params["resend_period"], self.params["command_timeout"]) / 4)
            self.create_timer(tick, self._on_lockstep_tick, clock=self.wall)
        else:
            self.create_timer(
                self.sim.dt / self.params["real_time_factor"], self._on_real_time_tick, clock=self.wall
            )
        self.create_timer(self.params["diagnostics_period"], self._report, clock=self.wall)
        self.get_logger().info(
            f"{self.params['model']} ({', '.join(self.arm.joint_names)}), payload {self.params['payload_mass']:g} kg, "
            f"{self.params['integrator']} at dt = {self.sim.dt:g} s ({self.sim.stepping_note()}), "
            f"{self.params['mode']}, "
            f"active controller {self.sim.commands.active!r}"
        )
        self._drain_events()  # start-up warnings, before a paused start waits

    # --- inputs -------------------------------------------------------------------------

    def _on_ship_motion(self, kind, data):
        taken, reason = self.sim.offer_ship_motion(kind, data)
        if reason is not None:
            self._last_problem = reason
            self._log_rejections()
        if taken:
            self._advance()

    def _on_command(self, controller, message):
        self._heard_a_command = True
        reason = self.sim.offer_command(
            controller, time_to_ns(message.header.stamp), list(message.name), list(message.effort)
        )
        if reason is not None:
            self._log_rejections()
        if reason is None or controller == self.sim.commands.active:
            self._advance()

    def _on_valve_command(self, controller, message):
        self._heard_a_command = True
        reason = self.sim.offer_valve_command(
            controller, time_to_ns(message.header.stamp), list(message.name), list(message.effort)
        )
        if reason is not None:
            self._log_rejections()
        if reason is None or controller == self.sim.commands.active:
            self._advance()

    def _on_select(self, message):
        name = message.data.strip()
        # Lockstep: the core's rule (ArmSimulation.request_switch), which the in-process runner follows too.
        decision = (
            self.sim.request_switch(name) if self.lockstep else self.sim.commands.select(name, self.sim.t_ns)
        )
        if decision is not None:
            self._announce_switch(*decision)
        self._advance()

    def _announce_switch(self, accepted, text):
        if accepted:
            self.get_logger().info(text)
            self.active_pub.publish(String(data=self.sim.commands.active))
        else:
            self.get_logger().warning(text)
        self._publish_diagnostics(DiagnosticStatus.OK if accepted else DiagnosticStatus.WARN, text)

    def _on_wrench(self, message):
        wrench = message.wrench
        reason = self.sim.offer_tip_wrench(
            time_to_ns(message.header.stamp),
            message.header.frame_id,
            (wrench.force.x, wrench.force.y, wrench.force.z),
            (wrench.torque.x, wrench.torque.y, wrench.torque.z),
        )
        if reason is not None:
            self._last_problem = reason
            self._log_rejections()

    # --- services -----------------------------------------------------------------------

    def _on_pause(self, request, response):
        self._paused = True
        response.success, response.message = True, f"paused at t = {self.sim.t_ns * 1e-9:.6f} s"
        return response

    def _on_resume(self, request, response):
        self._paused, self._single_steps = False, 0
        if self._waiting_since:  # waits are timed from here, not from the paused re-sends
            self._waiting_since = time.monotonic()
        response.success, response.message = True, f"resumed at t = {self.sim.t_ns * 1e-9:.6f} s"
        self._advance()
        return response

    def _on_step(self, request, response):
        if not self._paused:
            response.success, response.message = False, "not paused: call ~/pause first"
            return response
        self._single_steps += 1
        before = self.sim.t_ns
        self._advance()
        response.success = True
        response.message = (
            f"stepped to t = {self.sim.t_ns * 1e-9:.6f} s"
            if self.sim.t_ns != before
            else f"one step queued at t = {before * 1e-9:.6f} s (waiting for its inputs)"
        )
        return response

    def _on_reset(self, request, response):
        self._reset_pending = True
        if self._published_ns != self.sim.t_ns:
            self._apply_reset()
        response.success = True
        response.message = "reset to the initial joint state" + (
            "" if not self._reset_pending else " after the step in progress"
        )
        return response

    def _apply_reset(self):
        self._reset_pending = False
        self.sim.reset()
        self._drain_events()

    # --- stepping -----------------------------------------------------------------------

    def _may_step(self):
        return not self._stopping and (not self._paused or self._single_steps > 0)

    def _advance(self, timed_out=False):
        """Lockstep: publish and step for as long as the inputs allow."""
        if not self.lockstep:
            return
        while not self._stopping:
            if self._published_ns != self.sim.t_ns:
                if not self.sim.ready():
                    self._note_waiting()
                    return
                self._publish_state()
            if not self._may_step() or not (timed_out or self.sim.answered()):
                return
            decision = self.sim.take_pending_switch()  # refused, with the reason, when not answered in time
            if decision is not None:
                self._announce_switch(*decision)
                timed_out = timed_out and not self.sim.commands.answered(self.sim.t_ns)
            self._step(timed_out)
            timed_out = False

    def _on_lockstep_tick(self):
        if self._stopping or self._published_ns != self.sim.t_ns:
            self._warn_if_ship_motion_stale()
            if not self._stopping:
                self._resend_clock()
            return
        now = time.monotonic()
        if self._no_controller_yet():
            self._waiting_since = now  # a start-up order, not a fault: no watchdog yet
            if now - self._last_send >= self.params["resend_period"]:
                self._publish_state()
            return
        # While the watchdog holds, wait only one resend period, so a dead controller does
        # not slow every step to command_timeout; a returning one is heard within a step.
        patience = (
            self.params["resend_period"] if self.sim.watchdog_active else self.params["command_timeout"]
        )
        if self._may_step() and now - self._waiting_since >= patience:
            self._advance(timed_out=True)
        elif now - self._last_send >= self.params["resend_period"]:
            self._publish_state()

    def _no_controller_yet(self):
        """True before any command has come while the active controller has no publisher:
        nodes started in terminals in any order then begin at t = 0 as in the demo."""
        if self._heard_a_command:
            return False
        topic = f"/controllers/{self.sim.commands.active}/joint_torque"
        valves = f"/controllers/{self.sim.commands.active}/valve_command"
        if self.count_publishers(topic) == 0 and (
            self.sim.hydraulics is None or self.count_publishers(valves) == 0
        ):
            if not self._said_waiting:
                self._said_waiting = True
                self.get_logger().info(f"lockstep: waiting for a publisher on {topic} before the first step")
            return True
        return False

    def _on_real_time_tick(self):
        """The steps due on the wall clock (one, or those a late wake-up owes): each with
        the command in force, its new state published for the next."""
        if not self._may_step():
            self.schedule.restart()
            # Paused, the state is re-sent as in lockstep, so a node that joins meanwhile
            # (or a tool waiting for the answers before it resumes) has it.
            if (
                not self._stopping
                and time.monotonic() - self._last_send >= self.params["resend_period"]
                and self.sim.can_publish()
            ):
                self._publish_state()
            return
        self.schedule.take_due_steps(time.monotonic, self._ready_for_real_time_step, self._real_time_step)

    def _ready_for_real_time_step(self):
        """Whether the step due can run now; else it waits (for its state to be published,
        or for ship motion beyond the hold)."""
        if not self._may_step():
            return False
        if self._published_ns != self.sim.t_ns:  # the state is published one tick before its step
            if self.sim.can_publish():
                self._publish_state()
            else:
                self._note_waiting()
            return False
        if not self.sim.ready():
            held = self.sim.hold_ship_motion(self.hold_ns)
            self._drain_events()
            if not held:
                self._note_waiting()
                return False
        return True

    def _real_time_step(self):
        self._step(False)
        if not self._stopping and self.sim.can_publish():
            self._publish_state()

    def _note_waiting(self):
        self._waiting_since = self._waiting_since or time.monotonic()
        self._warn_if_ship_motion_stale()
        self._resend_clock()

    def _resend_clock(self):
        """While a step waits for ship motion, /clock (the last one sent) again every
        resend_period: a sea_state (re)started meanwhile learns where the run is (its
        /clock subscription is volatile), else it would publish from t = 0."""
        now = time.monotonic()
        if self._published_ns is not None and now - self._last_send >= self.params["resend_period"]:
            self.clock_pub.publish(clock_message(self._published_ns))
            self._last_send = now

    def _warn_if_ship_motion_stale(self):
        if (
            self._waiting_since
            and time.monotonic() - self._waiting_since > self.params["ship_motion_timeout"]
            and not self.sim.ready()
        ):
            self._last_problem = (
                f"waiting {time.monotonic() - self._waiting_since:.0f} s for ship motion up to "
                f"t = {self.sim.stage_times()[-1] * 1e-9:.6f} s (newest: "
                f"{'none' if self.sim.deck.newest_ns is None else self.sim.deck.newest_ns * 1e-9})"
            )
            if self._stale_since_ns != self.sim.t_ns:  # once per stalled step, in the log as well
                self._stale_since_ns = self.sim.t_ns
                self.get_logger().warning(
                    f"{self._last_problem}: is sea_state running, on this domain, "
                    "with a lookahead beyond the step?"
                )

    def _step(self, timed_out):
        if self._paused:
            self._single_steps -= 1
        try:
            self.sim.step(timed_out)
        except SimulationStopped as stop:
            self._stop(STOP_STATUS, str(stop))
            return
        self._drain_events()
        if self._reset_pending:
            self._apply_reset()
        if self.duration_ns and self.sim.t_ns >= self.duration_ns:
            if self.sim.can_publish():
                self._publish_state()
            self._stop(0, f"finished: t = {self.sim.t_ns * 1e-9:.6f} s reached duration")

    def _publish_state(self):
        """The state at the current time and /clock; a re-send keeps the wait's start.

        /joint_states goes first: the controller's answer to it is the lockstep's critical
        path, and the rest is published while the controller computes. The tip poses and
        markers are made only when someone subscribes (building a message costs more than
        the step)."""
        sim = self.sim
        self.joint_pub.publish(joint_state_message(sim))
        self.clock_pub.publish(clock_message(sim.t_ns))
        if self.actuator_pub is not None:
            self.actuator_pub.publish(actuator_state_message(sim))
        if self.tip_pub.get_subscription_count() or self.tip_world_pub.get_subscription_count():
            tip, tip_world = tip_pose_messages(sim)
            self.tip_pub.publish(tip)
            self.tip_world_pub.publish(tip_world)
        self._last_send = time.monotonic()
        if self._published_ns != sim.t_ns:
            if sim.steps % self.marker_every == 0 and self.marker_pub.get_subscription_count():
                self.marker_pub.publish(marker_array(sim))
            self._published_ns = sim.t_ns
            self._waiting_since = self._last_send

    def _stop(self, status, reason):
        self._stopping = True
        self._log_rejections(flush=True)
        level = DiagnosticStatus.OK if status == 0 else DiagnosticStatus.ERROR
        (self.get_logger().info if status == 0 else self.get_logger().error)(reason)
        self._publish_diagnostics(level, reason)
        timer = None

        def leave():
            timer.cancel()
            # A reliable message whose packet was lost on the way is re-sent only after the
            # reader hears a heartbeat (DDS: every few seconds), so a writer that exits
            # at once can lose the last state or a latched /arm/active_controller_state.
            for publisher in (
                *([] if self.actuator_pub is None else [self.actuator_pub]),
                self.joint_pub,
                self.clock_pub,
                self.active_pub,
                self.tip_pub,
                self.tip_world_pub,
                self.diagnostics_pub,
            ):
                publisher.wait_for_all_acked(Duration(seconds=ACK_WAIT_SECONDS))
            self.pending_exit = NodeExit(status, reason)

        timer = self.create_timer(FLUSH_SECONDS, leave, clock=self.wall)

    # --- reporting ----------------------------------------------------------------------

    def _drain_events(self):
        for level, text in self.sim.events:
            self.get_logger().warning(text) if level == "warning" else self.get_logger().info(text)
        self.sim.events.clear()

    def _report(self):
        if self._stopping:
            return
        now = time.monotonic()
        self._real_time_factor = (
            (self.sim.t_ns - self._report_sim_ns) * 1e-9 / max(now - self._report_wall, 1e-9)
        )
        self._report_wall, self._report_sim_ns = now, self.sim.t_ns
        rejected = sum(self.sim.commands.rejected.values())
        gap = self.sim.ship_motion_gap
        problems = (
            rejected > self._rejections_reported or self.sim.watchdog_active or self._last_problem or gap
        )
        self._rejections_reported = rejected
        self._log_rejections()
        gap_text = {
            "held": "ship motion late: holding the newest deck sample",
            "lost": "ship motion lost: stepping stopped until it is back",
        }.get(gap, "")
        summary = (
            "watchdog: " + self.params["watchdog_policy"]
            if self.sim.watchdog_active
            else gap_text or self._last_problem or ("paused" if self._paused else "running")
        )
        self._publish_diagnostics(DiagnosticStatus.WARN if problems else DiagnosticStatus.OK, summary)
        self._last_problem = ""

    def _log_rejections(self, flush=False):
        """A log line per kind of input rejected since the last, at most once per diagnostics_period."""
        now = time.monotonic()
        if not flush and now - self._rejection_log_wall < self.params["diagnostics_period"]:
            return
        for kind, count, last in self.sim.rejections():
            logged = self._rejections_logged.get(kind, 0)
            if count > logged:
                self.get_logger().warning(f"{count - logged} {kind} rejected; last: {last}")
                self._rejections_logged[kind], self._rejection_log_wall = count, now

    def _publish_diagnostics(self, level, summary):
        sim = self.sim
        counters = sim.status()
        values = {
            "t": counters.pop("t"),
            "steps": counters.pop("steps"),
            "mode": self.params["mode"],
            "real_time_factor": f"{self._real_time_factor:.3f}"
            if math.isfinite(self._real_time_factor)
            else "n/a",
            "paused": self._paused,
            # the controllers whose command topic has a publisher here (`shipsim-ctl status`
            # waits until its own view of the graph has them too)
            "controllers_publishing": " ".join(
                name
                for name in sim.commands.controllers
                if self.count_publishers(f"/controllers/{name}/joint_torque")
            ),
            **({} if self.lockstep else self.schedule.figures()),
            **counters,
        }
        self.diagnostics_pub.publish(
            diagnostics_message(sim.t_ns, level, summary, values, self.params["model"])
        )


def main(args=None):
    return run_node(SimulatorNode, args, executor=EventsLoop(), parameters=SIMULATOR_PARAMETERS)


if __name__ == "__main__":
    raise SystemExit(main())
