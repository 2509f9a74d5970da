"""The simulator node's parameter specs (pure data; the ParamSpec core is auv_common.parameters), and the
specs of the whole graph for bringup's params-file check."""

from __future__ import annotations

from auv_common.limits import MAX_CURRENT, MAX_EXTENT
from auv_common.parameters import ParamSpec, common_parameters, frame_parameters, free_running_parameters

SIMULATOR_PARAMETERS: tuple[ParamSpec, ...] = (
    ParamSpec("vehicle", "ibubble", "Vehicle description: packaged name or YAML path.", read_only=True),
    ParamSpec("scenario", "", "Scenario YAML (path or packaged name); when set it fixes vehicle, start and "
              "environment.", read_only=True),
    ParamSpec("seed", 1, "Noise seed; the same seed gives the same run.", minimum=0, maximum=2**32 - 1,
              read_only=True),
    *common_parameters(),
    *frame_parameters(),
    ParamSpec("physics_rate", 100.0, "RK4 physics rate, Hz, a whole multiple of control_rate.", minimum=0.0,
              maximum=1e4, exclusive_minimum=True, read_only=True),
    ParamSpec("duration", 0.0, "Simulated seconds to run; 0 runs until stopped.", minimum=0.0, maximum=1e6,
              read_only=True),
    ParamSpec("paused", False, "Hold the simulation before its first step (bringup releases it). Only a start "
              "gate: once the simulator has started a live change is refused (the lockstep cannot be frozen "
              "mid-run); pause the mission through the planner's ~/pause instead."),
    ParamSpec("initial_pose", [0.0, 0.0, 0.0, 0.0], "Start pose without a scenario: map ENU x, y (m), depth "
              "down (m), yaw ENU (rad).", minimum=-MAX_EXTENT, maximum=MAX_EXTENT, length=4, read_only=True),
    ParamSpec("current", [0.0, 0.0, 0.0], "Constant current without a scenario, map ENU, m/s.",
              minimum=-MAX_CURRENT, maximum=MAX_CURRENT, length=3, read_only=True),
    *free_running_parameters(),
    ParamSpec("free_running.real_time_factor", 1.0, "Free-running: sim seconds per wall second the simulator "
              "steps at (1.0 = real time).", minimum=0.0, maximum=100.0, exclusive_minimum=True, read_only=True),
    ParamSpec("free_running.max_lead", 0.0, "Free-running: how far behind the step about to be integrated the "
              "loop's newest answers (actuator state, guidance reference) may be, s; 0: the step from t waits until "
              "both answered t (at most free_running.max_wait).", minimum=0.0, maximum=60.0, read_only=True),
    ParamSpec("free_running.max_wait", 1.0, "Free-running: wall seconds the world waits for a silent actuator "
              "state or reference before running on without it (0: never wait, pure wall-clock pacing).",
              minimum=0.0, maximum=60.0, read_only=True),
)
