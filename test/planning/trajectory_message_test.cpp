// SPDX-License-Identifier: Apache-2.0
// The negotiated path as the protocol's Trajectory message and back: fields by hand, the
// round trip of a negotiated path, and every refusal named.
#include "mobidock/planning/trajectory_message.hpp"

#include "mobidock/comms/wire.hpp"
#include "mobidock/planning/negotiation.hpp"
#include "mobidock/planning/path_follower.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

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


// A line of 100 m then an arc of radius 50 m and length 25 pi: the bound by hand.
// Line: 2 (sqrt(2) p + p / 2 + L h / 2) = 2 (1.41421e-3 + 0.5e-3 + 5e-3) m, yaw 2 h.
// Arc: adds p / 2 (2 + L / r) to the position and p / 2 (1 / r + L / r^2) to the yaw.
TEST(TrajectoryMessage, WireJoinToleranceIsTheStatedBoundByHand) {
  const JoinTolerance t = wireJoinTolerance(toTrajectoryMessage(lineThenLeftTurn(), 1));
  const double p = 1e-3, h = 1e-4;
  const double line_m = 2.0 * (std::sqrt(2.0) * p + 0.5 * p + 0.5 * 100.0 * h);
  const double arc_len = 25.0 * kPi;
  const double arc_m = 2.0 * (std::sqrt(2.0) * p + 0.5 * p + 0.5 * arc_len * h + 0.5 * p * (2.0 + arc_len / 50.0));
  EXPECT_NEAR(t.position_m, std::max(line_m, arc_m), 1e-15);
  EXPECT_NEAR(t.yaw_rad, 2.0 * (h + 0.5 * p * (1.0 / 50.0 + arc_len / 2500.0)), 1e-15);
}

// The bound holds against rounding itself: every field of a joined path moved by up to half
// its wire step, independently, many times; each perturbed path joins within the tolerance,
// and each join within its own.
TEST(TrajectoryMessage, EveryRoundingWithinHalfAStepJoinsWithinTheWireTolerance) {
  const protocol::Trajectory exact = toTrajectoryMessage(lineThenLeftTurn(), 1);
  const JoinTolerance t = wireJoinTolerance(exact);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const double p = comms::kWirePositionResolutionM, h = comms::kWireHeadingResolutionRad;
  int rejected_at_1mm = 0;
  for (int k = 0; k < 20000; ++k) {
    protocol::Trajectory m = exact;
    for (std::size_t i = 0; i < m.count; ++i) {
      auto& s = m.segments[i];
      s.start_x_m += p * u(rng);
      s.start_y_m += p * u(rng);
      s.heading_rad += h * u(rng);
      s.length_m += p * u(rng);
      if (s.kind == protocol::SegmentKind::kArc) s.radius_m += p * u(rng);
    }
    Path out;
    ASSERT_TRUE(fromTrajectoryMessage(m, out, t.position_m, t.yaw_rad).isOk()) << "draw " << k;
    // Each join within its own (tighter) bound: the line's 2 h in yaw, not the arc's.
    ASSERT_EQ(firstWireJoinBeyondTolerance(m), 0u) << "draw " << k;
    if (!fromTrajectoryMessage(m, out, 1e-3, 1e-3).isOk()) ++rejected_at_1mm;
  }
  // The path follower's former fixed 1e-3 m refused such a rounded line-and-arc path: the
  // 100 m line alone moves its end by up to 5 mm for half a heading step.
  EXPECT_GT(rejected_at_1mm, 1000);
  // And it still refuses a path that was not joined when it was sent.
  protocol::Trajectory gap = exact;
  gap.segments[1].start_y_m += 2.0 * t.position_m;
  Path out;
  EXPECT_FALSE(fromWireTrajectoryMessage(gap, out).isOk());
  protocol::Trajectory kink = exact;
  kink.segments[1].heading_rad += 2.0 * t.yaw_rad;
  EXPECT_FALSE(fromWireTrajectoryMessage(kink, out).isOk());
}

