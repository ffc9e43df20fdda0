"""Rotations, in one place: roll–pitch–yaw attitudes, quaternions and their kinematics.

More in docs/design.md (shipsim_common.rotations).
"""

import math

import numpy as np


class Attitude:
    """The attitudes `rpy` (3, *S): roll, pitch, yaw [rad], each of shape S. `matrix` is
    R (3, 3, *S), matrix[i, j] the entry R_ij of every sample. Vectors are (3, ..., *S),
    one or more per sample, or (3,), one for all."""

    def __init__(self, rpy):
        self.rpy = np.asarray(rpy, dtype=float)
        # One cosine and one sine per angle, of its half: the quaternion needs those, and
        # the double-angle formulas give the whole angle's to within an ulp of 1.
        half = 0.5 * self.rpy
        self._half_cos, self._half_sin = np.cos(half), np.sin(half)
        c, s = self._half_cos, self._half_sin
        self._cos, self._sin = (c - s) * (c + s), 2.0 * s * c
        (cr, cp, cy), (sr, sp, sy) = self._cos, self._sin
        cy_sp, sy_sp = cy * sp, sy * sp
        self._yawed_sin_pitch = cy_sp, sy_sp  # R and dω/dt share them
        self.matrix = np.array(
            [
                [cy * cp, cy_sp * sr - sy * cr, cy_sp * cr + sy * sr],
                [sy * cp, sy_sp * sr + cy * cr, sy_sp * cr - cy * sr],
                [-sp, cp * sr, cp * cr],
            ]
        )

    def to_world(self, vectors):
        """R·v: world components of vectors given in `deck` axes."""
        columns = self._broadcast(vectors).swapaxes(0, 1)
        return columns[0] * vectors[0] + columns[1] * vectors[1] + columns[2] * vectors[2]

    def to_deck(self, vectors):
        """Rᵀ·v: `deck` components of vectors given in `world`."""
        rows = self._broadcast(vectors)
        return rows[0] * vectors[0] + rows[1] * vectors[1] + rows[2] * vectors[2]

    def _broadcast(self, vectors):
        """`matrix` with axes inserted after the two of R to line up with vectors (3, ..., *S)."""
        extra = np.ndim(vectors) - self.rpy.ndim
        return self.matrix.reshape((3, 3) + (1,) * extra + self.rpy.shape[1:]) if extra > 0 else self.matrix

    def angular_velocity(self, rpy_rate):
        """ω in `world` [rad/s] (3, *S) of the rpy rates (3, *S)."""
        r, (dr, dp, dy), cy, sy = self.matrix, rpy_rate, self._cos[2], self._sin[2]
        # R e_x = Rz Ry e_x is the first column of R; Rz e_y = (−sin ψ, cos ψ, 0).
        return np.array([dr * r[0, 0] - dp * sy, dr * r[1, 0] + dp * cy, dy + dr * r[2, 0]])

    def angular_acceleration(self, rpy_rate, rpy_acceleration):
        """dω/dt in `world` [rad/s²] (3, *S), the exact derivative of `angular_velocity`."""
        r, (dr, dp, dy), (ar, ap, ay) = self.matrix, rpy_rate, rpy_acceleration
        (_, cp, cy), sy, (cy_sp, sy_sp) = self._cos, self._sin[2], self._yawed_sin_pitch
        dp_dy = dp * dy
        return np.array(
            [
                ar * r[0, 0] - ap * sy - dr * (dy * r[1, 0] + dp * cy_sp) - dp_dy * cy,
                ar * r[1, 0] + ap * cy + dr * (dy * r[0, 0] - dp * sy_sp) - dp_dy * sy,
                ay + ar * r[2, 0] - dr * dp * cp,
            ]
        )

    def quaternion(self):
        """Unit quaternions (x, y, z, w) of R, (4, *S), w ≥ 0 for |roll|, |pitch|, |yaw| < π."""
        (cr, cp, cy), (sr, sp, sy) = self._half_cos, self._half_sin
        cr_cp, sr_sp, sr_cp, cr_sp = cr * cp, sr * sp, sr * cp, cr * sp
        return np.array(
            [
                sr_cp * cy - cr_sp * sy,
                cr_sp * cy + sr_cp * sy,
                cr_cp * sy - sr_sp * cy,
                cr_cp * cy + sr_sp * sy,
            ]
        )


# The functions over a trailing axis: `.T` puts the components first (and the sample
# axes, if several, in reverse order, which elementwise arithmetic does not mind).
def _attitude(rpy):
    return Attitude(np.asarray(rpy, dtype=float).T)


def _components_last(vectors):
    return np.ascontiguousarray(vectors.T)


def rotation_matrix(rpy):
    """R = Rz(yaw)·Ry(pitch)·Rx(roll), shape (..., 3, 3)."""
    return _components_last(_attitude(rpy).matrix.swapaxes(0, 1))


