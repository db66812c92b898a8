// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file The docking latch between the DS and the TAUV (issue 11 item 6; docs/protocol.md,
/// "The latch in the simulator"). Once closed it holds the DS at the relative pose it had
/// when it closed (the docked pose, within the docking criterion's tolerance), until opened.
///
/// Model: a stiff, damped spring-damper, not a rigid constraint. The simulator integrates its
/// own Fossen dynamics (body.hpp) and uses Bullet for collision detection only, so there is no
/// Bullet dynamics world whose btGeneric6DofConstraint could hold the pair; a penalty coupling
/// of the same kind as the hull contact (contact.hpp) fits the integrator and is evaluated
/// the same way, once per physics substep. In the TAUV's body axes, with d the displacement of
/// the DS's docking interface from its latched place on the TAUV and theta the rotation vector
/// of the DS's orientation error against its latched orientation:
///   F_ds = -(k d + c_i (v_a - v_b)_i),   tau_ds = -(k_r theta + c_r,i w_rel,i),
/// with -F_ds at the TAUV's point and -tau_ds on the TAUV. Per axis i the damping is
/// c_i = 2 zeta sqrt(k m_i), m_i the pair's effective mass at the interface on that axis
/// (reduced mass of the two bodies with their added mass and the lever arm of the interface
/// about each CG), likewise c_r,i from the reduced inertias. A static load F deflects the
/// latch by F / k (the unit test checks it); configure() refuses a stiffness whose natural
/// frequency the physics step cannot resolve (omega dt > kMaxOmegaDt), omega the coupled
/// pair's highest mode (coupledOmegaMax), not a per-axis estimate.

#include "mobidock/config/range.hpp"
#include "mobidock/control/rigid_body_model.hpp"
#include "mobidock/geo/pose.hpp"
#include "mobidock/sim/vehicle.hpp"
#include "mobidock/status.hpp"

namespace mobidock::sim {

struct LatchParams {
  static constexpr double kMaxOmegaDt = 0.5;  ///< natural frequency x physics step, at most
  /// The damping ratio's bounds. The latch's wrench is held through each body's RK4 step;
  /// for one axis that scheme's amplification matrix has determinant 1 - 2 zeta w h + (w h)^2/2
  /// and 1 + trace + det = 4 (1 - zeta w h), so it adds energy for zeta < w h / 4 (0.125 at
  /// w h = 0.5) and diverges for zeta w h >= 1 (zeta 2 at 0.5). The coupled pair's per-axis
  /// damping is not modal: measured at w h = 0.499 (latch test, free oscillation in vacuum,
  /// bounds relaxed) zeta 0.05 gains, 1.5 diverges, 0.1 to 1.45 decay. [0.3, 1.2] keeps a
  /// margin on both sides; the test checks both limits.
  static constexpr double kMinDampingRatio = 0.3;
  static constexpr double kMaxDampingRatio = 1.2;
  double stiffness_n_per_m = 2.0e4;           ///< [N/m] k, (0, 1e7]
  double damping_ratio = 1.0;                 ///< zeta of each translational axis, [0.3, 1.2]
  double angular_stiffness_nm_per_rad = 350.0;  ///< [N m/rad] k_r, (0, 1e6]
  double angular_damping_ratio = 1.0;           ///< zeta of each rotational axis, [0.3, 1.2]
  [[nodiscard]] Status validate() const;
};

/// What the latch did at one evaluation.
struct LatchReport {
  bool closed = false;
  double displacement_m = 0.0;  ///< |d|, the DS interface from its latched place
  double rotation_rad = 0.0;    ///< |theta|, the DS orientation from its latched one
  double force_n = 0.0;         ///< |F_ds|
  double torque_nm = 0.0;       ///< |tau_ds| (the pure couple, without the force's moment)
  Vec6 wrench_ds_body = Vec6::Zero();    ///< on the DS, its body frame
  Vec6 wrench_tauv_body = Vec6::Zero();  ///< on the TAUV, its body frame
};

/// [rad/s] The highest natural frequency of the latched pair, undamped: the generalized
/// eigenproblem K phi = omega^2 M phi of the two bodies' 12 degrees of freedom (mass matrices
/// with added mass, body frames; the interfaces in each body frame) coupled by the latch's
/// stiffness at the interfaces, body axes aligned. NaN if the solver fails. Not real-time safe.
double coupledOmegaMax(const LatchParams& p, const control::Mat6& ds_mass, const Vec3& ds_interface,
                       const control::Mat6& tauv_mass, const Vec3& tauv_interface);

class Latch {
 public:
  /// Set-up: the two rigid-body models (mass and added mass), the interface points in each
  /// body frame [m] and the physics step [s]. Error naming the field when k or k_r is too
  /// stiff for dt (omega dt > kMaxOmegaDt) or a parameter is out of range.
  [[nodiscard]] Status configure(const LatchParams& p, const control::RigidBodyModel& ds, const Vec3& ds_interface,
                                 const control::RigidBodyModel& tauv, const Vec3& tauv_interface, double physics_dt_s);

  /// Closes at these states: the DS's interface and orientation relative to the TAUV become
  /// the latched pose. Does nothing before a successful configure(). Real-time safe.
  void close(const geo::KinematicState& ds, const geo::KinematicState& tauv) noexcept;
  /// Opens: no wrench from now on. Real-time safe.
  void open() noexcept { closed_ = false; }
  bool closed() const noexcept { return closed_; }

  /// The latch's wrench at these states (zero when open). Real-time safe.
  LatchReport update(const geo::KinematicState& ds, const geo::KinematicState& tauv) const noexcept;

  /// [rad/s] the coupled pair's highest natural frequency (coupledOmegaMax), after configure().
  double omegaMax() const noexcept { return omega_max_; }
  const Vec3& damping() const noexcept { return c_; }          ///< c_i [N s/m], TAUV axes
  const Vec3& angularDamping() const noexcept { return c_r_; }  ///< c_r,i [N m s/rad], TAUV axes

 private:
  LatchParams p_;
  Vec3 ds_if_ = Vec3::Zero(), tauv_if_ = Vec3::Zero();
  Vec3 c_ = Vec3::Zero(), c_r_ = Vec3::Zero();
  double omega_max_ = 0.0;
  bool configured_ = false;
  bool closed_ = false;
  Vec3 p_latched_in_tauv_ = Vec3::Zero();  // the DS interface's latched place, TAUV frame
  Quat q_tauv_from_ds_ = Quat::Identity();
};

}  // namespace mobidock::sim
