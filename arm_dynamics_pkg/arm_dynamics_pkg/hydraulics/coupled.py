"""The arm and its hydraulic actuators integrated as one system by RK4, sub-stepped.

State: joint positions q and rates v of the arm, and per hydraulic joint (spool, spool
rate, p_A, p_B). Every sub-step is a classical RK4 step of the whole coupled system (the
hydraulic spring and the arm's inertia form an oscillator: the arm is not frozen while
the pressures move); the deck motion enters each stage at its own time. The number of
sub-steps is measured: more in docs/hydraulics.md (stiffness and sub-steps).
"""

import math

import numpy as np
from shipsim_common.errors import ConfigurationError

from arm_dynamics_pkg.compiled_rk4 import compiled_rk4
from arm_dynamics_pkg.hydraulics.linkage import RackLinkage

# Fraction of the largest stable RK4 step actually used: the linearization holds at one
# state, and the stiffness changes with chamber volumes and spool opening along a run.
SAFETY = 0.7
MAX_SUBSTEPS = 1000
DECAY_LIMIT = 2.785  # RK4 on the negative real axis (integrators.DECAY_STABILITY_LIMIT)

# The numbers of one actuator the compiled step takes (src/hydraulic_actuator.hpp, enum
# Field): (name, how to read it from a HydraulicActuator).
COMPILED_FIELDS = (
    ("joint", lambda a, i: float(i)),
    ("rack", lambda a, i: 1.0 if isinstance(a.linkage, RackLinkage) else 0.0),
    ("base_radius", lambda a, i: getattr(a.linkage, "base_radius", 0.0)),
    ("rod_radius", lambda a, i: getattr(a.linkage, "rod_radius", 0.0)),
    ("angle_offset", lambda a, i: getattr(a.linkage, "angle_offset", 0.0)),
    ("pitch_radius", lambda a, i: getattr(a.linkage, "pitch_radius", 0.0)),
    ("centre_length", lambda a, i: getattr(a.linkage, "centre_length", 0.0)),
    ("retracted_length", lambda a, i: a.retracted_length),
    ("supply", lambda a, i: a.supply),
    ("tank", lambda a, i: a.tank),
    ("valve_gain", lambda a, i: a.valve.gain),
    ("centre_leakage", lambda a, i: a.valve.centre_leakage),
    ("transition", lambda a, i: a.valve.transition),
    ("rated_current", lambda a, i: a.valve.rated_current),
    ("omega", lambda a, i: a.valve.omega),
    ("damping", lambda a, i: a.valve.damping),
    ("area_a", lambda a, i: a.area_a),
    ("area_b", lambda a, i: a.area_b),
    ("stroke", lambda a, i: a.cylinder.stroke),
    ("dead_volume_a", lambda a, i: a.cylinder.dead_volume_a),
    ("dead_volume_b", lambda a, i: a.cylinder.dead_volume_b),
    ("bulk_modulus", lambda a, i: a.cylinder.bulk_modulus),
    ("internal_leakage", lambda a, i: a.cylinder.internal_leakage),
    ("external_leakage", lambda a, i: a.cylinder.external_leakage),
    ("viscous_friction", lambda a, i: a.cylinder.viscous_friction),
    ("coulomb_friction", lambda a, i: a.cylinder.coulomb_friction),
    ("coulomb_velocity", lambda a, i: a.cylinder.coulomb_velocity),
    ("stop_stiffness", lambda a, i: a.cylinder.stop_stiffness),
    ("stop_damping", lambda a, i: a.cylinder.stop_damping),
    ("cavitation_pressure", lambda a, i: a.cylinder.cavitation_pressure),
    ("air_release_pressure", lambda a, i: a.cylinder.air_release_pressure),
    ("loop_gain", lambda a, i: a.loop.gain),
    ("velocity_feedforward", lambda a, i: a.loop.velocity_feedforward),
    ("loop_rated_current", lambda a, i: a.loop.rated_current),
    ("flow_per_current_a", lambda a, i: a.loop.flow_per_current_a),
    ("flow_per_current_b", lambda a, i: a.loop.flow_per_current_b),
)


