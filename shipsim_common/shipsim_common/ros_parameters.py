"""Declare a node's parameters from its ParameterSpec table, with descriptors and ranges.

Values are validated at start-up (a bad one raises ParameterError, which `run_node`
turns into one line and a non-zero exit) and on every later set (refused with the
reason; the node keeps running with the old value).
"""
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult

from shipsim_common.parameter_spec import ParameterError, resolve


def _descriptor(spec):
    # Dynamic typing so `-p h:=3` works for a float, and no rcl range fields: rcl would
    # refuse first with a terser message; ParameterSpec.coerce checks type and range.
    return ParameterDescriptor(
        name=spec.name, description=spec.description,
        additional_constraints=f"allowed: {spec.allowed()}", dynamic_typing=True)


def declare_parameters(node, specs, on_change=None):
    """Declare `specs` on `node`; return the validated values as a dict.

    `on_change(name, value)` is called for each accepted run-time change; without it,
    run-time changes are refused as read-only after start-up.
    """
    by_name = {spec.name: spec for spec in specs}
    for spec in specs:
        node.declare_parameter(spec.name, spec.default, _descriptor(spec))
    values = resolve(specs, {name: node.get_parameter(name).value for name in by_name})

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
