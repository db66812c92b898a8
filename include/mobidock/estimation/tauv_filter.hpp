// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file The odometry filter of the paper (Sec. IV-C): a UKF on the DS estimating the TAUV's
/// pose and velocities in the local frame from telemetry, USBL fixes, visual markers and the
/// planned course, despite acoustic delay.
///
/// - **Initialisation** from the planned course (start, heading, speed) with wide variances.
/// - **Measurement models**: telemetry (WGS-84 pose and velocity projected through the local
///   tangent plane; attitude as a rotation-vector residual); USBL relative fix (range, azimuth,
///   elevation in the DS USBL frame, fused as the converted Cartesian position with its
///   Jacobian-mapped covariance, combined with the DS's own pose at the fix's time of
///   validity); USBL geographic fix (the SV's fix of the transponder, relayed as WGS-84);
///   visual marker pose (6-DOF, in the DS camera frame); planned speed and depth as
///   a weak pseudo-measurement at `plan_rate_hz`.
/// - **Delayed and out-of-order measurements, exactly**: the filter keeps snapshots of
///   (time, state, covariance) and a log of the measurements it fused over `history_s`. A
///   measurement older than the filter time restores the last snapshot before its time of
///   validity, and replays it together with every logged measurement after it, in time order,
///   up to the present (re-propagation). Older than the window: dropped, counted, status.
/// - **Gating**: normalized innovation squared against the chi-square quantile of
///   `gate_probability` for the measurement's dimension; rejected measurements are counted.
/// - **Bad input**: NaN/Inf measurements are rejected with a status; the state is never touched.
///
/// configure() allocates (the history); fuse() and predictTo() are noexcept and allocate
/// nothing.

#include "mobidock/estimation/measurements.hpp"
#include "mobidock/estimation/tauv_state.hpp"
#include "mobidock/estimation/ukf.hpp"
#include "mobidock/geo/geodetic.hpp"
#include "mobidock/status.hpp"

#include <array>
#include <memory>
#include <optional>

namespace mobidock::estimation {

enum class FuseStatus : std::uint8_t {
  kFused = 0,
  kStored,            ///< DS navigation: kept for the relative models, not fused
  kRejectedByGate,
  kNonFinite,
  kTooOld,            ///< older than history_s: dropped
  kNoDsPose,          ///< a relative measurement with no DS pose known at its time
  kFilterFault,       ///< the UKF could not apply it (covariance); state unchanged
  kNotConfigured,
};
const char* toString(FuseStatus s);

struct PlannedCourse {
  double t0_s = 0.0;              ///< time of the plan's start point
  Vec3 start = Vec3::Zero();      ///< [m] local
  double yaw_rad = 0.0;
  double speed_mps = 0.5;
};

struct TauvFilterParams {
  UkfParams ukf;
  double accel_noise = 0.02;           ///< [m/s^2/sqrt(Hz)] white acceleration of the TAUV
  double angular_accel_noise = 0.005;  ///< [rad/s^2/sqrt(Hz)]
  double max_predict_step_s = 0.1;
  double history_s = 10.0;             ///< how late a measurement may be and still be fused
  double gate_probability = 0.999;
  // Sensor geometry, body frames.
  geo::Pose ds_usbl;                   ///< T_ds_from_usbl
  geo::Pose ds_camera;                 ///< T_ds_from_camera
  Vec3 tauv_transponder = Vec3::Zero();///< TAUV USBL transponder in the TAUV frame
  geo::Pose tauv_marker;               ///< T_tauv_from_marker
  double ds_position_sigma_m = 0.02;   ///< DS pose uncertainty folded into each USBL fix [m]
  // The plan: prior and pseudo-measurement.
  PlannedCourse plan;
  double init_position_sigma_m = 5.0;
  double init_yaw_sigma_rad = 0.2;
  double init_tilt_sigma_rad = 0.05;
  double init_speed_sigma_mps = 0.2;
  double init_rate_sigma_radps = 0.05;
  double plan_rate_hz = 1.0;           ///< 0 disables the pseudo-measurement
  double plan_speed_sigma_mps = 0.2;
  double plan_depth_sigma_m = 1.0;

  Status validate() const;
};

/// Per measurement kind, what fuse() returned (each call counted once: a measurement
/// re-applied during a replay is not counted again).
struct FilterCounters {
  std::array<std::uint32_t, kMeasurementKinds> fused{}, gated{}, non_finite{}, too_old{}, no_ds_pose{}, faults{};
  std::uint32_t replays = 0;
  std::uint32_t predict_faults = 0;  ///< predictions the UKF refused (state kept)
};

class TauvFilter {
 public:
  TauvFilter();
  ~TauvFilter();
  TauvFilter(const TauvFilter&) = delete;
  TauvFilter& operator=(const TauvFilter&) = delete;

  /// @param ltp the local frame for telemetry projection; must outlive the filter.
  Status configure(const TauvFilterParams& p, const geo::LocalTangentPlane& ltp);

  /// Fuses (or stores, for DS navigation) one measurement at its time of validity.
  FuseStatus fuse(const Measurement& m) noexcept;
  /// Predicts to t_s (no-op for t_s <= time()), applying planned-course pseudo-measurements.
  void predictTo(double t_s) noexcept;

  double time() const { return t_; }
  const TauvState& state() const;
  const Mat12& covariance() const;
  /// The estimate as pose, twist and acceleration (w x v of the constant-turn model).
  geo::KinematicState estimate() const;
  const FilterCounters& counters() const { return counters_; }
  /// Normalized innovation squared of the last fused or gated measurement.
  double lastNis() const { return last_nis_; }
  /// DS pose at time t from the stored DS navigation (interpolated), if known.
  std::optional<geo::Pose> dsPoseAt(double t) const noexcept;

 private:
  struct Impl;
  void advance(double t) noexcept;
  FuseStatus apply(const Measurement& m) noexcept;             // updates; counts nothing
  FuseStatus count(MeasurementKind kind, FuseStatus s) noexcept;  // the one place counters move
  void snapshot() noexcept;

  std::unique_ptr<Impl> impl_;
  bool configured_ = false;
  double t_ = 0.0;
  double next_plan_t_ = 0.0;
  double last_nis_ = 0.0;
  FilterCounters counters_;
};

/// chi-square quantile (Wilson-Hilferty, with a rational normal quantile; about 1e-3
/// relative for k >= 1, better for large k).
double chiSquareQuantile(double probability, int dof);

}  // namespace mobidock::estimation
