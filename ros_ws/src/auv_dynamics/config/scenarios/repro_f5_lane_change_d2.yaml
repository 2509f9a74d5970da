# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# Chism 1990 through the graph: `auv reproduce` case F5. Start as the thesis: at the
# origin, 10 m deep, heading north (map yaw pi/2), at 6 ft/s; 1 L = 17.4 ft = 5.3035 m.
# Plain law, target distance 2 L, still water.
name: repro_f5_lane_change_d2
description: "F5: lane change, plain law, target distance 2 L (Chism 1990)."
vehicle: sdv
mission: repro_sdv_lane_change_d2
control:
  law: sdv_plain
initial_state: {x: 0.0, y: 0.0, depth: 10.0, yaw: 1.5707963267948966, body_velocity: [1.8288, 0.0, 0.0, 0.0, 0.0, 0.0]}
environment:
  current: {type: constant, velocity: [0.0000, 0.0000, 0.0]}   # map ENU, m/s
duration: 110
seed: 1
control_rate: 10
physics_rate: 100
