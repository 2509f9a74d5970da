# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# Quick-test mission: a 6 m square at 2 m depth, clockwise seen from above (N, E, S, W),
# starting with a dive in place at (0, 0). Positions map/ENU (x = east, y = north) in metres.
name: square_small
description: "Quick-test mission: a 6 m clockwise square at 2 m depth after a dive in place at the origin."
frame: map
acceptance_radius: 0.5
depth_acceptance: 0.3
lookahead: 2.0
switching: acceptance
monitor_rate_time: 2.0
slow_down_distance: 1.5
end_action: hold
waypoints:
  - {x: 0.0, y: 0.0, depth: 2.0, speed: 0.4}
  - {x: 0.0, y: 6.0, depth: 2.0, speed: 0.4}
  - {x: 6.0, y: 6.0, depth: 2.0, speed: 0.4}
  - {x: 6.0, y: 0.0, depth: 2.0, speed: 0.4}
  - {x: 0.0, y: 0.0, depth: 2.0, speed: 0.4}
