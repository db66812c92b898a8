// SPDX-License-Identifier: Apache-2.0
#include "mobidock/planning/restrictions.hpp"

#include "mobidock/config/range.hpp"
#include "geometry.hpp"

#include <string>

namespace mobidock::planning {

using config::Range;
using config::requireRange;
using config::requireRanges;

namespace {
constexpr double kMaxSpeed = 20.0;           // [m/s] beyond any AUV or docking station
constexpr double kMaxExtent = 1.0e5;         // [m] a local tangent plane is not for more than 100 km
constexpr double kMaxCoordinate = 1.0e6;     // [m] positions in the local frame

Status requireFinitePoint(const std::string& key, const Vec2& p) {
  if (p.allFinite() && std::abs(p.x()) <= kMaxCoordinate && std::abs(p.y()) <= kMaxCoordinate) return Status::ok();
  return Status::invalid(key + " must be finite and within " + formatNumber(kMaxCoordinate) +
                         " m of the origin, got (" + formatNumber(p.x()) + ", " + formatNumber(p.y()) + ")");
}
}  // namespace

Status VehicleLimits::validate(const std::string& name) const {
  if (Status s = requireRanges({{"min_speed_mps", min_speed_mps, Range::closed(0.0, kMaxSpeed, "m/s")},
                                {"max_speed_mps", max_speed_mps, Range::aboveLow(0.0, kMaxSpeed, "m/s")},
                                {"min_turn_radius_m", min_turn_radius_m, Range::aboveLow(0.0, 1.0e4, "m")}},
                               name);
      !s) {
    return s;
  }
  if (max_speed_mps <= min_speed_mps) {
    return Status::invalid(name + "max_speed_mps must be > " + name + "min_speed_mps (" + formatNumber(min_speed_mps) +
                           "), got " + formatNumber(max_speed_mps));
  }
  return Status::ok();
}

Status TetherLimit::validate() const {
  if (Status s = requireFinitePoint("tether.sv_position_in_local", sv_position_in_local); !s) return s;
  return requireRange("tether.length_m", length_m, Range::aboveLow(0.0, kMaxExtent, "m"));
}

Status MissionSite::validate() const {
  if (Status s = requireFinitePoint("site.centre_in_local", centre_in_local); !s) return s;
  return requireRange("site.max_distance_m", max_distance_m, Range::aboveLow(0.0, kMaxExtent, "m"));
}

Status NoGoPolygon::validate(int index) const {
  const std::string key = "no_go[" + std::to_string(index) + "]" + (name.empty() ? "" : " (" + name + ")");
  std::size_t n = vertices_in_local.size();
  if (n > 1 && vertices_in_local.front() == vertices_in_local.back()) --n;
  if (n < 3) return Status::invalid(key + ".vertices_in_local needs at least 3 vertices, got " + std::to_string(n));
  for (std::size_t i = 0; i < vertices_in_local.size(); ++i) {
    const std::string vkey = key + ".vertices_in_local[" + std::to_string(i) + "]";
    if (Status s = requireFinitePoint(vkey, vertices_in_local[i]); !s) return s;
  }
  const detail::BPolygon poly = detail::polygonFrom(vertices_in_local);
  std::string why;
  if (!detail::bg::is_valid(poly, why)) {
    return Status::invalid(key + ".vertices_in_local is not a simple polygon: " + why);
  }
  if (!(detail::bg::area(poly) > 0.0)) return Status::invalid(key + ".vertices_in_local encloses no area");
  return Status::ok();
}

Status Restrictions::validate() const {
  if (Status s = ds.validate("ds."); !s) return s;
  if (Status s = tauv.validate("tauv."); !s) return s;
  if (Status s = tether.validate(); !s) return s;
  if (Status s = site.validate(); !s) return s;
  if (no_go.size() > static_cast<std::size_t>(kMaxNoGo)) {
    return Status::invalid("no_go has " + std::to_string(no_go.size()) + " polygons, at most " +
                           std::to_string(kMaxNoGo));
  }
  for (std::size_t i = 0; i < no_go.size(); ++i) {
    if (Status s = no_go[i].validate(static_cast<int>(i)); !s) return s;
  }
  return Status::ok();
}

}  // namespace mobidock::planning
