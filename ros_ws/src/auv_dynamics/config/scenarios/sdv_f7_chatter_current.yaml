# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# Chism's F7 finding ON PURPOSE (Chism 1990 notes §4.9, Figs. 45-46, V15): the DEC law at the thesis's
# NOMINAL boundary layer phi = 0.5 and no software rudder lag, fed noisy navigation (here the EKF on the
# vehicle's sensors), chatters: the rudder swings between its stops on the straight leg, "so that this
# design cannot be accepted". Every other SDV scenario ships the thesis's remedy (a software rudder lag
# T_r = 0.5 s, Fig. 52); compare with sdv_single_waypoint_current, the same run with it.
name: sdv_f7_chatter_current
description: "SDV single waypoint in a 2 ft/s current at the nominal phi = 0.5: the F7 rudder chatter (Chism 1990)."
vehicle: sdv
mission: sdv_single_waypoint
control:
  law: sdv_dec
  parameters: {sdv_dec.steering.phi: 0.5, sdv_dec.steering.rudder_lag: 0.0}   # the nominal law, no remedy
initial_state: {x: 0.0, y: 0.0, depth: 10.0, yaw: 1.5707963267948966,
                body_velocity: [1.8288, 0.0, 0.0, 0.0, 0.0, 0.0]}
environment:
  current: {type: constant, velocity: [0.6096, 0.0, 0.0]}   # map ENU, m/s  (2 ft/s toward east: Chism's V_c = 2)
duration: 150
seed: 1
control_rate: 10.0
physics_rate: 100.0
