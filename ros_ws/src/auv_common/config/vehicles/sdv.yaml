# yaml-language-server: $schema=../../../../../schemas/nps_auv2_vehicle.schema.json
# Swimmer Delivery Vehicle (SDV) Mk 9, the "NPS AUV II" coefficient set: nonlinear 6-DOF
# Gertler–Hagen model of a finned, single-screw AUV.
#
# Source: S. R. Chism, "Robust Path Tracking of Autonomous Underwater Vehicles Using Sliding Modes",
# NPS M.S. thesis, 1990 (Chism 1990; reading notes: shared/reference/notes/seed_000_notes.md §1).
# Every number is the thesis's FORTRAN listing (Appendix A `PARAMETER` blocks), in its units;
# "[R]" marks a value rebuilt from damaged OCR, with the reason. Signs the OCR lost were settled
# by rebuilding the thesis's linear design model (a11 … b2, notes §1.9) and by Healey & Lienard
# (1993) as transcribed in Fossen's MSS `npsauv.m` (notes §1.3: "M" = agrees, "≠M" = does not).
#
# Units: `units: imperial` = ft, slug, lbf, s, rad, rpm, exactly as the listing. The loader
# (auv_dynamics/nps_auv2.py) converts to SI (1 ft = 0.3048 m, 1 lbf = 4.4482216152605 N,
# 1 slug = 1 lbf·s²/ft = 14.5939 kg). The hydrodynamic coefficients are the thesis's prime
# (nondimensional) values: a term of power k is (ρ/2)L^k · coefficient · (velocities), and with
# ρ and L in SI that is the SI force. Body axes FRD, origin on the hull axis; world NED.
# The vehicle is neutrally buoyant (W = B) and bottom-heavy (CG 0.2 ft below CB).

name: sdv
description: "Swimmer Delivery Vehicle Mk 9 (NPS AUV II coefficients, Chism 1990): a finned single-screw AUV."
model: nps_auv2          # auv_dynamics.nps_auv2.NpsAuv2Model (Chism's listing), not the Fossen model
units: imperial

body:
  length: 17.4           # L, ft (5.3035 m): the scale of every prime coefficient
  weight: 12000.0        # W, lbf -> m = W/g = 372.67 slug = 5438.7 kg
  buoyancy: 12000.0      # B ("BOY"), lbf: neutrally buoyant
  gravity: 32.2          # g, ft/s² (the listing's G; 9.81456 m/s²)
  rho: 1.94              # slug/ft³ (999.8 kg/m³, fresh water; MSS uses 1025)
  # NU, ft²/s, as printed; used only in Re of the propeller's C_D0(Re). [?] It is ~65x water's
  # 1.3e-5 ft²/s; kept because C_D0(Re) was fitted with it (C_D0 = 0.00568 at 6 ft/s).
  viscosity: 8.47e-4
  # CG and CB from the body origin (xG, yG, zG), (xB, yB, zB), ft. zG = +0.20 [R]: listing A
  # "ZG - 0.20", B "ZG --0.20"; MSS +0.061 m = 0.20 ft. yB = 0 [R] (A "FYB - 10.0", B "YB - 0.-O").
  r_g: [0.0, 0.0, 0.20]
  r_b: [0.0, 0.0, 0.0]
  # slug·ft², about the body origin, Gertler–Hagen signs (tensor off-diagonals are -Ixy, -Ixz, -Iyz).
  # Iy = 10000 [R]: A reads "10600", B "10000"; MSS 13587 kg·m² = 10021 slug·ft².
  inertia: {Ix: 1500.0, Iy: 10000.0, Iz: 10000.0, Ixy: -10.0, Ixz: -10.0, Iyz: -10.0}

