# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# Station keeping: one way-point, hold the map origin at 10 m depth (Song & Arshad 2016 §3.1,
# Song & Arshad 2016, with the set-point moved to the origin). Positions map/ENU (x = east, y = north), m.
# The scenario song2016_station_keeping.yaml starts the vehicle at the surface 10 m south and 10 m
# west of it, so the initial error is the paper's e(0) = [10 m N, 10 m E, 10 m down].
# speed 0.2 m/s: the paper's observed maximum ("approximately 0.2 m/s", notes §4).
name: station_keeping_origin
description: Station keeping at the map origin, 10 m deep (Song & Arshad 2016, set-point moved to the origin).
frame: map
acceptance_radius: 0.5    # m
depth_acceptance: 0.3     # m
lookahead: 3.0            # m, LOS Delta (2 vehicle lengths)
switching: acceptance     # a single leg: nothing to monitor
slow_down_distance: 3.0   # m, surge ramps down before the hold
end_action: hold
waypoints:
  - {x: 0.0, y: 0.0, depth: 10.0, speed: 0.2}
