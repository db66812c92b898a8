// SPDX-License-Identifier: Apache-2.0
// The TAUV's path follower: Fossen's LOS against hand computation, convergence on a
// kinematic unicycle, the status and bad-input paths, and no allocation in step().
#include "mobidock/planning/path_follower.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include "../core/counting_new.hpp"  // the counting operator new of this executable

namespace mobidock::planning {
namespace {

constexpr double kDelta = 20.0;  // lookahead [m]

PathSegment line(const Vec2& start, double yaw, double length, double depth = 10.0) {
  PathSegment s;
  s.start_in_local = start;
  s.start_yaw_rad = yaw;
  s.length_m = length;
  s.depth_m = depth;
  return s;
}

PathSegment arcAfter(const PathSegment& prev, double length, double r) {
  PathSegment s = line(prev.end(), prev.endYaw(), length, prev.depth_m);
  s.kind = SegmentKind::kArc;
  s.signed_radius_m = r;
  return s;
}

PathFollower follower(const Path& p, double speed = 1.2) {
  PathFollower f;
  PathFollowerParams params;
  params.lookahead_m = kDelta;
  EXPECT_TRUE(f.configure(params));
  EXPECT_TRUE(f.setPath(p, speed));
  return f;
}

FollowerInput at(double x, double y, double yaw = 0.0) {
  FollowerInput in;
  in.position_in_local = Vec2(x, y);
  in.yaw_rad = yaw;
  return in;
}

TEST(PlanningFollower, LosOnALineMatchesHandComputation) {
  Path p;
  p.append(line(Vec2(0, 0), 0.0, 100.0, 12.0));
  PathFollower f = follower(p);
  // 3 m left of an eastward line, 5 m along: steer right by atan(3 / 20).
  FollowerOutput o = f.step(at(5, 3));
  EXPECT_NEAR(o.cross_track_m, 3.0, 1e-12);
  EXPECT_NEAR(o.along_track_m, 5.0, 1e-12);
  EXPECT_NEAR(o.yaw_setpoint_rad, -std::atan(3.0 / 20.0), 1e-12);  // -0.148890 rad
  EXPECT_NEAR(o.heading_setpoint_rad, 0.5 * kPi + std::atan(3.0 / 20.0), 1e-12);  // compass: east + right
  EXPECT_DOUBLE_EQ(o.speed_setpoint_mps, 1.2);
  EXPECT_DOUBLE_EQ(o.depth_setpoint_m, 12.0);
  EXPECT_NEAR(o.progress, 0.05, 1e-12);
  EXPECT_EQ(o.status, FollowerStatus::kFollowing);
  o = f.step(at(6, -4));  // 4 m right: steer left
  EXPECT_NEAR(o.yaw_setpoint_rad, std::atan(4.0 / 20.0), 1e-12);
}

TEST(PlanningFollower, LosOnARotatedLineMatchesHandComputation) {
  // Line from (100, 50) heading 60 deg ENU. A point 30 m along and 8 m to the right:
  // p = start + 30 (cos 60, sin 60) + 8 (sin 60, -cos 60).
  Path p;
  const double yaw = kPi / 3.0;
  p.append(line(Vec2(100, 50), yaw, 200.0));
  PathFollower f = follower(p);
  const Vec2 q = Vec2(100, 50) + 30.0 * Vec2(0.5, std::sqrt(3.0) / 2) + 8.0 * Vec2(std::sqrt(3.0) / 2, -0.5);
  const FollowerOutput o = f.step(at(q.x(), q.y()));
  EXPECT_NEAR(o.along_track_m, 30.0, 1e-9);
  EXPECT_NEAR(o.cross_track_m, -8.0, 1e-9);
  EXPECT_NEAR(o.yaw_setpoint_rad, yaw + std::atan(8.0 / 20.0), 1e-12);
}

TEST(PlanningFollower, ArcUsesTheTangentAndTheRadialErrorAsCrossTrack) {
  // Left arc of radius 50 from the origin heading east: centre (0, 50).
  Path p;
  PathSegment a = line(Vec2(0, 0), 0.0, 2.0 * kPi * 50.0);
  a.kind = SegmentKind::kArc;
  a.signed_radius_m = 50.0;
  p.append(a);
  PathFollower f = follower(p);
  // A quarter lap on, 5 m outside the circle: (55, 50). Tangent north; 5 m to the right.
  FollowerOutput o = f.step(at(55, 50));
  EXPECT_NEAR(o.along_track_m, 0.5 * kPi * 50.0, 1e-9);
  EXPECT_NEAR(o.cross_track_m, -5.0, 1e-12);
  EXPECT_NEAR(o.yaw_setpoint_rad, 0.5 * kPi + std::atan(5.0 / 20.0), 1e-12);
  // Half a lap on, 4 m inside: (0, 96). Tangent west (yaw pi wraps to -pi); 4 m to the left.
  o = f.step(at(0, 96));
  EXPECT_NEAR(o.along_track_m, kPi * 50.0, 1e-9);
  EXPECT_NEAR(o.cross_track_m, 4.0, 1e-12);
  EXPECT_NEAR(geo::wrapAngle(o.yaw_setpoint_rad - (kPi - std::atan(4.0 / 20.0))), 0.0, 1e-12);
  // Three quarters: (-50, 50), on the circle, heading south. The unwrapping keeps the
  // along-track position past half a lap instead of jumping back to -pi/2 R.
  o = f.step(at(-50, 50));
  EXPECT_NEAR(o.along_track_m, 1.5 * kPi * 50.0, 1e-9);
  EXPECT_NEAR(o.yaw_setpoint_rad, -0.5 * kPi, 1e-12);
}

TEST(PlanningFollower, RightArcSignsAreMirrored) {
  Path p;
  PathSegment a = line(Vec2(0, 0), 0.0, 100.0);
  a.kind = SegmentKind::kArc;
  a.signed_radius_m = -50.0;  // centre (0, -50)
  p.append(a);
  PathFollower f = follower(p);
  // A quarter on, 5 m outside: (55, -50); tangent south; outside a right turn is to the left.
  const FollowerOutput o = f.step(at(55, -50));
  EXPECT_NEAR(o.along_track_m, 0.5 * kPi * 50.0, 1e-9);
  EXPECT_NEAR(o.cross_track_m, 5.0, 1e-12);
  EXPECT_NEAR(o.yaw_setpoint_rad, -0.5 * kPi - std::atan(5.0 / 20.0), 1e-12);
}

// A unicycle with a turn-rate limit (a 10 m minimum turn radius) and a first-order heading
// autopilot of gain kHeadingGain, optionally taking the follower's yaw-rate feed-forward.
constexpr double kHeadingGain = 0.5;  // [1/s]
struct Unicycle {
  Vec2 p;
  double yaw;
  bool use_feedforward = false;
  void step(const FollowerOutput& o, double dt) {
    const double speed = o.speed_setpoint_mps;
    const double max_rate = speed / 10.0;
    const double ff = use_feedforward ? o.yaw_rate_feedforward_radps : 0.0;
    const double rate = std::clamp(ff + kHeadingGain * geo::wrapAngle(o.yaw_setpoint_rad - yaw), -max_rate, max_rate);
    yaw = geo::wrapAngle(yaw + rate * dt);
    p += speed * dt * Vec2(std::cos(yaw), std::sin(yaw));
  }
};

struct RunStats {
  bool finished = false;
  int last_segment = 0;
  double max_e_line = 0.0;  // |e| on the line's second half
  double mean_e_lap2 = 0.0, max_dev_lap2 = 0.0;  // e on the second full lap, and its spread
  double min_progress_step = std::numeric_limits<double>::infinity();  // on the arcs
};

// A line, two full left laps of 40 m and a quarter right, started 35 m off the path heading
// away from it.
RunStats runUnicycle(bool use_feedforward) {
  Path p;
  p.append(line(Vec2(0, 0), 0.3, 300.0));
  p.append(arcAfter(p.segments[0], 2.0 * kPi * 40.0, 40.0));
  p.append(arcAfter(p.segments[1], 2.0 * kPi * 40.0, 40.0));
  p.append(arcAfter(p.segments[2], 0.5 * kPi * 40.0, -40.0));
  EXPECT_TRUE(p.validate(1e-9, 1e-9));
  const double dt = 0.1;
  PathFollower f = follower(p, 1.5);
  Unicycle u{Vec2(-20, 30), -2.0, use_feedforward};
  RunStats r;
  double prev_along = 0.0, sum = 0.0;
  int n = 0;
  std::vector<double> lap2;
  lap2.reserve(2000);
  for (int k = 0; k < 20000 && !r.finished; ++k) {
    const FollowerOutput o = f.step(at(u.p.x(), u.p.y(), u.yaw));
    EXPECT_TRUE(std::isfinite(o.yaw_setpoint_rad));
    EXPECT_GE(o.segment, r.last_segment);  // never goes back a segment
    r.last_segment = o.segment;
    if (o.segment >= 1) r.min_progress_step = std::min(r.min_progress_step, o.along_track_m - prev_along);
    prev_along = o.along_track_m;
    if (o.segment == 0 && o.along_track_m > 150.0) r.max_e_line = std::max(r.max_e_line, std::abs(o.cross_track_m));
    if (o.segment == 2) {
      lap2.push_back(o.cross_track_m);
      sum += o.cross_track_m;
      ++n;
    }
    r.finished = o.status == FollowerStatus::kFinished;
    u.step(o, dt);
  }
  r.mean_e_lap2 = n > 0 ? sum / n : std::nan("");
  for (double e : lap2) r.max_dev_lap2 = std::max(r.max_dev_lap2, std::abs(e - r.mean_e_lap2));
  return r;
}

TEST(PlanningFollower, UnicycleConvergesOntoLineAndCirclesAndFinishes) {
  const RunStats r = runUnicycle(true);
  EXPECT_TRUE(r.finished);
  EXPECT_EQ(r.last_segment, 3);
  EXPECT_LT(r.max_e_line, 0.05);  // converged on the line within its first half
  // With the feed-forward the loop has no steady error on the arc.
  EXPECT_LT(std::abs(r.mean_e_lap2), 0.05);
  EXPECT_LT(r.max_dev_lap2, 0.05);
  EXPECT_GT(r.min_progress_step, 0.0);  // the along-track position only grows on the arcs
}

TEST(PlanningFollower, WithoutFeedForwardTheArcOffsetIsTheClosedFormLag) {
  // Steady state on a left circle: the vehicle runs on radius rho = R - e at rate w = v / rho
  // and its heading loop lags by w / k, less w dt / 2 because the simulated vehicle moves along
  // the chord of each step (heading updated first, it points at the mid-step tangent). LOS
  // must ask for that lag: atan(-e / Delta) = w (1 / k - dt / 2). Fixed point for R = 40 m,
  // v = 1.5 m/s, k = 0.5 1/s, dt = 0.1 s, Delta = 20 m: e = -1.414 m (-1.450 m in continuous time).
  double e = 0.0;
  for (int i = 0; i < 50; ++i) e = -kDelta * std::tan(1.5 / (40.0 - e) * (1.0 / kHeadingGain - 0.5 * 0.1));
  EXPECT_NEAR(e, -1.414, 1e-3);
  const RunStats r = runUnicycle(false);
  EXPECT_TRUE(r.finished);
  EXPECT_NEAR(r.mean_e_lap2, e, 0.005);
  EXPECT_LT(r.max_dev_lap2, 0.05);
}

TEST(PlanningFollower, StatusesBadInputAndSetUpErrors) {
  PathFollower f;
  EXPECT_EQ(f.step(at(0, 0)).status, FollowerStatus::kNotConfigured);
  Path p;
  p.append(line(Vec2(0, 0), 0.0, 50.0));
  Status s = f.setPath(p, 1.0);
  EXPECT_EQ(s.code(), StatusCode::kNotConfigured);
  PathFollowerParams bad;
  bad.lookahead_m = 0.0;
  s = f.configure(bad);
  EXPECT_NE(s.message().find("lookahead_m"), std::string::npos) << s.message();
  bad = PathFollowerParams();
  bad.max_cross_track_m = std::nan("");
  EXPECT_NE(f.configure(bad).message().find("max_cross_track_m"), std::string::npos);
  ASSERT_TRUE(f.configure(PathFollowerParams()));
  EXPECT_EQ(f.step(at(0, 0)).status, FollowerStatus::kNoPath);
  EXPECT_NE(f.setPath(p, 0.0).message().find("speed_mps"), std::string::npos);
  EXPECT_NE(f.setPath(Path(), 1.0).message().find("path.count"), std::string::npos);
  ASSERT_TRUE(f.setPath(p, 1.0));

  FollowerOutput o = f.step(at(10, 2));
  EXPECT_EQ(o.status, FollowerStatus::kFollowing);
  const FollowerOutput bad_out = f.step(at(std::nan(""), 0));
  EXPECT_EQ(bad_out.status, FollowerStatus::kBadInput);
  EXPECT_DOUBLE_EQ(bad_out.yaw_setpoint_rad, o.yaw_setpoint_rad);  // the last good set-points
  EXPECT_TRUE(std::isfinite(bad_out.heading_setpoint_rad));
  EXPECT_EQ(f.step(at(0, 0, std::numeric_limits<double>::infinity())).status, FollowerStatus::kBadInput);
  // A finite but absurd position (its cross-track product overflows) is bad input, and the
  // progress along the path is kept.
  const FollowerOutput huge = f.step(at(1.7e308, -1.7e308));
  EXPECT_EQ(huge.status, FollowerStatus::kBadInput);
  EXPECT_TRUE(std::isfinite(huge.cross_track_m));
  EXPECT_EQ(huge.segment, o.segment);
  EXPECT_EQ(f.step(at(1.0e7 + 1.0, 0)).status, FollowerStatus::kBadInput);
  EXPECT_EQ(f.step(at(10, 500)).status, FollowerStatus::kOffPath);  // 500 m > max_cross_track_m = 200
  o = f.step(at(60, 0));
  EXPECT_EQ(o.status, FollowerStatus::kFinished);
  EXPECT_DOUBLE_EQ(o.progress, 1.0);
  f.reset();
  EXPECT_EQ(f.step(at(1, 0)).status, FollowerStatus::kFollowing);
  EXPECT_STREQ(toString(FollowerStatus::kOffPath), "off_path");
}

TEST(PlanningFollower, BeforeTheFirstGoodStepBadInputGivesThePathsStartYaw) {
  Path p;
  p.append(line(Vec2(0, 0), 1.0, 50.0, 7.0));
  PathFollower f = follower(p, 0.9);
  const FollowerOutput o = f.step(at(std::nan(""), 0));
  EXPECT_EQ(o.status, FollowerStatus::kBadInput);
  EXPECT_DOUBLE_EQ(o.yaw_setpoint_rad, 1.0);
  EXPECT_DOUBLE_EQ(o.speed_setpoint_mps, 0.9);
  EXPECT_DOUBLE_EQ(o.depth_setpoint_m, 7.0);
}

TEST(PlanningFollower, StepAllocatesNothing) {
  Path p;
  p.append(line(Vec2(0, 0), 0.0, 100.0));
  for (int i = 0; i < Path::kMaxSegments - 1; ++i) p.append(arcAfter(p.segments[i], 30.0, i % 2 ? 25.0 : -25.0));
  PathFollower f = follower(p);
  Unicycle u{Vec2(-5, 5), 0.0, true};
  g_allocations = 0;
  g_counting = true;
  int finished = 0;
  for (int k = 0; k < 6000; ++k) {
    const FollowerOutput o = f.step(at(u.p.x(), u.p.y(), u.yaw));
    finished += o.status == FollowerStatus::kFinished;
    u.step(o, 0.1);
  }
  f.step(at(std::nan(""), 0));  // the bad-input path too
  f.reset();
  f.step(at(1e7, -1e7));  // far off, many segments behind
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(finished, 0);  // every segment was switched through
}

}  // namespace
}  // namespace mobidock::planning
