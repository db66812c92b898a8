// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file Thruster allocation for an over-actuated vehicle: body wrench -> N thrusts.
///
/// tau = B f with column i of B = [d_i; r_i x d_i] (d_i unit thrust axis, r_i position, both
/// in the body frame). Weighted pseudo-inverse with redistribution:
///   1. f = W B^T (B W B^T)^-1 tau_rem over the free thrusters (W = diag of free flags),
///   2. thrusters beyond their limits are fixed at the limit, their wrench is taken off
///      tau_rem, and step 1 repeats with the rest (at most N rounds).
/// A reachable wrench is reproduced exactly; an unreachable one degrades by keeping every
/// thrust within its limits and spending the remaining authority on the residual (least
/// squares). Fixed sizes: allocation-free and real-time safe.

#include "mobidock/geo/frames.hpp"
#include "mobidock/status.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace mobidock::control {

template <int N>
class ThrusterAllocator {
 public:
  using Wrench = Eigen::Matrix<double, 6, 1>;
  using Thrusts = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, 6, N>;

  struct Thruster {
    geo::Vec3 position = geo::Vec3::Zero();  ///< [m] body frame, from the CG
    geo::Vec3 axis = geo::Vec3::UnitX();     ///< unit thrust direction, body frame
    double min_thrust_n = -1.0;              ///< [N] (negative: reverse)
    double max_thrust_n = 1.0;               ///< [N]
  };

  Status configure(const std::array<Thruster, N>& thrusters) {
    for (int i = 0; i < N; ++i) {
      const Thruster& t = thrusters[i];
      if (!t.position.allFinite() || !t.axis.allFinite() || std::abs(t.axis.norm() - 1.0) > 1e-6)
        return Status::invalid("thruster " + std::to_string(i) + ": axis must be a finite unit vector");
      if (!(t.min_thrust_n < t.max_thrust_n && t.min_thrust_n <= 0.0 && t.max_thrust_n >= 0.0))
        return Status::invalid("thruster " + std::to_string(i) + ": needs min_thrust <= 0 <= max_thrust, min < max");
      B_.col(i).template head<3>() = t.axis;
      B_.col(i).template tail<3>() = t.position.cross(t.axis);
      lo_(i) = t.min_thrust_n;
      hi_(i) = t.max_thrust_n;
    }
    // Rank 6 <=> B B^T positive definite; its eigenvalues are the squared singular values.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(B_ * B_.transpose());
    if (eig.eigenvalues().minCoeff() < 1e-12 * eig.eigenvalues().maxCoeff())
      return Status::invalid("thruster layout does not span all six degrees of freedom");
    configured_ = true;
    return Status::ok();
  }

  /// Thrusts for wrench `tau` (body frame [N, N m]); `achieved` (optional) gets B f.
  /// Non-finite input gives zero thrust. Real-time safe.
  Thrusts allocate(const Wrench& tau, Wrench* achieved = nullptr) const noexcept {
    Thrusts f = Thrusts::Zero();
    if (!configured_ || !tau.allFinite()) {
      if (achieved) achieved->setZero();
      return f;
    }
    Eigen::Matrix<double, N, 1> free = Eigen::Matrix<double, N, 1>::Ones();
    Thrusts fixed = Thrusts::Zero();
    for (int round = 0; round < N; ++round) {
      const Wrench rem = tau - B_ * fixed;
      const Matrix Bw = B_ * free.asDiagonal();
      Eigen::Matrix<double, 6, 6> A = Bw * B_.transpose();
      A.diagonal().array() += 1e-9 * (1.0 + A.diagonal().maxCoeff());  // keeps it definite when few are free
      const Thrusts f_free = free.asDiagonal() * (B_.transpose() * A.ldlt().solve(rem));
      f = fixed + f_free;
      bool any = false;
      for (int i = 0; i < N; ++i) {
        if (free(i) > 0.0 && (f(i) > hi_(i) || f(i) < lo_(i))) {
          fixed(i) = std::clamp(f(i), lo_(i), hi_(i));
          free(i) = 0.0;
          any = true;
        }
      }
      if (!any) break;
      f = fixed + f_free.cwiseProduct(free);  // in case this was the last round
    }
    f = f.cwiseMax(lo_).cwiseMin(hi_);
    if (achieved) *achieved = B_ * f;
    return f;
  }

  const Matrix& matrix() const { return B_; }
  const Thrusts& minThrust() const { return lo_; }
  const Thrusts& maxThrust() const { return hi_; }

 private:
  Matrix B_ = Matrix::Zero();
  Thrusts lo_ = Thrusts::Zero(), hi_ = Thrusts::Zero();
  bool configured_ = false;
};

}  // namespace mobidock::control
