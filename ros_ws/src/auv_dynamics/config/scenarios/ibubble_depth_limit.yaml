# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# The default run with a mission whose depth envelope (max 2.3 m) the survey's 2.0-2.5 m glide
# breaks: the depth monitor trips (ERROR), the vehicle surfaces at 0.2 m/s keeping its heading,
# the mission ends "aborted" and the run fails (summary ok: false, exit code 1). README "Mission supervision".
name: ibubble_depth_limit
description: iBubble default survey with a 2.3 m depth limit it breaks on the glide (monitor trips, surfaces).
vehicle: ibubble
mission: default_survey_depth_limit
initial_state: {x: 0.0, y: 0.0, depth: 0.0, yaw: 0.0}
environment:
  current: {type: constant, velocity: [0.0, 0.0, 0.0]}
duration: 160.0
seed: 1
control_rate: 10.0
physics_rate: 100.0
