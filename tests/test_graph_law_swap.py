"""Live law swaps in the graph: pid -> roc -> robust_filter at scheduled sim times, bumpless, reproducible.

The scenario's `control.law_schedule` is turned by bringup into the controller's `law_schedule`
parameter; the controller swaps on the first step at or after each time, seeding the new law from
the current state, reference and last wrench (initialize_law). The run must complete the default
mission, record each swap on /diagnostics with its stamp, keep the wrench jump at each swap within
5 % of the wrench limits, and give the same bag twice for the same seed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from auv_bringup.graph import GraphError, GraphRun, RunOptions
from auv_common.bag import read_messages
from auv_common.stamps import header_ns
from auv_common.vehicle import load_vehicle
from auv_control.laws import make_control_law

pytestmark = pytest.mark.graph

SWAPS = {40.0: ("pid", "roc"), 80.0: ("roc", "robust_filter")}
# Song & Arshad's (2016) gains are the JHUROV's (K_P = 0.04: 251 s settling); on the iBubble mission the position
# stiffness is raised to 0.4 (still K_D² > 4 K_P) and roll/pitch get the cascade's levelling PD, since
# the iBubble's 4.7 N·m/rad of restoring alone does not hold it level while its thrusters work.
ROBUST_FILTER_ON_IBUBBLE = {"robust_filter.kp.x": 0.4, "robust_filter.kp.y": 0.4, "robust_filter.kp.z": 0.4,
                            "robust_filter.level.kp": 10.0, "robust_filter.level.kd": 5.0}


def _scenario(tmp: Path, schedule: list[str]) -> Path:
    path = tmp / "swap.yaml"
    path.write_text(yaml.safe_dump({
        "name": "law_swap", "description": "default survey, pid -> roc -> robust_filter",
        "vehicle": "ibubble", "mission": "default_survey", "duration": 160.0, "seed": 1,
        "control": {"law_schedule": schedule},
    }))
    return path


def _run(tmp: Path, name: str) -> dict:
    options = RunOptions(scenario=str(_scenario(tmp, ["roc@40", "robust_filter@80"])), name=name, runs_dir=tmp,
                         engine="batch",
                         progress=False, extra_parameters={"controller": dict(ROBUST_FILTER_ON_IBUBBLE)})
    return GraphRun(options).execute()


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> list[dict]:
    tmp = tmp_path_factory.mktemp("swap")
    return [_run(tmp, "swap_a")]  # same seed, same bag: tests/test_batch_engine.py[law_swap], across engines


def _wrenches(bag: str) -> tuple[np.ndarray, np.ndarray]:
    msgs = read_messages(bag, ["/auv/control/wrench"])["/auv/control/wrench"]
    t = np.array([header_ns(m) for m in msgs]) / 1e9
    w = np.array([[m.wrench.force.x, m.wrench.force.y, m.wrench.force.z,
                   m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z] for m in msgs])
    return t, w


def test_scheduled_swaps_complete_the_default_mission_without_a_bump(runs) -> None:
    s = runs[0]
    assert s["error"] is None, s["error"]
    assert s["mission_status"] == "completed" and s["ok"] is True
    assert not s["crashed_nodes"]
    events = []
    for array in read_messages(s["bag"], ["/diagnostics"])["/diagnostics"]:
        for status in array.status:
            if status.name.endswith("controller") and "control law changed" in status.message:
                events.append((header_ns(array) / 1e9, status.message))
    assert [t for t, _ in events] == list(SWAPS)
    for (t, message), (old, new) in zip(events, SWAPS.values(), strict=True):
        assert f"from '{old}' to '{new}' at {t:.3f} s" in message and "bumpless" in message
    ibubble = load_vehicle("ibubble")
    roc = make_control_law("roc", {}, ibubble)
    limits = np.maximum(np.abs(roc.lo), roc.hi)  # FRD per-DOF capacity; the wire's FLU only flips signs
    t, w = _wrenches(s["bag"])
    for t_swap, (old, new) in SWAPS.items():
        k = int(np.flatnonzero(np.isclose(t, t_swap))[0])
        jump = np.abs(w[k] - w[k - 1])
        print(f"swap {old} -> {new} at {t_swap} s: wrench jump {np.round(jump, 4)} "
              f"(largest {100 * (jump / limits).max():.3f} % of the limits); the step after: "
              f"{np.round(np.abs(w[k + 1] - w[k]), 3)}")
        assert np.all(jump <= 0.05 * limits)
    print(f"cross-track RMS on straight legs {s['cross_track_rms_straight']} m")



def test_an_unknown_law_in_the_schedule_stops_bringup_naming_the_field(tmp_path) -> None:
    path = _scenario(tmp_path, ["lqr@10"])
    with pytest.raises(GraphError, match="control.law_schedule.*lqr"):
        GraphRun(RunOptions(scenario=str(path), name="bad", runs_dir=tmp_path, progress=False))


def test_a_live_parameter_swap_happens_on_the_next_step_without_a_bump(tmp_path) -> None:
    """`controller: roc` set through the parameter service while the graph flies (the
    `ros2 param set` path): accepted, applied on the next lockstep step, stamped and bumpless."""
    import signal
    import threading
    import time

    from conftest import RosProbe
    from test_live_parameters import _set

    run = GraphRun(RunOptions(name="live_swap", sim_time=3600.0, runs_dir=tmp_path, progress=False))
    summary: dict = {}
    thread = threading.Thread(target=lambda: summary.update(run.execute()))
    thread.start()
    probe = RosProbe("swap_probe")
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and run.sim_time_ns < 5_000_000_000:
            thread.join(timeout=0.1)
        answer = _set(probe.node, probe.executor, "controller", "controller", "roc")
        set_at = run.sim_time_ns
        while time.monotonic() < deadline + 60 and run.sim_time_ns < set_at + 3_000_000_000:
            thread.join(timeout=0.1)
    finally:
        run.request_stop(signal.SIGINT)
        thread.join(timeout=180)
        probe.close()
    assert answer == (True, "")
    assert not summary["crashed_nodes"]
    events = [(header_ns(a) / 1e9, s.message) for a in read_messages(run.bag_dir, ["/diagnostics"])["/diagnostics"]
              for s in a.status if "control law changed" in s.message]
    assert len(events) == 1
    t_swap, message = events[0]
    assert f"from 'pid' to 'roc' at {t_swap:.3f} s (parameter, bumpless)" in message
    roc = make_control_law("roc", {}, load_vehicle("ibubble"))
    t, w = _wrenches(str(run.bag_dir))
    k = int(np.flatnonzero(np.isclose(t, t_swap))[0])
    print(f"live swap pid -> roc at {t_swap} s: wrench jump {np.round(np.abs(w[k] - w[k - 1]), 4)}")
    assert np.all(np.abs(w[k] - w[k - 1]) <= 0.05 * np.maximum(np.abs(roc.lo), roc.hi))


def test_scenario_control_parameters_give_the_law_a_wrong_nominal_model(tmp_path) -> None:
    """control.parameters (e.g. Xu et al.'s (2020) 20 % low nominal model) reach the controller's parameters;
    an unknown or out-of-range one, or a combination the law refuses, stops bringup naming the field."""
    def scenario(parameters: dict) -> str:
        path = tmp_path / "nominal.yaml"
        path.write_text(yaml.safe_dump({"name": "nominal", "vehicle": "ibubble", "mission": "default_survey",
                                        "duration": 10.0, "seed": 1, "control": {"parameters": parameters}}))
        return str(path)

    run = GraphRun(RunOptions(scenario=scenario({"roc.nominal.mass_scale": 0.8, "roc.nominal.damping_scale": 0.8}),
                              controller="roc", name="good", runs_dir=tmp_path, progress=False))
    controller = run.parameters()["/auv/controller"]["ros__parameters"]
    assert controller["roc.nominal.mass_scale"] == 0.8 and controller["roc.nominal.damping_scale"] == 0.8
    for bad, expect in (({"roc.nominal.mass_scale": -1.0}, "control.parameters.roc.nominal.mass_scale"),
                        ({"roc.no_such_gain": 1.0}, "not a control-law parameter"),
                        ({"robust_filter.kd.x": 0.1}, "K_D² > 4 K_P")):
        with pytest.raises(GraphError, match=expect):
            GraphRun(RunOptions(scenario=scenario(bad), name=f"bad{len(str(bad))}", runs_dir=tmp_path,
                                progress=False))