# Prime coefficients, the tables of notes §1.3 (listing names: ds = δs, db = δb, dr = δr; a
# trailing n = propeller-wash term multiplied by ε). The "dot" terms are the added-mass entries
# of the mass matrix (notes §1.4). Scale powers k: see nps_auv2.COEFFICIENTS.
hydrodynamics:
  X:
    Xudot: -7.6e-3
    Xpp: 7.0e-3
    Xqq: -1.5e-2
    Xrr: 4.0e-3
    Xpr: 7.5e-4
    Xwq: -2.0e-1
    Xvp: -3.0e-3
    Xvr: 2.0e-2
    Xqds: 2.5e-2
    Xqdb: -2.6e-3       # both bow planes (MSS Xqdb2 = -1.3e-3 per plane)
    Xrdr: -1.0e-3
    Xvv: 5.3e-2
    Xww: 1.7e-1
    Xvdr: 1.7e-3
    Xwds: 4.6e-2
    Xwdb: 1.0e-2        # [R] ≠M: A reads "-1.E-2", B "1.E-2"; MSS Xwdb2 = +0.5e-2 per plane
    Xdsds: -1.0e-2
    Xdbdb: -8.0e-3      # not in MSS
    Xdrdr: -1.0e-2
    Xqdsn: 2.0e-3
    Xwdsn: 3.5e-3
    Xdsdsn: -1.6e-3
  Y:
    Yvdot: -5.5e-2      # checked by a11 … b2
    Ypdot: 1.2e-4
    Yrdot: 1.2e-3       # checked by a11 … b2
    Ypq: 4.0e-3
    Yqr: -6.5e-3
    Yp: 3.0e-3
    Yr: 3.0e-2          # checked by a11 … b2
    Yvq: 2.4e-2
    Ywp: 2.3e-1
    Ywr: -1.9e-2
    Yv: -1.0e-1         # checked by a11 … b2
    Yvw: 6.8e-2
    Ydr: 2.7e-2         # checked by a11 … b2; > 0: positive rudder pushes the stern to starboard
  Z:
    Zwdot: -2.4e-1
    Zqdot: -6.8e-3
    Zpp: 1.3e-4
    Zpr: 6.7e-3
    Zrr: -7.4e-3
    Zq: -1.4e-1
    Zvp: -4.8e-2
    Zvr: 4.5e-2
    Zw: -3.0e-1
    Zvv: -6.8e-2
    Zds: -7.3e-2
    Zdb: -2.6e-2        # both bow planes (MSS -1.3e-2 per plane)
    Zqn: -2.9e-3
    Zwn: -5.1e-3
    Zdsn: -1.0e-2
  K:
    Kvdot: 1.3e-4       # ≠M: both listings 1.3e-4, MSS 1.2e-4 (= Ypdot); makes M slightly asymmetric
    Kpdot: -1.0e-3
    Krdot: -3.4e-5
    Kpq: -6.9e-5
    Kqr: 1.7e-2
    Kp: -1.1e-2
    Kr: -8.4e-4
    Kvq: -5.1e-3
    Kwp: -1.3e-4
    Kwr: 1.4e-2
    Kv: 3.1e-3
    Kvw: -1.9e-1
    Kpn: -5.7e-4
    Kdb: 0.0
    Kprop: 0.0          # KPROP: propeller roll torque, (ρ/2)L³u²·Kprop
  M:
    Mwdot: -6.8e-3
    Mqdot: -1.7e-2
    Mpp: 5.3e-5         # M (listing A's OCR looks negative)
    Mpr: 5.0e-3
    Mrr: -2.9e-3        # ≠M: both listings look negative; MSS +2.9e-3
    Mq: -6.8e-2
    Mvp: 1.2e-3
    Mvr: 1.7e-2
    Mw: 1.0e-1
    Mvv: -2.6e-2
    Mds: -4.1e-2
    Mdb: 6.9e-3         # both bow planes (MSS 3.5e-3 per plane)
    Mqn: -1.6e-3
    Mwn: -2.9e-3
    Mdsn: -5.2e-3
  N:
    Nvdot: 1.2e-3       # checked by a11 … b2
    Npdot: -3.4e-5
    Nrdot: -3.4e-3      # checked by a11 … b2
    Npq: -2.1e-2
    Nqr: 2.7e-3
    Np: -8.4e-4
    Nr: -1.6e-2         # checked by a11 … b2
    Nvq: -1.0e-2
    Nwp: -1.7e-2
    Nwr: 7.4e-3
    Nv: -7.4e-3         # checked by a11 … b2
    Nvw: -2.7e-2
    Ndr: -1.3e-2        # checked by a11 … b2; < 0: positive rudder turns the bow to port (r < 0)
    Nprop: 0.0          # NPROP: propeller yaw torque

