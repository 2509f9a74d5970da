# yaml-language-server: $schema=../../../../../schemas/campaign.schema.json
# The cascade PID on the default survey and in the Gauss-Markov current scenario, five seeds, as is and
# with a constant 0.2 m/s cross current in place of the scenario's (as --current): 2 x 1 x 5 x 2 = 20 runs.
#   python -m auv_bringup.campaign ros_ws/src/auv_bringup/config/campaigns/pid_currents.yaml
name: pid_currents
description: The cascade PID on the default survey and in a current scenario, five seeds, with and without a 0.2 m/s cross current (20 runs).
sim_time: 160
scenarios: [default, ibubble_current]
laws: [pid]
seeds: [1, 2, 3, 4, 5]
perturbations:
  - {name: nominal}
  - {name: cross_current_02, current: [0.2, 0.0, 0.0]}
stall_timeout: 30
run_timeout: 900
