"""pd: the paper's "linear position control" about the setpoint (Section IV, Figs. 6–9).

τ = G(q*) + K_p e + K_d ė + K_i ∫e,  e = q* − q,  ė = q̇* − v, with the gains of
pd_design at q* (≥ 60° phase and ≥ 10 dB gain margin by default, the paper's). Linear:
gravity is fed forward at the setpoint, not at the measured state. On start the
integral is cleared.
"""
import numpy as np

from controllers_pkg.control_law import ControlLaw
from controllers_pkg.setpoint_linearisation import SetpointLinearisation


class PositionHoldLaw(ControlLaw):
    name = "pd"

    def __init__(self, arm, params):
        super().__init__(arm, params)
        self.linearisation = SetpointLinearisation(arm, params)
        self._integral = np.zeros(self.joint_count)

    def _target_changed(self, target):
        self.linearisation.design_for(target)

    def _reset(self, t, q, v):
        self._integral[:] = 0.0

    def _position_command(self, t, q, v):
        """The PD(+I) torque and the error e it acted on."""
        gains = self.linearisation.gains
        error = self.target - q
        if self._last_time is not None:
            self._integral += error * (t - self._last_time)
        torque = (self.linearisation.gravity + gains.stiffness @ error
                  + gains.damping @ (self.target_velocity - v) + gains.integral @ self._integral)
        return torque, error

    def _command(self, t, q, v, ship):
        return self._position_command(t, q, v)[0]
