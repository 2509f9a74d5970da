"""Plant-side faults in the pure simulator core: dead and stuck thrusters, sensor outages.

The references are runs of the same core without the fault, driven by hand into the state the
fault forces, so every comparison is bit for bit.
"""

from __future__ import annotations

import numpy as np
import pytest

from auv_common.nav_types import NavState
from auv_common.samples import DvlSample, ImuSample, PressureSample, UsblSample
from auv_common.vehicle import load_vehicle, vehicle_file
from auv_dynamics.faults import FaultSchedule, PlantThrusterFaults, SensorOutage, ThrusterFault
from auv_dynamics.integrator import step_vehicle
from auv_dynamics.sensors import SensorSuite
from auv_dynamics.simulator import Disturbances, SimClock, Simulator

pytestmark = pytest.mark.unit

CLOCK = SimClock.from_rates(10.0, 100.0)
IBUBBLE = load_vehicle(vehicle_file("ibubble"))
NAMES = [t.name for t in IBUBBLE.thrusters]
T3, T5 = NAMES.index("T3"), NAMES.index("T5")
START = NavState(position_ned=np.array([0.0, 0.0, 2.0]))


def simulator(faults: FaultSchedule | None = None, vehicle=IBUBBLE) -> Simulator:
    return Simulator(vehicle, CLOCK, 1, START, Disturbances(faults=faults))


def fly(sim: Simulator, commands: list[np.ndarray]) -> tuple[list[np.ndarray], list]:
    """One control step per command; the state after each and every sensor sample."""
    samples = sim.initial_samples()
    states = []
    for command in commands:
        sim.set_actuators(command)
        samples += sim.advance()
        states.append(sim.x.copy())
    return states, samples


def thrust(**by_name: float) -> np.ndarray:
    f = np.zeros(len(NAMES))
    for name, value in by_name.items():
        f[NAMES.index(name)] = value
    return f


def assert_same(a: tuple[list, list], b: tuple[list, list]) -> None:
    for x, y in zip(a[0], b[0], strict=True):
        np.testing.assert_array_equal(x, y)
    assert len(a[1]) == len(b[1])
    for s, r in zip(a[1], b[1], strict=True):
        assert type(s) is type(r) and s.t == r.t
        for name in s.__slots__:
            np.testing.assert_array_equal(getattr(s, name), getattr(r, name))


def test_a_dead_thruster_delivers_nothing_from_at_whatever_it_is_commanded() -> None:
    """T3 commanded 20 N for 1 s, dead from 0.5 s: the same plant as T3 commanded 20 N then 0 N."""
    dead = FaultSchedule(thrusters=(ThrusterFault("T3", "dead", 0.5),))
    faulty = fly(simulator(dead), [thrust(T3=20.0)] * 10)
    reference = fly(simulator(), [thrust(T3=20.0)] * 5 + [thrust()] * 5)
    assert_same(faulty, reference)
    # and the fault really acted: the intact vehicle keeps accelerating along T3's direction
    intact = fly(simulator(), [thrust(T3=20.0)] * 10)
    u_intact, u_faulty = intact[0][-1][7], faulty[0][-1][7]
    assert u_intact > u_faulty > 0.0
    # from 0.5 s the dead thruster's 20 N is gone: the surge speed then only decays
    surge = [x[7] for x in faulty[0]]
    assert all(b < a for a, b in zip(surge[5:], surge[6:], strict=False))


def test_a_fault_between_control_steps_lands_on_its_physics_step() -> None:
    """at = 0.35 s: the first 35 physics steps see T3's 20 N, the rest none (the IMU sees it too)."""
    sim = simulator(FaultSchedule(thrusters=(ThrusterFault("T3", "dead", 0.35),)))
    sim.initial_samples()
    sim.set_actuators(thrust(T3=20.0))
    applied = []
    for _ in range(6):
        sim.advance()
        applied.append(sim.applied[T3])  # what the last physics step of the control step got
    assert applied == [20.0, 20.0, 20.0, 0.0, 0.0, 0.0]
    reference = simulator()
    reference.initial_samples()
    reference.set_actuators(thrust(T3=20.0))
    for _ in range(3):
        reference.advance()
    x = reference.x.copy()
    for n in range(10):  # step 3 by hand: 5 physics steps with 20 N, then 5 with none
        t = (30 + n) * CLOCK.physics_dt
        x = step_vehicle(reference.model, x, thrust(T3=20.0 if n < 5 else 0.0), CLOCK.physics_dt,
                         reference.current.velocity(t), np.zeros(6))
    faulty = simulator(FaultSchedule(thrusters=(ThrusterFault("T3", "dead", 0.35),)))
    faulty.initial_samples()
    faulty.set_actuators(thrust(T3=20.0))
    for _ in range(4):
        faulty.advance()
    np.testing.assert_array_equal(faulty.x, x)
    faults = PlantThrusterFaults(FaultSchedule(thrusters=(ThrusterFault("T3", "dead", 0.35),)), NAMES)
    assert faults.apply(349_999_999, thrust(T3=20.0))[T3] == 20.0
    assert faults.apply(350_000_000, thrust(T3=20.0))[T3] == 0.0
    assert faults.active(350_000_000) == ["T3:dead"] and faults.active(0) == []


