"""guard_live_parameters (auv_common/ros/parameters.py): the one on-set path of every node, with its audit trail.

In process, on the probe's own context: set_parameters answers as the parameter service would, and every
refused or accepted change is queued on the node's diagnostics; declarations are not audited.
"""

from __future__ import annotations

import pytest
import rclpy
from rclpy.exceptions import ParameterNotDeclaredException
from rclpy.parameter import Parameter

from auv_common.parameters import ParamSpec, common_parameters, spec_table
from auv_common.ros.parameters import check_against_specs, declare_from_specs, guard_live_parameters

pytestmark = pytest.mark.node

SPECS = [*common_parameters(), ParamSpec("pid.surge.kp", 1.0, "gain", minimum=0.0, maximum=100.0),
         ParamSpec("pid.surge.ki", 0.1, "gain", minimum=0.0, maximum=100.0)]
LATE = ParamSpec("late", 1.0, "declared after the guard, as LockstepPort may")


class _Diagnostics:
    def __init__(self) -> None:
        self.rejected: list[tuple[str, str]] = []
        self.events: list[str] = []

    def reject(self, what: str, reason: str) -> None:
        self.rejected.append((what, reason))

    def event(self, _level: bytes, message: str) -> None:
        self.events.append(message)


@pytest.fixture
def node(ros_probe):
    n = rclpy.create_node("audited", context=ros_probe.context)
    declare_from_specs(n, SPECS)
    guard_live_parameters(n, lambda params: check_against_specs(spec_table([*SPECS, LATE]), params))
    n.diagnostics = _Diagnostics()
    yield n
    n.destroy_node()


def test_accepted_and_refused_changes_are_queued_events(node) -> None:
    assert node.set_parameters([Parameter("pid.surge.kp", value=5.0)])[0].successful
    assert node.diagnostics.events == ["parameter pid.surge.kp = 5.0 accepted"]
    result = node.set_parameters([Parameter("pid.surge.kp", value=-1.0)])[0]  # rclpy's range check
    assert not result.successful
    result = node.set_parameters([Parameter("use_sim_time", value=True)])[0]  # the spec's read-only check
    assert not result.successful and "'use_sim_time' is read-only while running" in result.reason
    assert [what for what, _ in node.diagnostics.rejected] == ["parameter pid.surge.kp", "parameter use_sim_time"]
    assert "out of range" in node.diagnostics.rejected[0][1]
    assert node.diagnostics.events == ["parameter pid.surge.kp = 5.0 accepted"]  # nothing refused was "accepted"
    assert node.get_parameter("pid.surge.kp").value == 5.0 and node.get_parameter("use_sim_time").value is False


def test_an_unknown_name_is_answered_with_close_matches(node) -> None:
    with pytest.raises(ParameterNotDeclaredException, match=r"'pid.surge.kpp' is not a parameter of audited; "
                                                            r"did you mean pid.surge.kp, pid.surge.ki"):
        node.set_parameters([Parameter("pid.surge.kpp", value=1.0)])
    assert node.diagnostics.rejected[0][0] == "parameter pid.surge.kpp"


def test_a_declaration_is_not_audited(node) -> None:
    node.declare_parameter("late", 1.0)
    assert node.diagnostics.events == [] and node.diagnostics.rejected == []
    assert node.set_parameters([Parameter("late", value=2.0)])[0].successful
    assert node.diagnostics.events == ["parameter late = 2.0 accepted"]
