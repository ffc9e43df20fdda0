"""What a motion reference unit bolted to the deck reads.

Specific force f = Rᵀ(a − g_vec) with g_vec = (0, 0, −g) in `world`, so at rest it reads
+g along the deck's z (up); angular velocity Rᵀω; both in `deck` axes, plus a constant
bias and white noise of the given standard deviation per sample. The orientation is
reported without error. A reading stamped t describes the motion at t − latency. Noise
is drawn from a generator seeded with (seed, 1), a stream of its own apart from the
waves', in stamp order (none while both noise levels are zero): the same stamps in any
batching give the same readings.
"""

from dataclasses import dataclass

import numpy as np


_IMU_STREAM = 1


@dataclass(frozen=True)
class ImuReadings:
    """n readings: stamps t [s] (n,), orientation quaternions (x, y, z, w) (n, 4),
    angular_velocity [rad/s] (n, 3) and specific_force [m/s²] (n, 3) in `deck` axes."""

    t: np.ndarray
    orientation: np.ndarray
    angular_velocity: np.ndarray
    specific_force: np.ndarray


class ImuModel:
    """IMU of gravity g, noise, bias, latency and seed; `read(deck_model, t)`."""

    def __init__(
        self,
        gravity,
        accel_noise=0.0,
        gyro_noise=0.0,
        accel_bias=(0.0, 0.0, 0.0),
        gyro_bias=(0.0, 0.0, 0.0),
        latency=0.0,
        seed=0,
    ):
        self.gravity = float(gravity)
        self.accel_noise = float(accel_noise)
        self.gyro_noise = float(gyro_noise)
        self.accel_bias = np.asarray(accel_bias, dtype=float)
        self.gyro_bias = np.asarray(gyro_bias, dtype=float)
        self.latency = float(latency)
        self._rng = np.random.default_rng([seed, _IMU_STREAM])

    @classmethod
    def from_parameters(cls, params):
        """The IMU the resolved sea_state parameters describe."""
        return cls(
            params["gravity"],
            params["imu_accel_noise"],
            params["imu_gyro_noise"],
            params["imu_accel_bias"],
            params["imu_gyro_bias"],
            params["imu_latency"],
            params["seed"],
        )

    def read(self, deck_model, t):
        """ImuReadings stamped `t` (n,) of the DeckMotionModel `deck_model`; draws noise."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        motion = deck_model.evaluate(t - self.latency)
        attitude = motion.attitude
        # In `deck` axes, component-major (3, n) (the motion's arrays are views of such).
        force = attitude.to_deck(motion.linear_acceleration.T + np.array([[0.0], [0.0], [self.gravity]]))
        rate = attitude.to_deck(motion.angular_velocity.T)
        force, rate = force.T + self.accel_bias, rate.T + self.gyro_bias
        if self.accel_noise or self.gyro_noise:
            noise = self._rng.standard_normal((t.shape[0], 6))
            force, rate = force + self.accel_noise * noise[:, :3], rate + self.gyro_noise * noise[:, 3:]
        return ImuReadings(
            t=t.copy(), orientation=attitude.quaternion().T, angular_velocity=rate, specific_force=force
        )
