# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# Roy et al. 2013 5.2 through the graph (`auv reproduce` F9): TDC on the lawn mower,
# the plant's m, I and M_A varying as 1 + 0.5 |sin 0.2 t|; 20 Hz (TDC's t_d = 50 ms = one period).
name: repro_f9_lawn_mower_tdc
description: "F9: TDC on the lawn mower under payload variation (Roy et al.)."
vehicle: ibubble
mission: repro_ibubble_lawn_mower
control:
  law: tdc
initial_state: {x: 0.0, y: 7.5, depth: 2.0, yaw: -1.5707963267948966}
environment:
  current: {type: constant, velocity: [0.0000, 0.0000, 0.0]}   # map ENU, m/s
  parameter_variation: {mass_gain: 0.5, inertia_gain: 0.5, added_mass_gain: 0.5, omega: 0.2}   # 1 + 0.5 |sin 0.2 t|
duration: 200
seed: 1
control_rate: 20
physics_rate: 100
