"""Rotation matrices of unit quaternions, many at once.

The simulator turns every deck sample's orientation (Odometry's x, y, z, w) into the
deck-to-world rotation, and the analysis every recorded one: one array expression for
a whole block of samples costs what a single sample costs in Python floats. The
products are elementwise, so a row's bits do not depend on how many rows come with it.
"""
import numpy as np


def quaternion_matrices(quaternions):
    """(n, 3, 3) rotation matrices of (n, 4) unit quaternions x, y, z, w (not normalised here)."""
    x, y, z, w = np.asarray(quaternions, dtype=float).T
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz, wx, wy, wz = x * y, x * z, y * z, w * x, w * y, w * z
    matrices = np.empty((len(x), 3, 3))
    matrices[:, 0, 0], matrices[:, 0, 1], matrices[:, 0, 2] = 1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy)
    matrices[:, 1, 0], matrices[:, 1, 1], matrices[:, 1, 2] = 2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx)
    matrices[:, 2, 0], matrices[:, 2, 1], matrices[:, 2, 2] = 2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy)
    return matrices
