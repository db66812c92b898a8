// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file The negotiated path (planning::Path) as the protocol's Trajectory message and back:
/// the DS's planner sends the one, the TAUV's path follower runs on the other (Dahn et al.,
/// "Autonomous Docking between a Mobile Subsea Docking Station and an AUV while in Motion",
/// Sec. IV-D). Field for field; the message carries the same quantities in the same frame
/// (local ENU metres, ENU yaw, signed radius > 0 left, depth positive down).
///
/// Real-time safe: both functions are noexcept and allocate nothing; their loops are bounded
/// by kMaxPathSegments. fromTrajectoryMessage() validates the received path (Path::validate)
/// with join tolerances the caller states, because a path that crossed a link in a lossy
/// encoding (the wire format's fixed point) no longer joins exactly: fromWireTrajectoryMessage()
/// holds each join to the tolerance that covers the wire's rounding of it (wireJoinTolerance()).

#include "mobidock/comms/wire.hpp"
#include "mobidock/geo/frames.hpp"
#include "mobidock/planning/path.hpp"
#include "mobidock/protocol/messages.hpp"
#include "mobidock/status.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

namespace mobidock::planning {

static_assert(Path::kMaxSegments == static_cast<int>(protocol::kMaxPathSegments),
              "a negotiated path must fit one Trajectory message");

/// The path as a Trajectory message with the given id. A path's count outside
/// [0, kMaxSegments] cannot come from Path::append; it is clamped to the capacity.
inline protocol::Trajectory toTrajectoryMessage(const Path& path, std::uint32_t id) noexcept {
  protocol::Trajectory msg;
  msg.id = id;
  const int n = path.count < 0 ? 0 : (path.count > Path::kMaxSegments ? Path::kMaxSegments : path.count);
  msg.count = static_cast<std::uint8_t>(n);
  for (int i = 0; i < n; ++i) {
    const PathSegment& s = path.segments[static_cast<std::size_t>(i)];
    protocol::PathSegment& m = msg.segments[static_cast<std::size_t>(i)];
    m.kind = s.kind == SegmentKind::kArc ? protocol::SegmentKind::kArc : protocol::SegmentKind::kLine;
    m.start_x_m = s.start_in_local.x();
    m.start_y_m = s.start_in_local.y();
    m.heading_rad = s.start_yaw_rad;
    m.length_m = s.length_m;
    m.radius_m = s.signed_radius_m;
    m.depth_m = s.depth_m;
  }
  return msg;
}

/// How far apart consecutive segments of a path may be found after the path crossed the
/// wire format (comms/wire.hpp), which rounds each field to its resolution on its own.
struct JoinTolerance {
  double position_m = 0.0;
  double yaw_rad = 0.0;
};

/// The most any join may be off after the wire [m], [rad]: the rounding bound below is capped
/// here, so that a very long segment or a very tight arc cannot stretch its join's tolerance to
/// metres (r = 1 mm and L = 10 m would give about 10 m). The doubled bound reaches the cap only
/// after a line longer than about 2.46 km (the undoubled one, the worst rounding itself, beyond
/// 4.96 km) or an arc far tighter than any vehicle turns (0.01 rad: a full circle of radius
/// 15 m needs 0.69 mrad, one of about 0.7 m the cap), and a join the cap refuses is refused,
/// never waved through.
inline constexpr double kMaxWireJoinToleranceM = 0.25;
inline constexpr double kMaxWireJoinToleranceRad = 0.01;

/// The tolerance of the join that ends segment `s` (where the next segment must start), from
/// the resolutions and the segment's own length and radius; a received path that is farther
/// off at that join was not a joined path when it was sent. Bounds (p = position step,
/// h = heading step, each field off by at most half a step): the end of `s` computed from its
/// rounded start (sqrt(2) p / 2), length (p / 2), heading (L h / 2: the segment turns about its
/// start) and radius (p / 2 (2 + L / |r|): d end / d r of an arc), plus the rounded start of the
/// next segment (sqrt(2) p / 2); the end yaw from the rounded heading (h / 2) and L / r
/// (p / 2 (1 / |r| + L / r^2)), plus the next heading (h / 2). The next segment enters only
/// through its start and heading, so only `s`'s length and radius matter. Doubled for safety,
/// then capped at kMaxWireJoinToleranceM / kMaxWireJoinToleranceRad (an infinite bound, from
/// an arc so tight that L / r overflows, is the cap; a NaN one is 0). Real-time safe.
inline JoinTolerance wireJoinToleranceAfter(const protocol::PathSegment& s) noexcept {
  const double p = comms::kWirePositionResolutionM, h = comms::kWireHeadingResolutionRad;
  const double len = std::fabs(s.length_m);
  double pos = std::sqrt(2.0) * p + 0.5 * p + 0.5 * len * h;
  double yaw = h;
  if (s.kind == protocol::SegmentKind::kArc && std::fabs(s.radius_m) > 0.0) {
    const double r = std::fabs(s.radius_m);
    pos += 0.5 * p * (2.0 + len / r);
    yaw += 0.5 * p * (1.0 / r + len / (r * r));
  }
  JoinTolerance t;
  t.position_m = std::isnan(pos) ? 0.0 : std::min(2.0 * pos, kMaxWireJoinToleranceM);
  t.yaw_rad = std::isnan(yaw) ? 0.0 : std::min(2.0 * yaw, kMaxWireJoinToleranceRad);
  return t;
}

/// The tolerance of join `join` of `msg` (segment join - 1 ends, segment join starts), for
/// join in [1, count): wireJoinToleranceAfter(segment join - 1). Each join gets its own, so a
/// long segment or a tight arc loosens only the join it ends. Outside that range: 0.
inline JoinTolerance wireJoinTolerance(const protocol::Trajectory& msg, std::size_t join) noexcept {
  const std::size_t n = std::min<std::size_t>(msg.count, protocol::kMaxPathSegments);
  if (join < 1 || join >= n) return JoinTolerance{};
  return wireJoinToleranceAfter(msg.segments[join - 1]);
}

/// The largest tolerance wireJoinToleranceAfter() gives any segment of `msg` (the last one
/// included), at most the caps: a single tolerance that admits every join the per-join check
/// admits, for Path::validate() and PathFollower::setPath() after that check. Real-time safe:
/// noexcept, bounded by kMaxPathSegments.
inline JoinTolerance wireJoinTolerance(const protocol::Trajectory& msg) noexcept {
  JoinTolerance t;
  const std::size_t n = std::min<std::size_t>(msg.count, protocol::kMaxPathSegments);
  for (std::size_t i = 0; i < n; ++i) {
    const JoinTolerance s = wireJoinToleranceAfter(msg.segments[i]);
    t.position_m = std::max(t.position_m, s.position_m);
    t.yaw_rad = std::max(t.yaw_rad, s.yaw_rad);
  }
  return t;
}

/// The first join of `msg` (in [1, count)) whose gap or kink exceeds its own wire tolerance
/// (wireJoinTolerance(msg, join); a NaN gap exceeds it), or 0 when every join is within its
/// own. The segments are taken as the message gives them (start, heading, length, radius).
/// Real-time safe: noexcept, allocates nothing, bounded by kMaxPathSegments.
inline std::size_t firstWireJoinBeyondTolerance(const protocol::Trajectory& msg) noexcept {
  const std::size_t n = std::min<std::size_t>(msg.count, protocol::kMaxPathSegments);
  for (std::size_t i = 1; i < n; ++i) {
    const protocol::PathSegment& m = msg.segments[i - 1];
    PathSegment a;
    a.kind = m.kind == protocol::SegmentKind::kArc ? SegmentKind::kArc : SegmentKind::kLine;
    a.start_in_local = Vec2(m.start_x_m, m.start_y_m);
    a.start_yaw_rad = m.heading_rad;
    a.length_m = m.length_m;
    a.signed_radius_m = m.radius_m;
    const protocol::PathSegment& b = msg.segments[i];
    const JoinTolerance tol = wireJoinTolerance(msg, i);
    if (!((a.end() - Vec2(b.start_x_m, b.start_y_m)).norm() <= tol.position_m)) return i;
    if (!(std::fabs(geo::wrapAngle(a.endYaw() - b.heading_rad)) <= tol.yaw_rad)) return i;
  }
  return 0;
}

/// The path a Trajectory message describes, checked with Path::validate(join_tolerance_m,
/// join_tolerance_rad). On an error `out` is left empty (count 0) and the status names the
/// segment and field. Not real-time safe on the error path only (the message is a string).
inline Status fromTrajectoryMessage(const protocol::Trajectory& msg, Path& out, double join_tolerance_m = 1e-6,
                                    double join_tolerance_rad = 1e-6) {
  out = Path{};
  if (msg.count == 0 || msg.count > protocol::kMaxPathSegments) {
    return Status::invalid("trajectory " + std::to_string(msg.id) + ": count " + std::to_string(msg.count) +
                           " outside [1, " + std::to_string(protocol::kMaxPathSegments) + "]");
  }
  Path p;
  for (std::size_t i = 0; i < msg.count; ++i) {
    const protocol::PathSegment& m = msg.segments[i];
    if (m.kind != protocol::SegmentKind::kLine && m.kind != protocol::SegmentKind::kArc) {
      return Status::invalid("trajectory " + std::to_string(msg.id) + ": segment " + std::to_string(i) +
                             " kind " + std::to_string(static_cast<int>(m.kind)) + " is neither line nor arc");
    }
    PathSegment s;
    s.kind = m.kind == protocol::SegmentKind::kArc ? SegmentKind::kArc : SegmentKind::kLine;
    s.start_in_local = Vec2(m.start_x_m, m.start_y_m);
    s.start_yaw_rad = m.heading_rad;
    s.length_m = m.length_m;
    s.signed_radius_m = m.radius_m;
    s.depth_m = m.depth_m;
    p.append(s);  // cannot fail: count <= kMaxSegments (static_assert above)
  }
  Status st = p.validate(join_tolerance_m, join_tolerance_rad);
  if (!st.isOk()) return Status::invalid("trajectory " + std::to_string(msg.id) + ": " + st.message());
  out = p;
  return Status();
}

/// fromTrajectoryMessage() for a message that crossed the wire: each join within its own
/// tolerance (wireJoinTolerance(msg, join), firstWireJoinBeyondTolerance()), then the path
/// validated with the largest (wireJoinTolerance(msg)).
inline Status fromWireTrajectoryMessage(const protocol::Trajectory& msg, Path& out) {
  out = Path{};
  const JoinTolerance t = wireJoinTolerance(msg);
  Status st = fromTrajectoryMessage(msg, out, t.position_m, t.yaw_rad);
  if (!st.isOk()) return st;
  if (const std::size_t j = firstWireJoinBeyondTolerance(msg); j != 0) {
    out = Path{};
    const JoinTolerance tj = wireJoinTolerance(msg, j);
    return Status::invalid("trajectory " + std::to_string(msg.id) + ": segment " + std::to_string(j) +
                           " does not start where segment " + std::to_string(j - 1) +
                           " ends within that join's wire tolerance (" + std::to_string(tj.position_m) + " m, " +
                           std::to_string(tj.yaw_rad) + " rad)");
  }
  return st;
}

}  // namespace mobidock::planning
