// SPDX-License-Identifier: Apache-2.0
// Trajectory negotiation: the closed-form cases (open water, a strait, a boxed-in area, the
// rejections), the length formula, the disc polygons, and every path checked against the raw
// restrictions with Boost.Geometry, independently of the area the negotiation computed.
#include "mobidock/planning/negotiation.hpp"
#include "mobidock/planning/path_follower.hpp"

// Boost 1.74's Boost.Geometry includes one of Boost's own deprecated headers, which prints a
// #pragma message on every compile; the header is Boost's business, not ours.
#ifndef BOOST_ALLOW_DEPRECATED_HEADERS
#define BOOST_ALLOW_DEPRECATED_HEADERS
#endif
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

namespace mobidock::planning {
namespace {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint>;

NoGoPolygon box(double x0, double y0, double x1, double y1, const char* name = "") {
  NoGoPolygon p;
  p.vertices_in_local = {Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)};
  p.name = name;
  return p;
}

Restrictions openWater() {
  Restrictions r;
  r.tether.length_m = 2000.0;
  r.site.max_distance_m = 2000.0;
  return r;
}

// Every metre of the path, against the restrictions themselves: inside both true discs by the
// clearance, and at least the clearance from every no-go polygon (Boost's point-polygon
// distance is 0 inside it). `tol` [m] covers the polygon approximations of the negotiation
// (chords of the discs are inside them; the round joins of the erosion at most
// clearance (1 - cos(pi / 64)) = 0.012 m for 10 m).
void expectPathInsideRestrictions(const Path& path, const Restrictions& r, const NegotiationParams& p,
                                  double tol = 0.05) {
  std::vector<BPolygon> no_go;
  for (const NoGoPolygon& ng : r.no_go) {
    BPolygon poly;
    for (const Vec2& v : ng.vertices_in_local) bg::append(poly.outer(), BPoint(v.x(), v.y()));
    bg::correct(poly);
    no_go.push_back(poly);
  }
  const double total = path.totalLength();
  ASSERT_GT(total, 0.0);
  const int n = static_cast<int>(std::ceil(total)) + 1;
  for (int i = 0; i < n; ++i) {
    const Vec2 q = path.pointAt(std::min(total, static_cast<double>(i)));
    ASSERT_LE((q - r.tether.sv_position_in_local).norm(), r.tether.length_m - p.clearance_m + tol) << "s = " << i;
    ASSERT_LE((q - r.site.centre_in_local).norm(), r.site.max_distance_m - p.clearance_m + tol) << "s = " << i;
    for (std::size_t k = 0; k < no_go.size(); ++k) {
      ASSERT_GE(bg::distance(BPoint(q.x(), q.y()), no_go[k]), p.clearance_m - tol) << "s = " << i << ", no_go " << k;
    }
  }
}

TEST(PlanningNegotiation, RequiredLengthIsLeadInPlusSpeedTimesTimeWithMargin) {
  NegotiationParams p;
  p.lead_in_m = 30.0;
  p.expected_docking_time_s = 300.0;
  p.time_margin = 0.5;
  EXPECT_DOUBLE_EQ(requiredLength(1.0, p), 30.0 + 1.0 * 300.0 * 1.5);  // 480 m
  p.time_margin = 0.0;
  p.lead_in_m = 0.0;
  EXPECT_DOUBLE_EQ(requiredLength(0.8, p), 240.0);
}

TEST(PlanningNegotiation, DockingSpeedIsTheTauvSpeedClampedIntoBothRanges) {
  Restrictions r;
  r.ds = {0.2, 1.5, 5.0};
  r.tauv = {0.5, 2.5, 10.0};
  TauvSituation t;
  t.speed_mps = 1.0;
  EXPECT_DOUBLE_EQ(dockingSpeed(r, t), 1.0);
  t.speed_mps = 2.0;  // faster than the DS can go
  EXPECT_DOUBLE_EQ(dockingSpeed(r, t), 1.5);
  t.speed_mps = 0.1;  // slower than the TAUV holds course
  EXPECT_DOUBLE_EQ(dockingSpeed(r, t), 0.5);
}

TEST(PlanningNegotiation, DiscPolygonIsTheInscribedRegularPolygon) {
  Restrictions r;
  r.tether.sv_position_in_local = Vec2(30, -40);
  r.tether.length_m = 200.0;
  r.site.max_distance_m = 5000.0;  // the tether disc alone
  NegotiationParams p;
  p.clearance_m = 0.0;
  p.disc_vertices = 64;
  const Area a = availableArea(r, p);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(a[0].outer.size(), 64u);
  EXPECT_TRUE(a[0].holes.empty());
  BPolygon poly;
  for (const Vec2& v : a[0].outer) {
    EXPECT_NEAR((v - r.tether.sv_position_in_local).norm(), 200.0, 1e-9);
    bg::append(poly.outer(), BPoint(v.x(), v.y()));
  }
  bg::correct(poly);
  // Area of a regular n-gon of circumradius r: (n / 2) r^2 sin(2 pi / n).
  EXPECT_NEAR(bg::area(poly), 32.0 * 200.0 * 200.0 * std::sin(2.0 * kPi / 64.0), 1e-6);
}

TEST(PlanningNegotiation, OpenWaterGivesTheLineAlongTheTauvsCourseFromItsPosition) {
  const Restrictions r = openWater();
  TauvSituation t;
  t.position_in_local = Vec2(10, -20);
  t.yaw_rad = 0.5;
  t.speed_mps = 1.0;
  t.depth_m = 15.0;
  const NegotiationParams p;
  const NegotiationResult res = negotiate(r, t, p);
  ASSERT_TRUE(res.accepted()) << res.detail;
  EXPECT_EQ(res.kind, PathKind::kLine);
  ASSERT_EQ(res.path.count, 1);
  const PathSegment& s = res.path.segments[0];
  EXPECT_EQ(s.kind, SegmentKind::kLine);
  EXPECT_EQ(s.start_in_local, t.position_in_local);
  EXPECT_DOUBLE_EQ(s.start_yaw_rad, 0.5);
  EXPECT_DOUBLE_EQ(s.length_m, 30.0 + 300.0 * 1.5);
  EXPECT_DOUBLE_EQ(s.depth_m, 15.0);
  EXPECT_EQ(res.line_candidates_tested, 1);  // the first candidate fits and nothing can beat it
  EXPECT_TRUE(res.path.validate());
  expectPathInsideRestrictions(res.path, r, p);
  EXPECT_EQ(res.path_wgs84.count, 0);  // no tangent plane given
  // With one, the WGS-84 form comes along (its conversion is tested in path_test.cpp).
  const geo::LocalTangentPlane ltp({53.5, 8.1, 0.0});
  const NegotiationResult with_wgs84 = negotiate(r, t, p, &ltp);
  ASSERT_EQ(with_wgs84.path_wgs84.count, 1);
  EXPECT_NEAR((ltp.toLocal(with_wgs84.path_wgs84.segments[0].start).head<2>() - s.start_in_local).norm(), 0.0, 1e-6);
}

// A north-south strait 40 m wide between two land masses; the TAUV crosses it heading east.
// With 10 m clearance 20 m of width is left, so only a line within atan(20 / 480) = 2.4 deg of
// north or south fits.
Restrictions strait() {
  Restrictions r;
  r.tether.length_m = 400.0;
  r.site.max_distance_m = 400.0;
  r.ds.min_turn_radius_m = 15.0;
  r.tauv.min_turn_radius_m = 20.0;  // circles need 40 m + clearance: no circle fits the strait
  r.no_go = {box(-600, -600, -20, 600, "west shore"), box(20, -600, 600, 600, "east shore")};
  return r;
}

TEST(PlanningNegotiation, NarrowStraitLineFoundBySearchLiesInside) {
  const Restrictions r = strait();
  TauvSituation t;
  t.position_in_local = Vec2(0, -50);
  t.yaw_rad = 0.0;  // east, across the strait
  const NegotiationParams p;
  const NegotiationResult res = negotiate(r, t, p);
  ASSERT_TRUE(res.accepted()) << res.detail;
  ASSERT_EQ(res.kind, PathKind::kLine);
  const PathSegment& s = res.path.segments[0];
  EXPECT_LE(std::abs(std::abs(s.start_yaw_rad) - 0.5 * kPi), std::atan(20.0 / 480.0) + 1e-9) << s.start_yaw_rad;
  EXPECT_LE(std::abs(s.start_in_local.x()), 10.0 + 1e-9);
  EXPECT_GT(res.line_candidates_tested, 1);
  EXPECT_LE(res.line_candidates_tested, p.max_line_candidates);
  expectPathInsideRestrictions(res.path, r, p);
}

TEST(PlanningNegotiation, LineSearchStopsAtItsCandidateBound) {
  const Restrictions r = strait();
  TauvSituation t;
  t.position_in_local = Vec2(0, -50);
  NegotiationParams p;
  p.max_line_candidates = 1;  // only the TAUV's own course is examined, and it crosses the shore
  const NegotiationResult res = negotiate(r, t, p);
  EXPECT_EQ(res.line_candidates_tested, 1);
  EXPECT_EQ(res.rejection, Rejection::kNoneFits) << res.detail;
}

// A 140 m x 140 m basin walled in on all sides: 120 m x 120 m after the clearance, no line of
// 480 m, but circles of radius 2 * 20 = 40 m do.
Restrictions boxedIn() {
  Restrictions r = openWater();
  r.tauv.min_turn_radius_m = 20.0;
  r.tether.length_m = 500.0;  // the disc lies inside the walls' outer edge at 600 m: only the basin is left
  r.no_go = {box(-600, -600, 600, -70), box(-600, 70, 600, 600), box(-600, -70, -70, 70), box(70, -70, 600, 70)};
  return r;
}

TEST(PlanningNegotiation, BoxedInAreaGivesStackedCircles) {
  const Restrictions r = boxedIn();
  TauvSituation t;
  t.position_in_local = Vec2(-20, 10);
  t.yaw_rad = 1.0;
  const NegotiationParams p;
  const NegotiationResult res = negotiate(r, t, p);
  ASSERT_TRUE(res.accepted()) << res.detail;
  ASSERT_EQ(res.kind, PathKind::kCircles);
  EXPECT_DOUBLE_EQ(res.circle_radius_m, 40.0);  // the preferred radius fits: 2 * R_min
  const double lap = 2.0 * kPi * 40.0;
  EXPECT_EQ(res.laps, static_cast<int>(std::ceil(480.0 / lap)));  // 2
  ASSERT_EQ(res.path.count, res.laps);
  EXPECT_NEAR(res.path.totalLength(), 480.0, 1e-9);
  for (int i = 0; i < res.path.count; ++i) {
    EXPECT_EQ(res.path.segments[i].kind, SegmentKind::kArc);
    EXPECT_DOUBLE_EQ(std::abs(res.path.segments[i].signed_radius_m), 40.0);
  }
  EXPECT_TRUE(res.path.validate(1e-6, 1e-9)) << res.path.validate().message();
  expectPathInsideRestrictions(res.path, r, p);
}

TEST(PlanningNegotiation, CirclesShrinkTowardsTheMinimumTurnRadius) {
  Restrictions r = boxedIn();
  r.tauv.min_turn_radius_m = 30.0;  // preferred 2 * 30 = 60 m
  NegotiationParams p;
  p.circle_radius_steps = 4;  // 60, 50, 40, 30
  TauvSituation t;
  const NegotiationResult res = negotiate(r, t, p);
  ASSERT_TRUE(res.accepted()) << res.detail;
  ASSERT_EQ(res.kind, PathKind::kCircles);
  // 60 m needs all 120 m (the centre region is a point): 50 m is the largest that fits.
  EXPECT_DOUBLE_EQ(res.circle_radius_m, 50.0);
  expectPathInsideRestrictions(res.path, r, p);
}

TEST(PlanningNegotiation, ImpossibleAreaIsRejectedAsNoneFits) {
  Restrictions r = boxedIn();
  r.tauv.min_turn_radius_m = 70.0;  // a 140 m circle cannot fit 120 m
  TauvSituation t;
  const NegotiationResult res = negotiate(r, t, NegotiationParams());
  EXPECT_FALSE(res.accepted());
  EXPECT_EQ(res.rejection, Rejection::kNoneFits);
  EXPECT_EQ(res.kind, PathKind::kNone);
  EXPECT_EQ(res.path.count, 0);
  EXPECT_GT(res.area_m2, 0.0);
  EXPECT_NE(res.detail.find("radius 70"), std::string::npos) << res.detail;
}

TEST(PlanningNegotiation, NoGoCoveringEverythingIsRejectedAsAreaEmpty) {
  Restrictions r;
  r.tether.length_m = 100.0;
  r.no_go = {box(-200, -200, 200, 200, "exclusion zone")};
  const NegotiationResult res = negotiate(r, TauvSituation(), NegotiationParams());
  EXPECT_EQ(res.rejection, Rejection::kAreaEmpty);
  EXPECT_TRUE(res.area.empty());
}

TEST(PlanningNegotiation, ClearanceWiderThanTheAreaIsRejectedAsAreaEmpty) {
  Restrictions r;
  r.tether.length_m = 50.0;
  NegotiationParams p;
  p.clearance_m = 60.0;
  EXPECT_EQ(negotiate(r, TauvSituation(), p).rejection, Rejection::kAreaEmpty);
}

TEST(PlanningNegotiation, TetherAndSiteThatDoNotOverlapAreRejectedAsAreaEmpty) {
  Restrictions r;
  r.tether.sv_position_in_local = Vec2(1000, 0);
  r.tether.length_m = 200.0;
  r.site.max_distance_m = 500.0;
  EXPECT_EQ(negotiate(r, TauvSituation(), NegotiationParams()).rejection, Rejection::kAreaEmpty);
}

TEST(PlanningNegotiation, DisjointSpeedRangesAreRejected) {
  Restrictions r = openWater();
  r.ds = {0.1, 0.5, 5.0};
  r.tauv = {0.8, 2.0, 10.0};
  const NegotiationResult res = negotiate(r, TauvSituation(), NegotiationParams());
  EXPECT_EQ(res.rejection, Rejection::kSpeedRangesDisjoint);
  EXPECT_NE(res.detail.find("TAUV"), std::string::npos);
}

TEST(PlanningNegotiation, TooManyLapsAreRejectedAsPathTooLong) {
  Restrictions r = boxedIn();
  NegotiationParams p;
  p.expected_docking_time_s = 3000.0;  // 4530 m: 4530 / (2 pi 40) = 18.02, so 19 laps
  const NegotiationResult res = negotiate(r, TauvSituation(), p);
  EXPECT_EQ(res.rejection, Rejection::kPathTooLong);
  EXPECT_EQ(res.laps, 19);
}

TEST(PlanningNegotiation, InvalidInputIsRejectedWithTheFieldNamed) {
  NegotiationParams p;
  p.heading_count = 2;
  NegotiationResult res = negotiate(openWater(), TauvSituation(), p);
  EXPECT_EQ(res.rejection, Rejection::kInvalidInput);
  EXPECT_NE(res.detail.find("heading_count"), std::string::npos) << res.detail;
  Restrictions r = openWater();
  r.tauv.min_turn_radius_m = -1.0;
  res = negotiate(r, TauvSituation(), NegotiationParams());
  EXPECT_EQ(res.rejection, Rejection::kInvalidInput);
  EXPECT_NE(res.detail.find("tauv.min_turn_radius_m"), std::string::npos) << res.detail;
  TauvSituation t;
  t.speed_mps = std::nan("");
  res = negotiate(openWater(), t, NegotiationParams());
  EXPECT_NE(res.detail.find("tauv_situation.speed_mps"), std::string::npos) << res.detail;
  // A stationary TAUV with no lead-in needs no length at all: rejected, not a zero-length line.
  r = openWater();
  r.ds.min_speed_mps = 0.0;
  r.tauv.min_speed_mps = 0.0;
  t = TauvSituation();
  t.speed_mps = 0.0;
  p = NegotiationParams();
  p.lead_in_m = 0.0;
  EXPECT_EQ(negotiate(r, t, p).rejection, Rejection::kInvalidInput);
}

TEST(PlanningNegotiation, EveryRejectionHasAName) {
  EXPECT_STREQ(toString(Rejection::kNone), "none");
  EXPECT_STREQ(toString(Rejection::kInvalidInput), "invalid_input");
  EXPECT_STREQ(toString(Rejection::kSpeedRangesDisjoint), "speed_ranges_disjoint");
  EXPECT_STREQ(toString(Rejection::kAreaEmpty), "area_empty");
  EXPECT_STREQ(toString(Rejection::kNoneFits), "none_fits");
  EXPECT_STREQ(toString(Rejection::kPathTooLong), "path_too_long");
  EXPECT_STREQ(toString(PathKind::kCircles), "circles");
}

// Seeded random worlds: 2 to 8 random triangles and boxes, random tether and site, the TAUV
// anywhere. Every accepted path is checked against the raw restrictions; then a unicycle
// (10 m turn radius, heading gain 0.5 1/s, the follower's feed-forward) flies it, and once it
// is within 0.5 m of the path and on the set course its track must keep at least clearance - 1 m from every no-go
// polygon and stay inside the discs by as much.
TEST(PlanningNegotiation, RandomWorldsPathsAndFollowedTracksStayInside) {
  std::mt19937 rng(20261215);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  NegotiationParams p;
  p.expected_docking_time_s = 200.0;  // L = 30 + 300 = 330 m at 1 m/s: lines and circles both occur
  int lines = 0, circles = 0, rejected = 0;
  for (int c = 0; c < 60; ++c) {
    Restrictions r;
    r.tether.sv_position_in_local = Vec2(50 * u(rng), 50 * u(rng));
    r.tether.length_m = 200.0 + 80.0 * u(rng);
    r.site.max_distance_m = 250.0 + 80.0 * u(rng);
    r.tauv.min_turn_radius_m = 10.0;
    const int n = 2 + static_cast<int>(std::floor(3.5 * (u(rng) + 1.0)));
    for (int k = 0; k < n; ++k) {
      const Vec2 centre(250 * u(rng), 250 * u(rng));
      NoGoPolygon ng;
      if (k % 2 == 0) {
        const double w = 30 + 50 * std::abs(u(rng)), h = 40 + 200 * std::abs(u(rng));
        ng = box(centre.x() - w, centre.y() - h, centre.x() + w, centre.y() + h);
      } else {
        for (int v = 0; v < 3; ++v) ng.vertices_in_local.push_back(centre + 150.0 * Vec2(u(rng), u(rng)));
        if (!ng.validate(0)) continue;  // a degenerate triangle
      }
      r.no_go.push_back(ng);
    }
    TauvSituation t;
    t.position_in_local = Vec2(200 * u(rng), 200 * u(rng));
    t.yaw_rad = kPi * u(rng);
    const NegotiationResult res = negotiate(r, t, p);
    if (!res.accepted()) {
      ++rejected;
      EXPECT_TRUE(res.rejection == Rejection::kNoneFits || res.rejection == Rejection::kAreaEmpty) << res.detail;
      continue;
    }
    (res.kind == PathKind::kLine ? lines : circles)++;
    SCOPED_TRACE("case " + std::to_string(c) + ": " + res.detail);
    ASSERT_TRUE(res.path.validate(1e-6, 1e-9));
    EXPECT_NEAR(res.path.totalLength(), res.required_length_m, 1e-6);
    expectPathInsideRestrictions(res.path, r, p);

    PathFollower f;
    ASSERT_TRUE(f.configure(PathFollowerParams()));
    ASSERT_TRUE(f.setPath(res.path, res.docking_speed_mps));
    // Start on the path's first point with the TAUV's own yaw (the TAUV was sent there).
    Vec2 q = res.path.segments[0].start_in_local;
    double yaw = t.yaw_rad;
    bool captured = false;
    std::vector<Vec2> pts;  // the followed track after capture, every second
    for (int k = 0; k < 20000; ++k) {
      FollowerInput in;
      in.position_in_local = q;
      in.yaw_rad = yaw;
      const FollowerOutput o = f.step(in);
      if (o.status == FollowerStatus::kFinished) break;
      captured = captured ||
                 (std::abs(o.cross_track_m) < 0.5 && std::abs(geo::wrapAngle(o.yaw_setpoint_rad - yaw)) < 0.05);
      if (captured && k % 10 == 0) pts.push_back(q);
      const double v = o.speed_setpoint_mps, dt = 0.1;
      const double rate = std::clamp(o.yaw_rate_feedforward_radps + 0.5 * geo::wrapAngle(o.yaw_setpoint_rad - yaw),
                                     -v / 10.0, v / 10.0);
      yaw = geo::wrapAngle(yaw + rate * dt);
      q += v * dt * Vec2(std::cos(yaw), std::sin(yaw));
    }
    ASSERT_TRUE(captured);
    for (const Vec2& x : pts) {
      ASSERT_LE((x - r.tether.sv_position_in_local).norm(), r.tether.length_m - p.clearance_m + 1.0);
      ASSERT_LE((x - r.site.centre_in_local).norm(), r.site.max_distance_m - p.clearance_m + 1.0);
      for (const NoGoPolygon& ng : r.no_go) {
        BPolygon poly;
        for (const Vec2& v : ng.vertices_in_local) bg::append(poly.outer(), BPoint(v.x(), v.y()));
        bg::correct(poly);
        ASSERT_GE(bg::distance(BPoint(x.x(), x.y()), poly), p.clearance_m - 1.0);
      }
    }
  }
  // The worlds exercise both kinds (fixed seed: 31 lines, 29 circles, 0 rejected; the
  // rejections have their own tests above).
  EXPECT_GE(lines, 10);
  EXPECT_GE(circles, 10);
  std::printf("random worlds: %d lines, %d circles, %d rejected\n", lines, circles, rejected);
}

// ---- validate(), every branch ---------------------------------------------------------

void expectInvalid(const Status& s, const char* field) {
  EXPECT_FALSE(s);
  EXPECT_NE(s.message().find(field), std::string::npos) << "wanted '" << field << "' in: " << s.message();
}

TEST(PlanningValidate, VehicleLimits) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(VehicleLimits().validate("ds."));
  VehicleLimits v;
  v.min_speed_mps = -0.1;
  expectInvalid(v.validate("ds."), "ds.min_speed_mps");
  v = VehicleLimits();
  v.min_speed_mps = nan;
  expectInvalid(v.validate("ds."), "ds.min_speed_mps");
  v = VehicleLimits();
  v.max_speed_mps = 0.0;
  expectInvalid(v.validate("tauv."), "tauv.max_speed_mps");
  v = VehicleLimits();
  v.max_speed_mps = v.min_speed_mps;
  expectInvalid(v.validate("tauv."), "tauv.max_speed_mps must be > tauv.min_speed_mps");
  v = VehicleLimits();
  v.min_turn_radius_m = 0.0;
  expectInvalid(v.validate("tauv."), "tauv.min_turn_radius_m");
}

