"""The start-up error every core raises for a problem the user can fix (free of rclpy:
node_main turns it into one line on stderr and exit status 2)."""


class ConfigurationError(Exception):
    """A start-up problem the user can fix; the message says what and how."""
