# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# Chism 1990 through the graph: `auv reproduce` case F4. Start as the thesis: at the
# origin, 10 m deep, heading north (map yaw pi/2), at 6 ft/s; 1 L = 17.4 ft = 5.3035 m.
# DEC k_n = 2: v_c estimate 1.4142 ft/s, y -> 0; current 2 ft/s toward east.
name: repro_f4_dec_kn2
description: "F4: DEC k_n = 2: v_c estimate 1.4142 ft/s, y -> 0 (Chism 1990)."
vehicle: sdv
mission: repro_sdv_long_45
control:
  law: sdv_dec
  parameters: {sdv_dec.steering.k_n: 2.0}
initial_state: {x: 0.0, y: 0.0, depth: 10.0, yaw: 1.5707963267948966, body_velocity: [1.8288, 0.0, 0.0, 0.0, 0.0, 0.0]}
environment:
  current: {type: constant, velocity: [0.6096, 0.0000, 0.0]}   # map ENU, m/s
duration: 150
seed: 1
control_rate: 10
physics_rate: 100
