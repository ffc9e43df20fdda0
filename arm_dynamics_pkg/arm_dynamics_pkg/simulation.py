"""One control step of the arm on the moving deck: the simulator's core, free of ROS.

More in docs/arm_dynamics.md (arm_dynamics_pkg.simulation).
"""

from collections import deque
from operator import gt, le
from typing import NamedTuple

import numpy as np
from ship_motion_pkg.deck_cdr import cdr_fields, stamp_of
from ship_motion_pkg.deck_motion import DeckSample
from ship_motion_pkg.deck_pairs import OdomAccelPairs
from shipsim_common.errors import ConfigurationError
from shipsim_common.stamps import seconds_to_ns
from shipsim_common.threshold_search import least_passing

from arm_dynamics_pkg.command_arbiter import CommandArbiter
from arm_dynamics_pkg.deck_trajectory import DeckTrajectory
from arm_dynamics_pkg.hydraulics import HydraulicArm, actuator_kinds, build_actuator, check_linkage
from arm_dynamics_pkg.integrators import DECAY_STABILITY_LIMIT, INTEGRATORS, STAGES
from arm_dynamics_pkg.moving_base_dynamics import base_motion, ship_motion_problem
from arm_dynamics_pkg.simulator_parameters import check_simulator_parameters, controller_names, joint_values

WATCHDOG = "watchdog"
# Ship-motion halves held waiting for their partner (deck_pairs): sea_state runs at most
# `lookahead` ahead, far fewer samples than this; the bound only stops a lost stream's
# partner from growing without end.
PENDING_HALVES = 10000
WRENCH_FRAMES = ("world", "deck")
# [N, N·m] the largest tip force or moment component taken: far above anything the arm's
# actuators can react (its effort limits are a few 1e4 N·m), so a larger one is a broken
# publisher's, which would only throw the arm over its speed limit and stop the run.
TIP_WRENCH_LIMIT = 1e5


class SimulationStopped(Exception):
    """The state cannot be advanced (non-finite, or a joint above its speed limit)."""


class StepRecord(NamedTuple):
    """What one step did: the new time, the effort applied over the step and its source
    (the controller's name or 'watchdog'), and whether it was saturated."""

    t_ns: int
    effort: np.ndarray
    source: str
    saturated: bool


def _friction_step_rate(friction, compliance, dt, coulomb_velocity):
    """The largest decay rate x dt of the joints' friction near rest: near v = 0 friction
    is a damper S = diag(b + f_c / v_c) on the arm, v' = -M^-1 S v, whose rates are the
    eigenvalues of S^1/2 M^-1 S^1/2 (symmetric, so real)."""
    root = np.sqrt(friction.viscous + friction.coulomb / coulomb_velocity)
    return float(np.linalg.eigvalsh(dt * root[:, None] * compliance * root[None, :]).max())


def _check_friction_stiffness(arm, q, dt, integrator):
    """ConfigurationError when joint friction is too stiff for the step to settle at rest:
    above the integrator's decay stability limit the step overshoots zero speed each time
    and the joints creep on instead of stopping. Checked at the initial configuration
    (the inertia changes with it); the advice is the least coulomb_velocity that passes.
    """
    friction = arm.friction
    if not friction.active:
        return
    compliance = np.linalg.inv(arm.mass_matrix(q))
    limit = DECAY_STABILITY_LIMIT[integrator]
    rate = _friction_step_rate(friction, compliance, dt, friction.coulomb_velocity)
    if rate < limit:
        return
    advice = "lower dt"
    if friction.coulomb.any() and _friction_step_rate(friction, compliance, dt, np.inf) < limit:
        # The rate falls as coulomb_velocity grows, and passes at infinity (just checked).
        least = least_passing(
            lambda v_c: _friction_step_rate(friction, compliance, dt, v_c) < limit, friction.coulomb_velocity
        )
        advice = f"raise coulomb_velocity to at least {least:.3g} rad/s or lower dt"
    raise ConfigurationError(
        f"joint friction is too stiff for {integrator} at dt = {dt:g} s: near rest it damps the arm (at its initial "
        f"configuration) at {rate:.3g} per step, above {limit} where the joints no longer settle at rest; {advice}"
    )


