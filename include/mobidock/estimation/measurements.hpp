// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file What the DS learns about itself and the TAUV (paper Sec. IV-C), as plain values.
/// Every measurement carries its time of validity (when it was true) and its arrival time
/// (when the DS got it); the odometry filter fuses by validity, in arrival order.

#include "mobidock/geo/geodetic.hpp"
#include "mobidock/geo/pose.hpp"

#include <cstdint>

namespace mobidock::estimation {

using geo::Quat;
using geo::Vec3;

enum class MeasurementKind : std::uint8_t {
  kDsNavigation,   ///< the DS's own INS/DVL/USBL-aided navigation solution, local frame
  kUsblRelative,   ///< DS USBL fix of the TAUV transponder: range and bearing in the DS body frame
  kTelemetry,      ///< TAUV's own navigation sent acoustically: geodetic pose and velocity
  kMarker,         ///< camera pose of the TAUV marker board in the DS camera frame
  kPlannedCourse,  ///< pseudo-measurement from the negotiated plan (speed, depth); made by the filter
  kUsblGeographic, ///< the SV's USBL fix of the TAUV transponder, relayed as a WGS-84 position
};
constexpr int kMeasurementKinds = 6;

inline const char* toString(MeasurementKind k) {
  switch (k) {
    case MeasurementKind::kDsNavigation: return "ds_navigation";
    case MeasurementKind::kUsblRelative: return "usbl_relative";
    case MeasurementKind::kTelemetry: return "telemetry";
    case MeasurementKind::kMarker: return "marker";
    case MeasurementKind::kPlannedCourse: return "planned_course";
    case MeasurementKind::kUsblGeographic: return "usbl_geographic";
  }
  return "unknown";
}

/// One measurement. Fields used per kind:
/// - kDsNavigation: pose (T_local_from_ds), velocity (local), angular_velocity (local).
/// - kUsblRelative: range_m, azimuth_rad (about DS z from x), elevation_rad (above DS x-y plane).
/// - kTelemetry: geodetic (TAUV CG), pose.orientation (q_local_from_tauv: the sender's ENU
///   attitude), velocity (ENU at the TAUV).
/// - kMarker: pose (T_camera_from_marker).
/// - kPlannedCourse: range_m = planned speed [m/s], pose.position.z() = planned depth z.
/// - kUsblGeographic: geodetic (the TAUV transponder), position_sigma_m.
/// The sigmas are what the sensor states about itself (1-sigma).
struct Measurement {
  MeasurementKind kind = MeasurementKind::kDsNavigation;
  double t_valid_s = 0.0;
  double t_arrival_s = 0.0;
  geo::Pose pose;
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
  geo::GeodeticPoint geodetic;
  double range_m = 0.0;
  double azimuth_rad = 0.0;
  double elevation_rad = 0.0;
  double position_sigma_m = 0.0;
  double angle_sigma_rad = 0.0;
  double velocity_sigma_mps = 0.0;
};

}  // namespace mobidock::estimation
