// SPDX-License-Identifier: Apache-2.0
// The SV's trajectory check with its bounding-box pre-test and its per-step budget gives the
// verdict of the exact check it replaced: every sample against every no-go polygon with
// Boost.Geometry (the reference below), on many random worlds, including polygons that graze
// a sample within its margin to well below a micrometre.
#include "mobidock/onboard/sv_onboard.hpp"

#include "mobidock/planning/trajectory_message.hpp"

#ifndef BOOST_ALLOW_DEPRECATED_HEADERS
#define BOOST_ALLOW_DEPRECATED_HEADERS
#endif
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <vector>

namespace mobidock::onboard {
namespace {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint>;
using protocol::Reason;
constexpr double kPi = 3.14159265358979323846;

// The check as it was before the pre-test: each sample h apart (n = ceil(L / step), at most
// kMaxSamplesPerSegment) must keep h / 2 inside the tether and the site and be neither in nor
// within h / 2 of any no-go polygon.
SvCheck referenceCheck(const SvOnboardParams& p, const protocol::Trajectory& t, double sv_x, double sv_y) {
  SvCheck c;
  c.done = true;
  c.passed = true;
  c.subject = protocol::MsgType::kTrajectory;
  std::vector<BPolygon> polys;
  for (const planning::NoGoPolygon& g : p.no_go) {
    BPolygon b;
    for (const planning::Vec2& v : g.vertices_in_local) bg::append(b.outer(), BPoint(v.x(), v.y()));
    bg::correct(b);
    polys.push_back(b);
  }
  planning::Path path;
  if (!planning::fromTrajectoryMessage(t, path, 1e300, 1e300).isOk()) {
    c.passed = false;
    c.reason = Reason::kTrajectoryInfeasible;
    return c;
  }
  for (int i = 0; i < path.count; ++i) {
    const planning::PathSegment& s = path.segments[static_cast<std::size_t>(i)];
    const int n = std::clamp(static_cast<int>(std::ceil(s.length_m / p.check_step_m)), 1, kMaxSamplesPerSegment);
    const double h = s.length_m / n;
    const double m = 0.5 * h;
    c.spacing_m = std::max(c.spacing_m, h);
    for (int k = 0; k <= n; ++k) {
      const planning::Vec2 q = s.pointAt(s.length_m * k / n);
      Reason why = Reason::kNone;
      if (std::hypot(q.x() - sv_x, q.y() - sv_y) > p.tether_length_m - m)
        why = Reason::kTether;
      else if (std::hypot(q.x() - p.site_x_m, q.y() - p.site_y_m) > p.site_radius_m - m)
        why = Reason::kMissionSite;
      else
        for (const BPolygon& b : polys)
          if (bg::covered_by(BPoint(q.x(), q.y()), b) || bg::distance(BPoint(q.x(), q.y()), b) <= m) {
            why = Reason::kBorder;
            break;
          }
      if (why != Reason::kNone) {
        c.passed = false;
        c.reason = why;
        c.worst_x_m = q.x();
        c.worst_y_m = q.y();
        return c;
      }
    }
  }
  if (c.spacing_m > p.check_step_m) {
    c.passed = false;
    c.needs_human = true;
    c.reason = Reason::kTrajectoryInfeasible;
  }
  return c;
}

void expectSame(const SvCheck& a, const SvCheck& ref, int world) {
  EXPECT_EQ(a.passed, ref.passed) << "world " << world;
  EXPECT_EQ(a.reason, ref.reason) << "world " << world;
  EXPECT_EQ(a.needs_human, ref.needs_human) << "world " << world;
  EXPECT_EQ(a.worst_x_m, ref.worst_x_m) << "world " << world;
  EXPECT_EQ(a.worst_y_m, ref.worst_y_m) << "world " << world;
  EXPECT_EQ(a.spacing_m, ref.spacing_m) << "world " << world;
}

// A joined path of 1..16 random lines and arcs from near the origin.
protocol::Trajectory randomPath(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  protocol::Trajectory t;
  t.id = 1;
  t.count = static_cast<std::uint8_t>(1 + rng() % protocol::kMaxPathSegments);
  planning::Vec2 at(200.0 * u(rng) - 100.0, 200.0 * u(rng) - 100.0);
  double yaw = 2.0 * kPi * u(rng) - kPi;
  for (std::size_t i = 0; i < t.count; ++i) {
    planning::PathSegment s;
    s.start_in_local = at;
    s.start_yaw_rad = yaw;
    s.length_m = 5.0 + 295.0 * u(rng);
    if (u(rng) < 0.4) {
      s.kind = planning::SegmentKind::kArc;
      s.signed_radius_m = (u(rng) < 0.5 ? -1.0 : 1.0) * (20.0 + 200.0 * u(rng));
    }
    t.segments[i] = protocol::PathSegment{
        s.kind == planning::SegmentKind::kArc ? protocol::SegmentKind::kArc : protocol::SegmentKind::kLine,
        at.x(),
        at.y(),
        yaw,
        s.length_m,
        s.signed_radius_m,
        10.0};
    at = s.end();
    yaw = s.endYaw();
  }
  return t;
}

// A random star-shaped polygon of 3..40 vertices about (cx, cy).
planning::NoGoPolygon randomPolygon(std::mt19937_64& rng, double cx, double cy) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  planning::NoGoPolygon g;
  g.name = "random";
  const std::size_t n = 3 + rng() % 38;
  const double r0 = 5.0 + 80.0 * u(rng);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * (static_cast<double>(i) + 0.8 * u(rng)) / static_cast<double>(n);
    const double r = r0 * (0.3 + 0.7 * u(rng));
    g.vertices_in_local.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
  }
  return g;
}