def _still_level_deck():
    zero = np.zeros(3)
    return base_motion(DeckSample(zero, zero, zero, zero, zero, zero))


def hydraulic_arm(arm, params, dt_ns, initial_positions):
    """The HydraulicArm of the joints whose `actuator` is hydraulic, or None when every
    joint is ideal_torque. Its sub-steps are measured here, on a still level deck at the
    initial state with its chambers holding the arm against gravity, and its compiled step
    checked against the Python path there."""
    kinds = actuator_kinds({"actuator": params.get("actuator", "")}, arm.joint_names)
    if "hydraulic" not in kinds:
        return None
    actuators = {}
    for i, (joint, kind) in enumerate(zip(arm.joint_names, kinds)):
        if kind != "hydraulic":
            continue
        actuator = build_actuator(params, joint, arm.joint_names, params["model"])
        low, high = check_linkage(actuator, float(arm.lower_limits[i]), float(arm.upper_limits[i]))
        if not low <= initial_positions[i] <= high:
            raise ConfigurationError(
                f"parameter 'initial_positions': joint {joint!r} starts at {initial_positions[i]:g} rad, outside "
                f"its cylinder's stroke [{low:.4g}, {high:.4g}] rad"
            )
        actuators[i] = actuator
    hydraulics = HydraulicArm(arm, actuators, dt_ns, params["hydraulic_substeps"])
    still = _still_level_deck()
    holding = arm.dynamics.gravity_torque(initial_positions, still)
    hydraulics.hold(initial_positions, holding)
    hydraulics.measure(initial_positions, np.zeros(arm.dof), holding.tolist(), still)
    hydraulics.check_compiled(initial_positions, holding.tolist(), still)
    return hydraulics


