# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# Roy et al. 2013 3/5.3 through the graph (`auv reproduce` F10): ROC flies the
# default survey on the fused estimate; the bag holds the raw USBL fixes beside it.
name: repro_f10_roc_survey
description: "F10: ROC on the default survey, fused estimate vs raw position fixes (Roy et al.)."
vehicle: ibubble
mission: default_survey
control:
  law: roc
initial_state: {x: 0.0, y: 0.0, depth: 0.0, yaw: 0.0}
environment:
  current: {type: constant, velocity: [0.0000, 0.0000, 0.0]}   # map ENU, m/s
duration: 125
seed: 1
control_rate: 10
physics_rate: 100