// A thin triangle whose edge (p0, p1) lies `gap` m beyond the margin of the sample at `q`
// (which stands for `margin` m about it), on the side `normal` points to: its bounding box
// comes as near as the edge.
planning::NoGoPolygon grazing(const planning::Vec2& q, const planning::Vec2& normal, double margin, double gap) {
  const planning::Vec2 tangent(-normal.y(), normal.x());
  const planning::Vec2 c = q + (margin + gap) * normal;
  planning::NoGoPolygon g;
  g.name = "graze";
  g.vertices_in_local = {c - 3.0 * tangent, c + 3.0 * tangent, c + 2.0 * normal};
  return g;
}

TEST(SvCheckEquivalence, PreTestedCheckGivesTheExactVerdictOnRandomWorlds) {
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr int kWorlds = 2000;
  int failed_border = 0, graze_worlds = 0, passed = 0;
  for (int w = 0; w < kWorlds; ++w) {
    SvOnboardParams p;
    p.tether_length_m = 300.0 + 3000.0 * u(rng);
    p.site_radius_m = 500.0 + 5000.0 * u(rng);
    p.check_step_m = 4.0 + 8.0 * u(rng);
    const protocol::Trajectory t = randomPath(rng);
    planning::Path path;
    ASSERT_TRUE(planning::fromTrajectoryMessage(t, path, 1e-6, 1e-6).isOk());
    const std::size_t polys = rng() % (kMaxNoGoPolygons + 1);
    for (std::size_t i = 0; i < polys; ++i) {
      const planning::Vec2 near = path.pointAt(path.totalLength() * u(rng));
      p.no_go.push_back(randomPolygon(rng, near.x() + 300.0 * u(rng) - 150.0, near.y() + 300.0 * u(rng) - 150.0));
    }
    if (w % 3 == 0 && p.no_go.size() < kMaxNoGoPolygons) {
      // A polygon grazing one sample within its margin: gaps from 1 mm inside to 1 mm outside.
      ++graze_worlds;
      const planning::PathSegment& s = path.segments[rng() % static_cast<std::size_t>(path.count)];
      const int n = std::clamp(static_cast<int>(std::ceil(s.length_m / p.check_step_m)), 1, kMaxSamplesPerSegment);
      const int k = static_cast<int>(rng() % static_cast<std::uint64_t>(n + 1));
      // Half of them square to the axes, so that the bounding box's edge is the polygon's
      // edge and the pre-test itself is at its limit; the others across the path.
      const double yaw = u(rng) < 0.5 ? 0.5 * kPi * static_cast<double>(rng() % 4)
                                      : s.yawAt(s.length_m * k / n) + (u(rng) < 0.5 ? 0.5 : -0.5) * kPi;
      const double gaps[] = {-1e-3, -1e-7, -1e-9, 0.0, 1e-9, 1e-7, 1e-3};
      p.no_go.push_back(grazing(s.pointAt(s.length_m * k / n), planning::Vec2(std::cos(yaw), std::sin(yaw)),
                                0.5 * s.length_m / n, gaps[rng() % 7]));
    }
    const double sv_x = 100.0 * u(rng) - 50.0, sv_y = 100.0 * u(rng) - 50.0;
    auto sv = std::make_unique<SvOnboard>();
    ASSERT_TRUE(sv->configure(p).isOk()) << sv->configure(p).message();
    const SvCheck ref = referenceCheck(p, t, sv_x, sv_y);
    expectSame(sv->checkTrajectory(t, sv_x, sv_y), ref, w);
    // Spread over calls of a small budget: the same verdict.
    SvTetherCentres centres;
    centres.xy[0] = {sv_x, sv_y};
    centres.count = 1;
    SvCheckJob job;
    sv->beginCheck(t, centres, job);
    std::uint32_t calls = 0;
    while (!sv->advanceCheck(job, 1 + rng() % 2000)) ASSERT_LT(++calls, 100000u);
    expectSame(job.result, ref, w);
    if (ref.passed) ++passed;
    if (ref.reason == Reason::kBorder) ++failed_border;
  }
  // The worlds cover both verdicts and the borders (not all pass, not all fail).
  EXPECT_GT(passed, kWorlds / 10);
  EXPECT_GT(failed_border, kWorlds / 10);
  EXPECT_GT(graze_worlds, kWorlds / 4);
}

