# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# The SDV (NPS AUV II, Chism 1990) flies sdv_turn_90 with Chism's DEC sliding-mode law (sdv_dec).
# Start as the thesis: at the origin, 10 m deep, heading north (map yaw pi/2), at 6 ft/s.
name: sdv_turn_90_current
description: "SDV turn 90 in a 2 ft/s east current (Chism 1990)."
vehicle: sdv
mission: sdv_turn_90
control:
  law: sdv_dec
  parameters: {sdv_dec.steering.rudder_lag: 0.5}
  # The thesis's remedy for noisy navigation (Chism Ch. VII, Fig. 52): phi = 0.5 with the software rudder
  # lag T_r = 0.5 s. The nominal law (no lag) chatters on noise: sdv_f7_chatter_current shows it. A
  # leading_track mission's monitor_params must match these (bringup refuses a mismatch).
initial_state: {x: 0.0, y: 0.0, depth: 10.0, yaw: 1.5707963267948966,
                body_velocity: [1.8288, 0.0, 0.0, 0.0, 0.0, 0.0]}
environment:
  current: {type: constant, velocity: [0.6096, 0.0, 0.0]}   # map ENU, m/s  (2 ft/s toward east: Chism's V_c = 2)
duration: 100
seed: 1
control_rate: 10.0
physics_rate: 100.0
