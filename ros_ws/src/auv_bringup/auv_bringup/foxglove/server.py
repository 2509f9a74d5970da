"""A Foxglove WebSocket server (subprotocol foxglove.websocket.v1) on `websockets`, for a run or a bag.

Why not foxglove-sdk's server: foxglove-sdk 0.30.3 (like foxglove_bridge >= 3) accepts only the renamed
subprotocol foxglove.sdk.v1 and answers a foxglove.websocket.v1 handshake with HTTP 400, so Lichtblick
before its 2025-12 release, older Foxglove Studio and every ws-protocol client cannot connect. The wire
protocol is the same under both names, so this server accepts both: current Foxglove connects too.

Channels: one per bag connection, advertised with the bag's own schema (name 'nav_msgs/msg/Odometry',
encoding ros2msg, the bag's message definition) and 'cdr' messages: each message is sent with the bytes
and log time (sim time) the bag holds, so Foxglove decodes the live run exactly as it decodes the bag,
and the shipped layout works on both. Time: the server's time is /clock's (capability `time`).
Nothing the run's thread does waits on a client: `message` appends to each subscribed client's bounded
queue (a client that cannot keep up loses its oldest queued messages) and wakes its sender on the
server's own thread (asyncio loop), so a client can neither slow nor change a lockstep run.

With a GraphAccess (a live run) a client may also (capabilities parameters, parametersSubscribe,
services, clientPublish; encoding cdr):
* get, set and subscribe to parameters, named '/auv/controller.pid.surge.kp'; a set goes to the node
  (see access.py); a refusal is answered with the node's unchanged value and a status error with the reason;
* call the planner's pause/resume/abort and the estimator's reset (std_srvs/srv/Trigger, CDR);
* publish on the graph's operator inputs (/<ns>/mission/replace, /<ns>/set_pose), CDR.
Requests that wait for the graph run on a worker thread, never on the loop.
"""

from __future__ import annotations

import asyncio
import contextlib
import importlib
import json
import logging
import struct
import threading
import time
from collections import deque
from collections.abc import Iterable

from auv_bringup.foxglove import values

LOG = logging.getLogger("auv_bringup.foxglove")
SUBPROTOCOLS = ("foxglove.websocket.v1", "foxglove.sdk.v1")  # one wire protocol, two names
CLIENT_BACKLOG = 8192  # messages queued per client before its oldest is dropped (a burst of a fast run)
STATUS_INFO, STATUS_WARNING, STATUS_ERROR = 0, 1, 2
TRIGGER_TYPE = "std_srvs/srv/Trigger"
TRIGGER_RESPONSE = "bool success\nstring message\n"  # std_srvs/srv/Trigger_Request has no field
INPUT_TYPES = {  # a client may publish these (either spelling of the name), decoded with the class
    "nav_msgs/msg/Path": "nav_msgs.msg.Path", "nav_msgs/Path": "nav_msgs.msg.Path",
    "geometry_msgs/msg/PoseWithCovarianceStamped": "geometry_msgs.msg.PoseWithCovarianceStamped",
    "geometry_msgs/PoseWithCovarianceStamped": "geometry_msgs.msg.PoseWithCovarianceStamped",
}


class ServerError(RuntimeError):
    """The server cannot start (address in use, cannot bind)."""


class _Client:
    """One connection: its subscriptions, its parameter subscriptions, its queue of outgoing frames."""

    def __init__(self, ws, loop: asyncio.AbstractEventLoop) -> None:  # noqa: ANN001
        self.ws = ws
        self.loop = loop
        self.subscriptions: dict[int, int] = {}  # subscription id -> channel id
        self.parameters: set[str] = set()
        self.channels: dict[int, tuple[str, type]] = {}  # client channel id -> (topic, message class)
        self.frames: deque = deque(maxlen=CLIENT_BACKLOG)  # data (messages, time): the oldest dropped
        self.control: deque = deque()  # answers, advertisements, statuses: never dropped
        self.dropped = 0
        self.idle = False  # the sender waits for `wake`
        self.wake = asyncio.Event()

    def push(self, frame: bytes | str, control: bool = False) -> None:
        """Queue a frame from any thread; wake the sender if it sleeps. Never waits."""
        if control:
            self.control.append(frame)
        else:
            if len(self.frames) == self.frames.maxlen:
                self.dropped += 1
            self.frames.append(frame)
        if self.idle:
            self.idle = False
            self.loop.call_soon_threadsafe(self.wake.set)

    def send_json(self, msg: dict) -> None:
        self.push(json.dumps(msg), control=True)

    async def send_forever(self) -> None:
        while True:
            while self.control or self.frames:
                await self.ws.send(self.control.popleft() if self.control else self.frames.popleft())
            self.idle = True
            if self.control or self.frames:  # queued between the last pop and `idle`
                self.idle = False
                continue
            await self.wake.wait()
            self.wake.clear()


