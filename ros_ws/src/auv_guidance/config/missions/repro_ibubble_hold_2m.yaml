# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# One way-point held at 2 m depth at the map origin: a start inside the capture circle makes
# leg 0 a station leg, so the reference is the way-point itself (a step), not a leg to follow.
name: repro_ibubble_hold_2m
description: "iBubble holds one way-point at 2 m depth at the map origin, a step reference."
frame: map
acceptance_radius: 1.0
depth_acceptance: 0.05
lookahead: 3.0
switching: acceptance
end_action: hold
waypoints:
  - {x: 0.0000, y: 0.0000, depth: 2, speed: 0.5}
