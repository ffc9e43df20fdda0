"""Roll, pitch, yaw rates from the deck's angular velocity and acceleration in world.

omega = E(rpy) rpy' with E's columns Rz Ry e_x, Rz e_y, e_z (R = Rz Ry Rx, Eq. 7), and
omega' = E rpy'' + E' rpy'. E is inverted in closed form, regular while |pitch| < 90 deg
(a ship never pitches that far). The forward map is ship_motion_pkg.attitude's.
"""
import math


def rpy_rates(rpy, angular_velocity, angular_acceleration):
    """(rpy', rpy'') of the attitude `rpy` turning at omega, omega' (world), as tuples."""
    pitch, yaw = float(rpy[1]), float(rpy[2])
    cp, sp, cy, sy = math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)

    def solve(wx, wy, wz):
        roll_rate = (cy * wx + sy * wy) / cp
        return roll_rate, -sy * wx + cy * wy, wz + sp * roll_rate

    rates = solve(*(float(w) for w in angular_velocity))
    rd, pd, yd = rates
    e_dot_rates = ((-sy * cp * yd - cy * sp * pd) * rd - cy * yd * pd,
                   (cy * cp * yd - sy * sp * pd) * rd - sy * yd * pd,
                   -cp * pd * rd)
    accelerations = solve(*(float(w) - e for w, e in zip(angular_acceleration, e_dot_rates)))
    return rates, accelerations