class FoxgloveServer:
    """The server; also the recorder's tap (auv_common.ros.recorder.RecorderTap)."""

    def __init__(self, host: str, port: int, name: str, access=None, services: Iterable[str] = (),  # noqa: ANN001
                 inputs: dict[str, str] | None = None, latched: Iterable[str] = ()) -> None:
        """access: a GraphAccess (None: data only, as for a bag); services: Trigger services offered;
        inputs: topic -> message type a client may publish on; latched: topics published once (the
        mission path): a client subscribing later gets the last message, as a transient-local reader would."""
        self.name = name
        self.latched = set(latched)
        self._last: dict[str, tuple[int, bytes]] = {}  # latched topic -> its last (log time, bytes)
        self.access = access
        self.inputs = dict(inputs or {})
        self.services = {i + 1: s for i, s in enumerate(services)} if access is not None else {}
        self.channels: dict[int, dict] = {}  # channel id -> its advertisement
        self._channel_ids: dict[str, int] = {}  # topic -> channel id
        self._targets: dict[int, tuple[tuple[_Client, int], ...]] = {}  # channel id -> (client, subscription id)
        self._clients: set[_Client] = set()
        self.time_ns = -1
        self.session_id = str(time.time_ns())
        self._loop = asyncio.new_event_loop()
        self._ready = threading.Event()
        self._failure: BaseException | None = None
        self._stopped: asyncio.Future | None = None
        self._thread = threading.Thread(target=self._serve, args=(host, port), name="foxglove_server", daemon=True)
        self._thread.start()
        self._ready.wait()
        if self._failure is not None:
            raise ServerError(f"cannot listen on {host}:{port}: {self._failure}")
        self.host = host

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"ws://{host}:{self.port}"

    def capabilities(self) -> list[str]:
        base = ["time"]
        if self.access is not None:
            base += ["parameters", "parametersSubscribe", "services", "clientPublish"]
        return base

    # ---------------------------------------------------------------- the loop's thread

    def _serve(self, host: str, port: int) -> None:
        asyncio.set_event_loop(self._loop)
        try:
            self._loop.run_until_complete(self._main(host, port))
        except BaseException as exc:  # noqa: BLE001 - reported to the constructor (bind failed)
            self._failure = exc
        finally:
            self._ready.set()

    async def _main(self, host: str, port: int) -> None:
        from websockets.asyncio.server import serve

        self._stopped = self._loop.create_future()
        async with serve(self._connection, host, port, subprotocols=list(SUBPROTOCOLS), compression=None,
                         max_size=None, ping_interval=None) as server:
            self.port = server.sockets[0].getsockname()[1]
            self._ready.set()
            await self._stopped

    async def _connection(self, ws) -> None:  # noqa: ANN001 - a websockets ServerConnection
        client = _Client(ws, self._loop)
        client.send_json({"op": "serverInfo", "name": self.name, "capabilities": self.capabilities(),
                                "supportedEncodings": ["cdr"], "metadata": {}, "sessionId": self.session_id})
        if self.channels:
            client.send_json({"op": "advertise", "channels": list(self.channels.values())})
        if self.services:
            client.send_json({"op": "advertiseServices", "services": [
                self._service_advertisement(i, s) for i, s in self.services.items()]})
        if self.time_ns >= 0:
            client.push(struct.pack("<BQ", 2, self.time_ns))
        self._clients.add(client)
        sender = asyncio.create_task(client.send_forever())
        try:
            async for frame in ws:
                if isinstance(frame, str):
                    await self._on_text(client, frame)
                else:
                    await self._on_binary(client, frame)
        except Exception as exc:  # noqa: BLE001 - a client's fault ends its connection, never the server
            LOG.warning("foxglove client dropped: %s", exc)
        finally:
            self._clients.discard(client)
            for sub in list(client.subscriptions):
                self._unsubscribe(client, sub)
            sender.cancel()

    @staticmethod
    def _service_advertisement(service_id: int, name: str) -> dict:
        def part(kind: str, text: str) -> dict:
            return {"encoding": "cdr", "schemaName": f"{TRIGGER_TYPE}_{kind}", "schemaEncoding": "ros2msg",
                    "schema": text}

        return {"id": service_id, "name": name, "type": TRIGGER_TYPE, "requestSchema": "",
                "responseSchema": TRIGGER_RESPONSE, "request": part("Request", ""),
                "response": part("Response", TRIGGER_RESPONSE)}

    def _status(self, client: _Client | None, level: int, text: str) -> None:
        """A status message to one client (None: all)."""
        LOG.log(logging.ERROR if level == STATUS_ERROR else logging.INFO, "%s", text)
        frame = json.dumps({"op": "status", "level": level, "message": text})
        for c in [client] if client is not None else list(self._clients):
            c.push(frame, control=True)

    async def _on_text(self, client: _Client, text: str) -> None:
        msg = json.loads(text)
        op = msg.get("op")
        if op == "subscribe":
            for sub in msg.get("subscriptions", []):
                self._subscribe(client, int(sub["id"]), int(sub["channelId"]))
        elif op == "unsubscribe":
            for sub in msg.get("subscriptionIds", []):
                self._unsubscribe(client, int(sub))
        elif op in ("getParameters", "setParameters") and self.access is not None:
            work = self._get_parameters if op == "getParameters" else self._set_parameters
            argument = msg.get("parameterNames", []) if op == "getParameters" else msg.get("parameters", [])
            answer = await self._loop.run_in_executor(None, work, client, argument)
            if op == "getParameters" or msg.get("id") is not None:
                reply = {"op": "parameterValues", "parameters": answer}
                if msg.get("id") is not None:
                    reply["id"] = msg["id"]
                client.send_json(reply)
        elif op == "subscribeParameterUpdates" and self.access is not None:
            client.parameters |= set(msg.get("parameterNames", []))
        elif op == "unsubscribeParameterUpdates":
            client.parameters -= set(msg.get("parameterNames", []))
        elif op == "advertise" and self.access is not None:
            for channel in msg.get("channels", []):
                self._client_advertise(client, channel)
        elif op == "unadvertise":
            for channel_id in msg.get("channelIds", []):
                client.channels.pop(int(channel_id), None)
        else:
            self._status(client, STATUS_WARNING, f"operation {op!r} is not supported by this server")

    async def _on_binary(self, client: _Client, data: bytes) -> None:
        opcode = data[0]
        if opcode == 1 and self.access is not None:  # client message data: channel id, payload
            (channel_id,) = struct.unpack_from("<I", data, 1)
            target = client.channels.get(channel_id)
            if target is not None:
                self._client_message(client, target, bytes(data[5:]))
        elif opcode == 2 and self.access is not None:  # service call request
            service_id, call_id, n = struct.unpack_from("<III", data, 1)
            encoding = bytes(data[13:13 + n]).decode()
            asyncio.create_task(self._service_call(client, service_id, call_id, encoding))

    # ---------------------------------------------------------------- subscriptions and data

    def _subscribe(self, client: _Client, sub: int, channel_id: int) -> None:
        if channel_id not in self.channels:
            self._status(client, STATUS_WARNING, f"subscribe: no channel {channel_id}")
            return
        client.subscriptions[sub] = channel_id
        self._targets[channel_id] = (*self._targets.get(channel_id, ()), (client, sub))
        last = self._last.get(self.channels[channel_id]["topic"])
        if last is not None:
            client.push(struct.pack("<BIQ", 1, sub, last[0]) + last[1])

    def _unsubscribe(self, client: _Client, sub: int) -> None:
        channel_id = client.subscriptions.pop(sub, None)
        if channel_id is not None:
            self._targets[channel_id] = tuple(t for t in self._targets.get(channel_id, ()) if t != (client, sub))

    def connection(self, connection) -> None:  # noqa: ANN001 - a rosbags Connection
        """A channel for one bag connection, with the bag's schema (any thread)."""
        if connection.topic in self._channel_ids:
            return
        channel_id = len(self.channels) + 1
        advertisement = {"id": channel_id, "topic": connection.topic, "encoding": "cdr",
                         "schemaName": connection.msgtype, "schema": connection.msgdef.data,
                         "schemaEncoding": "ros2msg"}
        self.channels[channel_id] = advertisement
        self._channel_ids[connection.topic] = channel_id
        frame = json.dumps({"op": "advertise", "channels": [advertisement]})
        for client in list(self._clients):
            client.push(frame, control=True)

    def message(self, topic: str, t_ns: int, data: bytes) -> None:
        """One message as the bag holds it (log time = sim time); /clock also moves the server's time.
        Called on the run's thread: with no subscriber it is two dictionary look-ups."""
        if topic in self.latched:
            self._last[topic] = (t_ns, data)
        targets = self._targets.get(self._channel_ids.get(topic, 0))
        if targets:
            for client, sub in targets:
                client.push(struct.pack("<BIQ", 1, sub, t_ns) + data)
        if topic == "/clock":
            self.broadcast_time(t_ns)

    def broadcast_time(self, t_ns: int) -> None:
        """The server's time (sim time) moves to t_ns, if later."""
        if t_ns > self.time_ns:
            self.time_ns = t_ns
            if self._clients:
                frame = struct.pack("<BQ", 2, t_ns)
                for client in list(self._clients):
                    client.push(frame)

    def drain(self, timeout: float) -> None:
        """Wait (up to `timeout` wall seconds) until every client was sent what is queued for it."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and any(c.frames or c.control for c in list(self._clients)):
            time.sleep(0.02)

    def subscribers(self, topic: str) -> int:
        return len(self._targets.get(self._channel_ids.get(topic, 0), ()))

    def client_count(self) -> int:
        return len(self._clients)

    # ---------------------------------------------------------------- parameters (worker threads)

    def _get_parameters(self, client: _Client, names: list[str]) -> list[dict]:
        """Every node's parameters (no names) or the named ones, as the nodes hold them."""
        from auv_bringup.foxglove.access import AccessError

        by_node: dict[str, list[str] | None] = {node: None for node in self.access.nodes} if not names else {}
        for name in names:
            split = values.split_name(name)
            if split is None:
                self._status(client, STATUS_ERROR, f"parameter '{name}': not '<node>.<parameter>' "
                                                   f"(e.g. /auv/controller.controller)")
                continue
            by_node.setdefault(split[0], []).append(split[1])
        out: list[dict] = []
        for node, wanted in by_node.items():
            try:
                wanted = wanted if wanted is not None else self.access.list_parameters(node)
                got = self.access.get_parameters(node, wanted)
            except AccessError as exc:
                self._status(client, STATUS_ERROR, f"get parameters of {node}: {exc}")
                continue
            out += [values.to_json(values.foxglove_name(node, n), v) for n, v in zip(wanted, got, strict=True)]
        return out

    def _set_parameters(self, client: _Client, entries: list[dict]) -> list[dict]:
        """Each change goes to its node as `auv param set` sends it (the node's declared type first);
        answered with the node's value after it. A refusal is a status error naming the reason."""
        from rclpy.parameter import Parameter

        from auv_bringup.foxglove.access import AccessError
        from auv_bringup.param_set import convert_for_type

        out: list[dict] = []
        for entry in entries:
            name = str(entry.get("name", ""))
            split = values.split_name(name)
            if split is None:
                self._status(client, STATUS_ERROR, f"parameter '{name}': not '<node>.<parameter>' "
                                                   f"(e.g. /auv/controller.controller)")
                continue
            node, parameter = split
            value = values.from_json(entry)
            try:
                if value is None:
                    ok, reason = False, "a parameter cannot be unset while the graph runs"
                else:
                    value = convert_for_type(value, self.access.parameter_type(node, parameter))
                    ok, reason = self.access.set_parameter(node, Parameter(parameter, value=value))
                if not ok:
                    self._status(client, STATUS_ERROR, f"{name} = {value!r} refused: {reason}")
                out += self._get_parameters(client, [name])
            except AccessError as exc:
                self._status(client, STATUS_ERROR, f"{name}: {exc}")
            except (TypeError, ValueError) as exc:  # a value rclpy cannot hold (a mixed list)
                self._status(client, STATUS_ERROR, f"{name} = {value!r} refused: {exc}")
        return out

    def parameters_changed(self, node: str, changed: list) -> None:
        """A node's /parameter_events (whoever made the change): to the clients subscribed to them."""
        node = node if node.startswith("/") else "/" + node
        named = [(values.foxglove_name(node, name), value) for name, value in changed]
        for client in list(self._clients):
            wanted = [values.to_json(n, v) for n, v in named if n in client.parameters]
            if wanted:
                client.send_json({"op": "parameterValues", "parameters": wanted})

    # ---------------------------------------------------------------- services, client publish

    async def _service_call(self, client: _Client, service_id: int, call_id: int, encoding: str) -> None:
        from rclpy.serialization import serialize_message

        from auv_bringup.foxglove.access import AccessError

        def failure(text: str) -> None:
            client.send_json({"op": "serviceCallFailure", "serviceId": service_id, "callId": call_id,
                                    "message": text})

        service = self.services.get(service_id)
        if service is None:
            failure(f"no service {service_id}")
            return
        if encoding != "cdr":
            failure(f"{service}: encoding {encoding!r} not supported (cdr)")
            return
        try:  # std_srvs/Trigger has an empty request: the payload is not needed
            response = await self._loop.run_in_executor(None, self.access.call_trigger, service)
        except AccessError as exc:
            failure(f"{service}: {exc}")
            return
        LOG.info("%s: %s", service, response.message)
        payload = serialize_message(response)
        client.push(struct.pack("<BIII", 3, service_id, call_id, 3) + b"cdr" + payload, control=True)

    def _client_advertise(self, client: _Client, channel: dict) -> None:
        topic, schema, encoding = channel.get("topic"), channel.get("schemaName"), channel.get("encoding")
        wanted = self.inputs.get(topic)
        module_path = INPUT_TYPES.get(schema)
        if wanted is None or encoding != "cdr" or module_path is None or INPUT_TYPES.get(wanted) != module_path:
            allowed = ", ".join(f"{t} ({m}, cdr)" for t, m in self.inputs.items()) or "none"
            self._status(client, STATUS_ERROR, f"client publish on {topic} ({schema}, {encoding}) refused: a "
                                               f"client may publish only on {allowed}")
            return
        module, _, cls = module_path.rpartition(".")
        client.channels[int(channel["id"])] = (topic, getattr(importlib.import_module(module), cls))

    def _client_message(self, client: _Client, target: tuple[str, type], data: bytes) -> None:
        from rclpy.serialization import deserialize_message

        topic, cls = target
        try:
            msg = deserialize_message(data, cls)
        except Exception as exc:  # noqa: BLE001 - bytes that are not a CDR message of the type
            self._status(client, STATUS_ERROR, f"client message on {topic}: not a CDR {cls.__name__} ({exc})")
            return
        self.access.publish(topic, msg)

    # ---------------------------------------------------------------- stop

    def stop(self) -> None:
        """Close every connection and stop listening."""
        if self._stopped is not None and not self._loop.is_closed():
            with contextlib.suppress(RuntimeError):
                self._loop.call_soon_threadsafe(lambda: self._stopped.done() or self._stopped.set_result(None))
        self._thread.join(timeout=10.0)