// Negotiated paths through the real wire format (encodeFrame / decodeFrame): the long line of
// open water and the stacked circles of a boxed-in area. Rounded, the circles no longer join
// to fromTrajectoryMessage's default 1e-6; with the wire tolerance the decoded path is
// accepted by fromWireTrajectoryMessage and by the follower.
TEST(TrajectoryMessage, NegotiatedPathsSurviveTheWireFormat) {
  comms::WireKey key;
  key.id = 1;
  for (std::size_t i = 0; i < key.key.size(); ++i) key.key[i] = static_cast<std::uint8_t>(17 * i + 3);
  Restrictions open;
  open.tether.length_m = 2000.0;
  open.site.max_distance_m = 2000.0;
  Restrictions boxed = open;
  boxed.tether.length_m = 120.0;  // a 120 m disc around the SV at the origin: no 480 m line fits
  TauvSituation tauv;
  tauv.position_in_local = Vec2(20.3, -30.7);
  tauv.yaw_rad = 0.7123;
  tauv.speed_mps = 1.0;
  int rejected_exact = 0;
  for (const Restrictions* r : {&open, &boxed}) {
    const NegotiationResult res = negotiate(*r, tauv, NegotiationParams{});
    ASSERT_TRUE(res.accepted()) << res.detail;
    protocol::Message msg;
    msg.header.sender = protocol::Party::kDs;
    msg.header.seq = 1;
    msg.body = toTrajectoryMessage(res.path, 5);
    std::uint8_t frame[comms::kMaxFrameBytes];
    const comms::WireResult enc = comms::encodeFrame(msg, protocol::Party::kTauv, 1, key.id, key.key, frame, sizeof frame);
    ASSERT_TRUE(enc.ok()) << comms::toString(enc.status) << " " << comms::toString(enc.field);
    protocol::Message back;
    const comms::WireResult dec = comms::decodeFrame(frame, enc.bytes, &key, 1, protocol::Party::kTauv, back);
    ASSERT_TRUE(dec.ok()) << comms::toString(dec.status) << " " << comms::toString(dec.field);
    const auto& traj = std::get<protocol::Trajectory>(back.body);
    Path path;
    if (!fromTrajectoryMessage(traj, path).isOk()) ++rejected_exact;
    ASSERT_TRUE(fromWireTrajectoryMessage(traj, path).isOk()) << fromWireTrajectoryMessage(traj, path).message();
    EXPECT_NEAR(path.totalLength(), res.path.totalLength(), 0.01 * res.path.count);
    PathFollower f;
    ASSERT_TRUE(f.configure(PathFollowerParams{}).isOk());
    const JoinTolerance t = wireJoinTolerance(traj);
    EXPECT_TRUE(f.setPath(path, 1.0, t.position_m, t.yaw_rad).isOk());
  }
  EXPECT_GE(rejected_exact, 1) << "the rounding should matter for at least one of the paths (the circles)";
}

// Two 10 m lines and a last arc of radius 1 mm and 10 m: the arc's own bound is
// 2 (sqrt(2) p + p / 2 + L h / 2 + p / 2 (2 + L / r)) = 10.0 m, which the single tolerance of
// the whole path used to be, so a 1 m gap between the lines passed. Now the join between the
// lines has the first line's bound, by hand 2 (sqrt(2) + 0.5 + 0.5) mm = 4.828 mm, and every
// bound is capped at 0.25 m / 0.01 rad.
protocol::Trajectory twoLinesThenATightArc(double gap_m) {
  protocol::Trajectory t;
  t.id = 9;
  t.count = 3;
  t.segments[0] = protocol::PathSegment{protocol::SegmentKind::kLine, 0.0, 0.0, 0.0, 10.0, 0.0, 10.0};
  t.segments[1] = protocol::PathSegment{protocol::SegmentKind::kLine, 10.0 + gap_m, 0.0, 0.0, 10.0, 0.0, 10.0};
  t.segments[2] = protocol::PathSegment{protocol::SegmentKind::kArc, 20.0 + gap_m, 0.0, 0.0, 10.0, 1e-3, 10.0};
  return t;
}

TEST(TrajectoryMessage, EachJoinHasItsOwnCappedWireTolerance) {
  const double line_m = 2.0 * (std::sqrt(2.0) * 1e-3 + 0.5e-3 + 0.5 * 10.0 * 1e-4);
  const protocol::Trajectory t = twoLinesThenATightArc(0.0);
  EXPECT_NEAR(wireJoinTolerance(t, 1).position_m, line_m, 1e-15);
  EXPECT_NEAR(wireJoinTolerance(t, 1).yaw_rad, 2e-4, 1e-15);
  EXPECT_NEAR(wireJoinTolerance(t, 2).position_m, line_m, 1e-15);  // ended by the second line
  EXPECT_DOUBLE_EQ(wireJoinTolerance(t).position_m, 0.25);          // the arc's 10.0 m, capped
  EXPECT_DOUBLE_EQ(wireJoinTolerance(t).yaw_rad, 0.01);
  EXPECT_DOUBLE_EQ(wireJoinTolerance(t, 0).position_m, 0.0);  // not a join
  EXPECT_DOUBLE_EQ(wireJoinTolerance(t, 3).position_m, 0.0);
  protocol::Trajectory arc_first = t;  // a tight arc ending a join gets the cap, not metres
  arc_first.segments[0] = t.segments[2];
  EXPECT_DOUBLE_EQ(wireJoinTolerance(arc_first, 1).position_m, 0.25);
  EXPECT_DOUBLE_EQ(wireJoinTolerance(arc_first, 1).yaw_rad, 0.01);

  Path out;
  EXPECT_TRUE(fromWireTrajectoryMessage(t, out).isOk()) << fromWireTrajectoryMessage(t, out).message();
  EXPECT_EQ(out.count, 3);
  for (const double gap : {1.0, 0.2, line_m + 1e-5}) {
    const protocol::Trajectory g = twoLinesThenATightArc(gap);
    EXPECT_EQ(firstWireJoinBeyondTolerance(g), 1u) << gap;
    const Status s = fromWireTrajectoryMessage(g, out);
    EXPECT_FALSE(s.isOk()) << gap;
    // 1 m is beyond the cap too, so Path::validate names it first; the others, the join check.
    EXPECT_NE(s.message().find(gap == 1.0 ? "segments[1]" : "segment 1 does not start"), std::string::npos)
        << s.message();
    EXPECT_EQ(out.count, 0);
  }
  EXPECT_EQ(firstWireJoinBeyondTolerance(twoLinesThenATightArc(line_m - 1e-5)), 0u);
  EXPECT_TRUE(fromWireTrajectoryMessage(twoLinesThenATightArc(line_m - 1e-5), out).isOk());
}

}  // namespace
}  // namespace mobidock::planning
