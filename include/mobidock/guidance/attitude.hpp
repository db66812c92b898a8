// SPDX-License-Identifier: Apache-2.0
#pragma once

#include "mobidock/guidance/types.hpp"
#include "mobidock/status.hpp"

#include <cmath>
#include <string>

namespace mobidock::guidance {

/// Gains of the attitude-matching term every law shares: the DS holds the TAUV's attitude
/// so that the docking interfaces line up (paper Sec. IV-D2: "matching both orientation and
/// speed of the TAUV").
struct AttitudeParams {
  double kp = 0.64;                  ///< [1/s^2] on the rotation vector error
  double kd = 1.6;                   ///< [1/s] on the angular velocity error
  double feedforward = 1.0;          ///< [-] gain on the TAUV's angular acceleration
  double max_angular_acc = 0.5;      ///< [rad/s^2] norm limit

  Status validate() const {
    if (!(kp >= 0.0 && std::isfinite(kp))) return Status::invalid("attitude.kp must be >= 0, got " + formatNumber(kp));
    if (!(kd >= 0.0 && std::isfinite(kd))) return Status::invalid("attitude.kd must be >= 0, got " + formatNumber(kd));
    if (!(feedforward >= 0.0 && feedforward <= 2.0))
      return Status::invalid("attitude.feedforward must be in [0, 2], got " + formatNumber(feedforward));
    if (!(max_angular_acc > 0.0 && std::isfinite(max_angular_acc)))
      return Status::invalid("attitude.max_angular_acc must be > 0, got " + formatNumber(max_angular_acc));
    return Status::ok();
  }
};

/// Angular acceleration command [rad/s^2, local] that makes the DS match `ref`'s attitude.
/// Real-time safe.
inline Vec3 attitudeCommand(const AttitudeParams& p, const KinematicState& ds, const Reference& ref) noexcept {
  const Vec3 e_rot = geo::rotationError(ds.pose.orientation, ref.orientation);
  const Vec3 e_w = ref.angular_velocity - ds.twist.angular;
  return clampNorm(p.feedforward * ref.angular_acceleration + p.kp * e_rot + p.kd * e_w, p.max_angular_acc);
}

}  // namespace mobidock::guidance
