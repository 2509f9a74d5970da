# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# Chism Figs. 6-8 (F5): the lane change (10,0),(20,5),(30,5) L with a fixed target distance d = 2 L.
name: repro_sdv_lane_change_d2
description: "SDV lane change with a fixed target distance d = 2 L (Chism 1990, F5)."
frame: map
acceptance_radius: 1.0
depth_acceptance: 0.5
lookahead: 10.0
switching: target_distance
target_distance: 10.6070   # m, 2 L
end_action: hold
waypoints:
  - {x: 0.0000, y: 53.0352, depth: 10, speed: 1.8288}   # (10, 0) L
  - {x: 26.5176, y: 106.0704, depth: 10, speed: 1.8288}   # (20, 5) L
  - {x: 26.5176, y: 159.1056, depth: 10, speed: 1.8288}   # (30, 5) L