def compiled_fields(actuator, joint):
    """The numbers of `actuator` (on joint index `joint`) in the compiled step's order."""
    return [float(read(actuator, joint)) for _, read in COMPILED_FIELDS]


def rk4_amplification(z):
    """|R(z)| of classical RK4 for the test equation y' = lambda y, z = h lambda."""
    return abs(1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0))))


def largest_stable_step(eigenvalues):
    """The largest h with |R(h lambda)| <= 1 for every eigenvalue (a growing physical mode,
    Re > 0, is held to its oscillation, its imaginary part)."""
    best = math.inf
    for lam in eigenvalues:
        lam = complex(lam)
        if lam.real > 0.0:
            lam = complex(0.0, lam.imag)
        size = abs(lam)
        if size == 0.0:
            continue
        low, high = 0.0, None
        for k in range(1, 401):  # RK4's region lies within |z| < 3
            h = k * 0.01 / size
            if rk4_amplification(h * lam) > 1.0 + 1e-12:
                high = h
                break
            low = h
        if high is None:
            continue  # a neutral mode RK4 keeps (on the imaginary axis up to 2.83)
        for _ in range(60):
            mid = 0.5 * (low + high)
            if rk4_amplification(mid * lam) > 1.0 + 1e-12:
                high = mid
            else:
                low = mid
        best = min(best, low)
    return best


def allowed_substeps(dt_ns, least):
    """The least n >= `least` whose RK4 stages (every dt / 2n) fall on the integer-ns grid."""
    n = max(1, least)
    while dt_ns % (2 * n):
        n += 1
    return n


