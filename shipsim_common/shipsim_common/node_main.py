"""The one `main()` every node of the project uses (demo_nodes_py hygiene).

Start-up errors a user can fix (a parameter out of range, an unreadable file) become
one line on stderr naming the problem and exit status 2; Ctrl-C and external shutdown
end quietly with status 0; a node may end itself with a status by raising NodeExit.
"""
import sys

import rclpy
from rclpy.executors import ExternalShutdownException


class ConfigurationError(Exception):
    """A start-up problem the user can fix; the message says what and how."""


class NodeExit(Exception):
    """Raised from a callback to stop the node with `status` (e.g. a NaN state)."""

    def __init__(self, status, reason):
        super().__init__(reason)
        self.status = status


def run_node(node_class, args=None, executor=None):
    """Construct `node_class()` and spin it until shutdown; return the exit status."""
    from shipsim_common.parameter_spec import ParameterError

    rclpy.init(args=args)
    node = None
    status = 0
    try:
        node = node_class()
        if executor is None:
            rclpy.spin(node)
        else:
            executor.add_node(node)
            executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ParameterError, ConfigurationError) as error:
        print(f"{node_class.__name__}: {error}", file=sys.stderr)
        status = 2
    except NodeExit as stop:
        print(f"{node_class.__name__}: {stop}", file=sys.stderr)
        status = stop.status
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status