TEST(PlanningValidate, TetherAndSite) {
  EXPECT_TRUE(TetherLimit().validate());
  EXPECT_TRUE(MissionSite().validate());
  TetherLimit t;
  t.sv_position_in_local.y() = std::numeric_limits<double>::infinity();
  expectInvalid(t.validate(), "tether.sv_position_in_local");
  t = TetherLimit();
  t.length_m = 0.0;
  expectInvalid(t.validate(), "tether.length_m");
  MissionSite s;
  s.centre_in_local.x() = 2.0e6;
  expectInvalid(s.validate(), "site.centre_in_local");
  s = MissionSite();
  s.max_distance_m = -5.0;
  expectInvalid(s.validate(), "site.max_distance_m");
}

TEST(PlanningValidate, NoGoPolygon) {
  EXPECT_TRUE(box(0, 0, 1, 1).validate(0));
  NoGoPolygon p = box(0, 0, 1, 1);
  p.vertices_in_local.push_back(p.vertices_in_local.front());  // closed form: accepted
  EXPECT_TRUE(p.validate(0));
  std::reverse(p.vertices_in_local.begin(), p.vertices_in_local.end());  // other orientation
  EXPECT_TRUE(p.validate(0));
  p.vertices_in_local = {Vec2(0, 0), Vec2(1, 0)};
  expectInvalid(p.validate(3), "no_go[3].vertices_in_local needs at least 3 vertices, got 2");
  p.vertices_in_local = {Vec2(0, 0), Vec2(1, 0), Vec2(0, 0)};  // a triangle that is really 2 points
  expectInvalid(p.validate(0), "at least 3 vertices");
  p = box(0, 0, 1, 1, "lane A");
  p.vertices_in_local[2].x() = std::nan("");
  expectInvalid(p.validate(1), "no_go[1] (lane A).vertices_in_local[2]");
  p.vertices_in_local = {Vec2(0, 0), Vec2(1, 1), Vec2(1, 0), Vec2(0, 1)};  // a bow tie
  expectInvalid(p.validate(0), "not a simple polygon");
  p.vertices_in_local = {Vec2(0, 0), Vec2(1, 1), Vec2(2, 2)};  // collinear
  expectInvalid(p.validate(0), "no_go[0] (lane A).vertices_in_local is not a simple polygon");
}

