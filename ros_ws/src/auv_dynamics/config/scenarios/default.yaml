# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# The default run, identical to the bringup's defaults: iBubble, default survey, 160 s, seed 1,
# still water, no disturbance, the vehicle file's sensors. Loader: auv_dynamics/scenario.py.
name: default
description: iBubble flies the default lawn-mower survey in still water.
vehicle: ibubble
mission: default_survey
initial_state:            # map ENU (x east, y north, m), depth down (m), yaw ENU (rad, 0 = east)
  x: 0.0
  y: 0.0
  depth: 0.0
  yaw: 0.0
environment:
  current: {type: constant, velocity: [0.0, 0.0, 0.0]}   # map ENU, m/s (as --current)
duration: 160.0           # s of simulated time
seed: 1
control_rate: 10.0        # Hz
physics_rate: 100.0       # Hz, a whole multiple of control_rate
