# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# Station keeping: hold the map origin at 10 m depth, heading 1 rad east of north (Song & Arshad 2016
# §3.1, with the set-point moved to the origin). Positions map/ENU (x = east, y = north), m.
# The scenario song2016_station_keeping.yaml starts the vehicle at the surface 10 m south and 10 m
# west of it, facing north, so the initial error is the paper's e(0) = [10 m N, 10 m E, 10 m down, 1 rad].
# station: the reference is the set-point itself from t = 0, a step as the paper applies it (no glide
# down a leg, no homing course); yaw: the held heading in map ENU, π/2 − 1 rad (NED ψ_d = 1 rad).
name: station_keeping_origin
description: Station keeping at the map origin, 10 m deep, heading 1 rad (Song & Arshad 2016, set-point moved to the origin).
frame: map
acceptance_radius: 0.5    # m: completes (and goes on holding the same set-point) on arrival
depth_acceptance: 0.3     # m
lookahead: 3.0            # m, LOS Delta (unused on a station leg)
switching: acceptance     # a single leg: nothing to monitor
end_action: hold
waypoints:
  - {x: 0.0, y: 0.0, depth: 10.0, speed: 0.2, station: true, yaw: 0.5707963267948966}
