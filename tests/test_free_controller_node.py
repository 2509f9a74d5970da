"""The controller node in free-running mode: the staleness gate through ROS.

The test plays the simulator's /clock and the estimator and planner: the law runs on a sim-time
timer; with the estimate stopped the wrench goes to zero with an ERROR naming the estimate and its
age, and the law resumes when estimates come again. Every assertion is on stamps, never on time.
"""

from __future__ import annotations

import math

import pytest
from conftest import start_node, stop_node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock

from auv_common.ros.conversions import time_msg
from auv_common.ros.qos import LOCKSTEP_QOS
from auv_common.stamps import stamp_to_ns

pytestmark = pytest.mark.node

STEP_NS = 100_000_000
MAX_AGE_NS = 300_000_000  # the default: three control periods at 10 Hz


def _odometry(t_ns: int, east: float = 0.0) -> Odometry:
    msg = Odometry()
    msg.header.stamp = time_msg(t_ns)
    msg.pose.pose.orientation.w = 1.0
    msg.pose.pose.position.x = east
    return msg


def _norm(w: WrenchStamped) -> float:
    f, t = w.wrench.force, w.wrench.torque
    return math.sqrt(sum(v * v for v in (f.x, f.y, f.z, t.x, t.y, t.z)))


@pytest.fixture
def controller(ros_probe):
    proc = start_node("auv_control.controller_node", "controller", "-p", "free_running:=true",
                      "-p", "use_sim_time:=true")
    yield ros_probe
    stop_node(proc)


def test_stale_estimate_zeroes_the_wrench_with_an_error_and_the_law_resumes(controller):
    node = controller.node
    wrenches: dict[int, WrenchStamped] = {}
    diagnostics: list[tuple[bytes, str]] = []
    node.create_subscription(WrenchStamped, "/auv/control/wrench",
                             lambda m: wrenches.setdefault(stamp_to_ns(m.header.stamp), m), LOCKSTEP_QOS)
    node.create_subscription(DiagnosticArray, "/diagnostics",
                             lambda m: diagnostics.extend((s.level, s.message) for s in m.status), LOCKSTEP_QOS)
    clock_pub = node.create_publisher(Clock, "/clock", LOCKSTEP_QOS)
    odom_pub = node.create_publisher(Odometry, "/auv/odometry/filtered", LOCKSTEP_QOS)
    ref_pub = node.create_publisher(Odometry, "/auv/guidance/reference", LOCKSTEP_QOS)
    assert controller.spin_until(lambda: min(p.get_subscription_count() for p in (clock_pub, odom_pub, ref_pub)) >= 1
                                 and node.count_publishers("/auv/control/wrench") >= 1)

    def step(k: int, estimate: bool) -> WrenchStamped:
        """Inputs stamped t_k (the estimate only if asked), then /clock = t_k; the wrench of t_k."""
        t_ns = k * STEP_NS
        if estimate:
            odom_pub.publish(_odometry(t_ns))
        ref_pub.publish(_odometry(t_ns, east=2.0))  # 2 m east of the vehicle: a clear demand
        # rclpy reads /clock best effort: a lost tick is sent again (the same time twice fires no timer twice)
        for _attempt in range(10):
            clock_pub.publish(Clock(clock=time_msg(t_ns)))
            if controller.spin_until(lambda: t_ns in wrenches, timeout=2.0):
                return wrenches[t_ns]
        raise AssertionError(f"no wrench stamped {t_ns / 1e9:.1f} s")

    k = 0
    # Fresh inputs: the law flies (once both inputs have arrived, within the age limit).
    flying = [step(k := k + 1, estimate=True) for _ in range(5)]
    assert _norm(flying[-1]) > 1e-3
    last_estimate_ns = k * STEP_NS

    # Estimate stopped: once it is older than max_age the wrench is zero and an ERROR names it.
    stale = [step(k := k + 1, estimate=False) for _ in range(6)]
    for w in stale:
        age = stamp_to_ns(w.header.stamp) - last_estimate_ns
        if age > MAX_AGE_NS:
            assert _norm(w) == 0.0, f"wrench at age {age / 1e9:.1f} s not zero"
        else:
            assert _norm(w) > 1e-3, f"wrench at age {age / 1e9:.1f} s held although the estimate is fresh"
    assert controller.spin_until(lambda: any(level == DiagnosticStatus.ERROR and "estimate stale" in text
                                             for level, text in diagnostics))
    error = next(text for level, text in diagnostics if level == DiagnosticStatus.ERROR and "estimate stale" in text)
    assert "s old" in error and "reference" not in error.split(":")[0]

    # Estimates again: the law resumes (reset, reported) and the wrench is non-zero.
    resumed = [step(k := k + 1, estimate=True) for _ in range(3)]
    assert _norm(resumed[-1]) > 1e-3
    assert controller.spin_until(lambda: any("resumed" in text for _level, text in diagnostics))
