"""`--help` for nodes configured only by ROS parameters: their contract and parameter table.

rclpy has no help of its own (`--help` would start the node), so a node's `main` hands
its ParameterSpec table to run_node, which prints this and exits when asked.
"""

import inspect
import os
import sys

EXIT_STATUSES = (
    "exit status: 0 normal stop (Ctrl-C, shutdown, or the end of the run); 1 the run stopped",
    "on a fault (e.g. the simulator on a non-finite state or a joint over its speed limit);",
    "2 refused at start (a bad parameter or file), with one line on stderr saying why.",
)


def help_requested(args=None):
    """True when `-h` or `--help` comes before any `--ros-args` in `args` (default sys.argv)."""
    argv = list(sys.argv if args is None else args)[1:]
    user = argv[: argv.index("--ros-args")] if "--ros-args" in argv else argv
    return "-h" in user or "--help" in user


def program_name(node_class, args=None):
    """What the user ran, as argparse names it: the basename of argv[0] (`args`, default
    sys.argv; the module's file for `python -m`), else the node class's name (`args`
    without a program name, which rclpy.init takes too: empty or starting with an option)."""
    argv = sys.argv if args is None else args
    if argv and argv[0] and not argv[0].startswith("-"):
        return os.path.basename(argv[0])
    return node_class.__name__


def node_description(node_class):
    """The module docstrings of `node_class` and of the node classes it derives from, in
    that order: a node's module states its contract (topics, services, modes, faults)."""
    from rclpy.node import Node

    modules = []
    for cls in node_class.__mro__:
        if cls is not Node and issubclass(cls, Node) and cls.__module__ not in modules:
            modules.append(cls.__module__)
    docs = (inspect.cleandoc(sys.modules[name].__doc__ or "") for name in modules)
    return "\n\n".join(doc for doc in docs if doc)


def parameter_help(executable, description, specs):
    """Usage, `description`, every parameter with its type, range, default and help, exit statuses."""
    lines = [
        f"usage: {executable} [-h] [--ros-args [-p NAME:=VALUE]... [--params-file FILE] [-r FROM:=TO]...]",
        "",
        description.strip(),
        "",
        "parameters (-p NAME:=VALUE or a params file; a number parameter also takes an integer;",
        "a node's own section of a params file takes precedence over -p and may hold only these",
        "and use_sim_time; keys of a /** section that the node does not have are ignored):",
    ]
    for spec in specs:
        lines.append(f"  {spec.name} ({spec.allowed()}; default {spec.default!r})")
        lines.append(f"      {spec.description}")
    lines += ["", *EXIT_STATUSES]
    return "\n".join(lines)
