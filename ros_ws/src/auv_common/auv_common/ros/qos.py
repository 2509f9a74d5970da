"""QoS profiles of the graph, and draining a subscription's queue in one callback."""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Lockstep topics must never drop a sample: reliable, deep history, and transient local, so a
# reader whose match with a writer completes only after the writer's first messages (DDS matches
# each side on its own schedule) still receives them. Consumers are idempotent by stamp
# (`auv_common.lockstep`), so a re-delivered sample can never be fused twice.
LOCKSTEP_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=200,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
# Published once, delivered to late joiners (mission path).
LATCHED_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

# Free-running sensor inputs: best effort matches both reliable and best-effort publishers (real
# drivers publish best effort), volatile matches transient-local ones; deep enough for a burst.
SENSOR_DATA_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=100,
    reliability=ReliabilityPolicy.BEST_EFFORT,
    durability=DurabilityPolicy.VOLATILE,
)


def take_queued(subscription) -> list:
    """Every message already queued on a subscription, taken without another executor pass.

    The executor takes one message per wake-up and rebuilds its wait set each time; a burst of
    samples (five IMU messages per control step) is far cheaper drained in one callback. A guarded
    subscription takes only the graph's publishers' messages (auv_common.ros.publisher_filter).
    """
    if getattr(subscription, "in_process", False):  # a bus subscription: every message was already delivered
        return []
    from auv_common.ros.publisher_filter import take_message

    out = []
    with subscription.handle:
        while (taken := take_message(subscription)) is not None:
            out.append(taken[0])
    return out
