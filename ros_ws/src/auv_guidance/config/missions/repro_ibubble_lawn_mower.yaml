# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# Roy et al. 5.1's lawn mower (a = 2, b = 15) at half size as way-points: legs of 15 m along
# north, 6.28 m apart (2 pi a x 0.5), 2 m deep, 0.5 m/s (the iBubble tops out at 0.82 m/s).
name: repro_ibubble_lawn_mower
description: "iBubble flies Roy et al.'s lawn mower at half size, 2 m deep at 0.5 m/s."
frame: map
acceptance_radius: 0.75
depth_acceptance: 0.3
lookahead: 3.0
switching: acceptance
slow_down_distance: 2.0
end_action: hold
waypoints:
  - {x: 0.0000, y: -7.5000, depth: 2, speed: 0.5}
  - {x: 6.2832, y: -7.5000, depth: 2, speed: 0.5}
  - {x: 6.2832, y: 7.5000, depth: 2, speed: 0.5}
  - {x: 12.5664, y: 7.5000, depth: 2, speed: 0.5}
  - {x: 12.5664, y: -7.5000, depth: 2, speed: 0.5}
  - {x: 18.8496, y: -7.5000, depth: 2, speed: 0.5}
  - {x: 18.8496, y: 7.5000, depth: 2, speed: 0.5}
