"""The one `main()` every node of the project uses (demo_nodes_py hygiene).

Start-up errors a user can fix (a parameter out of range, an unreadable file) become
one line on stderr, prefixed with the program's name, and exit status 2; Ctrl-C, SIGTERM
and external shutdown end quietly with status 0; a node ends itself with a status by
raising NodeExit (with the default executor) or by setting `node.pending_exit =
NodeExit(...)` (either).

A signal only asks the loop to stop: it is acted on between callbacks, and the context is
shut down after the last one. rclpy's own handler shuts the context down at once, under
a running callback, whose next publish then fails ("publisher's context is invalid",
logged as FATAL with a traceback by the executor). A second Ctrl-C interrupts at once.
"""

import gc
import signal
import sys
import threading

import rclpy
from rclpy.executors import ExternalShutdownException

from shipsim_common.errors import ConfigurationError

__all__ = ["ConfigurationError", "EventsLoop", "NodeExit", "run_node"]


class NodeExit(Exception):
    """Raised from a callback to stop the node with `status` (e.g. a NaN state)."""

    def __init__(self, status, reason):
        super().__init__(reason)
        self.status = status


class EventsLoop:
    """rclpy's EventsExecutor (rclpy.experimental), driven by spin_once from Python.

    The default executor rebuilds its wait set of every subscription, timer and service
    at each wake-up, which costs more than a lockstep step; EventsExecutor dispatches
    several times faster. Its spin() ignores shutdown in this rclpy and it never returns
    once a callback has raised, so a node stops it by setting `pending_exit`, which is
    raised here between callbacks.
    """

    def __init__(self):
        self._executor = self._node = None

    def add_node(self, node):
        from rclpy.experimental import EventsExecutor

        self._node = node
        self._executor = EventsExecutor()  # after rclpy.init: it binds the default context
        self._executor.add_node(node)

    def spin(self):
        try:
            while (
                self._executor.context.ok()
                and not _stop_requested.is_set()
                and getattr(self._node, "pending_exit", None) is None
            ):
                try:
                    self._executor.spin_once(timeout_sec=0.1)
                except Exception:
                    # A SIGINT shuts the context down under a running spin_once: a callback
                    # then fails to publish, or the executor to convert its pending event
                    # (sometimes just before the context reports the shutdown). That is a
                    # normal stop, not an error of the node.
                    if not _shut_down_soon(self._executor.context):
                        raise
        finally:
            self._executor.shutdown()
        if getattr(self._node, "pending_exit", None) is not None:
            raise self._node.pending_exit


class _DefaultLoop:
    """rclpy's default executor, spun once at a time so a requested stop is seen between callbacks."""

    def __init__(self):
        self._executor = None

    def add_node(self, node):
        from rclpy.executors import SingleThreadedExecutor

        self._executor = SingleThreadedExecutor()
        self._executor.add_node(node)

    def spin(self):
        try:
            while self._executor.context.ok() and not _stop_requested.is_set():
                self._executor.spin_once(timeout_sec=0.1)
        finally:
            self._executor.shutdown()


_stop_requested = threading.Event()  # set by SIGINT or SIGTERM: leave the loop between callbacks


def _on_stop_signal(number, _frame):
    if _stop_requested.is_set():
        raise KeyboardInterrupt  # a second Ctrl-C: a callback that does not return is interrupted
    _stop_requested.set()


def _install_stop_handlers():
    """Our SIGINT/SIGTERM handlers (the main thread only: elsewhere rclpy's); the previous ones, or None."""
    if threading.current_thread() is not threading.main_thread():
        return None
    _stop_requested.clear()
    return {sig: signal.signal(sig, _on_stop_signal) for sig in (signal.SIGINT, signal.SIGTERM)}


def _shut_down_soon(context, within=1.0):
    """True when `context` is, or within `within` s becomes, shut down."""
    import time

    deadline = time.monotonic() + within
    while context.ok():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True


_init_arguments = None  # the argv run_node handed rclpy.init; None: rclpy's default, sys.argv


def init_arguments():
    """The command line rclpy was initialised with by run_node (sys.argv when given none)."""
    return sys.argv if _init_arguments is None else _init_arguments


def run_node(node_class, args=None, executor=None, parameters=None):
    """Construct `node_class()` and spin it until shutdown; return the exit status.

    `executor`: None for rclpy's default, or an object with add_node(node) and spin()
    such as EventsLoop(), given the node after rclpy.init. `parameters`: the node's
    ParameterSpec table, printed after the node's module docstrings (node_description)
    for `-h`/`--help`. Errors are prefixed with the program's name (program_name).
    """
    global _init_arguments
    from shipsim_common.node_help import help_requested, node_description, parameter_help, program_name
    from shipsim_common.parameter_spec import ParameterError

    program = program_name(node_class, args)
    if parameters is not None and help_requested(args):
        print(parameter_help(program, node_description(node_class), parameters))
        return 0

    from rclpy.signals import SignalHandlerOptions

    node = None
    status = 0
    previous_handlers = _install_stop_handlers()
    try:
        _init_arguments = args
        try:
            rclpy.init(
                args=args,
                signal_handler_options=SignalHandlerOptions.ALL
                if previous_handlers is None
                else SignalHandlerOptions.NO,
            )
        except RuntimeError as error:  # rclpy's RCLError: a bad --params-file or --ros-args
            print(f"{program}: {str(error).splitlines()[0]}", file=sys.stderr)
            return 2
        node = node_class()
        # The node's long-lived objects (models, tables, modules) leave the collector's
        # generations, so a full collection has little to walk and does not stall a step.
        gc.collect()
        gc.freeze()
        if _stop_requested.is_set():
            return 0  # Ctrl-C while the node was being built
        loop = _DefaultLoop() if executor is None else executor
        loop.add_node(node)
        loop.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ParameterError, ConfigurationError) as error:
        print(f"{program}: {error}", file=sys.stderr)
        status = 2
    except NodeExit as stop:
        print(f"{program}: {stop}", file=sys.stderr)
        status = stop.status
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        _init_arguments = None
        for sig, handler in (previous_handlers or {}).items():
            signal.signal(sig, handler)
    return status
