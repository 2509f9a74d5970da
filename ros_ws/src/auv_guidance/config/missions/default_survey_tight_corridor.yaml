# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# The default survey with a tight cross-track corridor (1 m for 5 s, action hold, ERROR), for the
# scenario ibubble_strong_current, whose 0.5 m/s beam current the iBubble cannot hold against:
# thrusters saturate (saturation monitor, WARN) and the vehicle leaves the corridor (holds station;
# the run fails). Otherwise identical to default_survey.yaml:
# a small lawn-mower survey for a hovering AUV (iBubble class, 0.8 m long).
# Positions in the ROS `map` frame, ENU (x = east, y = north), metres; depth positive down (m);
# speed (m/s) is the speed on the leg that ends at the way-point.
# The vehicle starts at (0, 0) at the surface: leg 0 is a dive in place to 2 m, facing north;
# then four 90-degree turns (right, right, left, left) over five 10-12 m legs, 56 m at 0.5 m/s,
# gliding from 2 m to 2.5 m on the southbound leg. About 140 s in the kinematic test model.
name: default_survey_tight_corridor
description: The default survey with a 1 m cross-track corridor that a strong beam current pushes the vehicle out of.
frame: map
acceptance_radius: 0.75   # m, horizontal capture circle (also the final hold's arrival radius)
depth_acceptance: 0.3     # m, vertical tolerance at the dive and the final way-point
lookahead: 3.0            # m, LOS Delta (about 4 vehicle lengths)
switching: predicted_cross_track  # next-leg cross-track predicted T_r ahead (auv_guidance/tracker.py)
monitor_rate_time: 2.0    # s, T_r: heading response time the monitor predicts ahead by
slow_down_distance: 2.0   # m, surge ramps down before the final way-point
end_action: hold
guidance:                 # auv_guidance/heading_laws.py; README "Guidance laws"
  law: los                # los | ilos | alos
supervision:              # auv_guidance/supervision.py; README "Mission supervision"
  surface_rate: 0.2       # m/s, controlled ascent of the "surface" action
  cross_track: {limit: 1.0, time: 5.0, action: hold, level: ERROR}         # m, s: tight on purpose
  progress: {min_progress: 0.5, time: 30.0, action: surface, level: ERROR}  # m per s
  depth: {max_depth: 4.0, action: surface, level: ERROR}                    # m (the survey flies 2-2.5 m)
  estimator: {max_position_std: 3.0, time: 10.0, sensor_timeout: 5.0, sensors: [dvl], action: warn, level: WARN}
  saturation: {time: 5.0, action: warn, level: WARN}                        # s of saturated thrusters
waypoints:
  - {x: 0.0, y: 0.0, depth: 2.0, speed: 0.5}
  - {x: 0.0, y: 12.0, depth: 2.0, speed: 0.5}
  - {x: 10.0, y: 12.0, depth: 2.0, speed: 0.5}
  - {x: 10.0, y: 0.0, depth: 2.5, speed: 0.5}
  - {x: 20.0, y: 0.0, depth: 2.5, speed: 0.5}
  - {x: 20.0, y: 12.0, depth: 2.5, speed: 0.5}
