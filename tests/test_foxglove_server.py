"""The Foxglove server alone: address rules, the protocol handshake, data as given, values both ways.

The server (auv_bringup.foxglove.server) listens on loopback unless a remote address is asked for
explicitly; it speaks foxglove.websocket.v1 (and its new name foxglove.sdk.v1) and refuses a client
that offers neither; what the tap gives it reaches a subscribed client byte for byte with its log
time; a client that is not subscribed costs the tap nothing but a look-up; parameter values keep their
ROS type through JSON (a whole double stays a double).
"""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from conftest import bringup_refusal
from foxglove_client import FoxgloveClient
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from auv_bringup.foxglove import values
from auv_bringup.foxglove.address import AddressError, parse_address
from auv_bringup.foxglove.server import FoxgloveServer

pytestmark = pytest.mark.unit


@pytest.mark.parametrize(("text", "expected"), [
    ("127.0.0.1:8765", ("127.0.0.1", 8765)), (":9000", ("127.0.0.1", 9000)), ("9001", ("127.0.0.1", 9001)),
    ("localhost", ("localhost", 8765)), ("127.0.0.2:0", ("127.0.0.2", 0)), ("[::1]:8766", ("::1", 8766)),
])
def test_loopback_addresses_are_taken(text, expected):
    assert parse_address(text) == expected


@pytest.mark.parametrize(("text", "reason"), [
    ("0.0.0.0:8765", "not a loopback address"), ("192.168.1.5", "not a loopback address"),
    ("robot.local:8765", "not a loopback address"), ("127.0.0.1:70000", "port must be in [0, 65535]"),
    ("127.0.0.1:http", "port must be an integer"),
])
def test_bad_or_remote_addresses_are_refused_with_the_reason(text, reason):
    with pytest.raises(AddressError, match=reason.replace("[", r"\[")):
        parse_address(text)


def test_a_remote_address_is_taken_only_when_asked_for():
    assert parse_address("0.0.0.0:8765", allow_remote=True) == ("0.0.0.0", 8765)


def test_bringup_refuses_a_remote_foxglove_address_in_one_line(tmp_path):
    line = bringup_refusal(tmp_path / "runs", "--foxglove", "0.0.0.0:8765")
    assert line.startswith("bringup: --foxglove: 0.0.0.0 is not a loopback address") and "--foxglove-remote" in line
    line = bringup_refusal(tmp_path / "runs", "--foxglove-remote")
    assert line == "bringup: --foxglove-remote: only with --foxglove"


def _connection(topic: str, msgtype: str, definition: str) -> SimpleNamespace:
    return SimpleNamespace(topic=topic, msgtype=msgtype, msgdef=SimpleNamespace(data=definition))


def test_a_subscribed_client_gets_the_taps_bytes_and_time_and_others_nothing():
    server = FoxgloveServer("127.0.0.1", 0, name="unit")
    try:
        server.connection(_connection("/clock", "rosgraph_msgs/msg/Clock", "builtin_interfaces/Time clock\n"))
        server.connection(_connection("/a", "std_msgs/msg/String", "string data\n"))
        client = FoxgloveClient(server.url)
        assert client.ws.subprotocol == "foxglove.websocket.v1"
        assert client.server_info["capabilities"] == ["time"]  # no graph: data only
        client.wait(lambda: len(client.channels) == 2, what="both channels")
        assert client.channel("/a")["schema"] == "string data\n" and client.channel("/a")["schemaEncoding"] == "ros2msg"
        sub = client.subscribe("/a")
        client.wait(lambda: server.subscribers("/a") == 1, what="the subscription")
        payloads = [bytes([0, 1, 0, 0, 2, 0, 0, 0, 120 + i, 0]) for i in range(50)]
        for i, payload in enumerate(payloads):
            server.message("/a", 1_000_000 * i, payload)
            server.message("/clock", 1_000_000 * i, b"clock")  # not subscribed: only the time moves
        client.wait(lambda: len(client.received(sub)) == 50 and client.times[-1:] == [49_000_000], what="50 messages")
        assert client.received(sub) == [(1_000_000 * i, p) for i, p in enumerate(payloads)]
        assert list(client.messages) == [sub]  # nothing of /clock's data
        assert client.times == sorted(set(client.times))
        client.close()
    finally:
        server.stop()


def test_a_client_without_the_foxglove_subprotocol_is_refused():
    server = FoxgloveServer("127.0.0.1", 0, name="unit")
    try:
        with pytest.raises(InvalidStatus):
            connect(server.url, subprotocols=["some.other.v1"], open_timeout=30, legacy=True).close()
        with connect(server.url, subprotocols=["foxglove.sdk.v1"], open_timeout=30) as ws:  # the new name
            assert ws.subprotocol == "foxglove.sdk.v1" and '"serverInfo"' in ws.recv(timeout=30)
    finally:
        server.stop()


def test_a_busy_port_is_refused_with_the_reason():
    from auv_bringup.foxglove.server import ServerError

    first = FoxgloveServer("127.0.0.1", 0, name="unit")
    try:
        with pytest.raises(ServerError, match=f"cannot listen on 127.0.0.1:{first.port}"):
            FoxgloveServer("127.0.0.1", first.port, name="unit")
    finally:
        first.stop()


def test_parameter_values_keep_their_ros_type_through_json():
    from rcl_interfaces.msg import ParameterValue

    double = ParameterValue(type=values.DOUBLE, double_value=5.0)
    entry = values.to_json("/auv/controller.pid.surge.kp", double)
    assert entry == {"name": "/auv/controller.pid.surge.kp", "value": 5.0, "type": "float64"}
    assert isinstance(values.from_json({"name": "x", "value": 5, "type": "float64"}), float)
    array = values.to_json("/auv/x.a", ParameterValue(type=values.DOUBLE_ARRAY, double_array_value=[1.0, 2.0]))
    assert array["type"] == "float64_array" and values.from_json(array) == [1.0, 2.0]
    raw = values.to_json("/auv/x.b", ParameterValue(type=values.BYTE_ARRAY, byte_array_value=[b"\x01", b"\xff"]))
    assert raw["type"] == "byte_array" and values.from_json(raw) == b"\x01\xff"
    assert values.to_json("/auv/x.c", ParameterValue(type=values.STRING, string_value="roc"))["value"] == "roc"
    assert values.to_json("/auv/x.d", ParameterValue()) == {"name": "/auv/x.d"}  # not set
    assert values.split_name("/auv/controller.pid.surge.kp") == ("/auv/controller", "pid.surge.kp")
    assert values.split_name("controller.kp") is None and values.split_name("/auv/controller") is None


def test_bag_play_refuses_a_remote_foxglove_address_in_one_line(tmp_path, capsys):
    from auv_bringup import replay

    (tmp_path / "metadata.yaml").write_text("")
    assert replay.main([str(tmp_path), "--foxglove", "0.0.0.0:8765"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("replay: --foxglove: 0.0.0.0 is not a loopback address")
