# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# Fleet mission of the JHUROV (fleet ibubble_jhurov, namespace auv2): an 8 m square at 2 m depth,
# well clear of the default survey (which spans x 0..20 m, y 0..12 m): the square's nearest
# corner is 20 m west of the survey. The vehicle starts at the first way-point (x -20, y 0) at
# the surface, facing north; leg 0 is a dive in place. Positions map/ENU (x = east, y = north),
# metres; depth positive down; counter-clockwise seen from above (N, W, S, E).
name: jhurov_square
description: An 8 m square at 2 m depth for the JHUROV of the fleet, 20 m west of the default survey.
frame: map
acceptance_radius: 0.75   # m
depth_acceptance: 0.3     # m
lookahead: 3.0            # m, LOS Delta
switching: predicted_cross_track
monitor_rate_time: 2.0    # s
slow_down_distance: 2.0   # m
end_action: hold
waypoints:
  - {x: -20.0, y: 0.0, depth: 2.0, speed: 0.4}
  - {x: -20.0, y: 8.0, depth: 2.0, speed: 0.4}
  - {x: -28.0, y: 8.0, depth: 2.0, speed: 0.4}
  - {x: -28.0, y: 0.0, depth: 2.0, speed: 0.4}
  - {x: -20.0, y: 0.0, depth: 2.0, speed: 0.4}
