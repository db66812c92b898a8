// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file The TAUV's own simple autopilot: speed (propeller PI with drag feed-forward),
/// heading (rudder PD) or a fixed rudder, and depth (outer loop to a pitch angle, inner
/// elevator PD). Sign conventions of body.hpp: +rudder yaws to port, +elevator pitches the
/// nose up; in FLU a positive pitch angle is nose down.

#include "mobidock/geo/pose.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace mobidock::sim {

struct TauvAutopilotParams {
  double speed_kp = 20.0;        ///< [N/(m/s)]
  double speed_ki = 2.0;         ///< [N/m]
  double drag_quadratic = 1.62;  ///< feed-forward X_u|u| [kg/m]
  double drag_linear = 1.6;      ///< [N s/m]
  double heading_kp = 2.0;       ///< [rad/rad]
  double heading_kd = 2.0;       ///< [rad/(rad/s)]
  double depth_kp = 0.3;         ///< [rad/m] depth error to pitch
  double max_pitch_rad = 0.35;
  double pitch_kp = 3.0;
  double pitch_kd = 2.0;
};

struct TauvCommand {
  double propeller_n = 0.0;
  double rudder_rad = 0.0;
  double elevator_rad = 0.0;
};

class TauvAutopilot {
 public:
  explicit TauvAutopilot(const TauvAutopilotParams& p = {}) : p_(p) {}

  /// @param fixed_rudder_rad if set, the rudder is held there (no heading control)
  TauvCommand step(const geo::KinematicState& s, double speed_mps, double heading_yaw_rad, double depth_z_m,
                   std::optional<double> fixed_rudder_rad, double dt) noexcept {
    TauvCommand c;
    const geo::Mat3 Rt = s.pose.orientation.toRotationMatrix().transpose();
    const geo::Vec3 v_b = Rt * s.twist.linear, w_b = Rt * s.twist.angular;
    const double u = v_b.x();
    const double e_u = speed_mps - u;
    integral_ = std::clamp(integral_ + e_u * dt, -5.0, 5.0);
    c.propeller_n = p_.drag_quadratic * speed_mps * std::abs(speed_mps) + p_.drag_linear * speed_mps + p_.speed_kp * e_u +
                    p_.speed_ki * integral_;
    const geo::Vec3 rpy = geo::rpyFromQuat(s.pose.orientation);
    if (fixed_rudder_rad) {
      c.rudder_rad = *fixed_rudder_rad;
    } else {
      c.rudder_rad = p_.heading_kp * geo::wrapAngle(heading_yaw_rad - rpy.z()) - p_.heading_kd * w_b.z();
    }
    // Deeper than wanted (z below target) -> nose up (negative pitch in FLU), and vice versa.
    const double pitch_des = std::clamp(p_.depth_kp * (s.pose.position.z() - depth_z_m), -p_.max_pitch_rad, p_.max_pitch_rad);
    c.elevator_rad = -p_.pitch_kp * (pitch_des - rpy.y()) + p_.pitch_kd * w_b.y();
    return c;
  }

 private:
  TauvAutopilotParams p_;
  double integral_ = 0.0;
};

}  // namespace mobidock::sim
