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
///
/// Any finite wrench gives finite thrusts within limits. Unscaled, a wrench near 1e300
/// overflows inside the solve and gave eight NaN thrusts (a DS velocity of 1e150 m/s makes
/// one through the quadratic damping). A wrench whose largest component exceeds
/// S = kScaleLimit x the largest reachable component is therefore solved on its direction
/// at magnitude S: what a wrench 1000 times beyond reach gets, it gets at any larger
/// magnitude. The map is continuous at S (factor 1 there). This is a choice, not a limit:
/// the redistribution is not scale-invariant in saturation (more thrusters saturate in the
/// first round as |tau| grows, and the 1e-9 regularisation of the solve leaks roundoff in
/// proportion to |tau|); the unscaled answers at 1e3 and 3e3 x reach differ by up to half
/// the reach in some directions. What stays true at every magnitude, and is tested: finite,
/// within limits, a positive component along the requested wrench, and the hand-computed
/// saturated heave and yaw of the DS layout. The caller learns from the status:
/// kSaturated means the thrusters could not give the wrench asked for.
///
/// Limits: each thruster's own [min_thrust_n, max_thrust_n], asymmetric where its curve is
/// (a T200-class thruster gives about 0.79 of its forward thrust in reverse).
///
/// Failed thrusters (setFailed): a failed thruster's column leaves the solve (its weight is 0
/// in W from the first round) and its thrust is exactly zero, so the wrench is redistributed
/// over the others; the same bounded rounds, no allocation. A wrench the remaining thrusters
/// cannot give is reported as kSaturated, as any unreachable one (spansAllDofs() says whether
/// they still span all six degrees of freedom).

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

/// What ThrusterAllocator::allocate did; the thrusts are finite and within limits in every case.
enum class AllocationStatus {
  kOk,                ///< the wrench is reproduced (to 1e-6 relative; the solve is regularised)
  kSaturated,         ///< unreachable: thrusts at limits, the residual spent by least squares
  kNonFiniteInput,    ///< NaN or inf in the wrench: zero thrust
  kNotConfigured,     ///< configure() has not succeeded: zero thrust
  kNumericalFailure,  ///< the solve gave a non-finite result: zero thrust
};

inline const char* toString(AllocationStatus s) {
  switch (s) {
    case AllocationStatus::kOk: return "ok";
    case AllocationStatus::kSaturated: return "saturated";
    case AllocationStatus::kNonFiniteInput: return "non_finite_input";
    case AllocationStatus::kNotConfigured: return "not_configured";
    case AllocationStatus::kNumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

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

  /// A wrench whose largest component exceeds this many times the largest reachable
  /// component is solved on its direction at that magnitude (see the file comment).
  static constexpr double kScaleLimit = 1e3;

  Status configure(const std::array<Thruster, N>& thrusters) {
    configured_ = false;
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
    // Largest reachable |tau_j| is at most sum_i |B_ji| max(|lo_i|, |hi_i|) (triangle inequality).
    const Thrusts fmax = lo_.cwiseAbs().cwiseMax(hi_.cwiseAbs());
    const double reach = (B_.cwiseAbs() * fmax).maxCoeff();
    if (!(reach > 0.0 && std::isfinite(reach))) return Status::invalid("thruster limits must be finite");
    scale_limit_ = kScaleLimit * reach;
    working_.setOnes();
    full_rank_ = true;
    configured_ = true;
    return Status::ok();
  }

  /// Marks thruster i failed (true) or working (false); configure() marks all working. False
  /// (and no change) for an index outside [0, N). Real-time safe: a fault detector may call
  /// it between steps.
  [[nodiscard]] bool setFailed(int i, bool failed) noexcept {
    if (i < 0 || i >= N) return false;
    working_(i) = failed ? 0.0 : 1.0;
    // Rank of the working columns: B W B^T positive definite (fixed size, no allocation).
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(
        Eigen::Matrix<double, 6, 6>(B_ * working_.asDiagonal() * B_.transpose()), Eigen::EigenvaluesOnly);
    const double top = eig.eigenvalues().maxCoeff();
    full_rank_ = top > 0.0 && eig.eigenvalues().minCoeff() >= 1e-12 * top;
    return true;
  }
  bool failed(int i) const noexcept { return i >= 0 && i < N && working_(i) == 0.0; }
  int failedCount() const noexcept { return N - static_cast<int>(working_.sum()); }
  /// Whether the working thrusters still span all six degrees of freedom (then every wrench
  /// small enough is reachable; otherwise only those in their span).
  bool spansAllDofs() const noexcept { return full_rank_; }

  /// Thrusts for wrench `tau` (body frame [N, N m]); `achieved` (optional) gets B f and
  /// `status` (optional) what happened. The thrusts are finite and within limits for every
  /// input; non-finite input gives zero thrust. Real-time safe.
  Thrusts allocate(const Wrench& tau, Wrench* achieved = nullptr, AllocationStatus* status = nullptr) const noexcept {
    Thrusts f = Thrusts::Zero();
    auto done = [&](AllocationStatus s) {
      if (s != AllocationStatus::kOk && s != AllocationStatus::kSaturated) f.setZero();
      if (achieved) *achieved = B_ * f;
      if (status) *status = s;
      return f;
    };
    if (!configured_) return done(AllocationStatus::kNotConfigured);
    if (!tau.allFinite()) return done(AllocationStatus::kNonFiniteInput);
    // Infinity norm: tau.norm() itself overflows for components past 1e154.
    const double peak = tau.cwiseAbs().maxCoeff();
    const bool scaled = peak > scale_limit_;
    const Wrench tau_s = scaled ? Wrench(tau * (scale_limit_ / peak)) : tau;
    Eigen::Matrix<double, N, 1> free = working_;  // a failed thruster is fixed at zero from the start
    Thrusts fixed = Thrusts::Zero();
    for (int round = 0; round < N; ++round) {
      const Wrench rem = tau_s - B_ * fixed;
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
    if (!f.allFinite()) return done(AllocationStatus::kNumericalFailure);
    f = f.cwiseMax(lo_).cwiseMin(hi_);
    for (int i = 0; i < N; ++i) {
      if (working_(i) == 0.0) f(i) = 0.0;  // exactly zero
    }
    const double residual = (B_ * f - tau_s).cwiseAbs().maxCoeff();
    return done(scaled || residual > 1e-6 * (1.0 + peak) ? AllocationStatus::kSaturated : AllocationStatus::kOk);
  }

  const Matrix& matrix() const { return B_; }
  const Thrusts& minThrust() const { return lo_; }
  const Thrusts& maxThrust() const { return hi_; }

 private:
  Matrix B_ = Matrix::Zero();
  Thrusts lo_ = Thrusts::Zero(), hi_ = Thrusts::Zero();
  double scale_limit_ = 0.0;  ///< [N or N m] kScaleLimit x the largest reachable component
  Thrusts working_ = Thrusts::Ones();  ///< 1 working, 0 failed
  bool full_rank_ = true;              ///< the working columns span all six DOF
  bool configured_ = false;
};

}  // namespace mobidock::control
