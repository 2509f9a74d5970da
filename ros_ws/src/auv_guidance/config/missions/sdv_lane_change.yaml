# yaml-language-server: $schema=../../../../../schemas/mission.schema.json
# Chism Figs. 6-8 and 35-37 / V12, V14: lane change (10, 0), (20, 5), (30, 5) L with leading-track monitoring.
# Way-points in map ENU metres: x = east = Y·L, y = north = X·L (L = 17.4 ft = 5.3035 m). Speed 6 ft/s;
# the SDV laws hold their design speed on every leg (auv_control/laws/cross_track_sliding_mode.py). Fly it with an sdv_* law.
name: sdv_lane_change
description: Chism 1990's lane change for the SDV, (10, 0) to (20, 5) to (30, 5) vehicle lengths, with leading-track monitoring.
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
  - {x: 0.0, y: 53.0352, depth: 10, speed: 1.8288}   # (10, 0.0) L
  - {x: 26.5176, y: 106.0704, depth: 10, speed: 1.8288}   # (20, 5) L
  - {x: 26.5176, y: 159.1056, depth: 10, speed: 1.8288}   # (30, 5) L
