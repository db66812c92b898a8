// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file SE(3) pose and twist types on Eigen (frames: see geo/frames.hpp).

#include "mobidock/geo/frames.hpp"

namespace mobidock::geo {

/// Rigid transform T_parent_from_child: maps points in the child frame into the parent frame.
struct Pose {
  Vec3 position = Vec3::Zero();             ///< origin of child in parent [m]
  Quat orientation = Quat::Identity();      ///< q_parent_from_child (unit)

  static Pose identity() { return Pose(); }

  Vec3 transformPoint(const Vec3& p_in_child) const { return position + orientation * p_in_child; }
  Vec3 rotateVector(const Vec3& v_in_child) const { return orientation * v_in_child; }

  Pose inverse() const {
    Pose inv;
    inv.orientation = orientation.conjugate();
    inv.position = -(inv.orientation * position);
    return inv;
  }

  /// Composition: (T_a_from_b * T_b_from_c) = T_a_from_c.
  Pose operator*(const Pose& rhs) const {
    Pose out;
    out.position = position + orientation * rhs.position;
    out.orientation = (orientation * rhs.orientation).normalized();
    return out;
  }

  bool isFinite() const { return position.allFinite() && orientation.coeffs().allFinite(); }
};

/// Linear and angular velocity, both expressed in the same frame (named by the holder).
struct Twist {
  Vec3 linear = Vec3::Zero();   ///< [m/s]
  Vec3 angular = Vec3::Zero();  ///< [rad/s]

  bool isFinite() const { return linear.allFinite() && angular.allFinite(); }
};

/// Pose, twist and acceleration of a rigid body, everything in the local frame.
struct KinematicState {
  Pose pose;                           ///< T_local_from_body
  Twist twist;                         ///< velocities in local
  Vec3 linear_acc = Vec3::Zero();      ///< [m/s^2] in local
  Vec3 angular_acc = Vec3::Zero();     ///< [rad/s^2] in local

  bool isFinite() const {
    return pose.isFinite() && twist.isFinite() && linear_acc.allFinite() && angular_acc.allFinite();
  }

  /// Velocity [m/s, local] of a point fixed in the body, given in body coordinates.
  Vec3 pointVelocity(const Vec3& p_in_body) const {
    return twist.linear + twist.angular.cross(pose.orientation * p_in_body);
  }
  /// Acceleration [m/s^2, local] of a point fixed in the body, given in body coordinates.
  Vec3 pointAcceleration(const Vec3& p_in_body) const {
    const Vec3 r = pose.orientation * p_in_body;
    return linear_acc + angular_acc.cross(r) + twist.angular.cross(twist.angular.cross(r));
  }
};

}  // namespace mobidock::geo
