# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# Mehdi 2017 2.2: a 1 m depth step from the surface at the start position (a station leg:
# the reference is the way-point's depth itself).
name: repro_ibubble_depth_step
description: "iBubble 1 m depth step from the surface, held at the start position (Mehdi 2017, F16)."
frame: map
acceptance_radius: 0.5
depth_acceptance: 0.02
lookahead: 3.0
switching: acceptance
end_action: hold
waypoints:
  - {x: 0.0000, y: 0.0000, depth: 1, speed: 0.5}
