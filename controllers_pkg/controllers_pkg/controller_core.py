"""What a controller does with each input, free of rclpy: the controller node's core.

The narrative (what it does and why) is in docs/controllers.md.
"""

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from arm_dynamics_pkg.arm import load_arm
from arm_dynamics_pkg.simulator_parameters import ARM_PARAMETERS
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import Imu, JointState
from ship_motion_pkg.deck_motion import DeckSample
from ship_motion_pkg.deck_cdr import cdr_fields, stamp_of
from ship_motion_pkg.deck_messages import deck_samples
from ship_motion_pkg.deck_pairs import OdomAccelPairs
from shipsim_common.errors import ConfigurationError
from shipsim_common.parameter_spec import ParameterSpec
from shipsim_common.stamps import NS_PER_S, time_to_ns

from controllers_pkg.controller_messages import (
    joint_setpoint,
    joint_state_values,
    point_setpoint,
    torque_message,
)
from controllers_pkg.deck_estimation import ImuDeckEstimator
from controllers_pkg.deck_history import DeckSampleHistory
from controllers_pkg.laws import law_parameters, make_law
from controllers_pkg.controller_parameters import NODE_PARAMETERS
from controllers_pkg.setpoints import Setpoint, SetpointRefused, SetpointResolver


def controller_parameters(law_name: str) -> list[ParameterSpec]:
    """The ParameterSpec table of controller `law_name`'s node: the arm's, the law's, the node's."""
    return ARM_PARAMETERS + law_parameters(law_name) + NODE_PARAMETERS


def _quiet(*_):
    pass


