# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# Chism 1990 through the graph: `auv reproduce` case F3. Start as the thesis: at the
# origin, 10 m deep, heading north (map yaw pi/2), at 6 ft/s; 1 L = 17.4 ft = 5.3035 m.
# integral law k_n = 2: y -> 0 with some overshoot; current 2 ft/s toward east.
name: repro_f3_integral_kn2
description: "F3: integral law k_n = 2: y -> 0 with some overshoot (Chism 1990)."
vehicle: sdv
mission: repro_sdv_long_45
control:
  law: sdv_integral
  parameters: {sdv_integral.steering.k_n: 2.0}
initial_state: {x: 0.0, y: 0.0, depth: 10.0, yaw: 1.5707963267948966, body_velocity: [1.8288, 0.0, 0.0, 0.0, 0.0, 0.0]}
environment:
  current: {type: constant, velocity: [0.6096, 0.0000, 0.0]}   # map ENU, m/s
duration: 400   # the integral pole (-0.05/s) settles after the overshoot: 400 s as the 6-DOF core test
seed: 1
control_rate: 10
physics_rate: 100
