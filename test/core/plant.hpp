// SPDX-License-Identifier: Apache-2.0
#pragma once

// Test plants independent of the simulator: a rigid point mass with optional linear drag
// (the DS, driven by acceleration commands), and targets with prescribed motion.

#include "mobidock/geo/pose.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace mobidock::test {

using geo::KinematicState;
using geo::Quat;
using geo::Vec3;

/// Integrates an acceleration command (held over dt) exactly for a double integrator, with
/// an optional unmodelled linear drag -c v; attitude integrates the angular acceleration.
inline void integratePlant(KinematicState& s, const Vec3& acc, const Vec3& ang_acc, double dt, double drag = 0.0) {
  const Vec3 a = acc - drag * s.twist.linear;
  s.pose.position += s.twist.linear * dt + 0.5 * a * dt * dt;
  s.twist.linear += a * dt;
  s.linear_acc = a;
  const Vec3 w_mid = s.twist.angular + 0.5 * ang_acc * dt;
  s.twist.angular += ang_acc * dt;
  s.angular_acc = ang_acc;
  const double ang = w_mid.norm() * dt;
  if (ang > 0.0) s.pose.orientation = (Quat(Eigen::AngleAxisd(ang, w_mid.normalized())) * s.pose.orientation).normalized();
}

enum class TargetMotion { kStraight, kSpeedVarying, kTurning, kStationary };

/// gtest parameter names.
inline std::string motionName(const ::testing::TestParamInfo<TargetMotion>& info) {
  switch (info.param) {
    case TargetMotion::kStraight: return "Straight";
    case TargetMotion::kSpeedVarying: return "SpeedVarying";
    case TargetMotion::kTurning: return "Turning";
    case TargetMotion::kStationary: return "Stationary";
  }
  return "Unknown";
}

/// TAUV-like target at depth 20 m heading east. Speed-varying: +-0.02 m/s ramps (over 2 s)
/// every 5 s between 0.2 and 0.7 m/s, as the paper's scenario, deterministic. Turning:
/// constant yaw rate, speed 0.5 m/s.
class Target {
 public:
  explicit Target(TargetMotion m, double speed = 0.5, double yaw_rate = 0.05) : m_(m), speed_(speed), yaw_rate_(yaw_rate) {
    s_.pose.position = Vec3(0, 0, -20);
    if (m_ == TargetMotion::kStationary) speed_ = 0.0;
  }

  void step(double t, double dt) {
    double acc = 0.0;
    if (m_ == TargetMotion::kSpeedVarying) {
      const int period = static_cast<int>(t / 5.0);
      const double phase = t - 5.0 * period;
      // Deterministic up/down pattern that stays inside [0.2, 0.7].
      const int dir = ((period / 10) % 2 == 0) ? 1 : -1;
      const double target_speed = std::clamp(speed_ + dir * 0.02, 0.2, 0.7);
      if (phase < 2.0 && target_speed != speed_) acc = (target_speed - speed_) / (2.0 - phase);
      if (phase < 2.0) acc = std::clamp(acc, -0.01, 0.01);
    }
    const double yaw_rate = m_ == TargetMotion::kTurning ? yaw_rate_ : 0.0;
    const double yaw = yaw_ + yaw_rate * dt;
    const double v_new = speed_ + acc * dt;
    const Vec3 dir_old(std::cos(yaw_), std::sin(yaw_), 0), dir_new(std::cos(yaw), std::sin(yaw), 0);
    s_.pose.position += 0.5 * (speed_ * dir_old + v_new * dir_new) * dt;
    speed_ = v_new;
    yaw_ = yaw;
    s_.pose.orientation = Quat(Eigen::AngleAxisd(yaw_, Vec3::UnitZ()));
    s_.twist.linear = speed_ * dir_new;
    s_.twist.angular = Vec3(0, 0, yaw_rate);
    // acceleration: tangential + centripetal
    s_.linear_acc = acc * dir_new + yaw_rate * speed_ * Vec3(-std::sin(yaw_), std::cos(yaw_), 0);
  }

  const KinematicState& state() const { return s_; }
  double speed() const { return speed_; }

 private:
  TargetMotion m_;
  double speed_;
  double yaw_rate_;
  double yaw_ = 0.0;
  KinematicState s_;
};

}  // namespace mobidock::test

namespace mobidock::test {

/// Error statistics of a closed loop in which `law(ds, ref, dt)` steers a point mass onto a
/// reference point at `offset` (target body frame) of a moving target.
struct LoopStats {
  double rms_err_last = 0.0;     ///< [m] RMS position error over the last `tail_s`
  double max_err_last = 0.0;     ///< [m]
  double rel_speed_end = 0.0;    ///< [m/s]
  double att_err_end = 0.0;      ///< [rad]
  double max_cmd_jump = 0.0;     ///< [m/s^2] largest change between consecutive commands
  bool finite = true;
};

template <typename Law>
LoopStats runEscortLoop(Law& law, TargetMotion motion, double duration_s, const Vec3& ds_start_offset,
                        double tail_s = 20.0, double drag = 0.0) {
  constexpr double kDt = 0.1, kSubDt = 0.01;
  Target target(motion);
  KinematicState ds;
  ds.pose.position = target.state().pose.position + ds_start_offset;
  ds.pose.orientation = geo::quatFromRpy(0.05, -0.05, 0.3);
  ds.twist.linear = Vec3(0.4, 0.0, 0.0);
  LoopStats st;
  double t = 0.0, sum2 = 0.0;
  int n_tail = 0;
  Vec3 last_cmd = Vec3::Zero();
  bool first = true;
  const int steps = static_cast<int>(duration_s / kDt);
  for (int k = 0; k < steps; ++k) {
    const auto& ts = target.state();
    mobidock::guidance::Reference ref;
    ref.position = ts.pose.position;
    ref.velocity = ts.twist.linear;
    ref.acceleration = ts.linear_acc;
    ref.orientation = ts.pose.orientation;
    ref.angular_velocity = ts.twist.angular;
    const auto c = law.compute(ds, ref, kDt);
    if (!c.isFinite()) {
      st.finite = false;
      return st;
    }
    if (!first) st.max_cmd_jump = std::max(st.max_cmd_jump, (c.linear_acc - last_cmd).norm());
    first = false;
    last_cmd = c.linear_acc;
    for (int j = 0; j < 10; ++j) {
      integratePlant(ds, c.linear_acc, c.angular_acc, kSubDt, drag);
      target.step(t, kSubDt);
      t += kSubDt;
    }
    if (t > duration_s - tail_s) {
      const double e = (ds.pose.position - target.state().pose.position).norm();
      sum2 += e * e;
      ++n_tail;
      st.max_err_last = std::max(st.max_err_last, e);
    }
  }
  st.rms_err_last = std::sqrt(sum2 / std::max(n_tail, 1));
  st.rel_speed_end = (ds.twist.linear - target.state().twist.linear).norm();
  st.att_err_end = geo::rotationError(ds.pose.orientation, target.state().pose.orientation).norm();
  return st;
}

}  // namespace mobidock::test
