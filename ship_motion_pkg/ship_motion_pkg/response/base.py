"""The ship response contract: complex RAOs per DOF, whatever their source.

More in docs/ship_motion.md (ship_motion_pkg.response.base).
"""

DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")


class ShipResponse:
    """Base of every RAO source; see the module docstring for the contract."""

    def transfer(self, omega, relative_heading, speed):
        """Complex RAOs, shape (len(omega), 6), DOF order `DOF_NAMES`."""
        raise NotImplementedError
