// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file The odometry filter's state: the TAUV's pose and velocities in the local frame
/// (paper Sec. IV-C), as a 12-dimensional manifold [dp, dtheta, dv, dw] for the UKF, with the
/// orientation as a unit quaternion and its error in USQUE's chart (Crassidis & Markley 2003,
/// "Unscented filtering for spacecraft attitude estimation"): generalized Rodrigues
/// parameters with a = 1, f = 4, left perturbation q = dq(dtheta) q_hat in the local frame.
/// dtheta = 4 tan(angle/4) axis is the rotation vector plus angle^3/48 (and higher orders), and
/// both directions of the chart are rational: no trigonometry in a sigma-point step.

#include "mobidock/geo/pose.hpp"

#include <Eigen/Core>

#include <cmath>

namespace mobidock::estimation {

using geo::Quat;
using geo::Vec3;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

/// exp of a rotation vector v (angle |v|, axis v/|v|) as a unit quaternion. Half angles up to
/// 0.5 rad use the Taylor series of cos and sin(x)/x, four terms below 0.0316 rad (a
/// propagation step: dt |w| < 0.126 rad) and nine above, each truncated where the next term
/// is below 3e-17 relative, so the result matches std::sin/std::cos to rounding without
/// calling them (test `TauvState.ExpRotationMatchesAngleAxis`); larger angles call them.
inline Quat expRotation(const Vec3& v) {
  const double a2 = v.squaredNorm();
  const double x2 = 0.25 * a2;  // (half angle)^2
  double c, k;                   // cos(a/2), sin(a/2)/a
  if (x2 < 1e-3) {  // the usual step: four terms, the next below 3e-17 relative
    c = 1.0 + x2 * (-1.0 / 2 + x2 * (1.0 / 24 + x2 * (-1.0 / 720)));
    k = 0.5 * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040))));
  } else if (x2 < 0.25) {
    c = 1.0 + x2 * (-1.0 / 2 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320 + x2 * (-1.0 / 3628800 +
        x2 * (1.0 / 479001600 + x2 * (-1.0 / 87178291200.0 + x2 * (1.0 / 20922789888000.0))))))));
    k = 0.5 * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 + x2 * (-1.0 / 39916800 +
        x2 * (1.0 / 6227020800.0 + x2 * (-1.0 / 1307674368000.0))))))));
  } else {
    const double a = std::sqrt(a2);
    c = std::cos(0.5 * a);
    k = std::sin(0.5 * a) / a;
  }
  return Quat(c, k * v.x(), k * v.y(), k * v.z());
}

struct TauvState {
  static constexpr int kDim = 12;
  Vec3 p = Vec3::Zero();          ///< CG position, local [m]
  Quat q = Quat::Identity();      ///< q_local_from_tauv, unit (plusPair and propagate renormalise
                                  ///< by one Newton step, exact only for unit inputs; plus normalises)
  Vec3 v = Vec3::Zero();          ///< CG velocity, local [m/s]
  Vec3 w = Vec3::Zero();          ///< angular velocity, local [rad/s]

