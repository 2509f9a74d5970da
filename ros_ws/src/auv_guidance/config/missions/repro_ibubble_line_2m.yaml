# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# One 15 m leg north at 2 m, started at depth (nn_backstepping commands no heave: no dive leg).
name: repro_ibubble_line_2m
description: "iBubble flies one 15 m leg north at 2 m depth, started at depth (F13)."
frame: map
acceptance_radius: 0.75
depth_acceptance: 0.3
lookahead: 3.0
switching: acceptance
slow_down_distance: 2.0
end_action: hold
waypoints:
  - {x: 0.0000, y: 15.0000, depth: 2, speed: 0.5}
