# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# Chism 1990 through the graph: `auv reproduce` case F7. Start as the thesis: at the
# origin, 10 m deep, heading north (map yaw pi/2), at 6 ft/s; 1 L = 17.4 ft = 5.3035 m.
# Ch. VII noise study: DEC, k_n = 2, controller poles -0.25, observer poles -0.5, 10 Hz, 2 ft/s
# across the 45 deg track; T_r = 0.5 s. The noise is the graph's own (sensors + EKF), not Chism's sigma.
name: repro_f7_noise_tr05
description: "F7: DEC under the graph's sensor noise, T_r = 0.5 s (Chism 1990 Ch. VII)."
vehicle: sdv
mission: repro_sdv_long_45
control:
  law: sdv_dec
  parameters: {sdv_dec.design.pole1: -0.25, sdv_dec.design.pole2: -0.25, sdv_dec.design.pole3: -0.25, sdv_dec.observer.pole1: -0.5, sdv_dec.observer.pole2: -0.5, sdv_dec.observer.pole3: -0.5, sdv_dec.steering.k_n: 2.0, sdv_dec.steering.rudder_lag: 0.5}
initial_state: {x: 0.0, y: 0.0, depth: 10.0, yaw: 1.5707963267948966, body_velocity: [1.8288, 0.0, 0.0, 0.0, 0.0, 0.0]}
environment:
  current: {type: constant, velocity: [0.4311, -0.4311, 0.0]}   # map ENU, m/s
duration: 200
seed: 1
control_rate: 10
physics_rate: 100
