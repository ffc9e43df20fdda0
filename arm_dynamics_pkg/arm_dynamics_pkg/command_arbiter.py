"""Which controller's torque the simulator applies, and whether it may be trusted.

Every configured controller publishes its own command; the arbiter validates each one
(finite, known joint names, one effort per joint), keeps the newest valid command per
controller, and hands the step the active controller's command in force: the newest
valid one stamped at or before the step time and at most `timeout_ns` old. A rejected
command therefore leaves the previous valid one in force until that age runs out, when
the caller applies its watchdog policy. Switching goes only to a known controller that
is publishing (a valid command within the timeout of the current step).

A command stamped after the simulator's present time cannot answer a state it has
published (a controller stamping wall time, without use_sim_time, does that): it is
rejected, or its stamp, the newest, would keep every later command out.
"""

import math
from collections import Counter

import numpy as np


class CommandArbiter:
    """Validation, per-controller latest command, active-controller selection; pure."""

    def __init__(self, joint_names, controllers, active, timeout_ns):
        self.joint_names = list(joint_names)
        self._index = {name: i for i, name in enumerate(self.joint_names)}
        self.controllers = list(controllers)
        if active not in self.controllers:
            raise ValueError(f"active controller {active!r} is not one of {', '.join(self.controllers)}")
        self.active = active
        self.timeout_ns = int(timeout_ns)
        self._latest = {}  # controller -> (stamp_ns, effort)
        self._answered = {}  # controller -> newest stamp answered, valid or not
        self.rejected = Counter()  # reason -> count
        self.last_rejection = ""

    def offer(self, controller, stamp_ns, names, efforts, now_ns):
        """Take a command at sim time `now_ns`; return None when accepted, else the reason it was rejected."""
        try:
            efforts = np.array(efforts, dtype=float).ravel()  # a copy, kept: the caller may reuse its buffer
            in_order = not names or list(names) == self.joint_names  # the usual case: every joint, in order
            reason = self._problem(names, in_order, efforts)
        except (TypeError, ValueError):
            reason = f"non-numeric effort: {efforts!r}"
        answers = stamp_ns
        if stamp_ns > now_ns:
            reason = (
                f"stamp ahead of sim time: {stamp_ns} ns > {now_ns} ns (does the controller run with "
                "use_sim_time:=true?)"
            )
            answers = now_ns  # it answered, wrongly, the state at the present time
        if controller not in self.controllers:
            reason = f"controller {controller!r} is not configured"
        previous = self._answered.get(controller)
        if previous is None or answers > previous:
            self._answered[controller] = answers
        if reason is not None:
            self.rejected[reason.split(":")[0]] += 1
            self.last_rejection = f"{controller} @ {stamp_ns} ns: {reason}"
            return reason
        if not in_order:
            position = {name: i for i, name in enumerate(names)}
            efforts = efforts[[position[joint] for joint in self.joint_names]]
        latest = self._latest.get(controller)
        if (
            latest is None or stamp_ns > latest[0]
        ):  # a re-sent state's second answer does not replace the first
            self._latest[controller] = (stamp_ns, efforts)
        return None

    def _problem(self, names, in_order, efforts):
        n = len(self.joint_names)
        if names and in_order:
            if len(efforts) != n:
                return f"wrong length: {len(efforts)} efforts for {n} names"
        elif names:
            unknown = [name for name in names if name not in self._index]
            if unknown:
                return f"unknown joint names: {', '.join(map(str, unknown))} (joints: {', '.join(self.joint_names)})"
            if len(names) != n or len(set(names)) != n:
                return f"wrong length: names {list(names)}, needs each of {', '.join(self.joint_names)} once"
            if len(efforts) != n:
                return f"wrong length: {len(efforts)} efforts for {n} names"
        elif len(efforts) != n:
            return f"wrong length: {len(efforts)} efforts without names, needs {n} in joint order"
        if not all(map(math.isfinite, efforts.tolist())):  # floats: cheaper than np.isfinite on a few joints
            return f"non-finite effort: {efforts.tolist()}"
        return None

    def answered(self, t_ns, controller=None):
        """True when `controller` (default: the active one) has answered (validly or not) the state stamped `t_ns`."""
        return self._answered.get(self.active if controller is None else controller, -1) >= t_ns

    def command_for(self, t_ns):
        """The active controller's effort in force at `t_ns`, or None (watchdog)."""
        latest = self._latest.get(self.active)
        if latest is None or latest[0] > t_ns or t_ns - latest[0] > self.timeout_ns:
            return None
        return latest[1]

    def stamp_for(self, t_ns):
        """The stamp of the command `command_for(t_ns)` returns, or None."""
        latest = self._latest.get(self.active)
        if latest is None or latest[0] > t_ns or t_ns - latest[0] > self.timeout_ns:
            return None
        return latest[0]

    def publishing(self, controller, t_ns):
        """True when `controller` has a valid command no older than the timeout at `t_ns`."""
        latest = self._latest.get(controller)
        return latest is not None and t_ns - latest[0] <= self.timeout_ns

    def select(self, controller, t_ns):
        """Make `controller` active; return (accepted, message for the log and /diagnostics)."""
        if controller not in self.controllers:
            return False, (
                f"refused switch to {controller!r}: not a configured controller "
                f"({', '.join(self.controllers)}); {self.active!r} stays active"
            )
        if controller == self.active:
            return True, f"{controller!r} is already active"
        if not self.publishing(controller, t_ns):
            return False, (
                f"refused switch to {controller!r}: it has sent no valid command in the last "
                f"{self.timeout_ns * 1e-9:g} s; {self.active!r} stays active"
            )
        previous, self.active = self.active, controller
        return True, f"switched from {previous!r} to {controller!r} at t = {t_ns * 1e-9:.6f} s"
