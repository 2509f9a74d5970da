# Controller node parameters (ROS 2 params file).
#
# The node is created as "controller" (auv_control/controller_node.py), so that is the key
# below. rclpy flattens the nested `pid:` block into pid.surge.kp, pid.limits.force_x_max, ...
# which is exactly what auv_control.laws.default_params("pid") declares. Every value is written
# as a float (100.0, not 100): a parameter declared as double refuses an integer override.
#
# Frames: body FRD (x forward, y starboard, z down), NED world; forces in N, moments in N·m,
# speeds in m/s, rates in rad/s, gains in SI (force per m/s, 1/s for the outer loops).
# Tuned for the iBubble (seed 004): M ≈ diag(36.0, 44.4, 44.4, 1.64, 2.71, 3.16),
# linear drag [5, 10, 10, 2, 2, 2], quadratic [181, 606, 281, 2.0, 4.2, 3.45]; stable and
# well damped at 10 Hz and 20 Hz, and with up to two samples of loop delay at 10 Hz.
controller:
  ros__parameters:
    controller: pid        # law to run; `ros2 param set /controller controller <name>` switches it
    control_rate: 10.0     # Hz, nominal (the law uses the measured step between stamps)
    pid:
      # Each translational axis and yaw: outer P on the position/heading error gives a velocity
      # set-point (plus the guidance feed-forward), capped at max_speed / max_rate; inner PI on
      # velocity gives the force, plus feed-forward of drag_linear·v + drag_quadratic·|v|·v at
      # that set-point. Inner gains: kp = 2ζωM - d_l, ki = ω²M with ζ ≈ 1.
      surge:
        kp_outer: 0.4        # 1/s
        kp: 100.0            # N per m/s   (ω = 1.5 rad/s)
        ki: 80.0             # N per m
        kd: 0.0
        max_speed: 0.7       # m/s (vehicle top speed ≈ 0.82 m/s)
        drag_linear: 5.0     # N per m/s
        drag_quadratic: 181.0  # N per (m/s)²
      sway:
        kp_outer: 0.4
        kp: 120.0            # ω = 1.5 rad/s
        ki: 100.0
        kd: 0.0
        max_speed: 0.25      # m/s (≈ 0.3 m/s achievable sideways)
        drag_linear: 10.0
        drag_quadratic: 606.0
      depth:                 # heave w, +down; the integrator absorbs the net buoyancy
        kp_outer: 0.4
        kp: 120.0            # ω = 1.5 rad/s
        ki: 100.0
        kd: 0.0
        max_speed: 0.4       # m/s
        drag_linear: 10.0
        drag_quadratic: 281.0
      yaw:                   # heading error wrapped to (-π, π]
        kp_outer: 0.8        # 1/s
        kp: 10.0             # N·m per rad/s (ω ≈ 1.8 rad/s; higher cuts the delay margin)
        ki: 10.0
        kd: 0.0
        max_rate: 0.35       # rad/s (90° turn ≈ 7 s)
        drag_linear: 2.0
        drag_quadratic: 3.45
      roll:                  # PD to level: K = -kp·φ - kd·p (hydrostatics add 4.7 N·m/rad)
        kp: 10.0             # N·m per rad
        kd: 4.0              # N·m per rad/s
      pitch:                 # M = -kp·θ - kd·q
        kp: 12.0
        kd: 6.0
      limits:                # per-DOF wrench the thrusters can give (output saturation, anti-windup)
        force_x_min: -98.0   # 4 × 28.4 N reverse × cos 30°
        force_x_max: 122.0   # 4 × 36.3 N forward × cos 30° (less a margin)
        force_y_min: -55.0
        force_y_max: 55.0
        force_z_min: -83.0   # up (3 vertical thrusters reversing)
        force_z_max: 105.0   # down
        moment_x_min: -13.0
        moment_x_max: 13.0
        moment_y_min: -13.0
        moment_y_max: 13.0
        moment_z_min: -50.0
        moment_z_max: 50.0
