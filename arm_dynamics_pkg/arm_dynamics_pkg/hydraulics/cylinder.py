"""Asymmetric double-acting cylinder: chamber volumes, pressure rates, friction, end stops.

More in docs/hydraulics.md (cylinder, cavitation).
"""

import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Cylinder:
    """Piston position y in [0, stroke] from the cap end (y grows as the rod extends).

    Chamber A (cap side, area A_A = pi bore^2 / 4) and B (rod side, A_B = A_A - pi rod^2 / 4),
    volumes V_A = V_A0 + A_A y, V_B = V_B0 + A_B (stroke - y) (y clipped to the stroke).
    Pressures are absolute.
    """

    bore: float
    rod: float
    stroke: float
    dead_volume_a: float
    dead_volume_b: float
    bulk_modulus: float
    internal_leakage: float  # m^3/s/Pa, A -> B across the piston
    external_leakage: float  # m^3/s/Pa, each chamber -> tank (drain)
    viscous_friction: float  # N s/m
    coulomb_friction: float  # N
    coulomb_velocity: float  # m/s, tanh scale
    stop_stiffness: float  # N/m
    stop_damping: float  # N s/m
    cavitation_pressure: float  # Pa absolute
    air_release_pressure: float  # Pa, scale of the effective bulk modulus' fall near cavitation
    area_a: float = field(init=False)  # m^2
    area_b: float = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "area_a", 0.25 * math.pi * self.bore**2)
        object.__setattr__(self, "area_b", 0.25 * math.pi * (self.bore**2 - self.rod**2))

    def volumes(self, y):
        y = 0.0 if y < 0.0 else (self.stroke if y > self.stroke else y)
        return self.dead_volume_a + self.area_a * y, self.dead_volume_b + self.area_b * (self.stroke - y)

    def effective_bulk_modulus(self, p):
        """beta (1 - exp(-(p - p_cav) / p_air)): gas comes out of solution as the pressure
        nears cavitation, so the fluid softens and the pressure cannot cross p_cav."""
        return self.bulk_modulus * -math.expm1(-(p - self.cavitation_pressure) / self.air_release_pressure)

    def bulk_modulus_slope(self, p):
        """d beta_e / dp: beta / p_air at cavitation, beta e^-20 / p_air above 21 bar."""
        return (
            self.bulk_modulus
            / self.air_release_pressure
            * math.exp(-(p - self.cavitation_pressure) / self.air_release_pressure)
        )

    def leakages(self, p_a, p_b, p_t):
        """(internal A->B, external A->tank, external B->tank), m^3/s."""
        return (
            self.internal_leakage * (p_a - p_b),
            self.external_leakage * (p_a - p_t),
            self.external_leakage * (p_b - p_t),
        )

    def pressure_rates(self, y, rate, p_a, p_b, p_t, q_a, q_b):
        """(p_A', p_B') for the valve's net inflows q_a, q_b: p' = beta / V (Q - V' - leakage)."""
        v_a, v_b = self.volumes(y)
        internal, out_a, out_b = self.leakages(p_a, p_b, p_t)
        return (
            self.effective_bulk_modulus(p_a) / v_a * (q_a - self.area_a * rate - internal - out_a),
            self.effective_bulk_modulus(p_b) / v_b * (q_b + self.area_b * rate + internal - out_b),
        )

    def hydraulic_force(self, p_a, p_b):
        return p_a * self.area_a - p_b * self.area_b

    def friction(self, rate):
        return self.viscous_friction * rate + self.coulomb_friction * math.tanh(rate / self.coulomb_velocity)

    def stop_force(self, y, rate):
        """Spring-damper of the end stops, pushing back into the stroke (0 inside it)."""
        if y < 0.0:
            return -self.stop_stiffness * y - self.stop_damping * rate
        if y > self.stroke:
            return -self.stop_stiffness * (y - self.stroke) - self.stop_damping * rate
        return 0.0
