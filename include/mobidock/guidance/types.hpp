// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file Types shared by the guidance laws. All vectors in the local ENU frame.

#include "mobidock/geo/pose.hpp"

#include <cstdint>

namespace mobidock::guidance {

using geo::KinematicState;
using geo::Quat;
using geo::Vec3;

/// 6-DOF acceleration command for the DS centre of gravity, local frame.
struct Command6 {
  Vec3 linear_acc = Vec3::Zero();   ///< [m/s^2]
  Vec3 angular_acc = Vec3::Zero();  ///< [rad/s^2]

  bool isFinite() const { return linear_acc.allFinite() && angular_acc.allFinite(); }
  Command6 operator*(double s) const { return {linear_acc * s, angular_acc * s}; }
  Command6 operator+(const Command6& o) const { return {linear_acc + o.linear_acc, angular_acc + o.angular_acc}; }
};

/// What a step reports besides its command. Values are ordered by severity.
enum class StepStatus : std::uint8_t {
  kOk = 0,
  kSolverBudgetExhausted,  ///< MPC stopped at its evaluation budget; best iterate used
  kSolverTimeLimit,        ///< MPC stopped at its time bound (NLopt's clock); best iterate used
  kSolverFailed,           ///< MPC solver failed; the last good plan (shifted) was used
  kInvalidTimeStep,        ///< dt not finite or <= 0; integrators were not advanced
  kNonFiniteInput,         ///< NaN/Inf in the input: a safe braking command was issued
  kNotConfigured,          ///< configure() has not succeeded: zero command
};

inline const char* toString(StepStatus s) {
  switch (s) {
    case StepStatus::kOk: return "ok";
    case StepStatus::kSolverBudgetExhausted: return "solver_budget_exhausted";
    case StepStatus::kSolverTimeLimit: return "solver_time_limit";
    case StepStatus::kSolverFailed: return "solver_failed";
    case StepStatus::kInvalidTimeStep: return "invalid_time_step";
    case StepStatus::kNonFiniteInput: return "non_finite_input";
    case StepStatus::kNotConfigured: return "not_configured";
  }
  return "unknown";
}

inline StepStatus worse(StepStatus a, StepStatus b) { return a > b ? a : b; }

/// The point a law steers the DS centre of gravity to, with its motion (local frame), and
/// the attitude the DS must match (the TAUV's).
struct Reference {
  Vec3 position = Vec3::Zero();      ///< [m]
  Vec3 velocity = Vec3::Zero();      ///< [m/s]
  Vec3 acceleration = Vec3::Zero();  ///< [m/s^2]
  Quat orientation = Quat::Identity();
  Vec3 angular_velocity = Vec3::Zero();      ///< [rad/s]
  Vec3 angular_acceleration = Vec3::Zero();  ///< [rad/s^2]
};

/// Clamps the norm of v to max_norm (no-op for max_norm <= 0 is not allowed: callers validate).
inline Vec3 clampNorm(const Vec3& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Vec3(v * (max_norm / n)) : v;
}

}  // namespace mobidock::guidance
