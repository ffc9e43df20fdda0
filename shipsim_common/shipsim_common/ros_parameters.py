"""Declare a node's parameters from its ParameterSpec table, with descriptors and ranges.

Values are validated at start-up (a bad one raises ParameterError, which `run_node`
turns into one line and a non-zero exit) and on every later set (refused with the
reason; the node keeps running with the old value). A key of the node's own section of
a --params-file that it does not declare refuses the start too (ConfigurationError), as
the in-process runner refuses it; a near miss given with -p only gets a warning.
"""

import difflib

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult

from shipsim_common.node_main import ConfigurationError, init_arguments
from shipsim_common.parameter_spec import ParameterError, resolve
from shipsim_common.params_files import own_parameters_in_files, params_file_paths


def _descriptor(spec):
    # Dynamic typing so `-p h:=3` works for a float, and no rcl range fields: rcl would
    # refuse first with a terser message; ParameterSpec.coerce checks type and range.
    return ParameterDescriptor(
        name=spec.name,
        description=spec.description,
        additional_constraints=f"allowed: {spec.allowed()}",
        dynamic_typing=True,
    )


def _overrides(node):
    # rclpy keeps the values given for this node (-p, params files: its own section and
    # /**) here; there is no public accessor.
    return list(getattr(node, "_parameter_overrides", {}))


def likely_misspelt(given, known):
    """[(given name, the known name it is close to)] for names not in `known`.

    Only near misses: a scenario's shared /** keys (dt, model, ...) reach nodes that do
    not declare them, and saying so for every node would bury the real typos.
    """
    known = list(known)
    out = []
    for name in given:
        if name in known or name == "use_sim_time":
            continue
        close = difflib.get_close_matches(name, known, n=1, cutoff=0.8)
        if close:
            out.append((name, close[0]))
    return out


def near_miss_warnings(given, known):
    """The warning for each name of `given` that is a near miss of one in `known` (likely_misspelt)."""
    return [
        f"parameter {name!r} is not one of this node's and is ignored; did you mean {meant!r}?"
        for name, meant in likely_misspelt(given, known)
    ]


def refuse_undeclared_in_own_sections(node, known, argv=None):
    """ConfigurationError for the first key of `node`'s own section of a --params-file of
    `argv` (default: the command line rclpy was started with) that `node` has not declared.

    rclpy would drop it silently. The node's name is its name after remapping
    (`-r __node:=other`); `known` (its parameter names) give the near-miss suggestion.
    """
    argv = init_arguments() if argv is None else argv
    for path, section, name in own_parameters_in_files(
        params_file_paths(argv), node.get_fully_qualified_name()
    ):
        if not node.has_parameter(name):  # use_sim_time and rclpy's own are declared already
            close = likely_misspelt([name], known)
            hint = f"did you mean {close[0][1]!r}?" if close else "see --help for its parameters"
            raise ConfigurationError(
                f"parameter {name!r} in section {section!r} of {path}: not one of this node's; {hint}"
            )


def declare_parameters(node, specs, on_change=None):
    """Declare `specs` on `node`; return the validated values as a dict.

    Refuses keys of the node's own params-file section it does not declare
    (refuse_undeclared_in_own_sections).

    `on_change(name, value)` is called for each accepted run-time change; without it,
    run-time changes are refused as read-only after start-up.
    """
    by_name = {spec.name: spec for spec in specs}
    for spec in specs:
        node.declare_parameter(spec.name, spec.default, _descriptor(spec))
    refuse_undeclared_in_own_sections(node, by_name)
    values = resolve(specs, {name: node.get_parameter(name).value for name in by_name})
    for warning in near_miss_warnings(_overrides(node), by_name):
        node.get_logger().warning(warning)

    def check(parameters):
        try:
            accepted = [(p.name, by_name[p.name].coerce(p.value)) for p in parameters if p.name in by_name]
        except ParameterError as error:
            node.get_logger().warning(f"refused: {error}")
            return SetParametersResult(successful=False, reason=str(error))
        if accepted and on_change is None:
            return SetParametersResult(successful=False, reason="parameters are fixed after start-up")
        for name, value in accepted:
            on_change(name, value)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(check)
    return values
