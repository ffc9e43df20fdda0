"""pd: the paper's "linear position control" about the setpoint (Section IV, Figs. 6–9).

τ = G(q*) + K_p e + K_d ė + K_i ∫e,  e = q* − q,  ė = q̇* − v, with the gains of
pd_design at q* (≥ 60° phase and ≥ 10 dB gain margin by default, the paper's). Linear:
gravity is fed forward at the setpoint, not at the measured state. On start the
integral is cleared.

Computed on plain floats, each joint's torque one dot product of its gain row
[K_p K_d K_i] with [e ė ∫e] (numpy's per-call cost would dominate 3-vectors).
"""

from operator import mul, sub

from controllers_pkg.laws.base import ControlLaw
from controllers_pkg.setpoint_linearisation import SetpointLinearisation


class PdLaw(ControlLaw):
    name = "pd"

    def __init__(self, arm, params):
        super().__init__(arm, params)
        self.linearisation = SetpointLinearisation(arm, params)
        self._integrating = params["integral_time"] > 0.0  # else K_i = 0: ∫e is left out
        self._integral = [0.0] * self.joint_count
        self._gain_rows = self._gravity = None

    def _target_changed(self, target):
        """Take the design at `target`; True when the gains were redesigned."""
        redesigned = self.linearisation.design_for(target)
        if redesigned:
            gains = self.linearisation.gains
            blocks = (gains.stiffness, gains.damping) + ((gains.integral,) if self._integrating else ())
            self._gain_rows = [
                sum((block[i].tolist() for block in blocks), []) for i in range(self.joint_count)
            ]
        self._gravity = self.linearisation.gravity.tolist()
        return redesigned

    def _reset(self, t, q, v):
        self._integral = [0.0] * self.joint_count

    def _position_command(self, t, q, v):
        """The PD(+I) torque and the error e it acted on (lists of floats)."""
        error = list(map(sub, self._target_floats, q))
        state = error + list(map(sub, self._target_velocity_floats, v))
        if self._integrating:
            if self._last_time is not None:
                step = t - self._last_time
                self._integral = [i + e * step for i, e in zip(self._integral, error)]
            state += self._integral
        return [g + sum(map(mul, row, state)) for g, row in zip(self._gravity, self._gain_rows)], error

    def _command(self, t, q, v, ship):
        return self._position_command(t, q, v)[0]