def angular_velocity(rpy, rpy_rate):
    """ω in `world` [rad/s] from the attitude and its rates, (..., 3)."""
    return _components_last(_attitude(rpy).angular_velocity(np.asarray(rpy_rate, dtype=float).T))


def angular_acceleration(rpy, rpy_rate, rpy_acceleration):
    """dω/dt in `world` [rad/s²], the exact derivative of `angular_velocity`, (..., 3)."""
    rate, acceleration = np.asarray(rpy_rate, dtype=float).T, np.asarray(rpy_acceleration, dtype=float).T
    return _components_last(_attitude(rpy).angular_acceleration(rate, acceleration))


def quaternion_from_rpy(rpy):
    """Unit quaternion (x, y, z, w) of R(rpy), (..., 4), w ≥ 0 for |roll|, |pitch|, |yaw| < π."""
    return _components_last(_attitude(rpy).quaternion())


def rpy_from_quaternion(quaternion):
    """(roll, pitch, yaw) of a unit quaternion (x, y, z, w), pitch in [−π/2, π/2]."""
    q = np.asarray(quaternion, dtype=float)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)


# Rotation matrices of unit quaternions, many at once.
#
# The simulator turns every deck sample's orientation (Odometry's x, y, z, w) into the
# deck-to-world rotation, and the analysis every recorded one: one array expression for
# a whole block of samples costs what a single sample costs in Python floats. The
# products are elementwise, so a row's bits do not depend on how many rows come with it.
def quaternion_matrices(quaternions):
    """(n, 3, 3) rotation matrices of (n, 4) unit quaternions x, y, z, w (not normalised here)."""
    x, y, z, w = np.asarray(quaternions, dtype=float).T
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz, wx, wy, wz = x * y, x * z, y * z, w * x, w * y, w * z
    matrices = np.empty((len(x), 3, 3))
    matrices[:, 0, 0], matrices[:, 0, 1], matrices[:, 0, 2] = (
        1.0 - 2.0 * (yy + zz),
        2.0 * (xy - wz),
        2.0 * (xz + wy),
    )
    matrices[:, 1, 0], matrices[:, 1, 1], matrices[:, 1, 2] = (
        2.0 * (xy + wz),
        1.0 - 2.0 * (xx + zz),
        2.0 * (yz - wx),
    )
    matrices[:, 2, 0], matrices[:, 2, 1], matrices[:, 2, 2] = (
        2.0 * (xz - wy),
        2.0 * (yz + wx),
        1.0 - 2.0 * (xx + yy),
    )
    return matrices


# Roll, pitch, yaw rates from the deck's angular velocity and acceleration in world.
#
# omega = E(rpy) rpy' with E's columns Rz Ry e_x, Rz e_y, e_z (R = Rz Ry Rx, Eq. 7), and
# omega' = E rpy'' + E' rpy'. E is inverted in closed form, regular while |pitch| < 90 deg
# (a ship never pitches that far). The forward map is Attitude.angular_velocity.
def rpy_rates(rpy, angular_velocity, angular_acceleration):
    """(rpy', rpy'') of the attitude `rpy` turning at omega, omega' (world), as tuples."""
    pitch, yaw = float(rpy[1]), float(rpy[2])
    cp, sp, cy, sy = math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)

    def solve(wx, wy, wz):
        roll_rate = (cy * wx + sy * wy) / cp
        return roll_rate, -sy * wx + cy * wy, wz + sp * roll_rate

    rates = solve(*(float(w) for w in angular_velocity))
    rd, pd, yd = rates
    e_dot_rates = (
        (-sy * cp * yd - cy * sp * pd) * rd - cy * yd * pd,
        (cy * cp * yd - sy * sp * pd) * rd - sy * yd * pd,
        -cp * pd * rd,
    )
    accelerations = solve(*(float(w) - e for w, e in zip(angular_acceleration, e_dot_rates)))
    return rates, accelerations


# One attitude in plain floats: numpy's per-call cost dominates 3-vectors, and these run
# for every deck sample the dynamics takes and every sample a benchmark turns back.
def rotation_rows(roll, pitch, yaw):
    """Rows of R = Rz(yaw) Ry(pitch) Rx(roll), the contract's space-fixed roll, pitch, yaw (Eq. 7)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return (
        (cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
        (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
        (-sp, cp * sr, cp * cr),
    )


def rpy_quaternion(roll, pitch, yaw):
    """[x, y, z, w] of the same rotation: q = q_z(yaw) q_y(pitch) q_x(roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def rpy_from_rotation(rotation):
    """(roll, pitch, yaw) of a rotation matrix R = Rz(yaw)·Ry(pitch)·Rx(roll), |pitch| < π/2."""
    return (
        math.atan2(rotation[2, 1], rotation[2, 2]),
        -math.asin(rotation[2, 0]),
        math.atan2(rotation[1, 0], rotation[0, 0]),
    )
