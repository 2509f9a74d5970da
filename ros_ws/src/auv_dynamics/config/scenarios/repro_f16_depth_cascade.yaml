# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# Mehdi 2017 2.2 through the graph (`auv reproduce` F16): the cascade
# P (A_p = 0.1) over PI (A_v = 10, tau_v = 7: kp 70, ki 10) on depth, no drag
# feed-forward, a 1 m step. Notes: overshoot 1.38 %, 2 % settling 46.9 s,
# peak descent rate 0.0765 m/s (on the thesis's identified T3D).
name: repro_f16_depth_cascade
description: "F16: depth cascade, 1 m step (Mehdi 2017)."
vehicle: ibubble
mission: repro_ibubble_depth_step
control:
  law: pid
  parameters: {pid.depth.kp_outer: 0.1, pid.depth.kp: 70.0, pid.depth.ki: 10.0, pid.depth.drag_linear: 0.0, pid.depth.drag_quadratic: 0.0}
initial_state: {x: 0.0, y: 0.0, depth: 0.0, yaw: 0.0}
environment:
  current: {type: constant, velocity: [0.0000, 0.0000, 0.0]}   # map ENU, m/s
duration: 150
seed: 1
control_rate: 10
physics_rate: 100
