# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# iBubble in a constant 0.5 m/s current toward the east, across the survey's north-south legs:
# beyond what its thrusters hold at 0.5 m/s along the legs (full sway is 0.298 m/s), so the
# thrusters saturate for seconds (saturation monitor, WARN) and the vehicle is pushed out of the
# mission's 1 m cross-track corridor (monitor cross_track, ERROR, action hold: it holds station).
# The run fails. README "Mission supervision".
name: ibubble_strong_current
description: iBubble survey in a 0.5 m/s beam current it cannot hold; saturation and corridor monitors trip.
vehicle: ibubble
mission: default_survey_tight_corridor
initial_state: {x: 0.0, y: 0.0, depth: 0.0, yaw: 0.0}
environment:
  current: {type: constant, velocity: [0.5, 0.0, 0.0]}   # map ENU, m/s: toward the east
duration: 60.0
seed: 1
control_rate: 10.0
physics_rate: 100.0
