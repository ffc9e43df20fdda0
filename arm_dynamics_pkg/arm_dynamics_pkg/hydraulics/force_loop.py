"""The per-actuator force (pressure-difference) loop: a torque command to a valve current.

More in docs/hydraulics.md (force loop).
"""

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ForceLoop:
    """i = K_f (F_cmd - (p_A A_A - p_B A_B)) + k_v i_rated A y' / Q_rated, clipped to the
    rated current (the amplifier's limit); F_cmd = tau_cmd / (dL/dq). Runs continuously
    (an analogue servo amplifier) inside the integration, the torque command held over
    the step."""

    gain: float  # mA/N
    velocity_feedforward: float  # fraction of the flow-matching current
    rated_current: float  # mA
    flow_per_current_a: float  # m^3/s per mA with the rod extending (A_A y' into A)
    flow_per_current_b: float  # the same retracting (A_B y' into B)

    def current(self, force_command, hydraulic_force, area_a, area_b, rate):
        feed = (
            area_a * rate / self.flow_per_current_a
            if rate >= 0.0
            else area_b * rate / self.flow_per_current_b
        )
        i = self.gain * (force_command - hydraulic_force) + self.velocity_feedforward * feed
        limit = self.rated_current
        return limit if i > limit else (-limit if i < -limit else i)


def bandwidth_gain(bandwidth_hz, bulk_modulus, flow_gain, area_a, area_b, volume_a, volume_b, rated_current):
    """K_f (mA/N) that closes the force loop at `bandwidth_hz` on a blocked piston: there
    dF/dt = beta Q_x (A_A / V_A + A_B / V_B) i / i_rated, an integrator, so a proportional
    gain gives a first-order loop of bandwidth K_f times that slope (valve taken as fast)."""
    slope = bulk_modulus * flow_gain * (area_a / volume_a + area_b / volume_b) / rated_current
    return 2.0 * math.pi * bandwidth_hz / slope