class ArmSimulation:
    """The arm's state and the lockstep bookkeeping around `Arm` (see module doc).

    `params`: resolved simulator parameters (arm_dynamics_pkg.simulator_parameters).
    """

    def __init__(self, arm, params):
        check_simulator_parameters(params)
        self.arm = arm
        self.dt_ns = seconds_to_ns(params["dt"])
        self.dt = self.dt_ns * 1e-9
        self._speed_limits = arm.velocity_limits.tolist()
        self._effort_limits = arm.effort_limits.tolist()
        self._position_limits = (arm.lower_limits.tolist(), arm.upper_limits.tolist())
        self.integrator = params["integrator"]
        self._integrate = INTEGRATORS[self.integrator]
        self._rk4 = self.integrator == "rk4"  # the one the compiled step implements
        self._stage_offsets = tuple(int(round(f * self.dt_ns)) for f in STAGES[self.integrator])
        self.deck = DeckTrajectory()
        self._bases = {}
        self.commands = CommandArbiter(
            arm.joint_names,
            controller_names(params["controllers"]),
            params["active_controller"],
            seconds_to_ns(params["command_timeout"]),
        )
        self.command_delay_steps = params["command_delay_steps"]
        # The decisions (effort, source) of the last command_delay_steps states, oldest first.
        self._in_flight = deque()
        self.watchdog_policy = params["watchdog_policy"]
        self.hold_damping = params["hold_damping"]
        self.initial_positions = self._initial("initial_positions", params)
        self.initial_velocities = self._initial("initial_velocities", params)
        outside = [
            n
            for n, q, lo, hi in zip(
                arm.joint_names, self.initial_positions, arm.lower_limits, arm.upper_limits
            )
            if not lo <= q <= hi
        ]
        if outside:
            raise ConfigurationError(
                f"parameter 'initial_positions': joint {outside[0]!r} starts outside its URDF position limits"
            )
        too_fast = [
            (n, v, limit)
            for n, v, limit in zip(arm.joint_names, self.initial_velocities, arm.velocity_limits)
            if abs(v) > limit
        ]
        if too_fast:
            name, speed, limit = too_fast[0]
            raise ConfigurationError(
                f"parameter 'initial_velocities': joint {name!r} starts at {speed:g}, above "
                f"its URDF speed limit {limit:g}"
            )
        _check_friction_stiffness(arm, self.initial_positions, self.dt, params["integrator"])
        self._valve_in_force = False
        self.hydraulics = hydraulic_arm(arm, params, self.dt_ns, self.initial_positions)
        if self.hydraulics is not None and self.integrator != "rk4":
            raise ConfigurationError(
                "parameter 'integrator': hydraulic actuators are integrated with rk4 only"
            )
        self._initial_hydraulics = None if self.hydraulics is None else list(self.hydraulics.state)
        # Valve currents (mA) for hydraulic joints, torques for the others: /controllers/<name>/valve_command.
        self.valve_commands = (
            None
            if self.hydraulics is None
            else CommandArbiter(
                arm.joint_names,
                controller_names(params["controllers"]),
                params["active_controller"],
                seconds_to_ns(params["command_timeout"]),
            )
        )
        self.t_ns = 0
        self.q = self.initial_positions.copy()
        self.v = self.initial_velocities.copy()
        self.effort = np.zeros(arm.dof)
        self._wrenches = []
        self._wrench = None
        self.steps = 0
        self.watchdog_active = False
        self.watchdog_steps = 0
        self.watchdog_events = 0
        self.saturated_steps = 0
        self.limit_stops = 0
        self.rejected_wrenches = 0
        self.last_wrench_rejection = ""
        self._ship_pairs = OdomAccelPairs(keep=PENDING_HALVES)
        self.rejected_ship_motion = 0
        self.last_ship_motion_rejection = ""
        self._newest_received_ns = None  # the newest ship-motion stamp that came (not held)
        self.held_ship_motion_steps = 0
        self._ship_motion_gap = None  # real time: 'held' or 'lost' while sea_state's samples do not come
        self.pending_switch = None  # lockstep: the controller a requested switch goes to
        self.events = []  # (level, text) of transitions worth a log line, drained by the caller
        for text in self.hydraulics.hold_warnings if self.hydraulics is not None else ():
            self._event("warning", text)
        self._resets = 0
        self._tip_poses = (None, None)  # ((t_ns, resets), tip_poses()) of the latest state asked

    def _event(self, level, text):
        """A line for the caller's log at `level` ('info' or 'warning')."""
        self.events.append((level, text))

    def _initial(self, name, params):
        values = joint_values(name, params[name], self.arm.joint_names)
        return np.array([values.get(joint, 0.0) for joint in self.arm.joint_names])

    def stepping_note(self):
        """How a step without a tip wrench runs here, for a start-up line: 'compiled RK4
        step', or the Python path and why."""
        if self.hydraulics is not None:
            substeps = f"{self.hydraulics.substeps} sub-steps"
            if self.arm.friction.active:
                return f"Python RK4 of the arm with its hydraulics (joint friction), {substeps}"
            if self.hydraulics.compiled() is None:
                return f"Python RK4 of the arm with its hydraulics ({self.hydraulics.compiled_note()}), {substeps}"
            return f"compiled RK4 of the arm with its hydraulics, {substeps}"
        if not self._rk4:
            return f"Python {self.integrator} step"
        if self.arm.friction.active:
            return "Python RK4 step (joint friction)"
        if self.arm.dynamics.compiled_rk4() is None:
            return f"Python RK4 step ({self.arm.dynamics.compiled_rk4_note()})"
        return "compiled RK4 step"

    def stage_times(self):
        """Stamps (ns) of the deck samples the next step uses."""
        return [self.t_ns + offset for offset in self._stage_offsets]

    def ready(self):
        """True when the deck buffer covers every stage of the next step."""
        return all(self.deck.covers(t) for t in self.stage_times())

    def can_publish(self):
        """True when the deck motion at the current time is known (tip poses need it)."""
        return self.t_ns in self._bases or self.deck.covers(self.t_ns)

    def offer_command(self, controller, stamp_ns, names, efforts):
        """A controller's torque command; None when accepted, else the rejection reason."""
        return self.commands.offer(controller, stamp_ns, names, efforts, self.t_ns)

    def offer_valve_command(self, controller, stamp_ns, names, values):
        """A controller's valve command (mA for hydraulic joints, N m for the others); None
        when accepted, else the rejection reason. Refused without hydraulic joints."""
        if self.valve_commands is None:
            return "valve commands need a hydraulic joint (parameter 'actuator')"
        return self.valve_commands.offer(controller, stamp_ns, names, values, self.t_ns)

    def offer_ship_motion(self, kind, data):
        """A serialized /ship/odom (`kind` 'odom') or /ship/accel ('accel') message.

        Paired by stamp with its other half (deck_pairs); a complete pair goes into the
        deck trajectory. Returns (taken, reason): taken when a deck sample was added,
        reason the rejection (also counted in `rejected_ship_motion`, the last kept in
        `last_ship_motion_rejection`) or None. A half stamped behind the clock is ignored
        (a late joiner's re-delivery: no step needs it).
        """
        try:
            t_ns = stamp_of(data)
        except ValueError as error:
            return False, self._reject_ship_motion(str(error))
        if t_ns < self.t_ns:
            return False, None
        pair = self._ship_pairs.add(kind, t_ns, data)
        if pair is None:
            return False, None
        try:
            stamp, numbers = cdr_fields(*pair)
        except ValueError as error:
            return False, self._reject_ship_motion(str(error))
        problem = ship_motion_problem(numbers)
        if problem is not None:
            return False, self._reject_ship_motion(f"ship motion at {stamp} ns refused: {problem}")
        self.deck.add_message_fields(stamp, numbers)
        if self._newest_received_ns is None or stamp > self._newest_received_ns:
            self._newest_received_ns = stamp
        if self._ship_motion_gap is not None:
            self._ship_motion_gap = None
            self._event(
                "info", f"ship motion back at t = {self.t_ns * 1e-9:.6f} s (sample {stamp * 1e-9:.6f} s)"
            )
        return True, None

    @property
    def ship_motion_gap(self):
        """Real time: None, 'held' (the newest deck sample stands in) or 'lost' (stepping stopped)."""
        return self._ship_motion_gap

    def hold_ship_motion(self, hold_ns):
        """Real time without the ship motion the next step needs (sea_state lost): cover its
        stages with the newest deck sample (zero-order hold: pose, velocity and acceleration
        frozen) while the step ends at most `hold_ns` after the newest sample that came.
        True when the step can then run; False once the hold is over (the caller waits)."""
        newest = self.deck.newest_ns
        times = self.stage_times()
        if (
            newest is None
            or self._newest_received_ns is None
            or times[-1] - self._newest_received_ns > hold_ns
        ):
            if self._ship_motion_gap == "held":
                self._ship_motion_gap = "lost"
                self._event(
                    "info",
                    f"ship motion lost: held {hold_ns * 1e-9:g} s past its last sample "
                    f"({self._newest_received_ns * 1e-9:.6f} s); stepping stops at t = {self.t_ns * 1e-9:.6f} s "
                    "until it is back",
                )
            return False
        if self._ship_motion_gap is None:
            self._ship_motion_gap = "held"
            self._event(
                "info",
                f"ship motion late at t = {self.t_ns * 1e-9:.6f} s: holding the sample of "
                f"{newest * 1e-9:.6f} s for up to {hold_ns * 1e-9:g} s",
            )
        sample = self.deck.sample(newest)
        for t in times:
            if t > newest:
                self.deck.add(t, sample)
        self.held_ship_motion_steps += 1
        return True

    def _reject_ship_motion(self, reason):
        self.rejected_ship_motion += 1
        self.last_ship_motion_rejection = f"ship motion rejected: {reason}"
        return self.last_ship_motion_rejection

    def rejections(self):
        """[(kind of input, how many were rejected, the last reason)] of every input the
        simulator refuses: commands, ship motion, tip wrenches."""
        return [
            ("command(s)", sum(self.commands.rejected.values()), self.commands.last_rejection),
            ("ship motion message(s)", self.rejected_ship_motion, self.last_ship_motion_rejection),
            ("tip wrench(es)", self.rejected_wrenches, self.last_wrench_rejection),
        ] + (
            []
            if self.valve_commands is None
            else [
                (
                    "valve command(s)",
                    sum(self.valve_commands.rejected.values()),
                    self.valve_commands.last_rejection,
                )
            ]
        )

    def status(self):
        """What the simulator reports on /diagnostics about itself, by key (strings and
        numbers): time, steps, the controller applied, the watchdog and every count of
        refused or limited input."""
        newest = self.deck.newest_ns
        return {
            "t": f"{self.t_ns * 1e-9:.6f}",
            "steps": self.steps,
            "active_controller": self.commands.active,
            "watchdog_active": self.watchdog_active,
            "watchdog_policy": self.watchdog_policy,
            "watchdog_events": self.watchdog_events,
            "watchdog_steps": self.watchdog_steps,
            "rejected_commands": sum(self.commands.rejected.values()),
            **{
                f"rejected_commands.{reason}": count
                for reason, count in sorted(self.commands.rejected.items())
            },
            "last_rejection": self.commands.last_rejection,
            "saturated_steps": self.saturated_steps,
            "limit_stops": self.limit_stops,
            "rejected_tip_wrenches": self.rejected_wrenches,
            "rejected_ship_motion": self.rejected_ship_motion,
            "held_ship_motion_steps": self.held_ship_motion_steps,
            "ship_motion_gap": self._ship_motion_gap or "none",
            "ship_motion_newest": "none" if newest is None else f"{newest * 1e-9:.6f}",
            **(
                {}
                if self.hydraulics is None
                else {
                    "rejected_valve_commands": sum(self.valve_commands.rejected.values()),
                    "hydraulic_substeps": self.hydraulics.substeps,
                    "cavitation_clamps": self.hydraulics.cavitation_clamps,
                }
            ),
        }

    # Switches in lockstep ----------------------------------------------------------------
    def request_switch(self, name):
        """A lockstep request on /arm/active_controller: (accepted, text), or None when pending.

        A switch to another known controller is made at the first state it has answered
        (`take_pending_switch` before that state's step), since an inactive controller
        may lag a lockstep running faster than real time; any other request (the active
        controller, an unknown one) is decided at once by the arbiter.
        """
        if name != self.commands.active and name in self.commands.controllers:
            self.pending_switch = name
            return None
        return self.commands.select(name, self.t_ns)

    def answered(self):
        """The active controller, and the one a pending switch goes to, have answered the present state."""
        return self._answered(self.commands.active) and (
            self.pending_switch is None or self._answered(self.pending_switch)
        )

    def _answered(self, name):
        return self.commands.answered(self.t_ns, name) or (
            self.valve_commands is not None and self.valve_commands.answered(self.t_ns, name)
        )

    def take_pending_switch(self):
        """Make the pending switch at the present state: (accepted, text), or None when none
        is pending (refused, with the reason, when the new controller has not answered)."""
        if self.pending_switch is None:
            return None
        name, self.pending_switch = self.pending_switch, None
        return self.commands.select(name, self.t_ns)

    def offer_tip_wrench(self, stamp_ns, frame, force, moment):
        """An external tip force and moment (frame 'world' or 'deck'), applied from the next step on.

        None when accepted, else the rejection reason (also kept in `last_wrench_rejection`).
        A stamp after the present sim time is refused (a publisher on wall time would
        otherwise wait for that far-off sim time): a wrench applies from when it is sent.
        """
        values = list(force) + list(moment)
        if frame not in WRENCH_FRAMES or not all(np.isfinite(values)):
            reason = f"tip wrench needs frame_id in {WRENCH_FRAMES} and finite values, got {frame!r} {values}"
        elif max(map(abs, values)) > TIP_WRENCH_LIMIT:
            reason = f"tip wrench component above {TIP_WRENCH_LIMIT:g} (N, N·m): {values}"
        elif stamp_ns > self.t_ns:
            reason = (
                f"tip wrench stamped {stamp_ns} ns, ahead of sim time {self.t_ns} ns (is its publisher "
                "on use_sim_time:=true?)"
            )
        else:
            reason = None
        if reason is not None:
            self.rejected_wrenches += 1
            self.last_wrench_rejection = reason
            return reason
        self._wrenches.append((stamp_ns, frame, np.array(force, dtype=float), np.array(moment, dtype=float)))
        self._wrenches.sort(key=lambda w: w[0])
        return None

    def _base(self, t_ns):
        base = self._bases.get(t_ns)
        if base is None:
            base = self._bases[t_ns] = self.deck.base(t_ns)
        return base

    def _tip_wrench(self, start):
        while self._wrenches and self._wrenches[0][0] <= self.t_ns:
            _, frame, force, moment = self._wrenches.pop(0)
            if frame == "deck":
                force, moment = start.rotation @ force, start.rotation @ moment
            self._wrench = None if not (force.any() or moment.any()) else (force, moment)
        return self._wrench

    def _watchdog_effort(self, start):
        if self.watchdog_policy == "zero_torque":
            return np.zeros(self.arm.dof)
        damping = self.arm.mass_matrix(self.q) @ (self.hold_damping * self.v)
        return self.arm.dynamics.gravity_torque(self.q, start) - damping

    def _valve_command(self):
        """The active controller's valve command in force, when newer than (or as new as)
        its torque command in force; else None."""
        valves = self.valve_commands
        valves.active = self.commands.active
        stamp = valves.stamp_for(self.t_ns)
        if stamp is None:
            return None
        torque_stamp = self.commands.stamp_for(self.t_ns)
        return None if torque_stamp is not None and torque_stamp > stamp else valves.command_for(self.t_ns)

    def _command(self, timed_out, start):
        effort = None if timed_out else self.commands.command_for(self.t_ns)
        self._valve_in_force = False
        if self.valve_commands is not None and not timed_out:
            currents = self._valve_command()
            if currents is not None:
                effort, self._valve_in_force = currents, True
        if effort is not None:
            if self.watchdog_active:
                self.watchdog_active = False
                self._event(
                    "info",
                    f"watchdog lifted at t = {self.t_ns * 1e-9:.6f} s: "
                    f"{self.commands.active!r} commands again",
                )
            return effort, self.commands.active
        if not self.watchdog_active:
            self.watchdog_active = True
            self.watchdog_events += 1
            why = "timed out waiting for" if timed_out else "no valid recent command from"
            self._event(
                "warning",
                f"watchdog at t = {self.t_ns * 1e-9:.6f} s: {why} {self.commands.active!r}; "
                f"applying {self.watchdog_policy}",
            )
        self.watchdog_steps += 1
        return self._watchdog_effort(start), WATCHDOG

    def _delayed(self, decision):
        """The decision that acts over this step: the one made command_delay_steps states ago.
        Before there is one, the first decision acts (an actuator starts on the controller's
        first output, not on zero torque, which would drop the arm)."""
        if not self.command_delay_steps:
            return decision
        in_flight = self._in_flight
        if not in_flight:
            in_flight.extend([decision] * self.command_delay_steps)
        in_flight.append(decision)
        return in_flight.popleft()

    def step(self, timed_out=False):
        """Advance one step (see module doc); `timed_out`: the wait for the command expired."""
        times = self.stage_times()
        bases = [self._base(t) for t in times]
        start = bases[0]
        # The valve flag travels with its decision through the command delay line.
        effort, source, valve = self._delayed((*self._command(timed_out, start), self._valve_in_force))
        currents = None
        if valve:
            currents = [float(effort[i]) for i in self.hydraulics.joints]
        limits = self._effort_limits
        if currents is not None:  # the hydraulic joints' entries are currents (the valve saturates them)
            limits = [limit if i not in self.hydraulics.joints else np.inf for i, limit in enumerate(limits)]
        saturated = any(map(gt, map(abs, effort.tolist()), limits))
        if saturated:
            limits = np.array(limits)
            effort = np.clip(effort, -limits, limits)
            self.saturated_steps += 1
        wrench = self._tip_wrench(start)
        arm = self.arm
        if self.hydraulics is not None:
            try:
                q, v, effort = self.hydraulics.step(
                    self.q.tolist(), self.v.tolist(), effort.tolist(), currents, self._base, self.t_ns, wrench
                )
            except (OverflowError, ZeroDivisionError, ValueError) as error:
                # The Python path's math raises where the compiled one gives inf or NaN.
                raise SimulationStopped(
                    f"hydraulic state out of range at t = {(self.t_ns + self.dt_ns) * 1e-9:.6f} s ({error}); stopped"
                ) from None
            if not all(np.isfinite(self.hydraulics.state)):
                raise SimulationStopped(
                    f"non-finite hydraulic state at t = {(self.t_ns + self.dt_ns) * 1e-9:.6f} s; stopped"
                )
        elif wrench is None and not arm.friction.active:
            compiled = arm.dynamics.compiled_rk4() if self._rk4 else None
            if compiled is not None:
                q, v = compiled.step(
                    self.q, self.v, effort, self.dt, bases[0].motion, bases[1].motion, bases[2].motion
                )
            else:
                # What Arm.joint_accelerations reduces to without friction or wrench, one call less per stage.
                dynamics = arm.dynamics.joint_accelerations
                q, v = self._integrate(
                    lambda q, v, base: dynamics(q, v, effort, base), self.q, self.v, self.dt, bases
                )
        else:
            q, v = self._integrate(
                lambda q, v, base: arm.joint_accelerations(q, v, effort, base, wrench),
                self.q,
                self.v,
                self.dt,
                bases,
            )
        q, v = self._checked(q, v)
        self.q, self.v, self.effort = q, v, effort
        self.t_ns += self.dt_ns
        self.steps += 1
        self._bases = {times[-1]: bases[-1]} if times[-1] == self.t_ns else {}
        self.deck.discard_before(self.t_ns)
        return StepRecord(self.t_ns, effort, source, saturated)

    def _checked(self, q, v):
        """The new state after the speed check (SimulationStopped) and the position limits."""
        # Plain floats: cheaper than numpy for a handful of joints; NaN and inf fail one of
        # the comparisons, so the usual case is these three.
        positions = q.tolist()
        lower, upper = self._position_limits
        if (
            all(map(le, map(abs, v.tolist()), self._speed_limits))
            and all(map(le, lower, positions))
            and all(map(le, positions, upper))
        ):
            return q, v
        self._check(q, v)
        return self._stop_at_limits(q, v)

    def _check(self, q, v):
        t = (self.t_ns + self.dt_ns) * 1e-9
        if not (np.isfinite(q).all() and np.isfinite(v).all()):
            raise SimulationStopped(
                f"non-finite joint state at t = {t:.6f} s (q = {q.tolist()}, v = {v.tolist()}); stopped"
            )
        over = np.abs(v) > self.arm.velocity_limits
        if not over.any():
            return  # finite and within the speed limits: a position limit was reached
        i = int(np.argmax(over))
        raise SimulationStopped(
            f"joint {self.arm.joint_names[i]!r} speed {abs(v[i]):.4g} above its limit "
            f"{self.arm.velocity_limits[i]:.4g} at t = {t:.6f} s; stopped"
        )

    def _stop_at_limits(self, q, v):
        low, high = q < self.arm.lower_limits, q > self.arm.upper_limits
        self.limit_stops += 1
        q = np.clip(q, self.arm.lower_limits, self.arm.upper_limits)
        v = np.where(low, np.maximum(v, 0.0), np.where(high, np.minimum(v, 0.0), v))
        return q, v

    def tip_poses(self):
        """((position, rotation) in `deck`, (position, rotation) in `world`) of the tip at the
        current state (the world one needs the deck sample); computed once per state."""
        key = (self.t_ns, self._resets)  # the state changes only by a step (t_ns) or a reset
        if self._tip_poses[0] != key:
            relative, relative_rotation = self.arm.dynamics.tip_in_deck(self.q)
            base = self._base(self.t_ns)
            rotation = base.rotation
            self._tip_poses = (
                key,
                (
                    (relative, relative_rotation),
                    (base.configuration[:3] + rotation @ relative, rotation @ relative_rotation),
                ),
            )
        return self._tip_poses[1]

    def current_base(self):
        """BaseMotion of the deck at the current time."""
        return self._base(self.t_ns)

    def reset(self):
        """Initial joint state again, watchdog cleared, the delay line emptied (its commands
        answered states before the reset); time and the commands held go on."""
        self.q = self.initial_positions.copy()
        self.v = self.initial_velocities.copy()
        self.effort = np.zeros(self.arm.dof)
        if self.hydraulics is not None:
            self.hydraulics.state = list(self._initial_hydraulics)
        self.watchdog_active = False
        self._in_flight.clear()
        self._resets += 1
        self._event("info", f"reset to the initial joint state at t = {self.t_ns * 1e-9:.6f} s")
