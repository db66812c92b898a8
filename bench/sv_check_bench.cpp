// SPDX-License-Identifier: Apache-2.0
// The SV's automatic trajectory check at its bound (docs/onboard.md, "SvOnboard"): 16
// segments of 64 samples (+1) each, against kMaxNoGoPolygons polygons of kMaxNoGoVertices
// vertices that the path clears, the tether and the site.
//  - checkFarPolygons: rings far from the path (the bounding-box pre-test rejects them all).
//  - checkNearPolygons: brackets about the path, so every sample lies in every polygon's
//    bounding box and is tested exactly against every polygon (covered_by and distance):
//    the whole check at once, and one step of it (kCheckBudgetPerStep).
//   mobidock_sv_check_bench [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]
#include "mobidock/onboard/sv_onboard.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <memory>

namespace {

using namespace mobidock;

planning::NoGoPolygon ring(double cx, double cy, double r, std::size_t n) {
  planning::NoGoPolygon p;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 2.0 * 3.14159265358979323846 * static_cast<double>(i) / static_cast<double>(n);
    p.vertices_in_local.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
  }
  p.name = "ring";
  return p;
}

// A U open to the west about the line y = 0, x in [0, end]: every point of the line lies in
// its bounding box, and 50 + 10 i m from it.
planning::NoGoPolygon bracket(double end, std::size_t i) {
  const double y0 = 50.0 + 10.0 * static_cast<double>(i);
  planning::NoGoPolygon g;
  const std::size_t along = onboard::kMaxNoGoVertices - 7;
  for (std::size_t k = 0; k < along; ++k)
    g.vertices_in_local.emplace_back(-100.0 + (end + 300.0) * static_cast<double>(k) / (along - 1), -y0);
  g.vertices_in_local.emplace_back(end + 200.0, -y0);
  g.vertices_in_local.emplace_back(end + 200.0, y0);
  g.vertices_in_local.emplace_back(-100.0, y0);
  g.vertices_in_local.emplace_back(-100.0, y0 + 5.0);
  g.vertices_in_local.emplace_back(end + 205.0, y0 + 5.0);
  g.vertices_in_local.emplace_back(end + 205.0, -y0 - 5.0);
  g.vertices_in_local.emplace_back(-100.0, -y0 - 5.0);
  g.name = "bracket";
  return g;
}

void checkFarPolygons(benchmark::State& state) {
  const auto polygons = static_cast<std::size_t>(state.range(0));
  onboard::SvOnboardParams p;
  p.tether_length_m = 1e5;
  p.site_radius_m = 1e6;
  p.check_step_m = 5.0;
  for (std::size_t i = 0; i < polygons; ++i)
    p.no_go.push_back(ring(-50000.0 + 6000.0 * static_cast<double>(i), 20000.0, 2000.0, onboard::kMaxNoGoVertices));
  auto sv = std::make_unique<onboard::SvOnboard>();
  if (!sv->configure(p).isOk()) {
    state.SkipWithError("configure failed");
    return;
  }
  protocol::Trajectory t;
  t.id = 1;
  t.count = static_cast<std::uint8_t>(protocol::kMaxPathSegments);
  const double len = onboard::kMaxSamplesPerSegment * p.check_step_m;  // 64 samples, h = check_step_m
  for (std::size_t i = 0; i < protocol::kMaxPathSegments; ++i)
    t.segments[i] =
        protocol::PathSegment{protocol::SegmentKind::kLine, len * static_cast<double>(i), 0.0, 0.0, len, 0.0, 10.0};
  for (auto _ : state) {
    const onboard::SvCheck c = sv->checkTrajectory(t, 0.0, 0.0);
    benchmark::DoNotOptimize(c);
    if (!c.passed) {
      state.SkipWithError("the path must pass");
      return;
    }
  }
  state.counters["samples"] = static_cast<double>(protocol::kMaxPathSegments * (onboard::kMaxSamplesPerSegment + 1));
  state.counters["vertices"] = static_cast<double>(polygons * onboard::kMaxNoGoVertices);
}
BENCHMARK(checkFarPolygons)->Arg(1)->Arg(static_cast<long>(onboard::kMaxNoGoPolygons))->Unit(benchmark::kMillisecond);

// range(0) = 0: the whole check; 1: one step of it (the first kCheckBudgetPerStep units).
void checkNearPolygons(benchmark::State& state) {
  const bool one_step = state.range(0) == 1;
  onboard::SvOnboardParams p;
  p.tether_length_m = 1e5;
  p.site_radius_m = 1e6;
  p.check_step_m = 5.0;
  const double len = onboard::kMaxSamplesPerSegment * p.check_step_m;
  for (std::size_t i = 0; i < onboard::kMaxNoGoPolygons; ++i)
    p.no_go.push_back(bracket(len * static_cast<double>(protocol::kMaxPathSegments), i));
  auto sv = std::make_unique<onboard::SvOnboard>();
  if (!sv->configure(p).isOk()) {
    state.SkipWithError("configure failed");
    return;
  }
  protocol::Trajectory t;
  t.id = 1;
  t.count = static_cast<std::uint8_t>(protocol::kMaxPathSegments);
  for (std::size_t i = 0; i < protocol::kMaxPathSegments; ++i)
    t.segments[i] =
        protocol::PathSegment{protocol::SegmentKind::kLine, len * static_cast<double>(i), 0.0, 0.0, len, 0.0, 10.0};
  onboard::SvTetherCentres centres;
  centres.count = 1;
  onboard::SvCheckJob job;
  std::uint32_t steps = 0;
  for (auto _ : state) {
    sv->beginCheck(t, centres, job);
    if (one_step) {
      benchmark::DoNotOptimize(sv->advanceCheck(job, onboard::kCheckBudgetPerStep));
    } else {
      while (!sv->advanceCheck(job, onboard::kCheckBudgetPerStep)) {
      }
      if (!job.result.passed) {
        state.SkipWithError("the worst case must pass (every sample against every polygon)");
        return;
      }
      steps = job.result.steps;
    }
    benchmark::DoNotOptimize(job);
  }
  state.counters["units"] = static_cast<double>(job.units);
  if (!one_step) state.counters["steps"] = static_cast<double>(steps);
}
BENCHMARK(checkNearPolygons)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
