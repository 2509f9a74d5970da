# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# Song & Arshad 2016 scenario 1 as the paper flies it: the set-point itself from t = 0 (a step).
# The capture circle (15 m) holds the start (14.1 m away), so leg 0 is a station leg: the
# reference is the way-point, not the closest point of a leg gliding down to it.
name: repro_jhurov_station_step
description: "JHUROV station keeping with the set-point as a step from t = 0 (Song & Arshad 2016)."
frame: map
acceptance_radius: 15.0
depth_acceptance: 0.1
lookahead: 3.0
switching: acceptance
end_action: hold
waypoints:
  - {x: 0.0000, y: 0.0000, depth: 10, speed: 0.2}