class ControllerCore:
    """Controller `law_name` (one of laws.CONTROLLER_NAMES) with resolved parameters `values`
    (the table `controller_parameters(law_name)`); see the module doc.

    Raises ConfigurationError or ParameterError for a start setpoint or law design that
    cannot be used.
    """

    def __init__(
        self,
        law_name: str,
        values: Mapping[str, Any],
        log: Callable[[str, str], None] = _quiet,
        report: Callable[[int, str, int | None], None] = _quiet,
    ) -> None:
        self.law_name = law_name
        self._log, self._report = log, report
        self.arm = load_arm({spec.name: values[spec.name] for spec in ARM_PARAMETERS})
        self.law = make_law(
            law_name, {spec.name: values[spec.name] for spec in law_parameters(law_name)}, self.arm
        )
        self.joint_names = list(self.arm.joint_names)
        self._command_message = JointState(name=self.joint_names)  # what `answer` refills
        self.resolver = SetpointResolver(self.arm)
        self.ship_source = values["ship_source"]
        self._imu_rate_cutoff = values["imu_rate_cutoff"]
        self.listens_to_deck_motion = False
        self._forget_deck_motion()
        self._pending_setpoint = self._start_setpoint(values["setpoint_frame"], values["setpoint"])
        self._listen_if_used()
        self.active = False
        self._confirmed_selection = False
        self.states = 0
        self._last_state: tuple[Sequence[float], Any] | None = None  # (q, ship) of the newest state
        self._said_no_ship = False
        self._in_trouble = False  # a problem was reported and no clean state has followed
        # Input refused, by kind: unreadable /joint_states, non-finite input (answered with
        # the gravity hold), setpoints, ship motion; reported on /diagnostics.
        self.rejected: Counter[str] = Counter()

    def _start_setpoint(self, frame, numbers):
        """The start setpoint, checked now as far as it can be without a state.

        A world point is checked for its form only. Whether it is in reach depends on where
        the mount is, i.e. on the sea state's mount offset and the ship's excursion, which
        are not controller parameters (and an irregular sea's excursion has no hard bound),
        so no honest reach bound exists here: the first state with a deck pose resolves it,
        and refuses it then (a warning; the previous target, none, stays)."""
        if frame == "none":
            return None
        setpoint = Setpoint(frame, np.array(numbers, dtype=float))
        if frame == "world" and self.ship_source == "imu":
            raise ConfigurationError(
                "parameter 'setpoint_frame': a world setpoint needs the deck pose, which "
                "ship_source 'imu' does not give (use odom_accel)"
            )
        try:
            if frame == "world":
                self.resolver.check_form(setpoint)
            else:
                SetpointResolver(self.arm).request(
                    setpoint, 0.5 * (self.resolver.lower + self.resolver.upper)
                )
        except SetpointRefused as error:
            raise ConfigurationError(f"parameter 'setpoint': {error}") from None
        return setpoint

    # Selection -------------------------------------------------------------------------
    def on_request(self, name: str) -> None:
        """A requested selection (/arm/active_controller); ignored once the simulator confirms one."""
        if not self._confirmed_selection:
            self._select(name.strip())

    def on_confirmed(self, name: str) -> None:
        """The simulator's selection in force (/arm/active_controller_state)."""
        self._confirmed_selection = True
        self._select(name.strip())

    def _select(self, name):
        active = name == self.law_name
        if active != self.active:
            self._log("info", f"{self.law_name}: {'active' if active else 'inactive'} (selected: {name!r})")
        self.active = active

    # Deck motion -----------------------------------------------------------------------
    def _listen_if_used(self):
        """Set `listens_to_deck_motion` by the rule of the module doc."""
        listens = self.law.needs_ship or any(
            setpoint is not None and setpoint.frame == "world"
            for setpoint in (self._pending_setpoint, self.resolver.setpoint)
        )
        if self.listens_to_deck_motion and not listens:
            self._forget_deck_motion()
        self.listens_to_deck_motion = listens

    def _forget_deck_motion(self):
        self.ships = DeckSampleHistory()
        if self.ship_source == "imu":
            self.imu = ImuDeckEstimator(self.arm.gravity, self._imu_rate_cutoff)
        else:
            self.pairs = OdomAccelPairs()

    def add_odom(self, data: bytes) -> None:
        """Serialized /ship/odom bytes (a raw subscription: converting an Odometry to Python
        costs more than the law's update, and an inactive controller must keep pace)."""
        if self.listens_to_deck_motion:
            self._add_ship("odom", data)

    def add_accel(self, data: bytes) -> None:
        """Serialized /ship/accel bytes (see add_odom)."""
        if self.listens_to_deck_motion:
            self._add_ship("accel", data)

    def _add_ship(self, kind, data):
        try:
            stamp = stamp_of(data)
            pair = self.pairs.add(kind, stamp, data)
            if pair is None:
                return
            stamp, row = cdr_fields(*pair)
        except ValueError as error:
            self.rejected["ship_motion"] += 1
            self._problem(DiagnosticStatus.WARN, f"ship motion refused: {error}", None)
            return
        self.add_deck_sample(stamp, deck_samples(np.array([row]))[0])  # messages_to_sample's arithmetic

    def has_deck_motion_for(self, stamp_ns: int) -> bool:
        """False while the core listens to deck motion and holds no sample stamped at or
        after `stamp_ns`: the state's own sample may still be on its way (the node waits
        for it a little, so the answer does not depend on delivery timing)."""
        if not self.listens_to_deck_motion:
            return True
        newest = self.ships.newest_ns
        return newest is not None and newest >= stamp_ns

    def add_deck_sample(self, stamp_ns: int, sample: DeckSample) -> None:
        """A deck sample (world frame) stamped `stamp_ns`, as messages_to_sample (or
        deck_messages.deck_samples on the same numbers) gives it; dropped when not listening."""
        if self.listens_to_deck_motion:
            self.ships.add(stamp_ns, sample)

    def add_imu(self, message: Imu) -> None:
        o, w, f = message.orientation, message.angular_velocity, message.linear_acceleration
        self.add_imu_reading(
            time_to_ns(message.header.stamp), (o.x, o.y, o.z, o.w), (w.x, w.y, w.z), (f.x, f.y, f.z)
        )

    def add_imu_reading(
        self,
        stamp_ns: int,
        orientation: Sequence[float],
        angular_velocity: Sequence[float],
        specific_force: Sequence[float],
    ) -> None:
        """The numbers of a /ship/imu message stamped `stamp_ns`: quaternion (x, y, z, w),
        angular velocity [rad/s] and specific force [m/s²] in `deck` axes; dropped when not listening."""
        if self.listens_to_deck_motion:
            self.ships.add(
                stamp_ns, self.imu.update(stamp_ns / NS_PER_S, orientation, angular_velocity, specific_force)
            )

    def _deck_pose_sample(self, ship):
        """The deck sample if it carries the deck's pose (not with an IMU), else None."""
        return ship if self.ship_source == "odom_accel" else None

    # Setpoints -------------------------------------------------------------------------
    def offer_point_setpoint(self, message: PointStamped) -> None:
        """A PointStamped tip setpoint (/arm/setpoint)."""
        self._take_setpoint(lambda: point_setpoint(message))

    def offer_joint_setpoint(self, message: JointState) -> None:
        """A JointState joint setpoint (/arm/setpoint_joints)."""
        self._take_setpoint(lambda: joint_setpoint(message, self.joint_names))

    def _take_setpoint(self, parse):
        try:
            setpoint = parse()
        except SetpointRefused as error:
            self._refuse(str(error))
            return
        if self._last_state is None or (setpoint.frame == "world" and self._last_state[1] is None):
            self._pending_setpoint = setpoint  # resolved against the first state (with a deck sample)
        else:
            self._request(setpoint, *self._last_state)
        self._listen_if_used()

    def _request(self, setpoint, q, ship):
        try:
            self.resolver.request(setpoint, q, self._deck_pose_sample(ship), self.law.set_target)
        except SetpointRefused as error:
            self._refuse(
                f"setpoint {setpoint.frame} {np.asarray(setpoint.value).tolist()} refused: {error}; "
                f"keeping the previous target"
            )
            return
        self._log(
            "info",
            f"{self.law_name}: holding {setpoint.frame} setpoint {np.asarray(setpoint.value).tolist()}",
        )

    def _refuse(self, text):
        self.rejected["setpoint"] += 1
        self._log("warning", f"{self.law_name}: {text}")
        self._problem(DiagnosticStatus.WARN, text, None)

    # The loop --------------------------------------------------------------------------
    def answer(self, message: JointState) -> JointState | None:
        """The command (JointState name + effort, stamped as the state) answering the
        /joint_states `message`, or None when the state cannot be read (reported). The
        same message object each time, refilled (publish it before the next answer)."""
        stamp = message.header.stamp
        stamp_ns = time_to_ns(stamp)
        try:
            q, v = joint_state_values(message, self.joint_names)
        except ValueError as error:
            self._count_state(stamp_ns)
            self.rejected["joint_states"] += 1
            self._problem(DiagnosticStatus.ERROR, f"state not answered: {error}", stamp_ns)
            return None
        return torque_message(
            stamp, self.joint_names, self.answer_state(stamp_ns, q, v), self._command_message
        )

    def _count_state(self, stamp):
        if self.states == 0:
            self._log("info", f"{self.law_name}: first /joint_states at t = {stamp / NS_PER_S:.3f} s")
        self.states += 1

    def answer_state(self, stamp_ns: int, q: Sequence[float], v: Sequence[float]) -> list[float]:
        """The joint torques [N·m] (a new list of floats, in `joint_names` order) answering
        the state stamped `stamp_ns` with positions `q` and velocities `v` (float sequences
        in that order, which the core may keep: not to be modified afterwards): what
        `answer` sends for a /joint_states carrying these numbers."""
        self._count_state(stamp_ns)
        ship = None
        if self.listens_to_deck_motion:
            found = self.ships.at_or_before(stamp_ns)
            if found is not None:
                ship = found[1]
            elif self.law.needs_ship and not self._said_no_ship:
                self._said_no_ship = True
                self._log(
                    "warning",
                    f"{self.law_name}: no deck motion at t = {stamp_ns / NS_PER_S:.3f} s yet "
                    f"(ship_source {self.ship_source}); running without it until it comes",
                )
        self._last_state = (q, ship)
        if self._pending_setpoint is not None:
            self._resolve_pending(q, ship)
        setpoint = self.resolver.setpoint
        if setpoint is not None and setpoint.frame == "world":
            self._follow_moving_target(ship)
        t = stamp_ns / NS_PER_S
        law = self.law
        if not self.active:
            law.start(t, q, v)
        torque = law.torques(t, q, v, ship)
        problem = law.last_fault or self.resolver.problem
        if law.last_fault is not None:
            self.rejected["faulted_states"] += 1
        if problem is not None:
            self._problem(
                DiagnosticStatus.ERROR if law.last_fault else DiagnosticStatus.WARN, problem, stamp_ns
            )
        elif self._in_trouble:
            self._in_trouble = False
            self._report(DiagnosticStatus.OK, "normal operation", stamp_ns)
        return torque

    def _resolve_pending(self, q, ship):
        """The pending setpoint, once this state allows it (a finite q; a world one: a deck pose)."""
        pending = self._pending_setpoint
        if pending.frame == "world" and self._deck_pose_sample(ship) is None or not np.all(np.isfinite(q)):
            return
        self._pending_setpoint = None
        self._request(pending, q, ship)
        self._listen_if_used()

    def _follow_moving_target(self, ship):
        """A world-frame setpoint: the joint target of this step's deck pose."""
        target, rate = self.resolver.joint_target(self._deck_pose_sample(ship))
        try:
            self.law.set_target(target, rate)
        except ValueError as error:
            self._problem(
                DiagnosticStatus.WARN, f"moving target refused: {error}; keeping the previous one", None
            )

    def _problem(self, level, text, stamp):
        self._in_trouble = True
        self._report(level, text, stamp)
