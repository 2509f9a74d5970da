#!/usr/bin/env python3
"""Print what taking one lockstep message costs: rclpy's take against the allow-listed take.

    .venv/bin/python scripts/benchmark_take.py            # Odometry, Imu, DiagnosticArray (typed) and raw
    .venv/bin/python scripts/benchmark_take.py --batch 200 --rounds 20

For each message type, a publisher queues a batch of messages on a subscription of the lockstep QoS
(both in this process, over DDS), then the batch is taken three ways, the order rotated per round:
* rclpy: `handle.take_message(msg_type, raw)`, what the graph took with before the allow-lists;
* gid: auv_common.ros.gid_take alone (rcl_take, or rcl_take_serialized_message for a raw
  subscription, with the publisher's GID, through ctypes);
* filtered: auv_common.ros.publisher_filter.take_message, the graph's take now (the GID take and
  the judgement, cached per GID, that the publisher is the graph's).
Figures are the median over rounds of the mean per message, microseconds of wall time; printed, never
asserted. The domain is ROS_DOMAIN_ID (set it), discovery on localhost.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--batch", type=int, default=200, help="messages queued per take (the lockstep depth)")
    parser.add_argument("--rounds", type=int, default=15)
    args = parser.parse_args()

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from nav_msgs.msg import Odometry
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import Imu

    from auv_common.ros import gid_take, publisher_filter
    from auv_common.ros.graph_node import GraphNode

    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=args.batch, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    rclpy.init()
    source = GraphNode("bench_source", start_parameter_services=False)
    sink = GraphNode("bench_sink", start_parameter_services=False)
    sink.publisher_filter = publisher_filter.PublisherFilter(sink, ["/bench_source"])
    manifest = DiagnosticArray(status=[DiagnosticStatus(name="sim_step", values=[
        KeyValue(key=k, value=" ".join(str(10**8 * i + j) for j in range(5))) for i, k in enumerate("abcde")])])
    cases = [("Odometry", Odometry, Odometry(), False), ("Imu", Imu, Imu(), False),
             ("DiagnosticArray", DiagnosticArray, manifest, False), ("Odometry raw", Odometry, Odometry(), True)]

    def rclpy_take(sub):  # noqa: ANN001, ANN202
        return sub.handle.take_message(sub.msg_type, sub.raw)

    def gid_only(sub):  # noqa: ANN001, ANN202
        taken = gid_take.take_with_gid(sub)
        return None if taken is None else (taken[0], taken[2])

    takes = {"rclpy": rclpy_take, "gid": gid_only, "filtered": publisher_filter.take_message}
    empty: dict[str, list[float]] = {name: [] for name in takes}
    print(f"per-message take, us (median of {args.rounds} rounds of {args.batch} queued messages)")
    print(f"{'message':<18}" + "".join(f"{name:>10}" for name in takes) + f"{'filtered/rclpy':>16}")
    for label, cls, msg, raw in cases:
        topic = f"/bench_take_{cls.__name__.lower()}{'_raw' if raw else ''}"
        pub = source.create_publisher(cls, topic, qos)
        sub = sink.create_subscription(cls, topic, lambda _m: None, qos, raw=raw, guarded=True)
        deadline = time.monotonic() + 30
        while (sub.get_publisher_count() < 1 or not sink.get_publishers_info_by_topic(topic)) \
                and time.monotonic() < deadline:
            time.sleep(0.05)
        samples: dict[str, list[float]] = {name: [] for name in takes}
        for r in range(args.rounds + 1):
            order = list(takes)[r % 3:] + list(takes)[:r % 3]
            for name in order:
                for _ in range(args.batch):
                    pub.publish(msg)
                time.sleep(0.1)  # delivered into the reader's history before the clock starts
                got = 0
                t0 = time.perf_counter()
                with sub.handle:
                    while takes[name](sub) is not None:
                        got += 1
                elapsed = time.perf_counter() - t0
                if r > 0:  # round 0 warms up (and judges the publisher once)
                    samples[name].append(elapsed / max(got, 1) * 1e6)
        with sub.handle:  # a take that finds nothing: the recorder looks at every tap on each /clock
            for name, take in takes.items():
                t0 = time.perf_counter()
                for _ in range(2000):
                    take(sub)
                empty[name].append((time.perf_counter() - t0) / 2000 * 1e6)
        medians = {name: statistics.median(v) for name, v in samples.items()}
        print(f"{label:<18}" + "".join(f"{medians[n]:>10.1f}" for n in takes)
              + f"{medians['filtered'] / medians['rclpy']:>16.2f}")
        source.destroy_publisher(pub)
        sink.destroy_subscription(sub)
    print(f"{'empty take':<18}" + "".join(f"{statistics.median(empty[n]):>10.1f}" for n in takes)
          + f"{statistics.median(empty['filtered']) / statistics.median(empty['rclpy']):>16.2f}")
    source.destroy_node()
    sink.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
