# Guidance parameters: the paper's three-waypoint approach (Sec. V-B). Units SI.
# Offsets are metres in the TAUV body frame (x forward, y left, z up) from the position of
# the DS centre of gravity when the two docking interfaces coincide.
max_linear_acc: 0.3      # [m/s^2]
max_angular_acc: 0.5     # [rad/s^2]
brake_gain: 0.5          # [1/s] safe command on bad input
attitude: {kp: 0.64, kd: 1.6, feedforward: 1.0, max_angular_acc: 0.5}
metric: {attitude_length_m: 0.5, velocity_time_s: 1.0}
zem: {navigation_constant: 3.0, closing_speed: 0.3, closing_gain: 0.5, brake_acc: 0.02, max_acc: 0.3}
pid: {navigation_constant: 1.0, kp: 0.16, ki: 0.008, kd: 0.8, integral_limit: 2.0, max_acc: 0.3}
mpc: {horizon: 20, dt: 0.1, w_dist: 1.0, w_vrel: 1.0, w_input: 0.1, max_acc: 0.3, max_evaluations: 200,
      max_time_s: 0.02, w_envelope: 1000.0, algorithm: lbfgs, split_axes: true}
# Safety envelope after the blend, every law (docs/guidance.md): speed limits towards the
# docking point, V(d) = clamp(min_mps + slope_per_s (d - start_m), min_mps, max_mps).
envelope:
  enabled: true
  time_constant_s: 1.0     # [s] a speed beyond its limit is brought back with this time constant
  closing: {min_mps: 0.10, max_mps: 1.0, slope_per_s: 0.2, start_m: 0.25}   # closing speed
  relative: {min_mps: 0.15, max_mps: 1.5, slope_per_s: 0.2, start_m: 1.0}   # |relative velocity|
  # Keep clear of the TAUV hull: closing speed on it against the hull clearance (the hulls from the URDFs).
  keep_clear_enabled: true
  keep_clear: {min_mps: 0.10, max_mps: 1.0, slope_per_s: 0.15, start_m: 0.30}
  # On estimates: clearance less k sigma, closing speed plus k sigma (the filter's covariance), capped.
  keep_clear_margin: {k_sigma: 2.0, max_position_m: 0.30, max_velocity_mps: 0.05}
waypoints:
  - {name: approach, offset_from_dock: {x: -1.5, y: 0.0, z: 4.0}, threshold_m: 3.0, law: zem}
  - {name: above_interface, offset_from_dock: {x: 0.0, y: 0.0, z: 2.0}, threshold_m: 1.0, law: pid}
  - {name: dock, offset_from_dock: {x: 0.0, y: 0.0, z: 0.0}, threshold_m: 0.5, law: close_range}
