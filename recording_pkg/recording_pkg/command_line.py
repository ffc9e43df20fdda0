"""Command-line flags as a front for ROS parameters (recorder and replay).

Flags before `--ros-args` are parsed with argparse (so `--help` works without ROS);
every flag given becomes `-p <dest>:=<value>` in a --ros-args section appended after
the user's own, so a params file can set the same parameters and the flags win.
Values are then validated by the node's ParameterSpec table, with its one-line errors.
"""


def _yaml_scalar(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, (list, tuple)):
        value = " ".join(str(v) for v in value)
    # ROS parses -p values as YAML; single quotes keep brackets, colons and '#' literal.
    return "'" + str(value).replace("'", "''") + "'"


def parameter_arguments(options):
    """`-p name:=value` for each option that was given (not None)."""
    arguments = []
    for name, value in vars(options).items():
        if value is not None:
            arguments += ["-p", f"{name}:={_yaml_scalar(value)}"]
    return arguments


def ros_arguments(argv, parser):
    """rclpy argv for `argv` (program name first) with `parser`'s flags as parameter overrides.

    argparse exits for --help (status 0) and for unknown or malformed flags (status 2).
    """
    program, rest = argv[0], list(argv[1:])
    split = rest.index("--ros-args") if "--ros-args" in rest else len(rest)
    overrides = parameter_arguments(parser.parse_args(rest[:split]))
    # rcl accepts several --ros-args sections; the last setting of a parameter wins.
    return [program] + rest[split:] + (["--ros-args"] + overrides if overrides else [])
