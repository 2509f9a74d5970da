# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# Chism Figs. 2-5 / V1-V4: start at the origin heading north, one way-point at (X, Y) = (20, 20) L (X north, Y east), a 45 deg track.
# Way-points in map ENU metres: x = east = Y·L, y = north = X·L (L = 17.4 ft = 5.3035 m). Speed 6 ft/s;
# the SDV laws hold their design speed on every leg (auv_control/laws/cross_track_sliding_mode.py). Fly it with an sdv_* law.
name: sdv_single_waypoint
description: "Chism 1990's single way-point for the SDV: one point at (20, 20) vehicle lengths, a 45 deg track from the origin."
frame: map
acceptance_radius: 1.0    # m: small, Chism has no capture circle
depth_acceptance: 0.5
lookahead: 10.0          # m, LOS Delta (unused by the SDV laws)
switching: target_distance
target_distance: 10.607   # m, 2 L: Chism's DAWAY <= d (his best for the lane change)
end_action: hold
waypoints:
  - {x: 106.0704, y: 106.0704, depth: 10, speed: 1.8288}   # (20, 20) L
