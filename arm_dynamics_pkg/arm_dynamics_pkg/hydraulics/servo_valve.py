"""Four-edge servo valve: second-order spool from the current, orifice flow per metering edge.

More in docs/hydraulics.md (servo valve).
"""

import math
from dataclasses import dataclass, field


def signed_root(dp, transition):
    """sign(dp) sqrt(|dp|), linear (laminar) below `transition` Pa so the slope stays finite at 0."""
    if dp >= transition:
        return math.sqrt(dp)
    if dp <= -transition:
        return -math.sqrt(-dp)
    return dp / math.sqrt(transition)


@dataclass(frozen=True)
class ServoValve:
    """A zero-lap 4/3 servo valve.

    Spool opening x in [-1, 1] (1: fully open P->A and B->T at rated current);
    x'' = w^2 (u - x) - 2 zeta w x', u = current / rated_current clipped to [-1, 1] (current
    saturation); the metering opening is x clipped to [-1, 1] (spool stop).
    Per edge Q = K x sqrt(dp) with K = rated_flow / sqrt(rated_drop / 2) (the rated drop is
    over both edges, Q = C_d w x_v sqrt(2 dp / rho), so K lumps C_d w x_v,max sqrt(2 / rho)),
    plus a laminar centre leakage G dp on each edge.
    """

    rated_flow: float  # m^3/s at rated current and rated drop
    rated_current: float  # mA
    rated_drop: float  # Pa, over both metering edges
    frequency: float  # Hz
    damping: float
    centre_leakage: float  # m^3/s/Pa on each edge
    transition: float  # Pa, laminar below
    gain: float = field(init=False)  # K of Q = K x sqrt(dp), m^3/s/sqrt(Pa)
    omega: float = field(init=False)  # rad/s

    def __post_init__(self):
        object.__setattr__(self, "gain", self.rated_flow / math.sqrt(0.5 * self.rated_drop))
        object.__setattr__(self, "omega", 2.0 * math.pi * self.frequency)

    def spool_acceleration(self, x, rate, current):
        """x'' of the spool for the commanded current (mA)."""
        u = current / self.rated_current
        u = 1.0 if u > 1.0 else (-1.0 if u < -1.0 else u)
        w = self.omega
        return w * w * (u - x) - 2.0 * self.damping * w * rate

    def flows(self, x, p_s, p_t, p_a, p_b):
        """(Q_PA, Q_AT, Q_PB, Q_BT), m^3/s, each positive in the named direction."""
        x = 1.0 if x > 1.0 else (-1.0 if x < -1.0 else x)
        k, g, d = self.gain, self.centre_leakage, self.transition
        a_open, b_open = (k * x, 0.0) if x > 0.0 else (0.0, -k * x)
        return (
            a_open * signed_root(p_s - p_a, d) + g * (p_s - p_a),
            b_open * signed_root(p_a - p_t, d) + g * (p_a - p_t),
            b_open * signed_root(p_s - p_b, d) + g * (p_s - p_b),
            a_open * signed_root(p_b - p_t, d) + g * (p_b - p_t),
        )