def test_a_stuck_thruster_holds_its_thrust_or_what_it_delivered_up_to_the_fault() -> None:
    """Stuck at 0.3 s, just as the command changes from 10 N to -5 N: it keeps delivering 10 N."""
    held = FaultSchedule(thrusters=(ThrusterFault("T5", "stuck", 0.3),))
    commands = [thrust(T5=10.0)] * 3 + [thrust(T5=-5.0)] * 4
    assert_same(fly(simulator(held), commands), fly(simulator(), [thrust(T5=10.0)] * 7))
    given = FaultSchedule(thrusters=(ThrusterFault("T5", "stuck", 0.3, thrust=-12.0),))
    assert_same(fly(simulator(given), commands), fly(simulator(), [thrust(T5=10.0)] * 3 + [thrust(T5=-12.0)] * 4))


def test_no_faults_is_bit_identical_to_the_simulator_without_a_schedule() -> None:
    commands = [thrust(T1=5.0, T5=3.0)] * 5
    assert_same(fly(simulator(FaultSchedule()), commands), fly(simulator(), commands))
    assert simulator().fault_values() == {}


# ------------------------------------------------------------------------------ sensor outages

SENSORS = {
    "imu": {"rate": 50.0, "orientation_noise": 0.005, "gyro_noise": 0.002, "accel_noise": 0.02},
    "dvl": {"rate": 5.0, "noise": 0.003},
    "pressure": {"rate": 10.0, "noise": 50.0},
    "usbl": {"rate": 1.0, "noise": 0.15, "delay": 0.5},
}
DT = 0.01


def sample_run(outages: tuple[SensorOutage, ...], steps: int = 1000) -> tuple[list, SensorSuite]:
    suite = SensorSuite(SENSORS, 7, 1025.0, 9.81, outages=FaultSchedule(sensor_outages=outages))
    state = NavState(position_ned=np.array([1.0, 2.0, 3.0]), velocity_body=np.array([0.5, 0.1, 0.0, 0.0, 0.0, 0.02]))
    out = []
    for n in range(steps + 1):
        out.extend(suite.sample(n, DT, state, np.zeros(3)))
    return out, suite


def key(sample) -> tuple:
    return type(sample).__name__, sample.t


def test_an_outage_drops_exactly_its_window_and_leaves_every_other_sample_bit_identical() -> None:
    """DVL 5 Hz off for [2, 5) s: pings 2.0, 2.2, ... 4.8 (15) are gone; nothing else changes."""
    reference, _ = sample_run(())
    silenced, suite = sample_run((SensorOutage("dvl", 2.0, 5.0),))
    dvl_ref = [s for s in reference if isinstance(s, DvlSample)]
    dvl = [s for s in silenced if isinstance(s, DvlSample)]
    gone = [s for s in dvl_ref if 2.0 - 1e-9 <= s.t < 5.0 - 1e-9]
    assert len(dvl_ref) == 51 and len(gone) == 15 and len(dvl) == 36
    assert suite.outage_suppressed == {"dvl": 15}
    kept = {key(s): s for s in silenced}
    assert [key(s) for s in reference if s not in gone] == [key(s) for s in silenced]
    for s in reference:
        if s in gone:
            continue
        twin = kept[key(s)]
        for name in s.__slots__:
            np.testing.assert_array_equal(getattr(twin, name), getattr(s, name))
    assert dvl[0].t < 2.0 and min(s.t for s in dvl if s.t >= 2.0) == pytest.approx(5.0)


def test_a_delayed_fix_due_inside_the_window_is_dropped_too() -> None:
    """USBL pings each second, delivered 0.5 s late: off for [3.2, 4.8) drops the ping of 3 s (due
    3.5 s) and the one of 4 s (measured inside); the 5 s ping comes out at 5.5 s as usual."""
    reference, _ = sample_run(())
    silenced, suite = sample_run((SensorOutage("usbl", 3.2, 4.8),))
    usbl_ref = [s.t for s in reference if isinstance(s, UsblSample)]
    usbl = [s.t for s in silenced if isinstance(s, UsblSample)]
    assert [t for t in usbl_ref if t not in usbl] == [3.0, 4.0]
    assert suite.outage_suppressed == {"usbl": 2}
    others = [key(s) for s in silenced if isinstance(s, ImuSample | PressureSample | DvlSample)]
    assert others == [key(s) for s in reference if isinstance(s, ImuSample | PressureSample | DvlSample)]


def test_the_simulator_reports_what_its_faults_did() -> None:
    faults = FaultSchedule(
        thrusters=(ThrusterFault("T3", "dead", 0.2),), sensor_outages=(SensorOutage("dvl", 0.0, 0.5),)
    )
    sim = simulator(faults)
    _states, samples = fly(sim, [thrust()] * 10)
    assert not [s for s in samples if isinstance(s, DvlSample) and s.t < 0.5 - 1e-9]
    assert len([s for s in samples if isinstance(s, DvlSample)]) == 3  # 0.6, 0.8, 1.0 s
    assert sim.fault_values() == {"dvl_outage_suppressed": 3, "thruster_faults": "T3:dead"}  # 0.0, 0.2, 0.4 s
    dvl_only = FaultSchedule(sensor_outages=faults.sensor_outages)
    with pytest.raises(ValueError, match="not configured"):
        SensorSuite({"imu": SENSORS["imu"]}, 1, 1025.0, 9.81, outages=dvl_only)
