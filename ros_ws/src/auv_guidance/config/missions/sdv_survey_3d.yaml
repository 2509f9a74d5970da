# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# A 3-D lawn-mower for the SDV: 90 deg turns, glides between 10 and 20 m, leading-track monitoring. Legs 15 L: the 90 deg monitor fires 4.1 L before the corner in still water and further out with the current behind, and Appendix B only looks in the last half of a leg.
# Way-points in map ENU metres: x = east = Y·L, y = north = X·L (L = 17.4 ft = 5.3035 m). Speed 6 ft/s;
# the SDV laws hold their design speed on every leg (auv_control/laws/cross_track_sliding_mode.py). Fly it with an sdv_* law.
name: sdv_survey_3d
description: "A 3-D lawn-mower for the SDV: 90 deg turns, glides between 10 and 20 m depth, leading-track monitoring."
frame: map
acceptance_radius: 1.0    # m: small, Chism has no capture circle
depth_acceptance: 0.5
lookahead: 10.0          # m, LOS Delta (unused by the SDV laws)
switching: leading_track
monitor_law: sdv_dec        # the law the monitor evaluates for the next leg: the controller's
# its parameters: the controller's (the scenario's control.parameters over the law's defaults);
# bringup refuses a mismatch. Defaults: poles -0.35/-0.36/-0.37 at 6 ft/s, k_n 2, phi 0.5; the
# scenarios fly the thesis's noise remedy, the software rudder lag T_r = 0.5 s.
monitor_params: {steering.rudder_lag: 0.5}
end_action: hold
waypoints:
  - {x: 0.0, y: 79.5528, depth: 10, speed: 1.8288}   # (15, 0.0) L
  - {x: 79.5528, y: 79.5528, depth: 15, speed: 1.8288}   # (15, 15) L
  - {x: 79.5528, y: 0.0, depth: 15, speed: 1.8288}   # (0.0, 15) L
  - {x: 159.1056, y: 0.0, depth: 20, speed: 1.8288}   # (0.0, 30) L
  - {x: 159.1056, y: 79.5528, depth: 20, speed: 1.8288}   # (15, 30) L
