// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file Contact between the two hulls through Bullet's collision detection
/// (btCollisionWorld, GJK/EPA narrow phase), double precision. The dynamics stay ours
/// (body.hpp): Bullet reports penetration points, we turn them into a spring-damper
/// contact wrench on both bodies and report the approach speed of a hit.

#include "mobidock/geo/pose.hpp"
#include "mobidock/sim/vehicle.hpp"

#include <memory>

namespace mobidock::sim {

struct ContactParams {
  double stiffness_n_per_m = 2.0e4;  ///< penalty spring
  double damping_ratio = 0.5;        ///< of the penalty spring on the lighter body
};

struct ContactReport {
  bool in_contact = false;
  int points = 0;
  double max_depth_m = 0.0;
  double normal_speed_mps = 0.0;  ///< largest approach speed along a contact normal (>= 0)
  Vec6 wrench_a_body = Vec6::Zero();  ///< on body A, A's body frame
  Vec6 wrench_b_body = Vec6::Zero();  ///< on body B, B's body frame
};

class ContactWorld {
 public:
  ContactWorld(const VehicleDescription& a, const VehicleDescription& b, const ContactParams& p = {});
  ~ContactWorld();
  ContactWorld(const ContactWorld&) = delete;
  ContactWorld& operator=(const ContactWorld&) = delete;

  /// Runs collision detection at the given states (CG poses and local-frame twists).
  ContactReport update(const geo::KinematicState& a, const geo::KinematicState& b) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mobidock::sim
