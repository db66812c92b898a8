// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file Fossen's 6-DOF model of a marine craft, written in the frames of geo/frames.hpp
/// (body FLU with origin at the centre of gravity, local ENU), shared by the simulator
/// (truth dynamics) and the DS controller (model-based inverse dynamics):
///
///   (M_RB + M_A) nu_dot = tau - C_RB(nu) nu - C_A(nu_r) nu_r - D(nu_r) nu_r - g(q) + M_A nu_c_dot
///
/// with nu = [v; w] in body, nu_r = nu - nu_c the velocity relative to the water.
/// - M_RB = diag(m I3, I_g) (origin at CG).
/// - C from any M by Fossen 2021 Thm 3.2 (C_RB at nu, C_A at nu_r).
/// - D(nu_r) = D_lin + diag(|nu_r|) D_quad (diagonal).
/// - g(q) = -[f_g + f_b; r_b x f_b] with f_g = R^T [0,0,-W], f_b = R^T [0,0,B] (z up).
/// Coefficients from NED/FRD sources keep their values for the diagonal and for the
/// (v,r), (w,q) couplings (both axes flip sign); see docs/vehicles.md.

#include "mobidock/geo/frames.hpp"
#include "mobidock/status.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <string>

namespace mobidock::control {

using geo::Mat3;
using geo::Quat;
using geo::Vec3;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

struct RigidBodyParams {
  double mass_kg = 1.0;
  Vec3 inertia_diag = Vec3::Ones();     ///< principal inertia at the CG [kg m^2]
  Vec3 cob_in_body = Vec3::Zero();      ///< centre of buoyancy relative to the CG [m]
  double weight_n = 9.81;               ///< W = m g [N]
  double buoyancy_n = 9.81;             ///< B = rho g V [N]
  Mat6 added_mass = Mat6::Zero();       ///< M_A (symmetric, positive semi-definite)
  Vec6 linear_damping = Vec6::Zero();   ///< diagonal of D_lin (>= 0)
  Vec6 quadratic_damping = Vec6::Zero();///< diagonal of D_quad (>= 0)

  Status validate(const std::string& name) const;
};

/// Evaluates the model's terms. Construction allocates nothing; every member is real-time safe.
class RigidBodyModel {
 public:
  RigidBodyModel() = default;
  explicit RigidBodyModel(const RigidBodyParams& p);

  const RigidBodyParams& params() const { return p_; }
  const Mat6& massMatrix() const { return M_; }  ///< M_RB + M_A
  const Mat6& rigidBodyMass() const { return M_rb_; }

  /// C(nu) nu for a generalized mass matrix M (Fossen 2021 Thm 3.2).
  static Vec6 coriolisTimesVelocity(const Mat6& M, const Vec6& nu) noexcept {
    const Vec3 v = nu.head<3>(), w = nu.tail<3>();
    const Vec3 a = M.topLeftCorner<3, 3>() * v + M.topRightCorner<3, 3>() * w;
    const Vec3 b = M.bottomLeftCorner<3, 3>() * v + M.bottomRightCorner<3, 3>() * w;
    Vec6 out;
    out.head<3>() = -a.cross(w);  // C11 = 0, C12 = -S(a): -S(a) w = -a x w
    out.tail<3>() = -a.cross(v) - b.cross(w);
    return out;
  }

  Vec6 damping(const Vec6& nu_r) const noexcept {
    return (p_.linear_damping.array() + p_.quadratic_damping.array() * nu_r.array().abs()).matrix().cwiseProduct(nu_r);
  }

  /// g(q): restoring generalized force on the left-hand side of the equation.
  Vec6 restoring(const Quat& q_local_from_body) const noexcept {
    const Mat3 Rt = q_local_from_body.toRotationMatrix().transpose();
    const Vec3 f_g = Rt * Vec3(0, 0, -p_.weight_n);
    const Vec3 f_b = Rt * Vec3(0, 0, p_.buoyancy_n);
    Vec6 g;
    g.head<3>() = -(f_g + f_b);
    g.tail<3>() = -p_.cob_in_body.cross(f_b);
    return g;
  }

  /// Everything but the inertia: C_RB(nu) nu + C_A(nu_r) nu_r + D(nu_r) nu_r + g(q).
  Vec6 bias(const Vec6& nu, const Vec6& nu_r, const Quat& q) const noexcept {
    return coriolisTimesVelocity(M_rb_, nu) + coriolisTimesVelocity(p_.added_mass, nu_r) + damping(nu_r) + restoring(q);
  }

  /// nu_dot = M^-1 (tau - bias + M_A nu_c_dot). Uses the factorization made at construction.
  Vec6 acceleration(const Vec6& tau, const Vec6& nu, const Vec6& nu_r, const Quat& q, const Vec6& nu_c_dot) const noexcept {
    return ldlt_.solve(tau - bias(nu, nu_r, q) + p_.added_mass * nu_c_dot);
  }

 private:
  RigidBodyParams p_;
  Mat6 M_rb_ = Mat6::Identity();
  Mat6 M_ = Mat6::Identity();
  Eigen::LDLT<Mat6> ldlt_;
};

}  // namespace mobidock::control
