"""Declaring a node's parameters from its ParamSpec table (auv_common.parameters) and checking live changes."""

from __future__ import annotations

from rclpy.node import Node

_SPEC_TYPES = {
    "bool": "PARAMETER_BOOL", "integer": "PARAMETER_INTEGER", "double": "PARAMETER_DOUBLE",
    "string": "PARAMETER_STRING", "bool_array": "PARAMETER_BOOL_ARRAY", "integer_array": "PARAMETER_INTEGER_ARRAY",
    "double_array": "PARAMETER_DOUBLE_ARRAY", "string_array": "PARAMETER_STRING_ARRAY",
}


def spec_descriptor(spec):  # noqa: ANN001, ANN201 - ParamSpec -> ParameterDescriptor
    """The ROS descriptor of a ParamSpec: type, description, read_only, range when both bounds are given,
    and the choices / strict lower bound / pattern / length as additional_constraints text."""
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType

    descriptor = ParameterDescriptor(
        name=spec.name, type=getattr(ParameterType, _SPEC_TYPES[spec.ros_type]), description=spec.description,
        read_only=spec.read_only,
    )
    if spec.minimum is not None and spec.maximum is not None:
        if spec.element_type == "double":
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=float(spec.minimum), to_value=float(spec.maximum), step=0.0)]
        elif spec.element_type == "integer":
            descriptor.integer_range = [IntegerRange(from_value=int(spec.minimum), to_value=int(spec.maximum), step=0)]
    notes = []
    if spec.choices is not None:
        notes.append(f"one of {', '.join(spec.choices)}")
    if spec.exclusive_minimum:
        notes.append(f"> {spec.minimum:g}")
    if spec.pattern is not None:
        notes.append(f"entries match {spec.pattern}")
    if spec.length is not None:
        notes.append(f"{spec.length} entries")
    descriptor.additional_constraints = "; ".join(notes)
    return descriptor


def declare_from_specs(node: Node, specs) -> None:  # noqa: ANN001 - Iterable[ParamSpec]
    """Declare every spec with its descriptor. A spec with default None is declared typed and unset;
    one with an empty-list default is declared dynamically typed (rclpy cannot type []).

    An integer override of a double parameter (YAML `100`) is taken as 100.0 instead of failing the
    declaration; a parameter rclpy already declared (use_sim_time) is left as it is.
    """
    from rclpy.parameter import Parameter

    overrides = getattr(node, "_parameter_overrides", {})  # rclpy keeps them here; no public accessor
    for spec in specs:
        if node.has_parameter(spec.name):
            continue
        override = overrides.get(spec.name)
        if override is not None and spec.element_type == "double" and spec.check(override.value) is None:
            overrides[spec.name] = Parameter(spec.name, value=spec.coerce(override.value))
        descriptor = spec_descriptor(spec)
        if spec.default is None:  # typed, unset: the core's own default applies
            default = getattr(Parameter.Type, _SPEC_TYPES[spec.ros_type].removeprefix("PARAMETER_"))
        elif spec.is_array and len(spec.default) == 0:
            # rclpy cannot type an empty list: declare it dynamically typed; check_against_specs keeps the type
            default = []
            descriptor.dynamic_typing = True
        else:
            default = spec.coerce(spec.default)
        node.declare_parameter(spec.name, default, descriptor)


def check_against_specs(specs_by_name, params):  # noqa: ANN001, ANN201 - Mapping[str, ParamSpec], list[Parameter]
    """SetParametersResult for an on-set-parameters callback: refuses unknown names, read-only
    parameters and values their spec refuses (type, finiteness, range, choices), naming the parameter."""
    from rcl_interfaces.msg import SetParametersResult

    for p in params:
        spec = specs_by_name.get(p.name)
        if spec is None:
            return SetParametersResult(successful=False, reason=f"'{p.name}': unknown parameter")
        if spec.read_only:
            return SetParametersResult(successful=False, reason=f"'{p.name}' is read-only while running")
        problem = spec.check(p.value)
        if problem:
            return SetParametersResult(successful=False, reason=f"'{p.name}' {problem}")
    return SetParametersResult(successful=True)


