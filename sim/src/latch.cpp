// SPDX-License-Identifier: Apache-2.0
#include "mobidock/sim/latch.hpp"

#include "mobidock/geo/frames.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace mobidock::sim {

namespace {

// 1 / m_eff of a force along body axis i at point r (body frame) of a body with mass matrix M:
// the translational diagonal plus the rotation the lever arm drives (diagonal inertias).
double inverseMassAt(const control::Mat6& M, const Vec3& r, int i) {
  const Vec3 arm = r.cross(Vec3::Unit(i));
  double inv = 1.0 / M(i, i);
  for (int j = 0; j < 3; ++j) inv += arm(j) * arm(j) / M(3 + j, 3 + j);
  return inv;
}

}  // namespace

double coupledOmegaMax(const LatchParams& p, const control::Mat6& ds_mass, const Vec3& ds_interface,
                       const control::Mat6& tauv_mass, const Vec3& tauv_interface) {
  // The pair as one linear 12-DOF system about the docked pose (body axes aligned; the docked
  // pose is within the docking tolerance of that): generalized coordinates q = [x_ds, theta_ds,
  // x_tauv, theta_tauv], small. The latch's relative displacement at the interfaces is J q,
  //   d = dx_ds - [r_a]x dtheta_ds - dx_tauv + [r_b]x dtheta_tauv,   theta = dtheta_ds - dtheta_tauv,
  // and its stiffness K = J^T diag(k I, k_r I) J. The modes solve K phi = omega^2 M phi with
  // M = diag(M_ds, M_tauv) (rigid body plus added mass). A per-axis estimate misses the modes
  // the lever arms couple (the TAUV's roll with sway through its interface's height).
  Eigen::Matrix<double, 6, 12> J = Eigen::Matrix<double, 6, 12>::Zero();
  J.block<3, 3>(0, 0) = geo::Mat3::Identity();
  J.block<3, 3>(0, 3) = -geo::skew(ds_interface);
  J.block<3, 3>(0, 6) = -geo::Mat3::Identity();
  J.block<3, 3>(0, 9) = geo::skew(tauv_interface);
  J.block<3, 3>(3, 3) = geo::Mat3::Identity();
  J.block<3, 3>(3, 9) = -geo::Mat3::Identity();
  Vec6 kl;
  kl << Vec3::Constant(p.stiffness_n_per_m), Vec3::Constant(p.angular_stiffness_nm_per_rad);
  const Eigen::Matrix<double, 12, 12> K = J.transpose() * kl.asDiagonal() * J;
  Eigen::Matrix<double, 12, 12> M = Eigen::Matrix<double, 12, 12>::Zero();
  M.topLeftCorner<6, 6>() = 0.5 * (ds_mass + ds_mass.transpose());
  M.bottomRightCorner<6, 6>() = 0.5 * (tauv_mass + tauv_mass.transpose());
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> es(K, M, Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

Status LatchParams::validate() const {
  using config::Range;
  return config::requireRanges({{"stiffness_n_per_m", stiffness_n_per_m, Range::aboveLow(0.0, 1e7, "N/m")},
                                {"damping_ratio", damping_ratio, Range::closed(kMinDampingRatio, kMaxDampingRatio, "")},
                                {"angular_stiffness_nm_per_rad", angular_stiffness_nm_per_rad,
                                 Range::aboveLow(0.0, 1e6, "N m/rad")},
                                {"angular_damping_ratio", angular_damping_ratio,
                                 Range::closed(kMinDampingRatio, kMaxDampingRatio, "")}},
                               "latch.");
}

Status Latch::configure(const LatchParams& p, const control::RigidBodyModel& ds, const Vec3& ds_interface,
                        const control::RigidBodyModel& tauv, const Vec3& tauv_interface, double physics_dt_s) {
  closed_ = false;
  configured_ = false;
  if (Status s = p.validate(); !s) return s;
  if (!ds_interface.allFinite() || !tauv_interface.allFinite())
    return Status::invalid("latch: the docking interfaces must be finite");
  if (!(physics_dt_s > 0.0) || !std::isfinite(physics_dt_s))
    return Status::invalid("latch: physics_dt_s must be finite and > 0");
  const control::Mat6& Md = ds.massMatrix();
  const control::Mat6& Mt = tauv.massMatrix();
  for (int i = 0; i < 3; ++i) {
    // The pair's effective mass at the interface: the two bodies in series.
    const double m = 1.0 / (inverseMassAt(Md, ds_interface, i) + inverseMassAt(Mt, tauv_interface, i));
    const double I = 1.0 / (1.0 / Md(3 + i, 3 + i) + 1.0 / Mt(3 + i, 3 + i));
    c_(i) = 2.0 * p.damping_ratio * std::sqrt(p.stiffness_n_per_m * m);
    c_r_(i) = 2.0 * p.angular_damping_ratio * std::sqrt(p.angular_stiffness_nm_per_rad * I);
  }
  // The step must resolve the coupled pair's highest mode, not only each axis's.
  const double omega = coupledOmegaMax(p, Md, ds_interface, Mt, tauv_interface);
  if (!(omega * physics_dt_s <= LatchParams::kMaxOmegaDt))
    return Status::invalid("latch.stiffness_n_per_m / latch.angular_stiffness_nm_per_rad: the pair's highest mode " +
                           std::to_string(omega) + " rad/s x physics_dt_s " + std::to_string(physics_dt_s) +
                           " s exceeds " + std::to_string(LatchParams::kMaxOmegaDt) +
                           "; soften the latch or shorten the step");
  omega_max_ = omega;
  p_ = p;
  ds_if_ = ds_interface;
  tauv_if_ = tauv_interface;
  configured_ = true;
  return Status::ok();
}

void Latch::close(const geo::KinematicState& ds, const geo::KinematicState& tauv) noexcept {
  if (!configured_) return;
  const Quat& qt = tauv.pose.orientation;
  const Vec3 a = ds.pose.position + ds.pose.orientation * ds_if_;
  p_latched_in_tauv_ = qt.conjugate() * (a - tauv.pose.position);
  q_tauv_from_ds_ = (qt.conjugate() * ds.pose.orientation).normalized();
  closed_ = true;
}

LatchReport Latch::update(const geo::KinematicState& ds, const geo::KinematicState& tauv) const noexcept {
  LatchReport r;
  r.closed = closed_;
  if (!closed_) return r;
  const Quat& qd = ds.pose.orientation;
  const Quat& qt = tauv.pose.orientation;
  const Vec3 ra = qd * ds_if_;                 // DS CG -> its interface, local
  const Vec3 rb = qt * p_latched_in_tauv_;     // TAUV CG -> the latched place, local
  const Vec3 a = ds.pose.position + ra, b = tauv.pose.position + rb;
  const Vec3 va = ds.twist.linear + ds.twist.angular.cross(ra);
  const Vec3 vb = tauv.twist.linear + tauv.twist.angular.cross(rb);
  // In the TAUV's axes, where the per-axis damping is defined.
  const Vec3 d_t = qt.conjugate() * (a - b);
  const Vec3 v_t = qt.conjugate() * (va - vb);
  const Vec3 f_t = -(p_.stiffness_n_per_m * d_t + c_.cwiseProduct(v_t));
  // Orientation error of the DS against its latched orientation, as a rotation vector in the
  // TAUV's axes (the shorter way round).
  Quat qe = (qt * q_tauv_from_ds_).conjugate() * qd;  // DS body from its latched orientation
  if (qe.w() < 0.0) qe.coeffs() = -qe.coeffs();
  const Eigen::AngleAxisd aa(qe);
  const Vec3 theta_t = q_tauv_from_ds_ * (aa.angle() * aa.axis());
  const Vec3 w_t = qt.conjugate() * (ds.twist.angular - tauv.twist.angular);
  const Vec3 tau_t = -(p_.angular_stiffness_nm_per_rad * theta_t + c_r_.cwiseProduct(w_t));
  const Vec3 F = qt * f_t, tau = qt * tau_t;  // on the DS, local
  const Vec3 m_ds = ra.cross(F) + tau;
  const Vec3 m_tauv = rb.cross(-F) - tau;
  r.displacement_m = d_t.norm();
  r.rotation_rad = theta_t.norm();
  r.force_n = F.norm();
  r.torque_nm = tau.norm();
  r.wrench_ds_body << qd.conjugate() * F, qd.conjugate() * m_ds;
  r.wrench_tauv_body << qt.conjugate() * (-F), qt.conjugate() * m_tauv;
  return r;
}

}  // namespace mobidock::sim
