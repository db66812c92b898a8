// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file Simulated sensors: DS own navigation, USBL fixes of the TAUV, TAUV telemetry, and
/// visual marker poses at close range. Each samples truth at its rate, adds seeded noise and
/// sends the measurement through the MeasurementBus, whose channels add latency and loss.

#include "mobidock/comms/measurement_bus.hpp"
#include "mobidock/geo/geodetic.hpp"
#include "mobidock/sim/vehicle.hpp"
#include "mobidock/status.hpp"

#include <optional>
#include <random>

namespace mobidock::sim {

struct DsNavParams {
  double rate_hz = 10.0;
  /// INS/DVL-aided position error: first-order Gauss-Markov (slowly varying, as a real
  /// navigation error is) with this standard deviation and correlation time, plus white noise.
  double position_sigma_m = 0.02;
  double position_tau_s = 60.0;
  double position_white_sigma_m = 0.002;
  double velocity_sigma_mps = 0.005;
  double attitude_sigma_rad = 0.001;    ///< FOG IMU
  double latency_s = 0.0;
};
struct UsblParams {
  double rate_hz = 1.0;
  double latency_s = 1.0;
  double range_sigma_m = 0.1;
  double bearing_sigma_rad = 0.0087;    ///< 0.5 deg
  double outlier_probability = 0.0;     ///< gross errors
  double outlier_sigma_m = 5.0;         ///< their range spread
  double loss_probability = 0.0;
};
/// The SV's USBL fixes of the TAUV transponder, relayed to the DS as WGS-84 positions. The SV
/// holds station above the DS start (it follows the tethered DS); the error is a base plus a
/// fraction of the slant range (USBL accuracy figures are quoted as % of slant range).
struct SvUsblParams {
  double rate_hz = 0.2;
  double latency_s = 2.0;             ///< acoustic fix plus the relay down the tether
  double base_sigma_m = 0.5;
  double range_fraction = 0.005;      ///< 0.5 % of slant range
  double loss_probability = 0.0;
  bool enabled = true;
};
struct TelemetryParams {
  double rate_hz = 0.5;
  double latency_s = 1.0;
  double position_sigma_m = 0.5;        ///< the TAUV's own navigation error
  double velocity_sigma_mps = 0.02;
  double attitude_sigma_rad = 0.005;
  double loss_probability = 0.0;
};
struct MarkerParams {
  double max_range_m = 6.0;
  double visibility_m = 20.0;           ///< turbidity: effective range is min(max_range, visibility)
  double half_fov_rad = 1.047;          ///< 60 deg
  double rate_hz = 10.0;
  double sigma_m = 0.01;
  double angle_sigma_rad = 0.0087;
  double latency_s = 0.05;
};

struct SensorParams {
  DsNavParams ds_nav;
  UsblParams usbl;
  TelemetryParams telemetry;
  MarkerParams marker;
  SvUsblParams sv_usbl;
  /// Every value within its physical range (sensors.cpp states them; docs/scenarios.md too).
  Status validate() const;
  /// [s] the largest latency of a sensor the odometry filter uses (sv_usbl only if enabled;
  /// the DS navigation too: relative fixes need the DS pose at their time).
  double maxFusedLatency() const;
  std::array<comms::ChannelParams, estimation::kMeasurementKinds> channels() const;
};

class SensorSuite {
 public:
  /// @throws std::invalid_argument if the vehicles lack frames a sensor needs.
  SensorSuite(const SensorParams& p, const VehicleDescription& ds, const VehicleDescription& tauv,
              const geo::LocalTangentPlane& ltp, std::uint64_t seed);

  /// Samples every sensor that is due at time t into the bus.
  void sample(double t, const geo::KinematicState& ds, const geo::KinematicState& tauv, comms::MeasurementBus& bus);

 private:
  double gauss(double sigma) { return sigma > 0.0 ? sigma * normal_(rng_) : 0.0; }
  double uniform() { return uniform_(rng_); }
  Quat noisyRotation(const Quat& q, double sigma);
  bool due(double t, double rate_hz, double& next);

  SensorParams p_;
  geo::Pose ds_usbl_, tauv_usbl_, ds_camera_, tauv_marker_;
  const geo::LocalTangentPlane* ltp_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  double next_nav_ = 0.0, next_usbl_ = 0.0, next_tel_ = 0.0, next_marker_ = 0.0, next_sv_ = 0.0;
  std::optional<Vec3> sv_position_;  // set at the first sample: above the DS, at the surface
  double last_nav_t_ = 0.0;
  Vec3 nav_error_ = Vec3::Zero();  // Gauss-Markov state
};

}  // namespace mobidock::sim
