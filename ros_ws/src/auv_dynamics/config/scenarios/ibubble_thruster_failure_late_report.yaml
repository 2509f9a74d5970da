# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# iBubble flies the default survey and loses one horizontal thruster on the way: T3 (aft port,
# direction [cos 30°, -sin 30°, 0]) dies at t = 36 s, early on the second leg (straight from ~34 s
# with the inertial estimator; it was 30 s with the constant-velocity one), and the
# thruster node hears of it 0.5 s later (a real ESC reports a stalled motor after a few
# revolutions). Between 36 and 36.5 s the allocator still commands T3 and the plant ignores it;
# from 36.5 s the allocator spreads the wrench over the six others. Three horizontal thrusters
# still span surge, sway and yaw (the 3 x 3 block of T1, T2, T4 has determinant -4·cos·sin·a ≠ 0),
# but pure surge now comes from the two front thrusters alone: half the 4-thruster force, enough
# for the 0.5 m/s legs (quadratic drag: (0.5 / 0.823)² = 37 % of full thrust).
# The unannounced half second is a yaw kick (~7 N·m, the yaw rate jumps to ~35 °/s). The inertial
# estimator (default) integrates it from the gyro; the constant-velocity one (ekf.process_model
# constant_velocity) needs ekf.process_noise r = 1.0 to follow it (tests/test_faults_integration.py).
# Faults: auv_dynamics/faults.py.
name: ibubble_thruster_failure_late_report
description: iBubble default survey with horizontal thruster T3 dead from 36 s (reported after 0.5 s).
vehicle: ibubble
mission: default_survey
initial_state: {x: 0.0, y: 0.0, depth: 0.0, yaw: 0.0}
environment:
  current: {type: constant, velocity: [0.0, 0.0, 0.0]}
faults:
  thrusters:
    - {thruster: T3, mode: dead, at: 36.0, reported_after: 0.5}
duration: 160.0           # s: the survey completes at ~115 s, intact or not
seed: 1
control_rate: 10.0
physics_rate: 100.0