# Cross-flow drag, strip integration by the trapezoid rule over nine stations (notes §1.6, the
# listing's DO 500 loop + TRAP). The listing gives inches and divides by 12; here ft = in/12.
#   x, in:       -105.9 [R: A "-165.9"; span -105.9 … 103.2 in = 17.43 ft ≈ L], -99.3, -87.3, -66.3, 72.7, 83.2, 91.2, 99.2, 103.2
#   height, in:  0, 8.24, 19.76, 29.36, 31.85, 27.84, 21.44, 12.00, 0  (breadth: the same numbers)
cross_flow:
  cdy: 0.35              # "3.5E-1" in both listings (MSS 0.5 with another strip geometry)
  cdz: 1.0               # MSS 0.6
  stations: [-8.825, -8.275, -7.275, -5.525, 6.058333333, 6.933333333, 7.6, 8.266666667, 8.6]
  heights: [0.0, 0.6866666667, 1.646666667, 2.446666667, 2.654166667, 2.32, 1.786666667, 1.0, 0.0]
  breadths: [0.0, 0.6866666667, 1.646666667, 2.446666667, 2.654166667, 2.32, 1.786666667, 1.0, 0.0]

# Propeller (notes §1.7): η = speed_per_rpm·n/u, Re = u L/ν, C_D0 = cd0 + cd2 (Re - reynolds0)²,
# X = (ρ/2)L²u²·C_D0(η|η| - 1): thrust minus hull drag, zero at η = 1, i.e. u = 0.012·n ft/s
# (6 ft/s at 500 rpm). ε = -1 + sgn(n)/sgn(u)·(sqrt(C_T+1) - 1)/(sqrt(C_T1+1) - 1) with
# C_T = |thrust_coefficient·L²η|η|/A0|, C_T1 = the same at η = 1: ε = 0 at the design point.
propulsion:
  speed_per_rpm: 0.012   # ft/s per rpm
  thrust_coefficient: 0.008
  # A0, ft². The listing's "AO = 2.0"; read as the propeller disc area so that L²/A0 is
  # dimensionless and the model keeps its meaning in SI (MSS divides SI L² by 2 instead).
  disc_area: 2.0
  cd0: 0.00385
  cd2: 1.296e-17
  reynolds0: 1.2e+7
  min_speed: 0.1         # X1TEST, ft/s: the propeller law uses max(u, 0.1) (guards η = n/u)

# Actuator limits of the listing (notes §1.10): fins in rad, propeller in rpm. Commands beyond
# them are clipped inside the model. The listing's bow-plane law DB = -DS is the autopilot's.
actuators:
  rudder: {limit: 0.4}        # δr, rad (±22.9°)
  stern_planes: {limit: 0.4}  # δs, rad
  bow_planes: {limit: 0.4}    # δb, rad
  propeller: {limit: 500.0}   # n, rpm

# Sensor suite: the iBubble's block (ibubble.yaml), which the simulator's sensor models read.
# The thesis has no sensor models (its navigation is a stub); these are placeholders. This block
# is SI (Hz, rad, m/s, Pa, m) whatever `units` says: it is passed through to the sensor models.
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

# Monterey Bay, off the Naval Postgraduate School (only for lat/lon outputs).
geodetic_origin: {latitude: 36.6, longitude: -121.9}
