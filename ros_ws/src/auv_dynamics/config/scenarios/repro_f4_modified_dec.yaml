# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# Chism 1990 through the graph: `auv reproduce` case F4. Start as the thesis: at the
# origin, 10 m deep, heading north (map yaw pi/2), at 6 ft/s; 1 L = 17.4 ft = 5.3035 m.
# modified DEC xi = 0.5, k_n = 0.2; current 2 ft/s toward east.
name: repro_f4_modified_dec
description: "F4: modified DEC xi = 0.5, k_n = 0.2 (Chism 1990)."
vehicle: sdv
mission: repro_sdv_long_45
control:
  law: sdv_modified_dec
  parameters: {sdv_modified_dec.steering.k_n: 0.2, sdv_modified_dec.steering.xi: 0.5}
initial_state: {x: 0.0, y: 0.0, depth: 10.0, yaw: 1.5707963267948966, body_velocity: [1.8288, 0.0, 0.0, 0.0, 0.0, 0.0]}
environment:
  current: {type: constant, velocity: [0.6096, 0.0000, 0.0]}   # map ENU, m/s
duration: 150
seed: 1
control_rate: 10
physics_rate: 100
