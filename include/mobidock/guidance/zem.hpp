// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file Zero-effort-miss proportional navigation, the far-range law (paper Sec. IV-D1).
///
/// Eq. (1) of the paper as printed is dimensionally inconsistent (it adds the unit LOS
/// vector L to a distance v_rel*t_go, projects with the wrong vector, and divides a distance
/// by t_go, giving m/s rather than m/s^2). We implement the law of its reference, Palumbo,
/// Blauwkamp & Lloyd (2010), "Basic principles of homing guidance", Eqs. (13)-(16):
///
///   r      = p_ref - p_ds                 relative position (the paper's LOS vector)
///   v      = v_ref - v_ds                 relative velocity
///   ZEM    = r + v * t_go (+ 0.5 a_ref t_go^2 with target-acceleration feed-forward)
///   ZEM_p  = ZEM - (ZEM . L) L,  L = r/|r|   component perpendicular to the LOS
///   a_pn   = N * ZEM_p / t_go^2              N in [2, 5]
///
/// Reading Eq. (1) with L as the LOS *vector* r, z = ZEM, z_perp = ZEM_p and one more
/// division by t_go gives exactly this, so the printed equation is this law with typos.
/// For constant velocities and t_go = R/V_c it equals classic PN, a = N V_c dLOS/dt.
///
/// Pure PN only removes the miss perpendicular to the LOS; a missile gets closing speed for
/// free, the DS does not. So a closing term along L tracks a closing-speed profile
/// v_c* = min(closing_speed, sqrt(2 a_brake R)) that brakes before the reference point.
///
/// Time-to-go t_go = R / max(V_c, min_closing_speed), clamped to [t_go_min, t_go_max]: this
/// stays finite and positive when the closing speed is zero or negative (receding target).

#include "mobidock/guidance/attitude.hpp"
#include "mobidock/guidance/types.hpp"
#include "mobidock/status.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace mobidock::guidance {

struct ZemParams {
  double navigation_constant = 3.0;   ///< N [-], Palumbo's range 2..5 (we accept 1..6)
  double closing_speed = 0.3;         ///< [m/s] cruise closing speed (paper Fig. 7: ~0.3 m/s)
  double closing_gain = 0.5;          ///< [1/s] gain of the closing-speed loop along the LOS
  double brake_acc = 0.02;            ///< [m/s^2] deceleration for the closing-speed profile
  double min_closing_speed = 0.05;    ///< [m/s] floor of V_c in the t_go estimate
  double t_go_min = 2.0;              ///< [s]
  double t_go_max = 300.0;            ///< [s]
  bool target_acc_feedforward = true; ///< add 0.5 a_ref t_go^2 to the ZEM (augmented PN)
  double max_acc = 0.3;               ///< [m/s^2] norm limit of the linear command

  Status validate() const {
    auto bad = [](const char* name, double v, const char* rule) {
      return Status::invalid(std::string("zem.") + name + " must be " + rule + ", got " + formatNumber(v));
    };
    if (!(navigation_constant >= 1.0 && navigation_constant <= 6.0)) return bad("navigation_constant", navigation_constant, "in [1, 6]");
    if (!(closing_speed > 0.0 && closing_speed <= 5.0)) return bad("closing_speed", closing_speed, "in (0, 5] m/s");
    if (!(closing_gain > 0.0 && closing_gain <= 20.0)) return bad("closing_gain", closing_gain, "in (0, 20] 1/s");
    if (!(brake_acc > 0.0 && brake_acc <= 10.0)) return bad("brake_acc", brake_acc, "in (0, 10] m/s^2");
    if (!(min_closing_speed > 0.0 && min_closing_speed <= closing_speed)) return bad("min_closing_speed", min_closing_speed, "in (0, closing_speed]");
    if (!(t_go_min > 0.0 && t_go_min < t_go_max && std::isfinite(t_go_max))) return bad("t_go_min", t_go_min, "> 0 and < t_go_max");
    if (!(max_acc > 0.0 && max_acc <= 20.0)) return bad("max_acc", max_acc, "in (0, 20] m/s^2");
    return Status::ok();
  }
};

/// ZEM law. Stateless; real-time safe.
class ZemLaw {
 public:
  Status configure(const ZemParams& p, const AttitudeParams& a) {
    if (Status s = p.validate(); !s) return s;
    if (Status s = a.validate(); !s) return s;
    p_ = p;
    att_ = a;
    return Status::ok();
  }

  void reset() noexcept {}

  /// Time-to-go [s] for range `range_m` and closing speed `closing_mps` (may be <= 0).
  double timeToGo(double range_m, double closing_mps) const noexcept {
    const double vc = std::max(closing_mps, p_.min_closing_speed);
    return std::clamp(range_m / vc, p_.t_go_min, p_.t_go_max);
  }

  /// @note Eq. (1) of the docking paper, as derived in the file comment.
  Command6 compute(const KinematicState& ds, const Reference& ref, double /*dt_s*/) noexcept {
    Command6 out;
    out.angular_acc = attitudeCommand(att_, ds, ref);
    const Vec3 r = ref.position - ds.pose.position;
    const Vec3 v = ref.velocity - ds.twist.linear;
    const double range = r.norm();
    if (range < 1e-6) {  // on the reference point: match its motion only
      out.linear_acc = clampNorm(ref.acceleration + p_.closing_gain * v, p_.max_acc);
      return out;
    }
    const Vec3 los = r / range;
    const double closing = -r.dot(v) / range;
    const double t_go = timeToGo(range, closing);
    Vec3 zem = r + v * t_go;
    if (p_.target_acc_feedforward) zem += 0.5 * ref.acceleration * t_go * t_go;
    const Vec3 zem_perp = zem - zem.dot(los) * los;
    const Vec3 a_pn = p_.navigation_constant * zem_perp / (t_go * t_go);
    const double closing_des = std::min(p_.closing_speed, std::sqrt(2.0 * p_.brake_acc * range));
    // Along the LOS: track the closing-speed profile, on top of the target's own acceleration.
    const Vec3 a_close = (p_.closing_gain * (closing_des - closing) + ref.acceleration.dot(los)) * los;
    out.linear_acc = clampNorm(a_pn + a_close, p_.max_acc);
    return out;
  }

  const ZemParams& params() const { return p_; }

 private:
  ZemParams p_;
  AttitudeParams att_;
};

}  // namespace mobidock::guidance
