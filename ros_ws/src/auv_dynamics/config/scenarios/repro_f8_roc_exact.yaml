# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# Roy et al. 2013 6.2 through the graph (`auv reproduce` F8): ROC on its exact
# nominal model (beta = 0, disturbance bound 0) from e0 = (0.2, -0.1, 0.2) m NED
# follows e0 (1 + 2t) e^-2t on each DOF. 100 Hz as the core test.
name: repro_f8_roc_exact
description: "F8: ROC exact model, step from e0 = (0.2 N, -0.1 E, 0.2 D) m (Roy et al.)."
vehicle: ibubble
mission: repro_ibubble_hold_2m
control:
  law: roc
  parameters: {roc.beta: 0.0, roc.disturbance_bound: 0.0}
initial_state: {x: -0.1, y: 0.2, depth: 2.2, yaw: 0.0}
environment:
  current: {type: constant, velocity: [0.0000, 0.0000, 0.0]}   # map ENU, m/s
duration: 10
seed: 1
control_rate: 100
physics_rate: 100
