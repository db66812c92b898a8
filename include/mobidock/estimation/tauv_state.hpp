// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file The odometry filter's state: the TAUV's pose and velocities in the local frame
/// (paper Sec. IV-C), as a 12-dimensional manifold [dp, dtheta, dv, dw] for the UKF, with the
/// orientation as a unit quaternion and its error as a rotation vector (left perturbation:
/// q = exp(dtheta) q_hat, in the local frame).

#include "mobidock/geo/pose.hpp"

#include <Eigen/Core>

namespace mobidock::estimation {

using geo::Quat;
using geo::Vec3;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

inline Quat expRotation(const Vec3& v) {
  const double a = v.norm();
  if (a < 1e-12) return Quat(1.0, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z()).normalized();
  return Quat(Eigen::AngleAxisd(a, v / a));
}

struct TauvState {
  static constexpr int kDim = 12;
  Vec3 p = Vec3::Zero();          ///< CG position, local [m]
  Quat q = Quat::Identity();      ///< q_local_from_tauv
  Vec3 v = Vec3::Zero();          ///< CG velocity, local [m/s]
  Vec3 w = Vec3::Zero();          ///< angular velocity, local [rad/s]

  static TauvState plus(const TauvState& x, const Vec12& d) {
    TauvState o;
    o.p = x.p + d.segment<3>(0);
    // Sigma points from the velocity and rate columns of the (lower-triangular) Cholesky
    // factor have an exactly zero attitude part: skip the rotation for them.
    const Vec3 dth = d.segment<3>(3);
    o.q = dth.isZero(0.0) ? x.q : (expRotation(dth) * x.q).normalized();
    o.v = x.v + d.segment<3>(6);
    o.w = x.w + d.segment<3>(9);
    return o;
  }
  static Vec12 minus(const TauvState& a, const TauvState& b) {
    Vec12 d;
    d.segment<3>(0) = a.p - b.p;
    d.segment<3>(3) = geo::rotationError(b.q, a.q);
    d.segment<3>(6) = a.v - b.v;
    d.segment<3>(9) = a.w - b.w;
    return d;
  }

  /// Process model: constant body-frame velocity and constant angular velocity, so the
  /// velocity turns with the vehicle (a constant turn is exact to second order).
  static TauvState propagate(const TauvState& x, double dt) {
    TauvState o = x;
    const Quat half = expRotation(0.5 * dt * x.w);
    const Quat full = half * half;
    o.p = x.p + dt * (half * x.v);
    o.v = full * x.v;
    o.q = (full * x.q).normalized();
    return o;
  }

  bool isFinite() const { return p.allFinite() && q.coeffs().allFinite() && v.allFinite() && w.allFinite(); }
};

/// Discrete process noise for white linear (sigma_a [m/s^2/sqrt(Hz)]) and angular
/// (sigma_alpha [rad/s^2/sqrt(Hz)]) acceleration over dt: the exact integrated-white-noise
/// blocks [dt^3/3, dt^2/2; dt^2/2, dt] for (p, v) and (theta, w).
inline Mat12 processNoise(double sigma_a, double sigma_alpha, double dt) {
  Mat12 Q = Mat12::Zero();
  const double a2 = sigma_a * sigma_a, b2 = sigma_alpha * sigma_alpha;
  const double t3 = dt * dt * dt / 3.0, t2 = 0.5 * dt * dt;
  for (int i = 0; i < 3; ++i) {
    Q(i, i) = a2 * t3;
    Q(i, 6 + i) = Q(6 + i, i) = a2 * t2;
    Q(6 + i, 6 + i) = a2 * dt;
    Q(3 + i, 3 + i) = b2 * t3;
    Q(3 + i, 9 + i) = Q(9 + i, 3 + i) = b2 * t2;
    Q(9 + i, 9 + i) = b2 * dt;
  }
  return Q;
}

}  // namespace mobidock::estimation