class HydraulicArm:
    """The coupled arm + actuators. `actuators`: {joint index: HydraulicActuator}."""

    def __init__(self, arm, actuators, dt_ns, substeps=0):
        self.arm = arm
        self.dof = arm.dof
        self.joints = sorted(actuators)
        self.actuators = [actuators[i] for i in self.joints]
        self.dt_ns = dt_ns
        self.requested_substeps = substeps
        self.state = []
        for actuator in self.actuators:
            self.state += [0.0, 0.0, *actuator.equilibrium_pressures()]
        self._command = ([0.0] * self.dof, None)  # the command of the latest step
        self.cavitation_clamps = 0
        self.substeps = None  # measured at the first step (it needs the deck's attitude)
        self.measured_step = None
        self.ledger = None  # set to a list of zeros to integrate the flow and energy ledger
        self._compiled = None  # (stepper or None, why not), made on the first step
        self.hold_warnings = []  # the joints `hold` could not hold within the supply

    # The right-hand side ---------------------------------------------------------------
    def rates(self, q, v, h, torque_command, currents, base, wrench):
        """(q'' list, hydraulic state rates list, joint torques list, valve currents)."""
        tau = list(torque_command)
        dh = []
        used = []
        for k, (i, actuator) in enumerate(zip(self.joints, self.actuators)):
            torque, dx, ddx, dpa, dpb, current = actuator.rates(
                q[i], v[i], h[4 * k : 4 * k + 4], tau[i], None if currents is None else currents[k]
            )
            tau[i] = torque
            dh += (dx, ddx, dpa, dpb)
            used.append(current)
        arm = self.arm
        if wrench is None and not arm.friction.active:  # what Arm.joint_accelerations reduces to
            acceleration = arm.dynamics.joint_accelerations(q, v, np.array(tau), base)
        else:
            acceleration = arm.joint_accelerations(np.array(q), np.array(v), np.array(tau), base, wrench)
        return acceleration.tolist(), dh, tau, used

    def _ledger_rates(self, q, v, h):
        out = []
        for k, (i, actuator) in enumerate(zip(self.joints, self.actuators)):
            out += actuator.power_ledger(q[i], v[i], h[4 * k : 4 * k + 4])
        return out

    # Stiffness -------------------------------------------------------------------------
    def linearized_step(self, q, v, torque_command, base):
        """The largest stable RK4 step of the coupled system linearized (central
        differences) at (q, v) and the present hydraulic state, torque command held."""
        y0 = list(q) + list(v) + list(self.state)
        n = self.dof

        def f(y):
            a, dh, _, _ = self.rates(y[:n], y[n : 2 * n], y[2 * n :], torque_command, None, base, None)
            return np.array(list(y[n : 2 * n]) + a + dh)

        jacobian = np.empty((len(y0), len(y0)))
        for j, value in enumerate(y0):
            eps = 1e-6 * max(1.0, abs(value))
            up, down = list(y0), list(y0)
            up[j] += eps
            down[j] -= eps
            jacobian[:, j] = (f(up) - f(down)) / (2.0 * eps)
        return largest_stable_step(np.linalg.eigvals(jacobian))

    def pressure_step(self, q, v):
        """The largest stable step of the chambers' own pressure decay at this state: the
        diagonal of the Jacobian of p' = beta_e(p) / V (Q - V' - leakage), both of its terms,
        beta_e / V dQ/dp (grows as the spool opens onto a small drop or a volume shrinks) and
        beta_e'(p) / V (Q - V' - leakage) (near cavitation, a chamber emptying faster than it
        is fed: beta_e' is beta / p_air there)."""
        best = math.inf
        for k, (i, actuator) in enumerate(zip(self.joints, self.actuators)):
            x, _, p_a, p_b = self.state[4 * k : 4 * k + 4]
            x = min(max(x, -1.0), 1.0)
            valve, cylinder = actuator.valve, actuator.cylinder
            y, yd = actuator.piston(q[i], v[i])[:2]
            v_a, v_b = cylinder.volumes(y)
            leak = 2.0 * valve.centre_leakage + cylinder.internal_leakage + cylinder.external_leakage
            open_a, open_b = (valve.gain * x, 0.0) if x > 0.0 else (0.0, -valve.gain * x)

            def slope(dp):
                return (
                    0.5 / math.sqrt(abs(dp))
                    if abs(dp) >= valve.transition
                    else 1.0 / math.sqrt(valve.transition)
                )

            q_pa, q_at, q_pb, q_bt = valve.flows(x, actuator.supply, actuator.tank, p_a, p_b)
            internal, out_a, out_b = cylinder.leakages(p_a, p_b, actuator.tank)
            net_a = q_pa - q_at - cylinder.area_a * yd - internal - out_a
            net_b = q_pb - q_bt + cylinder.area_b * yd + internal - out_b
            rate_a = (
                cylinder.effective_bulk_modulus(p_a)
                / v_a
                * (open_a * slope(actuator.supply - p_a) + open_b * slope(p_a - actuator.tank) + leak)
            ) + abs(cylinder.bulk_modulus_slope(p_a) * net_a / v_a)
            rate_b = (
                cylinder.effective_bulk_modulus(p_b)
                / v_b
                * (open_b * slope(actuator.supply - p_b) + open_a * slope(p_b - actuator.tank) + leak)
            ) + abs(cylinder.bulk_modulus_slope(p_b) * net_b / v_b)
            worst = max(rate_a, rate_b)
            if worst > 0.0:
                best = min(best, DECAY_LIMIT / worst)
        return best

    def measure(self, q, v, torque_command, base):
        """Sub-steps per step: the request, or the least stable count; ConfigurationError when
        the request is below it or it is beyond MAX_SUBSTEPS."""
        dt = self.dt_ns * 1e-9
        self.measured_step = min(self.linearized_step(q, v, torque_command, base), self.pressure_step(q, v))
        least = allowed_substeps(self.dt_ns, math.ceil(dt / (SAFETY * self.measured_step)))
        if self.requested_substeps:
            if self.requested_substeps < least:
                raise ConfigurationError(
                    f"parameter 'hydraulic_substeps': {self.requested_substeps} sub-steps of dt = {dt:g} s "
                    f"are {dt / self.requested_substeps:.3g} s, above the largest stable RK4 step "
                    f"{self.measured_step:.3g} s of the arm with its hydraulics (x {SAFETY}); use at least "
                    f"{least} (a step of {dt / least:.3g} s), or 0 for automatic"
                )
            least = allowed_substeps(self.dt_ns, self.requested_substeps)
        elif least > MAX_SUBSTEPS:
            raise ConfigurationError(
                f"parameter 'dt': the hydraulics need RK4 steps of at most {SAFETY * self.measured_step:.3g} s, "
                f"more than {MAX_SUBSTEPS} per dt = {dt:g} s"
            )
        self.substeps = least
        return least

    def check_compiled(self, q, torque_command, base):
        """One step from the start on both paths, the arm moving and the command off
        balance: a compiled step built from other sources, or reading a field out of order,
        would run other physics. Then the Python path serves and the note says why."""
        stepper = self.compiled()
        if stepper is None or self.arm.friction.active:
            return  # with joint friction every step runs in Python
        v = [0.05 * (k + 1) for k in range(self.dof)]
        command = [1.1 * t + 50.0 for t in torque_command]
        n, still = self.substeps, lambda t_ns: base
        saved = (list(self.state), self.cavitation_clamps, self._command)
        ledger, self.ledger = self.ledger, None
        python_bound = self.pressure_step(q, v)
        python = self._python_step(n, q, v, command, None, still, 0, None)
        python = np.concatenate([[python_bound], *python, self.state, [self.cavitation_clamps]])
        self.state, self.cavitation_clamps, self._command = list(saved[0]), saved[1], saved[2]
        compiled_bound = stepper.pressure_step(
            np.asarray(q, float), np.asarray(v, float), np.asarray(self.state)
        )
        compiled = self._compiled_step(stepper, n, q, v, command, None, still, 0)
        compiled = np.concatenate([[compiled_bound], *compiled, self.state, [self.cavitation_clamps]])
        self.state, self.cavitation_clamps, self._command = saved
        self.ledger = ledger
        # Equal to the bit where built as the project builds it; 1e-9 leaves room for
        # another compiler's rounding, and a wrong field is off by far more.
        if not np.all(np.abs(python - compiled) <= 1e-9 * np.abs(python) + 1e-300):
            self._compiled = (
                None,
                "the compiled hydraulic step disagrees with the Python path (built from other sources? rebuild it)",
            )

    def hold(self, q, torques):
        """Chamber pressures that give the joint `torques` at q (p_B at its centred equilibrium),
        `torques` then the command the readings assume before the first step. `hold_warnings`
        gets a line for each joint whose hold needs more than the supply pressure (clipped
        to it: that joint cannot hold the load and moves from the first step)."""
        self._command = ([float(t) for t in torques], None)
        short = []
        for k, (i, actuator) in enumerate(zip(self.joints, self.actuators)):
            _, p_b = actuator.equilibrium_pressures()
            force = torques[i] / actuator.linkage.moment_arm(q[i])
            p_a = (force + p_b * actuator.area_b) / actuator.area_a
            floor = actuator.cylinder.cavitation_pressure
            if p_a < actuator.tank:
                p_a = actuator.tank
                p_b = max((p_a * actuator.area_a - force) / actuator.area_b, floor)
            needed = max(p_a, p_b)
            if needed > actuator.supply:
                chamber = "A" if p_a >= p_b else "B"
                short.append(
                    f"joint {actuator.joint!r} cannot hold its initial load: it needs {needed * 1e-5:.1f} bar in "
                    f"chamber {chamber}, above the supply's {actuator.supply * 1e-5:.1f} bar, and moves from the "
                    "first step (raise hydraulic_supply_pressure or lighten the load)"
                )
            self.state[4 * k + 2 : 4 * k + 4] = [
                float(min(p_a, actuator.supply)),
                float(min(p_b, actuator.supply)),
            ]
        self.hold_warnings = short

    # Stepping ----------------------------------------------------------------------------
    def compiled(self):
        """The compiled arm's stepper with these actuators loaded, or None (the arm's compiled
        RK4 step is not available: `compiled_note` says why)."""
        if self._compiled is None:
            dynamics = self.arm.dynamics
            shared = dynamics.compiled_rk4()  # None where not built, switched off or disagreeing
            if shared is None:
                self._compiled = (None, dynamics.compiled_rk4_note())
            elif not hasattr(shared, "hydraulic_step"):
                self._compiled = (None, "the compiled step was built without hydraulics (rebuild it)")
            else:
                # A stepper of its own: its actuators are this arm's, whoever else shares the arm.
                stepper, why = compiled_rk4(dynamics.floating, dynamics.fixed)
                if stepper is not None:
                    stepper.set_hydraulics(
                        [compiled_fields(a, i) for i, a in zip(self.joints, self.actuators)]
                    )
                self._compiled = (stepper, why)
        return self._compiled[0]

    def compiled_note(self):
        """Why `compiled()` is None ('' when it is not)."""
        self.compiled()
        return self._compiled[1] or ""

    def step(self, q, v, torque_command, currents, base_at, t_ns, wrench=None):
        """(q, v, the joint torques averaged over the step) after dt, the hydraulic state
        advanced with them; `base_at(t_ns)` gives the deck motion at any stage time.
        Compiled where built, except with the ledger, a tip wrench or joint friction."""
        # Near cavitation the chambers stiffen by orders of magnitude for a few steps; past
        # MAX_SUBSTEPS the clamp at p_cav (counted) bounds what a too-long sub-step can do.
        stepper = None
        if self.ledger is None and wrench is None and not self.arm.friction.active:
            stepper = self.compiled()
        if stepper is not None:
            q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)  # once, for both calls
            stable = stepper.pressure_step(q, v, np.asarray(self.state, dtype=float))
        else:
            stable = self.pressure_step(q, v)
        least = min(math.ceil(self.dt_ns * 1e-9 / (SAFETY * stable)), MAX_SUBSTEPS)
        n = max(allowed_substeps(self.dt_ns, least), self.substeps)
        if stepper is not None:
            return self._compiled_step(stepper, n, q, v, torque_command, currents, base_at, t_ns)
        return self._python_step(n, q, v, torque_command, currents, base_at, t_ns, wrench)

    def _compiled_step(self, stepper, n, q, v, torque_command, currents, base_at, t_ns):
        h_ns = self.dt_ns // n
        half_ns = h_ns // 2
        motions = np.array([base_at(t_ns + m * half_ns).motion for m in range(2 * n + 1)])
        q, v, hyd, mean, clamps = stepper.hydraulic_step(
            np.asarray(q, dtype=float),
            np.asarray(v, dtype=float),
            np.asarray(self.state, dtype=float),
            np.asarray(torque_command, dtype=float),
            np.asarray(() if currents is None else currents, dtype=float),
            motions,
            h_ns * 1e-9,
        )
        self.state = hyd.tolist()
        self.cavitation_clamps += clamps
        self._command = (torque_command, currents)
        return q, v, mean

    def _python_step(self, n, q, v, torque_command, currents, base_at, t_ns, wrench):
        h_ns = self.dt_ns // n
        hs = h_ns * 1e-9
        half = 0.5 * hs
        sixth = hs / 6.0
        dof = self.dof
        q, v, hyd = list(q), list(v), list(self.state)
        mean = [0.0] * dof
        ledger = self.ledger
        for j in range(n):
            t0 = t_ns + j * h_ns
            b0, bh, b1 = base_at(t0), base_at(t0 + h_ns // 2), base_at(t0 + h_ns)
            a1, d1, t1, _ = self.rates(q, v, hyd, torque_command, currents, b0, wrench)
            q2 = [x + half * y for x, y in zip(q, v)]
            v2 = [x + half * y for x, y in zip(v, a1)]
            h2 = [x + half * y for x, y in zip(hyd, d1)]
            a2, d2, t2, _ = self.rates(q2, v2, h2, torque_command, currents, bh, wrench)
            q3 = [x + half * y for x, y in zip(q, v2)]
            v3 = [x + half * y for x, y in zip(v, a2)]
            h3 = [x + half * y for x, y in zip(hyd, d2)]
            a3, d3, t3, _ = self.rates(q3, v3, h3, torque_command, currents, bh, wrench)
            q4 = [x + hs * y for x, y in zip(q, v3)]
            v4 = [x + hs * y for x, y in zip(v, a3)]
            h4 = [x + hs * y for x, y in zip(hyd, d3)]
            a4, d4, t4, _ = self.rates(q4, v4, h4, torque_command, currents, b1, wrench)
            if ledger is not None:
                rates = [
                    self._ledger_rates(*s) for s in ((q, v, hyd), (q2, v2, h2), (q3, v3, h3), (q4, v4, h4))
                ]
                for m, (r1, r2, r3, r4) in enumerate(zip(*rates)):
                    ledger[m] += sixth * (r1 + 2.0 * (r2 + r3) + r4)
            q = [x + sixth * (k1 + 2.0 * (k2 + k3) + k4) for x, k1, k2, k3, k4 in zip(q, v, v2, v3, v4)]
            v = [x + sixth * (k1 + 2.0 * (k2 + k3) + k4) for x, k1, k2, k3, k4 in zip(v, a1, a2, a3, a4)]
            hyd = [x + sixth * (k1 + 2.0 * (k2 + k3) + k4) for x, k1, k2, k3, k4 in zip(hyd, d1, d2, d3, d4)]
            mean = [
                m + (k1 + 2.0 * (k2 + k3) + k4) / (6.0 * n) for m, k1, k2, k3, k4 in zip(mean, t1, t2, t3, t4)
            ]
            self._clamp(hyd)
        self.state = hyd
        self._command = (torque_command, currents)
        return np.array(q), np.array(v), np.array(mean)

    def _clamp(self, hyd):
        """No absolute pressure below cavitation: the softening fluid keeps the pressure
        above it in continuous time, and a step that overshoots is put back (counted)."""
        for k, actuator in enumerate(self.actuators):
            floor = actuator.cylinder.cavitation_pressure
            for m in (4 * k + 2, 4 * k + 3):
                if hyd[m] < floor:
                    hyd[m] = floor
                    self.cavitation_clamps += 1

    def readings(self, q, v):
        """Per hydraulic joint at (q, v) and the present hydraulic state, the latest step's
        command held: (joint, length, rate, force p_A A_A - p_B A_B, spool, spool rate,
        current, p_A, p_B)."""
        torque_command, currents = self._command
        stepper = self.compiled()  # the same bits as the loop below, cheaper
        if stepper is not None:
            rows = stepper.hydraulic_readings(
                np.asarray(q, dtype=float),
                np.asarray(v, dtype=float),
                np.asarray(self.state, dtype=float),
                np.asarray(torque_command, dtype=float),
                np.asarray(() if currents is None else currents, dtype=float),
            ).tolist()
            return [(actuator.joint, *row) for actuator, row in zip(self.actuators, rows)]
        out = []
        for k, (i, actuator) in enumerate(zip(self.joints, self.actuators)):
            state = self.state[4 * k : 4 * k + 4]
            current = actuator.rates(
                q[i], v[i], state, torque_command[i], None if currents is None else currents[k]
            )[5]
            _, rate, length, _ = actuator.piston(q[i], v[i])
            x, xd, p_a, p_b = state
            force = actuator.cylinder.hydraulic_force(p_a, p_b)
            out.append((actuator.joint, length, rate, force, x, xd, current, p_a, p_b))
        return out
