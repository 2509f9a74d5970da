# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# iBubble's default survey with navigation sensors as they come on a real vehicle: IMU turn-on
# biases (0.002 rad/s, 0.01 m/s^2 std) and bias walks, the DVL 0.3 m aft and 0.25 m below the
# body origin and turned 45 deg in yaw, the USBL transponder 0.3 m above it, and USBL fixes that
# arrive 1.0 s after their ping (stamped at the ping). The estimator reads the same geometry from
# the (merged) vehicle description, learns the biases and fuses each late fix at its own stamp.
name: ibubble_nav_sensors
description: iBubble default survey with IMU biases, DVL/USBL lever arms, a rotated DVL and 1 s USBL delay.
vehicle: ibubble
mission: default_survey
initial_state: {x: 0.0, y: 0.0, depth: 0.0, yaw: 0.0}
environment:
  current: {type: constant, velocity: [0.0, 0.0, 0.0]}
sensors:
  imu: {gyro_turn_on_bias: 0.002, accel_turn_on_bias: 0.01, gyro_bias_walk: 1.0e-4, accel_bias_walk: 1.0e-3}
  dvl: {lever_arm: [-0.3, 0.0, 0.25], mounting_rpy: [0.0, 0.0, 45.0]}
  usbl: {lever_arm: [0.0, 0.0, -0.3], delay: 1.0}
duration: 160.0
seed: 1
control_rate: 10.0
physics_rate: 100.0
