// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file WGS-84 geodetic <-> local ENU tangent plane, through GeographicLib::LocalCartesian.

#include "mobidock/geo/frames.hpp"
#include "mobidock/status.hpp"

#include <memory>

namespace mobidock::geo {

/// A geodetic position on the WGS-84 ellipsoid.
struct GeodeticPoint {
  double latitude_deg = 0.0;   ///< [deg], north positive, in [-90, 90]
  double longitude_deg = 0.0;  ///< [deg], east positive, in [-180, 180]
  double altitude_m = 0.0;     ///< [m] above the ellipsoid (negative below: depth)
};

/// Checks ranges and finiteness; names the offending field.
Status validate(const GeodeticPoint& p);

/// The local ENU frame anchored at a geodetic origin. Thin wrapper over
/// GeographicLib::LocalCartesian (exact ECEF-based transform, not a flat-earth approximation).
/// Construction allocates; toLocal/toGeodetic do not and are safe to call in a step.
class LocalTangentPlane {
 public:
  /// @throws std::invalid_argument if the origin is out of range or not finite.
  explicit LocalTangentPlane(const GeodeticPoint& origin);
  ~LocalTangentPlane();
  LocalTangentPlane(const LocalTangentPlane& other);
  LocalTangentPlane& operator=(const LocalTangentPlane& other);

  const GeodeticPoint& origin() const { return origin_; }

  /// Geodetic -> local ENU [m].
  Vec3 toLocal(const GeodeticPoint& p) const;
  /// Local ENU [m] -> geodetic.
  GeodeticPoint toGeodetic(const Vec3& p_in_local) const;

  /// Rotation from the ENU frame at geodetic point p to the local frame at the origin. The
  /// angle between them (meridian convergence) is about 1.1e-4 rad per km of easting at 45 deg.
  /// Allocates (GeographicLib returns the matrix in a std::vector): set-up use only.
  Quat localFromEnuAt(const GeodeticPoint& p) const;

 private:
  struct Impl;
  GeodeticPoint origin_;
  std::unique_ptr<Impl> impl_;
};

/// Compass heading (clockwise from true north) [rad] -> ENU yaw (counter-clockwise from east).
inline double enuYawFromHeading(double heading_rad) { return wrapAngle(0.5 * kPi - heading_rad); }
/// ENU yaw -> compass heading in [0, 2 pi).
inline double headingFromEnuYaw(double yaw_rad) {
  double h = std::fmod(0.5 * kPi - yaw_rad, 2.0 * kPi);
  return h < 0.0 ? h + 2.0 * kPi : h;
}

}  // namespace mobidock::geo
