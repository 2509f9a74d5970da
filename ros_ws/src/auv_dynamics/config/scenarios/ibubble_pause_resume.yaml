# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# The default run with mission commands at sim times: pause at 40 s (hold station at the pose of
# that step), resume at 60 s. Bringup turns `commands` into the planner's command_schedule
# ('pause@40'), applied at the first step stamped >= the time, so same-seed lockstep runs give
# the same bag byte for byte. The survey completes at 135.2 s (default run: 115.2 s).
name: ibubble_pause_resume
description: iBubble default survey paused 40-60 s by scheduled mission commands.
vehicle: ibubble
mission: default_survey
initial_state: {x: 0.0, y: 0.0, depth: 0.0, yaw: 0.0}
environment:
  current: {type: constant, velocity: [0.0, 0.0, 0.0]}
commands:
  - {command: pause, at: 40.0}
  - {command: resume, at: 60.0}
duration: 160.0
seed: 1
control_rate: 10.0
physics_rate: 100.0
