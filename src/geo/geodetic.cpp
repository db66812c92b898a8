// SPDX-License-Identifier: Apache-2.0
#include "mobidock/geo/geodetic.hpp"

#include <GeographicLib/LocalCartesian.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace mobidock::geo {

Status validate(const GeodeticPoint& p) {
  std::ostringstream err;
  if (!std::isfinite(p.latitude_deg) || p.latitude_deg < -90.0 || p.latitude_deg > 90.0) {
    err << "latitude_deg must be in [-90, 90], got " << p.latitude_deg;
  } else if (!std::isfinite(p.longitude_deg) || p.longitude_deg < -180.0 || p.longitude_deg > 180.0) {
    err << "longitude_deg must be in [-180, 180], got " << p.longitude_deg;
  } else if (!std::isfinite(p.altitude_m) || std::abs(p.altitude_m) > 1.0e5) {
    err << "altitude_m must be finite and within 100 km of the ellipsoid, got " << p.altitude_m;
  } else {
    return Status::ok();
  }
  return Status::invalid(err.str());
}

struct LocalTangentPlane::Impl {
  GeographicLib::LocalCartesian lc;
};

LocalTangentPlane::LocalTangentPlane(const GeodeticPoint& origin) : origin_(origin) {
  const Status s = validate(origin);
  if (!s) throw std::invalid_argument("LocalTangentPlane origin: " + s.message());
  impl_ = std::make_unique<Impl>(
      Impl{GeographicLib::LocalCartesian(origin.latitude_deg, origin.longitude_deg, origin.altitude_m)});
}

LocalTangentPlane::~LocalTangentPlane() = default;
LocalTangentPlane::LocalTangentPlane(const LocalTangentPlane& other)
    : origin_(other.origin_), impl_(std::make_unique<Impl>(*other.impl_)) {}
LocalTangentPlane& LocalTangentPlane::operator=(const LocalTangentPlane& other) {
  if (this != &other) {
    origin_ = other.origin_;
    impl_ = std::make_unique<Impl>(*other.impl_);
  }
  return *this;
}

Vec3 LocalTangentPlane::toLocal(const GeodeticPoint& p) const {
  Vec3 out;
  impl_->lc.Forward(p.latitude_deg, p.longitude_deg, p.altitude_m, out.x(), out.y(), out.z());
  return out;
}

GeodeticPoint LocalTangentPlane::toGeodetic(const Vec3& p_in_local) const {
  GeodeticPoint g;
  impl_->lc.Reverse(p_in_local.x(), p_in_local.y(), p_in_local.z(), g.latitude_deg, g.longitude_deg,
                    g.altitude_m);
  return g;
}

Quat LocalTangentPlane::localFromEnuAt(const GeodeticPoint& p) const {
  // GeographicLib's M maps ENU at p into ENU at the origin (row-major 3x3).
  double x, y, z;
  std::vector<double> M(9);
  impl_->lc.Forward(p.latitude_deg, p.longitude_deg, p.altitude_m, x, y, z, M);
  Mat3 R;
  R << M[0], M[1], M[2], M[3], M[4], M[5], M[6], M[7], M[8];
  return Quat(R).normalized();
}

}  // namespace mobidock::geo
