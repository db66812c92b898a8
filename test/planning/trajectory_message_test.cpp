// SPDX-License-Identifier: Apache-2.0
// The negotiated path as the protocol's Trajectory message and back: fields by hand, the
// round trip of a negotiated path, and every refusal named.
#include "mobidock/planning/trajectory_message.hpp"

#include "mobidock/planning/negotiation.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace mobidock::planning {
namespace {

constexpr double kPi = 3.14159265358979323846;

// 100 m east at 12 m depth, then a quarter turn left of radius 50 m: it starts at (100, 0)
// heading east and ends at (150, 50) heading north.
Path lineThenLeftTurn() {
  Path p;
  PathSegment a;
  a.kind = SegmentKind::kLine;
  a.start_in_local = Vec2(0.0, 0.0);
  a.start_yaw_rad = 0.0;
  a.length_m = 100.0;
  a.depth_m = 12.0;
  PathSegment b = a;
  b.kind = SegmentKind::kArc;
  b.start_in_local = Vec2(100.0, 0.0);
  b.length_m = 50.0 * kPi / 2.0;
  b.signed_radius_m = 50.0;
  EXPECT_TRUE(p.append(a));
  EXPECT_TRUE(p.append(b));
  return p;
}

TEST(TrajectoryMessage, CarriesEveryFieldOfEverySegment) {
  const protocol::Trajectory m = toTrajectoryMessage(lineThenLeftTurn(), 7);
  EXPECT_EQ(m.id, 7u);
  ASSERT_EQ(m.count, 2);
  EXPECT_EQ(m.segments[0].kind, protocol::SegmentKind::kLine);
  EXPECT_EQ(m.segments[0].start_x_m, 0.0);
  EXPECT_EQ(m.segments[0].length_m, 100.0);
  EXPECT_EQ(m.segments[0].radius_m, 0.0);
  EXPECT_EQ(m.segments[0].depth_m, 12.0);
  EXPECT_EQ(m.segments[1].kind, protocol::SegmentKind::kArc);
  EXPECT_EQ(m.segments[1].start_x_m, 100.0);
  EXPECT_EQ(m.segments[1].start_y_m, 0.0);
  EXPECT_EQ(m.segments[1].heading_rad, 0.0);
  EXPECT_EQ(m.segments[1].radius_m, 50.0);
  EXPECT_DOUBLE_EQ(m.segments[1].length_m, 25.0 * kPi);
  // Unused slots stay at their defaults.
  EXPECT_EQ(m.segments[2].length_m, 0.0);
}

TEST(TrajectoryMessage, RoundTripGivesTheSamePathAndItsClosedFormEnd) {
  Path back;
  ASSERT_TRUE(fromTrajectoryMessage(toTrajectoryMessage(lineThenLeftTurn(), 1), back).isOk());
  ASSERT_EQ(back.count, 2);
  const Vec2 end = back.segments[1].end();
  EXPECT_NEAR(end.x(), 150.0, 1e-9);
  EXPECT_NEAR(end.y(), 50.0, 1e-9);
  EXPECT_NEAR(back.totalLength(), 100.0 + 25.0 * kPi, 1e-9);
}

TEST(TrajectoryMessage, RoundTripOfANegotiatedPathIsExact) {
  Restrictions r;  // open water: a line along the TAUV's course
  r.tether.length_m = 2000.0;
  r.site.max_distance_m = 2000.0;
  TauvSituation tauv;
  tauv.position_in_local = Vec2(20.0, -30.0);
  tauv.yaw_rad = 0.7;
  tauv.speed_mps = 1.0;
  const NegotiationResult res = negotiate(r, tauv, NegotiationParams{});
  ASSERT_TRUE(res.accepted()) << res.detail;
  Path back;
  ASSERT_TRUE(fromTrajectoryMessage(toTrajectoryMessage(res.path, 3), back).isOk());
  ASSERT_EQ(back.count, res.path.count);
  for (int i = 0; i < back.count; ++i) {
    const auto& a = res.path.segments[static_cast<std::size_t>(i)];
    const auto& b = back.segments[static_cast<std::size_t>(i)];
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.start_in_local, b.start_in_local);
    EXPECT_EQ(a.start_yaw_rad, b.start_yaw_rad);
    EXPECT_EQ(a.length_m, b.length_m);
    EXPECT_EQ(a.signed_radius_m, b.signed_radius_m);
    EXPECT_EQ(a.depth_m, b.depth_m);
  }
}

TEST(TrajectoryMessage, RefusesAnEmptyOrOverfullCount) {
  protocol::Trajectory m = toTrajectoryMessage(lineThenLeftTurn(), 9);
  Path out;
  m.count = 0;
  Status s = fromTrajectoryMessage(m, out);
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("trajectory 9: count 0"), std::string::npos) << s.message();
  m.count = 17;
  s = fromTrajectoryMessage(m, out);
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("count 17"), std::string::npos) << s.message();
  EXPECT_EQ(out.count, 0);
}

TEST(TrajectoryMessage, RefusesAnUnknownKindAndASegmentThatDoesNotJoin) {
  protocol::Trajectory m = toTrajectoryMessage(lineThenLeftTurn(), 4);
  Path out;
  m.segments[1].kind = static_cast<protocol::SegmentKind>(5);
  Status s = fromTrajectoryMessage(m, out);
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("segment 1 kind 5"), std::string::npos) << s.message();

  m = toTrajectoryMessage(lineThenLeftTurn(), 4);
  m.segments[1].start_x_m += 0.01;  // 1 cm gap at the join
  EXPECT_FALSE(fromTrajectoryMessage(m, out).isOk());
  EXPECT_EQ(out.count, 0);
  // The same gap passes when the caller allows for a lossy encoding of 1 cm.
  EXPECT_TRUE(fromTrajectoryMessage(m, out, 0.02, 1e-6).isOk());
  EXPECT_EQ(out.count, 2);
}

TEST(TrajectoryMessage, RefusesANonFiniteField) {
  protocol::Trajectory m = toTrajectoryMessage(lineThenLeftTurn(), 2);
  m.segments[0].depth_m = std::nan("");
  Path out;
  const Status s = fromTrajectoryMessage(m, out);
  EXPECT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("trajectory 2"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace mobidock::planning
