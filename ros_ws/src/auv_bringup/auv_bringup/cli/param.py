"""`auv param list|get|set|describe`: a running node's parameters, through the standard rcl_interfaces services.

NODE is a bare name looked up in the graph's namespace (`controller` -> /<namespace>/controller) or a
full name (`/auv2/controller`). Values are read as YAML with YAML 1.2 / JSON numbers, and an integer
given to a double parameter is sent as a double (auv_bringup.param_set's rules); a name the node does
not declare is answered with its close matches. The node checks every value it is given: a refusal
comes back with the node's reason (exit 1).
"""

from __future__ import annotations

import click

from auv_bringup.cli.common import Failure, json_option, namespace_option, print_json, timeout_option, usage

# rcl_interfaces/ParameterType codes -> the names `ros2 param describe` prints
TYPE_NAMES = {0: "not set", 1: "boolean", 2: "integer", 3: "double", 4: "string", 5: "byte array",
              6: "boolean array", 7: "integer array", 8: "double array", 9: "string array"}


@click.group(short_help="Parameters of a running graph's nodes.")
def param() -> None:
    """Parameters of a running graph's nodes (list, get, set, describe)."""


class _Session:
    """The command line's node and a parameter client of NODE, once NODE is found on the graph."""

    def __init__(self, node: str, namespace: str, timeout: float) -> None:
        from rclpy.parameter_client import AsyncParameterClient

        from auv_bringup.cli.live import LiveGraph, full_node_name

        self.target = full_node_name(node, namespace)
        self.timeout = timeout
        self.graph = LiveGraph("param")
        try:
            self.graph.require_node(self.target, timeout)
            self.client = AsyncParameterClient(self.graph.node, self.target)
            if not self.client.wait_for_services(timeout_sec=timeout):
                raise Failure(f"node '{self.target}' has no parameter services")
        except BaseException:
            self.graph.close()
            raise

    def __enter__(self) -> _Session:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.graph.close()

    def ask(self, future):  # noqa: ANN001, ANN201 - an rclpy Future and its service response
        self.graph.executor.spin_until_future_complete(future, timeout_sec=self.timeout)
        if not future.done() or future.result() is None:
            raise Failure(f"'{self.target}' did not answer within {self.timeout:g} s")
        return future.result()

    def names(self) -> list[str]:
        return sorted(self.ask(self.client.list_parameters()).result.names)

    def require_declared(self, names: list[str]) -> None:
        from auv_bringup.param_set import unknown_name_reason

        declared = self.names()
        for name in names:
            if name not in declared:
                raise Failure(f"{self.target}: {unknown_name_reason(name, declared)}")


def _node_arguments(func):  # noqa: ANN001, ANN202 - a click command function
    func = timeout_option()(func)
    func = namespace_option(func)
    return click.argument("node")(func)


@param.command("list")
@_node_arguments
@json_option
def list_params(node: str, namespace: str, timeout: float, as_json: bool) -> None:
    """The parameters NODE declares, one name a line."""
    with _Session(node, namespace, timeout) as s:
        names = s.names()
    if as_json:
        print_json(names)
    else:
        for name in names:
            click.echo(name)


@param.command("get")
@_node_arguments
@click.argument("name")
@json_option
def get_param(node: str, name: str, namespace: str, timeout: float, as_json: bool) -> None:
    """The value of NODE's parameter NAME."""
    from rclpy.parameter import parameter_value_to_python

    with _Session(node, namespace, timeout) as s:
        s.require_declared([name])
        value = parameter_value_to_python(s.ask(s.client.get_parameters([name])).values[0])
    value = list(value) if isinstance(value, (tuple, bytes)) or hasattr(value, "tolist") else value
    if as_json:
        print_json({name: value})
    else:
        click.echo(_plain(value))


@param.command("set")
@_node_arguments
@click.argument("name")
@click.argument("value")
def set_param(node: str, name: str, value: str, namespace: str, timeout: float) -> None:
    """Set NODE's parameter NAME to VALUE (YAML: 1.5, 1e3, 3, true, pid, [1, 2]).

    Example, swapping the control law of a running graph: auv param set controller controller roc
    """
    import yaml
    from rclpy.parameter import Parameter

    from auv_bringup.param_set import convert_for_type, parse_value

    try:
        parsed = parse_value(value)
    except yaml.YAMLError as exc:
        raise usage(f"VALUE: '{value}' is not a YAML value ({' '.join(str(exc).split())})") from None
    with _Session(node, namespace, timeout) as s:
        s.require_declared([name])
        type_code = s.ask(s.client.get_parameter_types([name])).types[0]
        parsed = convert_for_type(parsed, type_code)
        try:
            parameter = Parameter(name, value=parsed)
        except (TypeError, ValueError) as exc:
            raise usage(f"VALUE: '{value}' is not a parameter value ({exc})") from None
        result = s.ask(s.client.set_parameters([parameter])).results[0]
    if not result.successful:
        raise Failure(f"{s.target} refused {name} = {parsed!r}: {result.reason}")
    click.echo(f"{s.target}: {name} = {parsed!r}")


@param.command("describe")
@_node_arguments
@click.argument("names", nargs=-1, required=True)
@json_option
def describe_param(node: str, names: tuple[str, ...], namespace: str, timeout: float, as_json: bool) -> None:
    """What NODE says of its parameters NAMES: type, description, constraints, read-only."""
    with _Session(node, namespace, timeout) as s:
        s.require_declared(list(names))
        descriptors = s.ask(s.client.describe_parameters(list(names))).descriptors
    described = [_descriptor(d) for d in descriptors]
    if as_json:
        print_json(described)
        return
    for d in described:
        click.echo(f"Parameter name: {d['name']}")
        click.echo(f"  Type: {d['type']}")
        if d["description"]:
            click.echo(f"  Description: {d['description']}")
        if d["additional_constraints"]:
            click.echo(f"  Constraints: {d['additional_constraints']}")
        for key in ("floating_point_range", "integer_range"):
            if d[key]:
                r = d[key]
                click.echo(f"  Range: {r['from_value']} .. {r['to_value']} (step {r['step']})")
        click.echo(f"  Read only: {str(d['read_only']).lower()}")
        click.echo(f"  Dynamic typing: {str(d['dynamic_typing']).lower()}")


def _descriptor(d) -> dict:  # noqa: ANN001 - rcl_interfaces/ParameterDescriptor
    def ranges(items) -> dict | None:  # noqa: ANN001
        return ({"from_value": items[0].from_value, "to_value": items[0].to_value, "step": items[0].step}
                if len(items) else None)

    return {"name": d.name, "type": TYPE_NAMES.get(d.type, str(d.type)), "description": d.description,
            "additional_constraints": d.additional_constraints, "read_only": bool(d.read_only),
            "dynamic_typing": bool(d.dynamic_typing), "floating_point_range": ranges(d.floating_point_range),
            "integer_range": ranges(d.integer_range)}


def _plain(value: object) -> str:
    """A value as the node holds it, in YAML's flow style ('pid', '1.5', '[1.0, 2.0]', 'true')."""
    import yaml

    return yaml.safe_dump(value, default_flow_style=True, width=1 << 20).strip().removesuffix("\n...").strip()