def guard_live_parameters(node: Node, check) -> None:  # noqa: ANN001 - list[Parameter] -> SetParametersResult
    """Install `check` as the node's on-set-parameters callback, with an audit trail on /diagnostics.

    The one place every node's live parameter changes go through:
    * a name the node does not declare is refused with its close matches (difflib over the declared names)
      instead of rclpy's `undeclared parameter(s): []`;
    * every refused change is a reject event (`parameter <name>: <reason>`), every accepted one an OK event
      (`parameter <name> = <value> accepted`), both queued on the node's `diagnostics` (Diagnostics.event /
      reject: published at the node's next lockstep tick, so same-seed bags stay identical).
    Declarations (rclpy runs on-set callbacks for them too) are not audited: only calls of set_parameters,
    which rclpy alone passes through the pre-set callbacks.
    """
    import difflib

    from rclpy.exceptions import ParameterNotDeclaredException

    live: list[list] = []  # the parameters of the set_parameters call under way (pre-set -> on-set -> post-set)

    def diagnostics():  # noqa: ANN202 - the node's Diagnostics, once it has one
        return getattr(node, "diagnostics", None)

    def pre_set(params):  # noqa: ANN001, ANN202
        for p in params:
            if not node.has_parameter(p.name):
                matches = difflib.get_close_matches(p.name, list(node._parameters), n=5, cutoff=0.6)
                hint = f"did you mean {', '.join(matches)}?" if matches else "no declared name is close"
                reason = f"'{p.name}' is not a parameter of {node.get_name()}; {hint}"
                if diagnostics() is not None:
                    diagnostics().reject(f"parameter {p.name}", reason)
                raise ParameterNotDeclaredException(reason)
        live.clear()
        # rclpy's own descriptor checks (type, range, read-only) come before the on-set callback: audit
        # their refusal here (the same check rclpy repeats next, on the same inputs), rclpy answers it
        result = node._apply_descriptors(list(params), node._descriptors, True)
        if not result.successful:
            if diagnostics() is not None:
                diagnostics().reject(f"parameter {', '.join(p.name for p in params)}", result.reason)
            return params
        live.append(list(params))
        return params

    def on_set(params):  # noqa: ANN001, ANN202
        result = check(params)
        if live and not result.successful:
            live.clear()
            if diagnostics() is not None:
                diagnostics().reject(f"parameter {', '.join(p.name for p in params)}", result.reason)
        return result

    def post_set(params):  # noqa: ANN001, ANN202
        if not live:
            return
        live.clear()
        if diagnostics() is not None:
            from diagnostic_msgs.msg import DiagnosticStatus

            for p in params:
                diagnostics().event(DiagnosticStatus.OK, f"parameter {p.name} = {p.value!r} accepted")

    node.add_pre_set_parameters_callback(pre_set)
    node.add_on_set_parameters_callback(on_set)
    node.add_post_set_parameters_callback(post_set)


def spec_values(node: Node, specs, prefix: str = "") -> dict[str, object]:  # noqa: ANN001 - Iterable[ParamSpec]
    """{name: value} of the declared specs that have a value (typed-unset ones are left out, so the
    core's default applies); with a prefix, only names under it, with the prefix stripped (ekf.)."""
    from rclpy.parameter import Parameter

    values: dict[str, object] = {}
    for spec in specs:
        if prefix and not spec.name.startswith(prefix):
            continue
        parameter = node._parameters.get(spec.name)  # get_parameter raises on a typed-unset parameter
        if parameter is None or parameter.type_ == Parameter.Type.NOT_SET:
            continue
        values[spec.name.removeprefix(prefix)] = parameter.value
    return values


def frame_ids(node: Node) -> tuple[str, str]:
    """(map, base_link) frame ids from the node's read-only `frames.*` parameters (auv_common.parameters)."""
    return str(node.get_parameter("frames.map").value), str(node.get_parameter("frames.base_link").value)
