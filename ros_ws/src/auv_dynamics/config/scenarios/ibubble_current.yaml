# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# iBubble flies the default survey across a slowly wandering current: speed, direction and vertical
# velocity are first-order Gauss–Markov processes (environment.GaussMarkovProcess):
#   dx = -(x - mean)/T dt + noise dW,  stationary std = noise·sqrt(T/2),
# realised on a dt grid from the run seed (its own stream, independent of the sensors), REFLECTED at
# min/max. Mean 0.15 m/s toward the east crosses the survey's north-south legs; at the iBubble's
# 0.82 m/s top speed that is an 18 % cross current, a crab angle of about 17° at the 0.5 m/s legs.
name: ibubble_current
description: iBubble default survey in a Gauss–Markov cross current.
vehicle: ibubble
mission: default_survey
initial_state: {x: 0.0, y: 0.0, depth: 0.0, yaw: 0.0}
environment:
  current:
    type: gauss_markov
    dt: 0.1               # s, grid of the realisation (linear in between), independent of the physics rate
    speed:                # m/s over ground, horizontal; noise in (m/s)/√s
      {mean: 0.15, time_constant: 120.0, noise: 0.003873, min: 0.0, max: 0.3}        # std 0.03 m/s
    direction:            # degrees, compass (0 = north, 90 = east), the way the water flows TOWARD
      {mean: 90.0, time_constant: 300.0, noise: 1.2247, min: 45.0, max: 135.0}      # std 15°
    vertical_up:          # m/s, positive UP (map ENU z)
      {mean: 0.0, time_constant: 60.0, noise: 0.000913, min: -0.02, max: 0.02}      # std 0.005 m/s
  seabed_depth: 20.0      # m (no effect on the iBubble's DVL, which has no altitude limits)
duration: 200.0           # s: the survey takes longer against the cross current
seed: 1
control_rate: 10.0
physics_rate: 100.0
