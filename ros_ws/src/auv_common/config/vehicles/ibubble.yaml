# yaml-language-server: $schema=../../../../../schemas/vehicle.schema.json
# iBubble "Beluga" hovering AUV (Notilo+), the default vehicle of the simulator.
#
# Source: N. Mehdi, "Stabilization and Navigation for an Autonomous Underwater Vehicle",
# ENSTA Bretagne MSc thesis, 2017 (Mehdi 2017; reading notes: shared/reference/notes/seed_004_notes.md).
# "Thesis" below means that document; "Table 2.1", "eq. 2.16" are its numbering.
#
# Conventions: SI units; body axes FRD (x forward, y starboard, z down) with the origin at the
# centre of gravity; world NED. Signs follow Fossen: added mass and damping are given as the
# POSITIVE magnitudes M_A = -diag(X_udot, ...), D = diag(lin) + diag(quad)·|ν|.
#
# The thesis never gives rho, the centre of buoyancy, drag coefficients or thrust limits; every
# number chosen here to fill a gap says why. Loader: auv_dynamics/vehicle.py (strict: unknown
# keys, NaNs, negative damping, non-SPD matrices are start-up errors).

name: ibubble
description: "iBubble \"Beluga\" hovering AUV (Notilo+, Mehdi 2017), the simulator's default vehicle."
model: fossen            # Fossen 6-DOF: M ν̇ + C(ν)ν + D(ν)ν + g(η) = τ (the only model so far)

geometry:                # Table 2.1, outer envelope; documentation and drag/added-mass estimates only
  length: 0.8            # l, m
  width: 0.6             # b, m
  height: 0.4            # h, m

rigid_body:
  mass: 24.0             # kg, Table 2.1 -> W = m g = 235.44 N
  # Homogeneous cuboid about the CG, eq. 2.12 with the eq. 2.13 typo (b²+b² for Izz) corrected:
  # Ixx = m(b²+h²)/12 = 1.04, Iyy = m(l²+h²)/12 = 1.60, Izz = m(b²+l²)/12 = 2.00 kg·m².
  # Body axes are principal axes (thesis hypothesis), so the off-diagonal terms are zero.
  inertia: [1.04, 1.60, 2.00]
  r_g: [0.0, 0.0, 0.0]   # thesis hypothesis O = G; the body origin is the CG

hydrostatics:
  rho: 1025.0            # kg/m³, sea water. The thesis does not say; the product dives at sea (its
                         # 60 m rating) and fresh water (1000) would only lower B by 2.4 %.
  gravity: 9.81          # m/s², the value used for W in the notes
  # Displaced volume trimmed to B - W = +0.5 N (slightly positive: a vehicle that loses power
  # floats up, the usual fail-safe trim): V = (m g + 0.5)/(rho g) = 0.0234644 m³ = 23.46 L.
  # The thesis's "26 L" would give B - W = +26 N in sea water, a net lift that its own heave
  # simulations (steady descent under a 1 N step, notes §1.7) clearly did not include.
  volume: 0.023464359414236344
  # Centre of buoyancy 2 cm above the CG (FRD z is down, so negative). Not in the thesis (its
  # r_g = r_b gives no restoring moment at all); a small BG gives the passive roll/pitch
  # stability of a real trimmed frame: metacentric moment B·BG = 4.7 N·m/rad, roll period
  # 2π·sqrt((Ixx + Kpdot)/(B·BG)) ≈ 3.7 s, slow enough not to fight the attitude loop.
  r_b: [0.0, 0.0, -0.02]

