# yaml-language-server: $schema=../../../../../schemas/fleet.schema.json
# Two vehicles in one graph (one simulator, one /clock, one bag): the iBubble flies the default
# survey in /auv1 (x 0..20 m, y 0..12 m), the JHUROV an 8 m square at 2 m depth of its own in
# /auv2 (x -28..-20 m, y 0..8 m): they start 20 m apart and never come closer.
# Seed, sim time and rates are bringup's global options; each vehicle's noise seed is derived
# from (seed, namespace). Loader: auv_bringup/fleet.py.
name: ibubble_jhurov
description: iBubble on the default survey and JHUROV on a square of its own, 20 m apart.
vehicles:
  - namespace: auv1
    scenario: default
  - namespace: auv2
    vehicle: jhurov
    mission: jhurov_square
    initial_pose: [-20.0, 0.0, 0.0, 1.5707963267948966]   # map ENU x, y (m), depth (m), yaw (rad): facing north
