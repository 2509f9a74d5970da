"""`--foxglove` never changes a lockstep run, and what a client receives is what the bag holds.

The same scenario and seed is flown without the server and with it and a client (the Foxglove
WebSocket protocol, foxglove.websocket.v1, tests/foxglove_client.py) subscribed to every channel,
on the processes engine (DDS) and on the batch engine (no DDS: the server is fed by the recorder's
in-process tap): bag.mcap and metadata.yaml are byte-identical, and every message the client got
is a message of the bag, with its bytes, its log time and the bag's schema. `auv bag play
--foxglove` then serves that bag: the client gets every message of it, in log-time order, with the
server's time following it.
"""

from __future__ import annotations

import threading
import time
from collections import Counter
from pathlib import Path

import pytest
from foxglove_client import FoxgloveClient
from rosbags.rosbag2 import Reader

from auv_bringup.graph import GraphRun, RunOptions

pytestmark = pytest.mark.graph

SIM_TIME = 12.0


def _bag_messages(bag: Path) -> tuple[dict[str, tuple[str, str]], Counter]:
    """({topic: (schema name, message definition)}, Counter of (topic, log time, bytes))."""
    with Reader(bag) as reader:
        schemas = {c.topic: (c.msgtype, c.msgdef.data) for c in reader.connections}
        messages = Counter((c.topic, t, bytes(raw)) for c, t, raw in reader.messages())
    return schemas, messages


def _watch_everything(run: GraphRun, got: dict) -> None:
    """A client that connects as soon as the server listens and subscribes to every channel it is offered."""
    deadline = time.monotonic() + 300
    while run.live is None and time.monotonic() < deadline:
        time.sleep(0.01)
    client = FoxgloveClient(run.live.server.url)
    got["client"] = client
    subscribed: dict[int, int] = {}  # channel id -> subscription id
    while not client.closed:
        with client.lock:
            fresh = [cid for cid in client.channels if cid not in subscribed]
        for cid in fresh:
            subscribed[cid] = client._id()
            client._send({"op": "subscribe", "subscriptions": [{"id": subscribed[cid], "channelId": cid}]})
        got["subscribed"] = dict(subscribed)
        with client.lock:
            client.lock.wait(0.2)


def _fly(tmp: Path, name: str, engine: str, foxglove: bool) -> tuple[dict, dict]:
    run = GraphRun(RunOptions(name=name, runs_dir=tmp, progress=False, engine=engine, sim_time=SIM_TIME,
                              foxglove="127.0.0.1:0" if foxglove else None))
    got: dict = {}
    watcher = threading.Thread(target=_watch_everything, args=(run, got), daemon=True) if foxglove else None
    if watcher is not None:
        watcher.start()
    summary = run.execute()
    if watcher is not None:
        watcher.join(timeout=60)
    return summary, got


@pytest.mark.parametrize("engine", ["batch", "processes"])
def test_bag_is_byte_identical_with_a_client_watching_and_the_client_got_the_bags_bytes(tmp_path, engine):
    plain, _ = _fly(tmp_path, f"plain_{engine}", engine, foxglove=False)
    served, got = _fly(tmp_path, f"served_{engine}", engine, foxglove=True)
    assert plain["error"] is None and served["error"] is None, (plain["error"], served["error"])
    for name in ("bag.mcap", "metadata.yaml"):
        ours, theirs = (Path(s["bag"]) / name for s in (served, plain))
        assert ours.read_bytes() == theirs.read_bytes(), f"{engine}: {name} differs with --foxglove and a client"
    client: FoxgloveClient = got["client"]
    schemas, bag = _bag_messages(Path(served["bag"]))
    assert client.server_info["op"] == "serverInfo" and client.ws.subprotocol == "foxglove.websocket.v1"
    # every bag connection (recorded topics, /tf, markers) was advertised with the bag's schema, as cdr
    advertised = {c["topic"]: c for c in client.channels.values()}
    assert set(advertised) == set(schemas)
    for topic, (schema_name, definition) in schemas.items():
        channel = advertised[topic]
        assert (channel["schemaName"], channel["schema"], channel["encoding"], channel["schemaEncoding"]) == (
            schema_name, definition, "cdr", "ros2msg"), topic
    by_subscription = {sub: advertised_topic for cid, sub in got["subscribed"].items()
                       for advertised_topic in [client.channels[cid]["topic"]]}
    received = Counter((by_subscription[sub], t, payload) for sub, items in client.messages.items()
                       for t, payload in items)
    assert sum(received.values()) > 500
    assert not set(received) - set(bag), f"{engine}: the client got messages the bag does not hold"
    topics_seen = {topic for topic, _t, _b in received}
    for topic in ("/auv/odometry/filtered", "/auv/ground_truth/odometry", "/tf", "/diagnostics", "/clock",
                  "/auv/mission/path", "/auv/mission/markers"):  # the latched path: sent on subscription
        assert topic in topics_seen, topic
    # From its subscription on, the client got every message at the simulator's rate, none dropped (it
    # subscribes when a channel is advertised, which on the batch engine may be a step before release).
    ground_truth = sorted(t for topic, t, _b in received.elements() if topic == "/auv/ground_truth/odometry")
    in_bag = sorted(t for topic, t, _b in bag.elements() if topic == "/auv/ground_truth/odometry")
    assert ground_truth == in_bag[-len(ground_truth):] and len(ground_truth) > len(in_bag) / 2
    # the server's time followed /clock up to the end of the run
    assert client.times == sorted(client.times) and client.times[-1] >= SIM_TIME * 1e9 - 1e8
    client.close()


def test_bag_play_foxglove_serves_the_bag_with_its_schemas_bytes_and_time(tmp_path):
    from auv_bringup.foxglove.replay import serve_bag

    summary = GraphRun(RunOptions(name="source", runs_dir=tmp_path, progress=False, engine="batch",
                                  sim_time=8.0, report=False)).execute()
    assert summary["error"] is None
    bag = Path(summary["bag"])
    schemas, messages = _bag_messages(bag)
    ready = threading.Event()
    box: dict = {}

    def on_ready(server) -> None:  # noqa: ANN001
        box["url"] = server.url
        ready.set()

    player = threading.Thread(target=lambda: box.update(sent=serve_bag(bag, None, 40.0, 120.0, "127.0.0.1:0",
                                                                       on_ready=on_ready)))
    player.start()
    assert ready.wait(60)
    client = FoxgloveClient(box["url"])
    client.wait(lambda: len(client.channels) == len(schemas), what="every channel")
    subs = {client.subscribe(c["topic"]): c["topic"] for c in list(client.channels.values())}
    player.join(timeout=300)
    client.wait(lambda: client.closed, what="the end of the bag")
    got = Counter((subs[sub], t, payload) for sub, items in client.messages.items() for t, payload in items)
    assert got == messages  # every message of the bag, byte for byte, at its log time
    assert box["sent"] == dict(Counter(topic for topic, _t, _b in messages.elements()))
    assert all(sorted(client.messages[s]) == client.messages[s] for s in client.messages)  # log-time order
    assert client.times == sorted(client.times) and client.times[-1] == max(t for _tp, t, _b in messages)
