# yaml-language-server: $schema=../../../../../schemas/vehicle.schema.json
# JHUROV with READING B of Song & Arshad 2016 Table 1's drag columns (notes §1.5):
#   D_L = [10, 10, 10 kg/s; 20 kg·m²/s], D_Q = [173, 121, 767 kg/m; 187 kg·m²].
# Reading B takes the "1" after "kgs" as the superscript of s⁻¹; it needs a decoding rule that
# differs from row to row and its sway value is ambiguous (121, 212 or 2121: 121 kept, the value
# of the notes' re-simulation), but it is the reading that reproduces the paper's helix claim
# (max position error 0.0099 m vs the paper's "within 0.01 m"; Reading A gives 0.056 m).
# Everything else is jhurov.yaml (Reading A, the nominal plant, where every choice is explained);
# the two files differ ONLY in the name and the two damping vectors, which a test enforces.

name: jhurov_alt_drag
description: JHUROV with reading B of Song & Arshad 2016 Table 1's drag columns, the one behind the paper's helix claim.
model: fossen
locked_dofs: [roll, pitch]   # paper §II: roll/pitch passively stable, dropped from the model

geometry:                    # text of the paper: 1.5 m long, 1 m wide, 0.6 m high
  length: 1.5
  width: 1.0
  height: 0.6

rigid_body:
  mass: 140.0                # kg (text)
  # Uniform box about the CG, m(b²+h², l²+h², l²+b²)/12. Only I_z matters (roll/pitch locked);
  # its value is the notes' assumption I_z = 37.9 kg·m² (the paper gives only M_RB + M_A = 98).
  inertia: [15.866666666666665, 30.45, 37.916666666666664]
  r_g: [0.0, 0.0, 0.0]       # paper: body origin at the CG

hydrostatics:
  rho: 1000.0                # kg/m³: the JHUROV was identified in the JHU fresh-water test tank
  gravity: 9.81
  # Table 1: B - W_a = -31 N in heave ("slightly negative buoyant"): B = 140·9.81 - 31 = 1342.4 N,
  # V = B/(rho g) = 0.13684 m³ (15 % of the 0.9 m³ envelope, an open frame with foam).
  volume: 0.13683995922528033
  # Not in the paper. 5 cm above the CG for the passive roll/pitch stability the paper assumes;
  # no effect while roll and pitch are locked (the restoring moment acts only on them).
  r_b: [0.0, 0.0, -0.05]

hydrodynamics:
  # Table 1, M_RB + M_A = [266, 425, 1603 kg; 98 kg·m²] minus M_RB = [140, 140, 140; 37.9167]:
  # M_A = [126, 285, 1463; 60.0833]. Roll/pitch added mass 0 (locked; M stays positive definite).
  added_mass: [126.0, 285.0, 1463.0, 0.0, 0.0, 60.083333333333336]
  # Reading B (see the header). Roll/pitch 0: irrelevant while locked, not given by the paper.
  linear_damping: [10.0, 10.0, 10.0, 0.0, 0.0, 20.0]
  quadratic_damping: [173.0, 121.0, 767.0, 0.0, 0.0, 187.0]

# Thrusters: the paper gives none, only "an upper limit of 200 N" (per DOF, notes §1.7) and applies
# the generalised force directly. CHOSEN layout, the common vectored 4-DOF ROV arrangement:
# four horizontal thrusters at ±45° on the corners of a 1.2 x 0.8 m rectangle inside the 1.5 x 1 m
# frame, and two vertical ones on the centre line fore and aft. B = [d; r × d] actuates surge,
# sway, heave and yaw independently (rank 5 with pitch, which the locked plant ignores; roll row 0).
# Pure-DOF capacity with the symmetric ±100 N limits (actuators.max_pure_wrench):
#   surge = sway = 4·100·cos45° = 283 N, heave = 2·100 = 200 N, yaw = 4·100·(0.6 + 0.4)·sin45° = 283 N·m,
# all >= the paper's 200 N per DOF and far above the 15 N peak of the eq. (39) disturbance plus
# the 31 N of negative buoyancy; the paper's re-simulated peak demands (56, 81, 167 N; 19 N·m,
# notes §5) fit inside. Limits symmetric by choice (a 10 kgf-class ROV thruster).
thruster_defaults:
  max_thrust: 100.0
  min_thrust: -100.0
  # Ideal thrusters (static gain 1): the paper applies τ directly and models no thruster dynamics.
  motor: {num: [1.0], den: [1.0]}

# cos45° = sin45° = 0.7071067811865476
thrusters:
  - {name: H1, position: [0.6, 0.4, 0.0], direction: [0.7071067811865476, -0.7071067811865476, 0.0]}   # front stbd
  - {name: H2, position: [0.6, -0.4, 0.0], direction: [0.7071067811865476, 0.7071067811865476, 0.0]}   # front port
  - {name: H3, position: [-0.6, -0.4, 0.0], direction: [0.7071067811865476, -0.7071067811865476, 0.0]} # aft port
  - {name: H4, position: [-0.6, 0.4, 0.0], direction: [0.7071067811865476, 0.7071067811865476, 0.0]}   # aft stbd
  - {name: V1, position: [0.5, 0.0, 0.0], direction: [0.0, 0.0, 1.0]}                                  # vertical fore
  - {name: V2, position: [-0.5, 0.0, 0.0], direction: [0.0, 0.0, 1.0]}                                 # vertical aft

# Sensors: the paper simulates perfect measurements. CHOSEN: a tank-ROV suite of the kind the
# JHUROV literature describes (fibre-optic AHRS, 1200 kHz bottom-tracking DVL, precision depth
# sensor, acoustic positioning); the figures are typical class values, not the paper's.
# No GPS: a tethered tank vehicle has none. Bias, dropout and delay keys are explicit zeros:
# set them (or override them in a scenario) to study estimator robustness.
sensors:
  imu: {rate: 50.0, orientation_noise: 0.002, gyro_noise: 0.0005, accel_noise: 0.01,
        gyro_bias_walk: 0.0, accel_bias_walk: 0.0, gyro_turn_on_bias: 0.0, accel_turn_on_bias: 0.0}
  # 1200 kHz class: bottom lock from 0.5 m to 30 m altitude (used when the scenario gives a seabed)
  dvl: {rate: 5.0, noise: 0.003, min_altitude: 0.5, max_altitude: 30.0}
  pressure: {rate: 10.0, noise: 20.0, atmospheric: 101325.0}   # 20 Pa = 2 mm of water
  usbl: {rate: 1.0, noise: 0.1, delay: 0.0, dropout: 0.0}

# JHU Homewood campus, Baltimore (only for lat/lon outputs).
geodetic_origin: {latitude: 39.3299, longitude: -76.6205}
