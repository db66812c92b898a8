// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file The negotiated docking path: a fixed-capacity list of line and arc segments in the
/// local ENU frame (geo/frames.hpp), and its WGS-84 form (docs/negotiation.md).
///
/// A segment is what the protocol's trajectory message carries: kind, start point, start
/// yaw, length, signed radius and depth. An arc turns left (counter-clockwise seen from above)
/// for a positive radius and right for a negative one; a line has radius 0. An arc may be a
/// full lap (length 2 pi |r|): the stacked circles of the negotiation are one lap each.
/// Everything here but the WGS-84 conversion is real-time safe (no allocation, no throw).

#include "mobidock/geo/frames.hpp"
#include "mobidock/geo/geodetic.hpp"
#include "mobidock/status.hpp"

#include <array>
#include <cstdint>

namespace mobidock::planning {

using Vec2 = Eigen::Vector2d;
using geo::kPi;

enum class SegmentKind : std::uint8_t { kLine, kArc };
const char* toString(SegmentKind k);

struct PathSegment {
  SegmentKind kind = SegmentKind::kLine;
  Vec2 start_in_local = Vec2::Zero();  ///< [m] ENU east, north
  double start_yaw_rad = 0.0;          ///< [rad] ENU yaw of the tangent at the start
  double length_m = 0.0;               ///< [m] along the segment, > 0
  double signed_radius_m = 0.0;        ///< [m] 0 for a line; arc: > 0 turns left, < 0 right
  double depth_m = 0.0;                ///< [m] below the surface (local z = -depth_m)

  /// Point at arc length s [m] from the start (s outside [0, length] extends the segment).
  Vec2 pointAt(double s) const noexcept;
  /// ENU yaw of the tangent at arc length s [m], wrapped to [-pi, pi).
  double yawAt(double s) const noexcept;
  Vec2 end() const noexcept { return pointAt(length_m); }
  double endYaw() const noexcept { return yawAt(length_m); }
  /// Centre of an arc [m] (meaningless for a line).
  Vec2 centre() const noexcept;
};

/// An ordered path of at most kMaxSegments segments, each starting where the previous ends.
struct Path {
  static constexpr int kMaxSegments = 16;
  std::array<PathSegment, kMaxSegments> segments{};
  int count = 0;

  /// Appends a segment; false (and the path unchanged) when full.
  bool append(const PathSegment& s) noexcept;
  /// Sum of the segment lengths [m].
  double totalLength() const noexcept;
  /// Point at arc length s [m] from the path's start, clamped to [0, totalLength()].
  Vec2 pointAt(double s) const noexcept;

  /// Checks: 1..kMaxSegments segments; every field finite; length > 0; a line has radius 0,
  /// an arc |radius| > 0; depth >= 0; each start within `join_tolerance_m` [m] of the previous
  /// end and its yaw within `join_tolerance_rad` of the previous end yaw. Names the segment
  /// and field.
  Status validate(double join_tolerance_m = 1e-6, double join_tolerance_rad = 1e-6) const;
};

/// A segment in WGS-84: the start and end points and the true (compass) heading at the start,
/// clockwise from the north of the start point's own meridian. Length and radius stay in
/// metres on the local plane. The points are those of the local points (x, y, -depth_m), so
/// their altitude is the ellipsoidal height of the tangent plane there (it drops by about
/// d^2 / (2 R_earth), 2 m at 5 km from the origin); the depth set-point is depth_m.
struct GeodeticSegment {
  SegmentKind kind = SegmentKind::kLine;
  geo::GeodeticPoint start;
  geo::GeodeticPoint end;
  double start_heading_rad = 0.0;  ///< [rad] compass heading at `start`, [0, 2 pi)
  double length_m = 0.0;           ///< [m]
  double signed_radius_m = 0.0;    ///< [m] > 0 turns to port (left), < 0 to starboard
  double depth_m = 0.0;            ///< [m]
};

struct GeodeticPath {
  std::array<GeodeticSegment, Path::kMaxSegments> segments{};
  int count = 0;
};

/// Local -> WGS-84 through the local tangent plane (GeographicLib). The heading is corrected
/// for the meridian convergence between the origin and the start point. Set-up use: it
/// allocates (LocalTangentPlane::localFromEnuAt).
GeodeticPath toGeodetic(const Path& path, const geo::LocalTangentPlane& ltp);
/// WGS-84 -> local, the inverse of toGeodetic for the same tangent plane. Set-up use.
Path toLocal(const GeodeticPath& path, const geo::LocalTangentPlane& ltp);

}  // namespace mobidock::planning