TEST(PlanningValidate, Restrictions) {
  EXPECT_TRUE(Restrictions().validate());
  Restrictions r;
  r.ds.min_turn_radius_m = 0.0;
  expectInvalid(r.validate(), "ds.min_turn_radius_m");
  r = Restrictions();
  r.tauv.max_speed_mps = 50.0;
  expectInvalid(r.validate(), "tauv.max_speed_mps");
  r = Restrictions();
  r.tether.length_m = 0.0;
  expectInvalid(r.validate(), "tether.length_m");
  r = Restrictions();
  r.site.max_distance_m = 0.0;
  expectInvalid(r.validate(), "site.max_distance_m");
  r = Restrictions();
  r.no_go = {box(0, 0, 1, 1), NoGoPolygon()};
  expectInvalid(r.validate(), "no_go[1]");
  r = Restrictions();
  r.no_go.assign(Restrictions::kMaxNoGo + 1, box(0, 0, 1, 1));
  expectInvalid(r.validate(), "at most 64");
}

TEST(PlanningValidate, NegotiationParamsEveryField) {
  EXPECT_TRUE(NegotiationParams().validate());
  struct Case {
    const char* field;
    void (*set)(NegotiationParams&);
  };
  const Case cases[] = {
      {"disc_vertices", [](NegotiationParams& p) { p.disc_vertices = 4; }},
      {"clearance_m", [](NegotiationParams& p) { p.clearance_m = -1.0; }},
      {"expected_docking_time_s", [](NegotiationParams& p) { p.expected_docking_time_s = 0.0; }},
      {"time_margin", [](NegotiationParams& p) { p.time_margin = std::nan(""); }},
      {"lead_in_m", [](NegotiationParams& p) { p.lead_in_m = -1.0; }},
      {"heading_count", [](NegotiationParams& p) { p.heading_count = 1000; }},
      {"grid_points_per_axis", [](NegotiationParams& p) { p.grid_points_per_axis = 1; }},
      {"max_line_candidates", [](NegotiationParams& p) { p.max_line_candidates = 0; }},
      {"heading_weight", [](NegotiationParams& p) { p.heading_weight = -0.5; }},
      {"circle_radius_factor", [](NegotiationParams& p) { p.circle_radius_factor = 0.9; }},
      {"circle_radius_steps", [](NegotiationParams& p) { p.circle_radius_steps = 0; }},
      {"circle_vertices", [](NegotiationParams& p) { p.circle_vertices = 7; }},
  };
  for (const Case& c : cases) {
    NegotiationParams p;
    c.set(p);
    expectInvalid(p.validate(), c.field);
  }
}

TEST(PlanningValidate, TauvSituationEveryField) {
  EXPECT_TRUE(TauvSituation().validate());
  TauvSituation t;
  t.position_in_local.x() = std::nan("");
  expectInvalid(t.validate(), "tauv_situation.position_in_local");
  t = TauvSituation();
  t.yaw_rad = std::numeric_limits<double>::infinity();
  expectInvalid(t.validate(), "tauv_situation.yaw_rad");
  t = TauvSituation();
  t.speed_mps = -1.0;
  expectInvalid(t.validate(), "tauv_situation.speed_mps");
  t = TauvSituation();
  t.depth_m = -1.0;
  expectInvalid(t.validate(), "tauv_situation.depth_m");
}

}  // namespace
}  // namespace mobidock::planning
