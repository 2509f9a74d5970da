# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# Xu et al. 2020 through the graph (`auv reproduce` F13): NN backstepping at its
# required 200 Hz (K2 = 120) on a 15 m leg at 2 m, from rest.
name: repro_f13_nn_line
description: "F13: NN backstepping at 200 Hz on a 15 m leg (Xu et al.)."
vehicle: ibubble
mission: repro_ibubble_line_2m
control:
  law: nn_backstepping
initial_state: {x: 0.0, y: 0.0, depth: 2.0, yaw: 1.5707963267948966}
environment:
  current: {type: constant, velocity: [0.0000, 0.0000, 0.0]}   # map ENU, m/s
duration: 40
seed: 1
control_rate: 200
physics_rate: 200
