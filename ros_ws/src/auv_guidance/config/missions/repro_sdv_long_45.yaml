# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# Chism Ch. III-V steady states (F2-F4) flown long enough to settle: the (20, 20) L leg of
# sdv_single_waypoint extended to (100, 100) L (750 m at 45 deg), one way-point, no switching.
name: repro_sdv_long_45
description: "SDV on a 750 m leg at 45 deg, long enough for Chism's steady states to settle (F2-F4)."
frame: map
acceptance_radius: 1.0
depth_acceptance: 0.5
lookahead: 10.0          # m, LOS Delta (unused by the SDV laws)
switching: acceptance
end_action: hold
waypoints:
  - {x: 530.3520, y: 530.3520, depth: 10, speed: 1.8288}   # (100, 100) L
