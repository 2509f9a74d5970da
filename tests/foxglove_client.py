"""A small Foxglove WebSocket protocol client (subprotocol foxglove.websocket.v1) for the tests.

Written from the protocol's specification, on `websockets` (sync API), independent of the server's
library: JSON text messages for control (serverInfo, advertise, parameterValues, status, ...), binary
frames for data (opcode 1 message data, 2 time, 3 service call response). A reader thread files every
message; the test waits on conditions with wall-clock timeouts only as a guard against hanging.
"""

from __future__ import annotations

import json
import struct
import threading
import time
from collections.abc import Callable

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

SUBPROTOCOL = "foxglove.websocket.v1"


class FoxgloveClient:
    def __init__(self, url: str, connect_timeout: float = 120.0) -> None:
        deadline = time.monotonic() + connect_timeout
        while True:  # the server may not listen yet (the run is starting)
            try:
                self.ws = connect(url, subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=10, legacy=True)
                break
            except (OSError, TimeoutError):
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
        assert self.ws.subprotocol == SUBPROTOCOL
        self.lock = threading.Condition()
        self.server_info: dict | None = None
        self.channels: dict[int, dict] = {}  # channel id -> advertised channel
        self.services: dict[str, dict] = {}  # name -> advertised service
        self.messages: dict[int, list[tuple[int, bytes]]] = {}  # subscription id -> [(log time, payload)]
        self.times: list[int] = []
        self.statuses: list[dict] = []
        self.parameter_values: list[dict] = []  # every parameterValues message
        self.service_responses: dict[int, tuple[str, bytes]] = {}  # call id -> (encoding, payload)
        self.service_failures: dict[int, str] = {}
        self.closed = False
        self._next_id = 1
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.wait(lambda: self.server_info is not None, timeout=60, what="serverInfo")  # the server speaks first

    # ---------------------------------------------------------------- reading

    def _read(self) -> None:
        try:
            for frame in self.ws:
                with self.lock:
                    if isinstance(frame, str):
                        self._on_json(json.loads(frame))
                    else:
                        self._on_binary(frame)
                    self.lock.notify_all()
        except ConnectionClosed:
            pass
        with self.lock:
            self.closed = True
            self.lock.notify_all()

    def _on_json(self, msg: dict) -> None:
        op = msg.get("op")
        if op == "serverInfo":
            self.server_info = msg
        elif op == "advertise":
            for ch in msg["channels"]:
                self.channels[ch["id"]] = ch
        elif op == "unadvertise":
            for cid in msg["channelIds"]:
                self.channels.pop(cid, None)
        elif op == "advertiseServices":
            for s in msg["services"]:
                self.services[s["name"]] = s
        elif op == "parameterValues":
            self.parameter_values.append(msg)
        elif op == "status":
            self.statuses.append(msg)
        elif op == "serviceCallFailure":
            self.service_failures[msg["callId"]] = msg["message"]

    def _on_binary(self, data: bytes) -> None:
        opcode = data[0]
        if opcode == 1:  # message data: subscription id u32, log time u64, payload
            sub, log_time = struct.unpack_from("<IQ", data, 1)
            self.messages.setdefault(sub, []).append((log_time, bytes(data[13:])))
        elif opcode == 2:  # time u64
            self.times.append(struct.unpack_from("<Q", data, 1)[0])
        elif opcode == 3:  # service call response: service id, call id, encoding length, encoding, payload
            _service, call, n = struct.unpack_from("<III", data, 1)
            self.service_responses[call] = (data[13:13 + n].decode(), bytes(data[13 + n:]))

    def wait(self, condition: Callable[[], bool], timeout: float = 120.0, what: str = "") -> None:
        deadline = time.monotonic() + timeout
        with self.lock:
            while not condition():
                left = deadline - time.monotonic()
                if left <= 0 or self.closed:
                    raise AssertionError(f"foxglove client: gave up waiting for {what or condition}")
                self.lock.wait(min(left, 0.5))

    # ---------------------------------------------------------------- requests

    def _send(self, msg: dict) -> None:
        self.ws.send(json.dumps(msg))

    def _id(self) -> int:
        self._next_id += 1
        return self._next_id

    def channel(self, topic: str) -> dict:
        self.wait(lambda: any(c["topic"] == topic for c in self.channels.values()), what=f"channel {topic}")
        with self.lock:
            return next(c for c in self.channels.values() if c["topic"] == topic)

    def subscribe(self, topic: str) -> int:
        channel = self.channel(topic)
        sub = self._id()
        self._send({"op": "subscribe", "subscriptions": [{"id": sub, "channelId": channel["id"]}]})
        return sub

    def received(self, sub: int) -> list[tuple[int, bytes]]:
        with self.lock:
            return list(self.messages.get(sub, []))

    def get_parameters(self, names: list[str], timeout: float = 120.0) -> dict[str, object]:
        request = f"get{self._id()}"
        self._send({"op": "getParameters", "parameterNames": names, "id": request})
        self.wait(lambda: any(m.get("id") == request for m in self.parameter_values), timeout, f"getParameters {names}")
        with self.lock:
            answer = next(m for m in self.parameter_values if m.get("id") == request)
        return {p["name"]: p.get("value") for p in answer["parameters"]}

    def set_parameters(self, values: dict[str, object], timeout: float = 120.0) -> dict[str, object]:
        """Set, and the values the server answers with (the node's value after the change)."""
        request = f"set{self._id()}"
        params = []
        for name, value in values.items():
            entry = {"name": name, "value": value}
            if isinstance(value, float):
                entry["type"] = "float64"
            params.append(entry)
        self._send({"op": "setParameters", "parameters": params, "id": request})
        self.wait(lambda: any(m.get("id") == request for m in self.parameter_values), timeout, f"set {values}")
        with self.lock:
            answer = next(m for m in self.parameter_values if m.get("id") == request)
        return {p["name"]: p.get("value") for p in answer["parameters"]}

    def subscribe_parameters(self, names: list[str]) -> None:
        self._send({"op": "subscribeParameterUpdates", "parameterNames": names})

    def call_service(self, name: str, payload: bytes, timeout: float = 120.0) -> tuple[bool, bytes | str]:
        """(True, response payload) or (False, the failure message)."""
        self.wait(lambda: name in self.services, timeout, f"service {name}")
        service = self.services[name]
        call = self._id()
        encoding = b"cdr"
        self.ws.send(struct.pack("<BIII", 2, service["id"], call, len(encoding)) + encoding + payload)
        self.wait(lambda: call in self.service_responses or call in self.service_failures, timeout, f"call {name}")
        with self.lock:
            if call in self.service_failures:
                return False, self.service_failures[call]
            return True, self.service_responses[call][1]

    def advertise(self, topic: str, schema_name: str) -> int:
        channel = self._id()
        self._send({"op": "advertise", "channels": [{"id": channel, "topic": topic, "encoding": "cdr",
                                                     "schemaName": schema_name}]})
        return channel

    def publish(self, channel: int, payload: bytes) -> None:
        self.ws.send(struct.pack("<BI", 1, channel) + payload)

    def close(self) -> None:
        self.ws.close()
        self._reader.join(timeout=10)
