"""Ship attitude: roll φ, pitch θ, yaw ψ about the space-fixed x, y, z axes of `world`,
applied in that order, R = Rz(ψ)·Ry(θ)·Rx(φ) (paper §IV, Eq. 7), and its kinematics.

The angular velocity in `world` is the sum of the three rates about the axes they turn
about at that moment: ω = ψ̇·e_z + θ̇·Rz e_y + φ̇·Rz Ry e_x, i.e. Ṙ Rᵀ = [ω]×. Its time
derivative is taken term by term, exactly. All functions are vectorised over a leading
axis: rpy arrays are (..., 3).
"""
import numpy as np


def rotation_matrix(rpy):
    """R = Rz(yaw)·Ry(pitch)·Rx(roll), shape (..., 3, 3)."""
    rpy = np.asarray(rpy, dtype=float)
    cr, cp, cy = np.cos(rpy[..., 0]), np.cos(rpy[..., 1]), np.cos(rpy[..., 2])
    sr, sp, sy = np.sin(rpy[..., 0]), np.sin(rpy[..., 1]), np.sin(rpy[..., 2])
    rows = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def angular_velocity(rpy, rpy_rate):
    """ω in `world` [rad/s] from the attitude and its rates, (..., 3)."""
    rpy = np.asarray(rpy, dtype=float)
    rate = np.asarray(rpy_rate, dtype=float)
    cp, cy = np.cos(rpy[..., 1]), np.cos(rpy[..., 2])
    sp, sy = np.sin(rpy[..., 1]), np.sin(rpy[..., 2])
    dr, dp, dy = rate[..., 0], rate[..., 1], rate[..., 2]
    return np.stack([dr * cy * cp - dp * sy, dr * sy * cp + dp * cy, dy - dr * sp], axis=-1)


def angular_acceleration(rpy, rpy_rate, rpy_acceleration):
    """dω/dt in `world` [rad/s²], the exact derivative of `angular_velocity`, (..., 3)."""
    rpy = np.asarray(rpy, dtype=float)
    rate = np.asarray(rpy_rate, dtype=float)
    acc = np.asarray(rpy_acceleration, dtype=float)
    cp, cy = np.cos(rpy[..., 1]), np.cos(rpy[..., 2])
    sp, sy = np.sin(rpy[..., 1]), np.sin(rpy[..., 2])
    dr, dp, dy = rate[..., 0], rate[..., 1], rate[..., 2]
    ar, ap, ay = acc[..., 0], acc[..., 1], acc[..., 2]
    return np.stack([
        ar * cy * cp - ap * sy - dr * (dy * sy * cp + dp * cy * sp) - dp * dy * cy,
        ar * sy * cp + ap * cy + dr * (dy * cy * cp - dp * sy * sp) - dp * dy * sy,
        ay - ar * sp - dr * dp * cp,
    ], axis=-1)


def quaternion_from_rpy(rpy):
    """Unit quaternion (x, y, z, w) of R(rpy), (..., 4), w ≥ 0 for |roll|, |pitch|, |yaw| < π."""
    half = 0.5 * np.asarray(rpy, dtype=float)
    cr, cp, cy = np.cos(half[..., 0]), np.cos(half[..., 1]), np.cos(half[..., 2])
    sr, sp, sy = np.sin(half[..., 0]), np.sin(half[..., 1]), np.sin(half[..., 2])
    return np.stack([
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ], axis=-1)


def rpy_from_quaternion(quaternion):
    """(roll, pitch, yaw) of a unit quaternion (x, y, z, w), pitch in [−π/2, π/2]."""
    q = np.asarray(quaternion, dtype=float)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)
