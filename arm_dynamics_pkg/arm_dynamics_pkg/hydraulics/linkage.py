"""Cylinder length as a function of the joint angle, and its moment arm dL/dq.

More in docs/hydraulics.md (linkage geometry).
"""

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class PinnedLinkage:
    """A cylinder pinned at distance `base_radius` from the joint axis on the parent link
    and `rod_radius` on the child; the angle between the two radii is q + `angle_offset`.

    L^2 = a^2 + b^2 - 2 a b cos(q + phi) (law of cosines), dL/dq = a b sin(q + phi) / L.
    """

    base_radius: float
    rod_radius: float
    angle_offset: float

    def length(self, q):
        a, b = self.base_radius, self.rod_radius
        return math.sqrt(a * a + b * b - 2.0 * a * b * math.cos(q + self.angle_offset))

    def moment_arm(self, q):
        """dL/dq, m/rad: the torque is F dL/dq (virtual work)."""
        a, b = self.base_radius, self.rod_radius
        return a * b * math.sin(q + self.angle_offset) / self.length(q)

    def length_and_arm(self, q):
        a, b = self.base_radius, self.rod_radius
        theta = q + self.angle_offset
        length = math.sqrt(a * a + b * b - 2.0 * a * b * math.cos(theta))
        return length, a * b * math.sin(theta) / length


@dataclass(frozen=True)
class RackLinkage:
    """A rack-and-pinion rotary actuator (pitch radius r): L = `centre_length` + r q."""

    pitch_radius: float
    centre_length: float

    def length(self, q):
        return self.centre_length + self.pitch_radius * q

    def moment_arm(self, q):
        return self.pitch_radius

    def length_and_arm(self, q):
        return self.centre_length + self.pitch_radius * q, self.pitch_radius