hydrodynamics:
  # Added mass, positive magnitudes [-X_udot, -Y_vdot, -Z_wdot, -K_pdot, -M_qdot, -N_rdot].
  # The thesis's strip theory (eq. 2.30) applies to the full 192 L cuboid envelope and gives
  # M_A = diag(24, 155, 155, 18, 100, 101) at rho = 1025: 17-62x the rigid-body inertia in rotation,
  # incompatible with its own identified rotational time constants (0.13-0.22 s). Two corrections:
  #  1. integrals over ±L/2 (L³/12), not over [0, L] (the notes' "/12" variant):
  #     -Y_vdot = -Z_wdot = 0.375 π rho h² l = 154.6 kg, -K_pdot = 0.375 π rho h² (b³+h³)/12 = 4.51,
  #     -M_qdot = 0.375 π rho h² l³/12 + m h³/(12 l) = 8.40, -N_rdot = m b³/(12 l) + 0.375 π rho h² l³/12 = 8.78;
  #  2. the vehicle is an open frame: it displaces 26 L of its 192 L envelope, so every envelope
  #     term is scaled by the solidity ratio 26/192 = 0.1354.
  # Surge: the thesis's footnote takes -X_udot = m for a cuboid; an open frame is taken at 0.5 m.
  # Result at rho = 1025 (the same reasoning with the notes' rho = 1000 table gives
  # [12.0, 20.4, 20.4, 0.60, 1.11, 1.16], 2.5 % lower, well inside the solidity-scaling uncertainty):
  added_mass: [12.0, 20.93, 20.93, 0.610, 1.138, 1.189]
  # Linear damping (N per m/s, N·m per rad/s). The thesis keeps only quadratic drag; a small
  # linear term stands in for laminar skin friction and stops the velocity decay from becoming
  # infinitely slow near rest. It is 3-6 % of the drag at full speed.
  linear_damping: [5.0, 10.0, 10.0, 2.0, 2.0, 2.0]
  # Quadratic damping (N per (m/s)², N·m per (rad/s)²).
  # Translation CALIBRATED: d_lin·U + d_quad·U² = F_max, F_max = the largest pure force the seven
  # thrusters give in that DOF inside [min_thrust, max_thrust] (actuators.max_pure_wrench) times
  # the motor DC gain 75.55/77.34 = 0.97686:
  #   surge: F = 4 cos30° · 36.3 · 0.97686 = 122.84 N, U = 0.823 m/s (1.6 kn, Table 2.1, real vehicle)
  #          -> 175.28  (= ½ rho Cx b h with Cx ≈ 1.43)
  #   sway:  F = 4 sin30° · 28.4 · 0.97686 = 55.49 N (pure sway needs two thrusters in reverse,
  #          whose 28.4 N limit binds), U = 0.298 m/s (0.58 kn, Table 2.1, real vehicle)
  #          -> 591.25  (Cy ≈ 3.6, high for a bluff body; the real sway speed is what the thesis
  #          measured, its cuboid model was 2.3x faster, Table 2.2)
  #   heave: F = 3 · 36.3 · 0.97686 = 106.38 N, U = 0.605 m/s (thesis ODE45 simulation, Table 2.2;
  #          no real value exists) -> 274.11  (Cz ≈ 1.11). Calibrated at neutral buoyancy; the
  #          +0.5 N trim shifts dive/climb speeds by ±0.25 %.
  # Rotation: no usable thesis value (eq. 2.36/2.37 are dimensionally inconsistent, notes §1.3).
  # Flat-plate strip estimate for each face of the envelope rotating about its centre line:
  # K = rho C_D L w⁴/64 (L along the axis, w across it), C_D = 1, summed over the faces normal
  # to the motion: roll (l·b⁴ + l·h⁴) = 1.99, pitch (b·l⁴ + b·h⁴) = 4.18, yaw (h·b⁴ + h·l⁴) = 3.45.
  quadratic_damping: [175.28, 591.25, 274.11, 1.99, 4.18, 3.45]

# Seven Blue Robotics T200 (Table 2.1). Common to all: limits and the motor model.
thruster_defaults:
  # Public T200 datasheet at 12 V: 3.7 kgf forward, 2.9 kgf reverse (the thesis gives no limit).
  max_thrust: 36.3       # N, commanded
  min_thrust: -28.4      # N, commanded (reverse is weaker)
  # Motor + ESC identified on the thrust bench (eq. 2.38): (0.618 s + 75.55)/(s + 77.34),
  # DC gain 0.9769, pole 77.34 rad/s (τ = 12.9 ms), instantaneous feed-through 0.618.
  motor: {num: [0.618, 75.55], den: [1.0, 77.34]}

# Layout of eq. 2.15/2.16 (Fig. 2.2 is missing from the text; positions inferred so that the
# computed allocation matrix [d; r × d] reproduces eq. 2.16 exactly, see the tests).
# α = 30°, lx = 0.450, ly = 0.350 (horizontal), la = 0.150, lb = 0.259, lc = 0.300 (vertical), m.
# Note lx > l/2 and ly > b/2: the thesis's lever arms put the horizontal thrusters outside the
# 0.8 x 0.6 envelope (kept as printed: they set the yaw authority C = lx sinα + ly cosα = 0.5281).
# cos30° = 0.8660254037844386, sin30° = 0.5.
thrusters:
  - {name: T1, position: [0.45, 0.35, 0.0], direction: [0.8660254037844386, -0.5, 0.0]}    # front starboard
  - {name: T2, position: [0.45, -0.35, 0.0], direction: [0.8660254037844386, 0.5, 0.0]}    # front port
  - {name: T3, position: [-0.45, -0.35, 0.0], direction: [0.8660254037844386, -0.5, 0.0]}  # aft port
  - {name: T4, position: [-0.45, 0.35, 0.0], direction: [0.8660254037844386, 0.5, 0.0]}    # aft starboard
  - {name: T5, position: [0.15, 0.259, 0.0], direction: [0.0, 0.0, 1.0]}                   # vertical, front stbd
  - {name: T6, position: [0.15, -0.259, 0.0], direction: [0.0, 0.0, 1.0]}                  # vertical, front port
  - {name: T7, position: [-0.3, 0.0, 0.0], direction: [0.0, 0.0, 1.0]}                     # vertical, aft

# Sensor suite: passed through un-parsed by vehicle.py; its meaning (rates in Hz, noise figures)
# is defined by the sensor models that read it.
sensors:
  imu: {rate: 50.0, orientation_noise: 0.005, gyro_noise: 0.002, accel_noise: 0.02}
  dvl: {rate: 5.0, noise: 0.003}
  # Water track of the same head: velocity through the water, referenced to a layer about 1-2 m below
  # it, so it needs 2 m of water under the head; noisier than the bottom track (a water echo, not the
  # seabed's), 2 % of pings lost. Bottom track minus water track is the current the estimator learns.
  dvl_water: {rate: 5.0, noise: 0.01, min_altitude: 2.0, dropout: 0.02}
  pressure: {rate: 10.0, noise: 50.0, atmospheric: 101325.0}
  usbl: {rate: 1.0, noise: 0.15}
  gps: {rate: 1.0, noise: 1.5, max_depth: 0.15}

# Where the NED origin sits on Earth (only for lat/lon outputs): Brest, where the thesis was written.
geodetic_origin: {latitude: 48.3904, longitude: -4.4861}