// The grazing cases alone, exactly: an edge at the margin is a border (distance <= margin),
// a micrometre beyond it is not.
TEST(SvCheckEquivalence, AnEdgeAtTheMarginIsABorderAndAMicrometreBeyondIsNot) {
  protocol::Trajectory t;
  t.count = 1;
  t.segments[0] = protocol::PathSegment{protocol::SegmentKind::kLine, 0.0, 0.0, 0.0, 100.0, 0.0, 10.0};
  SvOnboardParams p;  // step 5 m: samples at x = 0, 5, ..., 100, each clearing 2.5 m
  p.tether_length_m = 1000.0;
  for (double gap : {0.0, 1e-6}) {
    p.no_go = {grazing(planning::Vec2(50.0, 0.0), planning::Vec2(0.0, 1.0), 2.5, gap)};
    auto sv = std::make_unique<SvOnboard>();
    ASSERT_TRUE(sv->configure(p).isOk());
    const SvCheck c = sv->checkTrajectory(t, 0.0, 0.0);
    expectSame(c, referenceCheck(p, t, 0.0, 0.0), 0);
    EXPECT_EQ(c.passed, gap > 0.0) << gap;
  }
}

// Polygons shaped as brackets about the path: every sample lies in every bounding box, so
// every sample is tested exactly against every polygon (the work bound). Spread with the
// step's budget, the check takes more than one call, at most kCheckMaxSteps, and no call
// spends more than the budget plus one sample's worst.
TEST(SvCheckEquivalence, WorstCaseIsSpreadOverAtMostTheStatedSteps) {
  SvOnboardParams p;
  p.tether_length_m = 1e5;
  p.site_radius_m = 1e6;
  const double len = kMaxSamplesPerSegment * p.check_step_m;
  const double end = len * protocol::kMaxPathSegments;
  for (std::size_t i = 0; i < kMaxNoGoPolygons; ++i) {
    const double y0 = 50.0 + 10.0 * static_cast<double>(i);  // a U open to the west about y = 0
    planning::NoGoPolygon g;
    g.name = "bracket";
    const std::size_t along = kMaxNoGoVertices - 7;
    for (std::size_t k = 0; k < along; ++k)  // the inner lower edge, many vertices
      g.vertices_in_local.emplace_back(-100.0 + (end + 300.0) * static_cast<double>(k) / (along - 1), -y0);
    g.vertices_in_local.emplace_back(end + 200.0, -y0);
    g.vertices_in_local.emplace_back(end + 200.0, y0);
    g.vertices_in_local.emplace_back(-100.0, y0);
    g.vertices_in_local.emplace_back(-100.0, y0 + 5.0);
    g.vertices_in_local.emplace_back(end + 205.0, y0 + 5.0);
    g.vertices_in_local.emplace_back(end + 205.0, -y0 - 5.0);
    // back along the outer lower edge closes it (the last vertex joins the first)
    g.vertices_in_local.emplace_back(-100.0, -y0 - 5.0);
    ASSERT_LE(g.vertices_in_local.size(), kMaxNoGoVertices);
    p.no_go.push_back(g);
  }
  protocol::Trajectory t;
  t.count = static_cast<std::uint8_t>(protocol::kMaxPathSegments);
  for (std::size_t i = 0; i < protocol::kMaxPathSegments; ++i)
    t.segments[i] =
        protocol::PathSegment{protocol::SegmentKind::kLine, len * static_cast<double>(i), 0.0, 0.0, len, 0.0, 10.0};
  auto sv = std::make_unique<SvOnboard>();
  ASSERT_TRUE(sv->configure(p).isOk()) << sv->configure(p).message();
  const SvCheck ref = referenceCheck(p, t, 0.0, 0.0);
  ASSERT_TRUE(ref.passed);
  SvTetherCentres centres;
  centres.count = 1;
  SvCheckJob job;
  sv->beginCheck(t, centres, job);
  std::uint64_t before = 0;
  bool done = false;
  while (!done) {
    done = sv->advanceCheck(job, kCheckBudgetPerStep);
    EXPECT_LT(job.units - before, std::uint64_t{kCheckBudgetPerStep} + kCheckMaxUnitsPerSample);
    before = job.units;
    ASSERT_LE(job.calls, kCheckMaxSteps);
  }
  expectSame(job.result, ref, 0);
  EXPECT_GT(job.result.steps, 1u);
  EXPECT_EQ(job.result.steps, job.calls);
  // Every sample went through every polygon's exact test.
  const std::uint64_t samples = protocol::kMaxPathSegments * (kMaxSamplesPerSegment + 1);
  EXPECT_GE(job.units, samples * kMaxNoGoPolygons * (kMaxNoGoVertices - 1));
  EXPECT_EQ(kCheckMaxSteps, 66u);  // ceil(16 * 65 * (1 + 16 + 16 * 256) / 65536)
}

}  // namespace
}  // namespace mobidock::onboard
