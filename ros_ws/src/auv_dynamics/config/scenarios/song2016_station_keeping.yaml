# yaml-language-server: $schema=../../../../../schemas/scenario.schema.json
# Song & Arshad 2016, scenario 1 (§3.1 of seed_002_notes.md): station keeping of the JHUROV under
# the current + wave disturbance of eq. (39), W = [10 + 5 sin(0.2π t), 0, 0, 0] in the EARTH frame
# (north), rotated into the body by the simulator (w = J^T W).
#
# The paper's set-point is η_d = [10 m N, 10 m E, 10 m depth, 1 rad] from η(0) = 0, applied as a
# step. The mission station_keeping_origin holds the origin (10 m depth) as a station way-point
# with a fixed heading, so the same RELATIVE start is built around it: the vehicle starts at the
# surface 10 m south and 10 m west (e(0) = [10, 10, 10] m), facing north (NED ψ(0) = 0), and the
# held heading is NED 1 rad: the reference is the paper's step in all four DOF from t = 0.
# Expect (paper §4, notes §5): no overshoot, position error 1 % settling ≈ 251 s, yaw ≈ 23.5 s, with the paper's
# controller (K_P 0.04, K_D 2.2, robust filter 6/30 rad/s), max speed ≈ 0.2 m/s, forces < 200 N.
# The paper simulates perfect sensors and no current; here the vehicle file's sensors apply.
name: song2016_station_keeping
description: JHUROV station keeping under the eq. (39) current + wave force (Song & Arshad 2016).
vehicle: jhurov           # drag Reading A; jhurov_alt_drag for Reading B (same result here, notes §5)
mission: station_keeping_origin
control:
  law: robust_filter      # the paper's controller (K_P 0.04, K_D 2.2, filter 6/30 rad/s: jhurov defaults)
initial_state:
  x: -10.0                # m east (map ENU)
  y: -10.0                # m north
  depth: 0.0              # the paper's z(0) = 0
  yaw: 1.5707963267948966 # rad ENU = π/2: facing north, the paper's ψ(0) = 0
environment:
  current: {type: constant, velocity: [0.0, 0.0, 0.0]}   # the paper's "current" is the 10 N force
  disturbance:
    frame: ned            # NED axes: x north, y east, z down (not map ENU)
    force:
      - {bias: 10.0, amplitude: 5.0, frequency_hz: 0.1, phase: 0.0}   # N: 10 + 5 sin(2π·0.1·t)
      - 0.0
      - 0.0
    torque: [0.0, 0.0, 0.0]
  seabed_depth: 25.0      # m: keeps the DVL (0.5-30 m lock) in range from the surface to 10 m
duration: 300.0           # s: position settles (1 %) at ≈ 251 s in the paper
seed: 1
control_rate: 50.0        # Hz: the robust filter's 30 rad/s pole needs a fast loop (paper: 100 Hz)
physics_rate: 100.0       # Hz: the paper's RK4 step of 0.01 s