  static TauvState plus(const TauvState& x, const Vec12& d) {
    TauvState o;
    o.p = x.p + d.segment<3>(0);
    // Sigma points from the velocity and rate columns of the (lower-triangular) Cholesky
    // factor have an exactly zero attitude part: skip the rotation for them.
    const Vec3 dth = d.segment<3>(3);
    o.q = dth.isZero(0.0) ? x.q : (grpToQuat(dth) * x.q).normalized();
    o.v = x.v + d.segment<3>(6);
    o.w = x.w + d.segment<3>(9);
    return o;
  }
  /// a = x [+] d and b = x [+] (-d) in one go, for the symmetric sigma-point pairs: the two
  /// attitude perturbations are each other's inverse, (c, u) and (c, -u), so they share one
  /// chart evaluation and the terms of the quaternion product dq q = (c w - u.v, c v + w u + u x v).
  static void plusPair(const TauvState& x, const Vec12& d, TauvState& a, TauvState& b) {
    a.p = x.p + d.segment<3>(0);
    b.p = x.p - d.segment<3>(0);
    a.v = x.v + d.segment<3>(6);
    b.v = x.v - d.segment<3>(6);
    a.w = x.w + d.segment<3>(9);
    b.w = x.w - d.segment<3>(9);
    const Vec3 dth = d.segment<3>(3);
    if (dth.isZero(0.0)) {
      a.q = b.q = x.q;
      return;
    }
    const Quat dq = grpToQuat(dth);
    const Vec3 qv = x.q.vec(), u = dq.vec();
    const double s = dq.w() * x.q.w(), t = u.dot(qv);
    const Vec3 cv = dq.w() * qv, r = x.q.w() * u + u.cross(qv);
    // Both products are unit to rounding (unit factors): one Newton step renormalises them
    // exactly to rounding, in registers, without a square root or a division.
    const double wa = s - t, wb = s + t;
    const Vec3 va = cv + r, vb = cv - r;
    const double ka = 0.5 * (3.0 - (wa * wa + va.squaredNorm()));
    const double kb = 0.5 * (3.0 - (wb * wb + vb.squaredNorm()));
    a.q = Quat(ka * wa, ka * va.x(), ka * va.y(), ka * va.z());
    b.q = Quat(kb * wb, kb * vb.x(), kb * vb.y(), kb * vb.z());
  }
  static Vec12 minus(const TauvState& a, const TauvState& b) {
    Vec12 d;
    d.segment<3>(0) = a.p - b.p;
    d.segment<3>(3) = quatToGrp(a.q * b.q.conjugate());
    d.segment<3>(6) = a.v - b.v;
    d.segment<3>(9) = a.w - b.w;
    return d;
  }

  /// The attitude chart: GRP (a = 1, f = 4) <-> unit quaternion, the shorter way round (so
  /// |dtheta| <= 4 and the chart's singularity at 2 pi is never reached).
  static Quat grpToQuat(const Vec3& g) {
    const double n2 = g.squaredNorm();
    const double k = 1.0 / (16.0 + n2);
    const double s = 8.0 * k;
    return Quat((16.0 - n2) * k, s * g.x(), s * g.y(), s * g.z());
  }
  static Vec3 quatToGrp(const Quat& dq) {
    const double sign = dq.w() < 0.0 ? -1.0 : 1.0;
    return (4.0 * sign / (1.0 + sign * dq.w())) * dq.vec();
  }

  /// Process model: constant body-frame velocity and constant angular velocity, so the
  /// velocity turns with the vehicle (a constant turn is exact to second order).
  static TauvState propagate(const TauvState& x, double dt) {
    // The half-step rotation (c, e) = exp(dt w / 2), written out on 3-vectors rather than with
    // Quaternion products: those store scalars and reload them as packets, a forwarding stall
    // per product. R(c, e) u = u + 2 e x (c u + e x u) rotates u.
    const Quat half = expRotation(0.5 * dt * x.w);
    const double c = half.w();
    const Vec3 e = half.vec();
    const auto rotate = [&](const Vec3& u) -> Vec3 { return u + 2.0 * e.cross(c * u + e.cross(u)); };
    const Vec3 hv = rotate(x.v);
    // The full step (c^2 - e.e, 2 c e), applied on the left of q, then renormalised by one
    // Newton step (both factors are unit to rounding, so it is exact to rounding).
    const double fw = c * c - e.squaredNorm();
    const Vec3 fv = 2.0 * c * e;
    const Vec3 qv = x.q.vec();
    const double qw = x.q.w();
    double w = fw * qw - fv.dot(qv);
    Vec3 u = fw * qv + qw * fv + fv.cross(qv);
    const double renorm = 0.5 * (3.0 - (w * w + u.squaredNorm()));
    w *= renorm;
    u *= renorm;
    TauvState o;
    o.p = x.p + dt * hv;
    o.q = Quat(w, u.x(), u.y(), u.z());
    o.v = rotate(hv);
    o.w = x.w;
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
