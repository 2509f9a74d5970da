# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# iBubble flies the default survey and its DVL goes silent for 60 s mid-mission (40-100 s: loss of
# bottom track, a reboot). The estimator then dead-reckons on the IMU and the 1 Hz USBL fixes
# alone; the horizontal error grows during the window and shrinks again once the DVL is back.
# The DVL's noise stream is drawn through the outage, so every ping outside [40, 100) s is
# bit-identical to the default scenario's. The whole instrument is down, so its water track too
# (alone, the water track and the current estimate would carry the velocity through the window:
# horizontal error RMS 0.075 m instead of growing past twice the 0.046 m before it). Faults:
# auv_dynamics/faults.py.
name: ibubble_dvl_outage
description: iBubble default survey with a 60 s DVL outage (40-100 s).
vehicle: ibubble
mission: default_survey
initial_state: {x: 0.0, y: 0.0, depth: 0.0, yaw: 0.0}
environment:
  current: {type: constant, velocity: [0.0, 0.0, 0.0]}
faults:
  sensor_outages:
    - {sensor: dvl, start: 40.0, end: 100.0}
    - {sensor: dvl_water, start: 40.0, end: 100.0}
duration: 160.0
seed: 1
control_rate: 10.0
physics_rate: 100.0
