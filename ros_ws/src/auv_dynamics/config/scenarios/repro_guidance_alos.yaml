# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# The SDV steered by heading alone (sdv_heading) under the planner's ALOS in a 2 ft/s current toward east.
# LOS settles at Delta tan(asin(V_c/U)) = 3.750 m; ILOS/ALOS learn the crab angle.
name: repro_guidance_alos
description: "Guidance: ALOS stand-off on the SDV in a 2 ft/s beam current."
vehicle: sdv
mission: repro_sdv_beam_alos
control:
  law: sdv_heading
initial_state: {x: 0.0, y: 0.0, depth: 10.0, yaw: 1.5707963267948966, body_velocity: [1.8288, 0.0, 0.0, 0.0, 0.0, 0.0]}
environment:
  current: {type: constant, velocity: [0.6096, 0.0000, 0.0]}   # map ENU, m/s
duration: 185
seed: 1
control_rate: 10
physics_rate: 100
