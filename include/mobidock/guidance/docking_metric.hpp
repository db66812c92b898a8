// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file The docking distance metric. The paper uses "a custom distance metric" for blending
/// and for judging success but does not spell it out; this is ours.
///
/// Between the DS docking interface (a point and frame on its underside) and the TAUV's
/// (on its top) we measure three errors:
///   e_p     = |p_if_ds - p_if_tauv|                 position error [m]
///   e_theta = angle of q_tauv * q_ds^-1            attitude error [rad]
///   e_v     = |v_if_ds - v_if_tauv|                 relative speed of the two points [m/s]
/// and combine them into one length
///   D = sqrt(e_p^2 + (l_theta e_theta)^2 + (t_v e_v)^2)
/// where l_theta [m] is the lever over which an attitude error misaligns the coupling
/// (0.5 m: 0.1 rad counts like 5 cm) and t_v [s] the time over which a relative speed
/// turns into a position error (1 s). The guidance blend uses the same D with e_p measured
/// to the closest wayline (wayline_guidance.hpp); the docking criterion below demands each
/// component within its own tolerance, held for hold_s.

#include "mobidock/geo/pose.hpp"
#include "mobidock/status.hpp"

#include <cmath>
#include <string>

namespace mobidock::guidance {

struct DockingMetricParams {
  double attitude_length_m = 0.5;  ///< l_theta [m]
  double velocity_time_s = 1.0;    ///< t_v [s]

  Status validate() const {
    if (!(attitude_length_m >= 0.0 && attitude_length_m <= 100.0))
      return Status::invalid("metric.attitude_length_m must be in [0, 100], got " + formatNumber(attitude_length_m));
    if (!(velocity_time_s >= 0.0 && velocity_time_s <= 100.0))
      return Status::invalid("metric.velocity_time_s must be in [0, 100], got " + formatNumber(velocity_time_s));
    return Status::ok();
  }

  /// Combines the three components into D [m].
  double combine(double position_m, double attitude_rad, double rel_speed_mps) const noexcept {
    const double a = attitude_length_m * attitude_rad;
    const double v = velocity_time_s * rel_speed_mps;
    return std::sqrt(position_m * position_m + a * a + v * v);
  }
};

struct DockingError {
  double position_m = 0.0;
  double attitude_rad = 0.0;
  double rel_speed_mps = 0.0;
  double metric_m = 0.0;  ///< D
};

/// Errors between the two interfaces. Interface points are given in each body frame.
inline DockingError dockingError(const geo::KinematicState& ds, const geo::Vec3& ds_interface_in_body,
                                 const geo::KinematicState& tauv, const geo::Vec3& tauv_interface_in_body,
                                 const DockingMetricParams& m) noexcept {
  DockingError e;
  e.position_m = (ds.pose.transformPoint(ds_interface_in_body) - tauv.pose.transformPoint(tauv_interface_in_body)).norm();
  e.attitude_rad = geo::rotationError(ds.pose.orientation, tauv.pose.orientation).norm();
  e.rel_speed_mps = (ds.pointVelocity(ds_interface_in_body) - tauv.pointVelocity(tauv_interface_in_body)).norm();
  e.metric_m = m.combine(e.position_m, e.attitude_rad, e.rel_speed_mps);
  return e;
}

/// Success criterion of a docking: every component within tolerance for hold_s in a row.
struct DockingCriterionParams {
  double max_distance_m = 0.05;      ///< paper: < 5 cm for the coupling to engage
  double max_rel_speed_mps = 0.05;
  double max_attitude_rad = 0.0873;  ///< 5 deg
  double hold_s = 2.0;

  Status validate() const {
    if (!(max_distance_m > 0.0 && max_distance_m <= 10.0)) return Status::invalid("success.max_distance_m must be in (0, 10], got " + formatNumber(max_distance_m));
    if (!(max_rel_speed_mps > 0.0 && max_rel_speed_mps <= 10.0)) return Status::invalid("success.max_rel_speed_mps must be in (0, 10], got " + formatNumber(max_rel_speed_mps));
    if (!(max_attitude_rad > 0.0 && max_attitude_rad <= 3.15)) return Status::invalid("success.max_attitude_rad must be in (0, pi], got " + formatNumber(max_attitude_rad));
    if (!(hold_s >= 0.0 && hold_s <= 600.0)) return Status::invalid("success.hold_s must be in [0, 600], got " + formatNumber(hold_s));
    return Status::ok();
  }
};

class DockingCriterion {
 public:
  explicit DockingCriterion(const DockingCriterionParams& p = {}) : p_(p) {}
  bool within(const DockingError& e) const noexcept {
    return e.position_m <= p_.max_distance_m && e.rel_speed_mps <= p_.max_rel_speed_mps &&
           e.attitude_rad <= p_.max_attitude_rad;
  }
  /// Advances the hold timer by dt_s; true once the errors stayed within for hold_s. A sample
  /// outside the tolerances is never docked, also with hold_s = 0.
  bool update(const DockingError& e, double dt_s) noexcept {
    const bool in = within(e);
    held_s_ = in ? held_s_ + dt_s : 0.0;
    return in && held_s_ >= p_.hold_s;
  }
  double heldFor() const { return held_s_; }
  void reset() { held_s_ = 0.0; }

 private:
  DockingCriterionParams p_;
  double held_s_ = 0.0;
};

}  // namespace mobidock::guidance
