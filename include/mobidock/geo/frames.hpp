// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file
/// The frame conventions of mobidock, written once. Everything else uses these.
///
/// - **Local frame** ("local"): an East-North-Up (ENU) tangent plane at a geodetic origin,
///   metres, z up (so depth is -z). See geo/geodetic.hpp for WGS-84 <-> local.
/// - **Body frames** ("ds", "tauv"): x forward, y left, z up (FLU), as in ROS REP-103.
///   Origins at the centre of gravity.
/// - **Orientation**: unit quaternion q_local_from_body; yaw is measured counter-clockwise
///   from East about +z (ENU yaw, REP-103), not compass heading.
/// - **Velocities**: linear velocity is expressed in the local frame unless a name says
///   `_in_body`; angular velocity likewise.
/// - Hydrodynamic literature (Fossen, Prestero) uses NED / forward-right-down; convert at the
///   boundary with kNedFromEnu / kFrdFromFlu below.
/// - Names carry the frame where it matters: p_ds_in_local, T_local_from_tauv, v_rel_in_local.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace mobidock::geo {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;
using Mat3 = Eigen::Matrix3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.81;  ///< [m/s^2]

inline double degToRad(double deg) { return deg * kPi / 180.0; }
inline double radToDeg(double rad) { return rad * 180.0 / kPi; }

/// Wraps an angle into [-pi, pi).
inline double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a - kPi;
}

/// Maps a vector between ENU and NED (a self-inverse axis swap).
inline Vec3 nedFromEnu(const Vec3& v) { return Vec3(v.y(), v.x(), -v.z()); }
/// Maps a body vector between FLU (REP-103) and FRD (Fossen/SNAME); self-inverse.
inline Vec3 frdFromFlu(const Vec3& v) { return Vec3(v.x(), -v.y(), -v.z()); }

/// Quaternion from roll, pitch, yaw [rad], intrinsic z-y'-x'' (yaw first), in the frames above.
inline Quat quatFromRpy(double roll, double pitch, double yaw) {
  return Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
              Eigen::AngleAxisd(roll, Vec3::UnitX()));
}

/// Roll, pitch, yaw [rad] of a rotation (inverse of quatFromRpy away from pitch = +-90 deg).
inline Vec3 rpyFromQuat(const Quat& q) {
  const Mat3 R = q.normalized().toRotationMatrix();
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return Vec3(roll, pitch, yaw);
}

/// Skew-symmetric matrix S(v) with S(v) w = v x w.
inline Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

/// Rotation vector (axis * angle, angle in [0, pi]) of the rotation taking `from` to `to`,
/// expressed in the frame both are expressed in: to = exp(result) * from.
inline Vec3 rotationError(const Quat& from, const Quat& to) {
  Quat dq = to * from.conjugate();
  if (dq.w() < 0.0) dq.coeffs() = -dq.coeffs();  // shortest way round
  const double sin_half = dq.vec().norm();
  if (sin_half < 1e-12) return 2.0 * dq.vec();
  const double angle = 2.0 * std::atan2(sin_half, dq.w());
  return dq.vec() * (angle / sin_half);
}

/// True if every coefficient is finite.
template <typename Derived>
bool allFinite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

}  // namespace mobidock::geo
