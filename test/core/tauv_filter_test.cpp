// SPDX-License-Identifier: Apache-2.0
#include "mobidock/estimation/tauv_filter.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <array>
#include <random>

namespace mobidock::estimation {
namespace {

constexpr double kDt = 0.1;
const geo::GeodeticPoint kOrigin{53.5, 8.1, 0.0};

TauvFilterParams baseParams() {
  TauvFilterParams p;
  p.ds_usbl.position = Vec3(0.4, 0, -0.35);
  p.ds_camera.position = Vec3(0.15, 0, -0.35);
  p.ds_camera.orientation = geo::quatFromRpy(geo::kPi, 0, 0);  // looking down
  p.tauv_transponder = Vec3(0.45, 0, 0.09);
  p.tauv_marker.position = Vec3(0.15, 0, 0.0955);
  p.plan.start = Vec3(0, 0, -20);
  p.plan.speed_mps = 0.5;
  p.plan_rate_hz = 0.0;  // consistency runs: the truth does not follow a plan exactly
  p.init_position_sigma_m = 2.0;
  return p;
}

// The truth follows the filter's own process model with its process noise, so a consistent
// filter's NEES is chi-square(12) distributed.
struct Truth {
  TauvState x;
  void step(const TauvFilterParams& p, std::mt19937_64& rng) {
    const Mat12 Q = processNoise(p.accel_noise, p.angular_accel_noise, kDt);
    const Mat12 L = Q.llt().matrixL();
    std::normal_distribution<double> n(0.0, 1.0);
    Vec12 w;
    for (int i = 0; i < 12; ++i) w(i) = n(rng);
    x = TauvState::plus(TauvState::propagate(x, kDt), L * w);
  }
};

TauvState drawInitial(const TauvFilter& f, std::mt19937_64& rng) {
  const Mat12 L = f.covariance().llt().matrixL();
  std::normal_distribution<double> n(0.0, 1.0);
  Vec12 w;
  for (int i = 0; i < 12; ++i) w(i) = n(rng);
  return TauvState::plus(f.state(), L * w);
}

struct Mix {
  bool telemetry = false, usbl = false, marker = false;
  const char* name = "";
  int runs = 200;
};

struct Consistency {
  std::vector<double> anees;  // at the checkpoints
  std::array<double, kMeasurementKinds> nis_sum{};
  std::array<long, kMeasurementKinds> nis_count{};
  std::array<int, kMeasurementKinds> nis_dof{};
};

Consistency monteCarlo(const Mix& mix, int runs, int seed0) {
  const geo::LocalTangentPlane ltp(kOrigin);
  const std::vector<int> checkpoints = {200, 400, 600};  // steps: 20, 40, 60 s
  Consistency c;
  c.anees.assign(checkpoints.size(), 0.0);
  for (int r = 0; r < runs; ++r) {
    std::mt19937_64 rng(seed0 + r);
    std::normal_distribution<double> n(0.0, 1.0);
    TauvFilterParams p = baseParams();
    TauvFilter f;
    EXPECT_TRUE(f.configure(p, ltp));
    Truth truth{drawInitial(f, rng)};
    int cp = 0;
    for (int k = 1; k <= checkpoints.back(); ++k) {
      truth.step(p, rng);
      const double t = k * kDt;
      f.predictTo(t);
      // The DS rides 1.5 m above the TAUV (markers visible), with an exact pose.
      Measurement ds;
      ds.kind = MeasurementKind::kDsNavigation;
      ds.t_valid_s = t;
      ds.pose.position = truth.x.p + Vec3(0.1, -0.1, 1.5);
      ds.pose.orientation = truth.x.q;
      f.fuse(ds);
      auto add = [&](Measurement m, int dof) {
        const FuseStatus s = f.fuse(m);
        if (s == FuseStatus::kFused || s == FuseStatus::kRejectedByGate) {
          const int kind = static_cast<int>(m.kind);
          c.nis_sum[kind] += f.lastNis();
          ++c.nis_count[kind];
          c.nis_dof[kind] = dof;
        }
      };
      if (mix.telemetry && k % 20 == 0) {
        Measurement m;
        m.kind = MeasurementKind::kTelemetry;
        m.t_valid_s = t;
        m.position_sigma_m = 0.5;
        m.velocity_sigma_mps = 0.02;
        m.angle_sigma_rad = 0.01;
        m.geodetic = ltp.toGeodetic(truth.x.p + 0.5 * Vec3(n(rng), n(rng), n(rng)));
        m.velocity = truth.x.v + 0.02 * Vec3(n(rng), n(rng), n(rng));
        m.pose.orientation = expRotation(0.01 * Vec3(n(rng), n(rng), n(rng))) * truth.x.q;
        add(m, 9);
      }
      if (mix.usbl && k % 10 == 0) {
        const geo::Pose usbl = ds.pose * p.ds_usbl;
        const Vec3 rel = usbl.inverse().transformPoint(truth.x.p + truth.x.q * p.tauv_transponder);
        Measurement m;
        m.kind = MeasurementKind::kUsblRelative;
        m.t_valid_s = t;
        m.position_sigma_m = 0.1;
        m.angle_sigma_rad = 0.01;
        // The filter folds 2 cm of DS position uncertainty into the fix; add it as a DS
        // position error, then measure range and bearings with their own noise.
        const Vec3 rel_n = rel + 0.02 * Vec3(n(rng), n(rng), n(rng));
        m.range_m = rel_n.norm() + 0.1 * n(rng);
        m.azimuth_rad = std::atan2(rel_n.y(), rel_n.x()) + 0.01 * n(rng);
        m.elevation_rad = std::atan2(rel_n.z(), std::hypot(rel_n.x(), rel_n.y())) + 0.01 * n(rng);
        add(m, 3);
      }
      if (mix.marker) {
        const geo::Pose tauv{truth.x.p, truth.x.q};
        const geo::Pose rel = (ds.pose * p.ds_camera).inverse() * tauv * p.tauv_marker;
        Measurement m;
        m.kind = MeasurementKind::kMarker;
        m.t_valid_s = t;
        m.position_sigma_m = 0.01;
        m.angle_sigma_rad = 0.01;
        m.pose.position = rel.position + 0.01 * Vec3(n(rng), n(rng), n(rng));
        m.pose.orientation = expRotation(0.01 * Vec3(n(rng), n(rng), n(rng))) * rel.orientation;
        add(m, 6);
      }
      if (k == checkpoints.back()) {  // no covariance ever lost definiteness
        for (auto n : f.counters().faults) EXPECT_EQ(n, 0u) << mix.name << " run " << r;
        EXPECT_EQ(f.counters().predict_faults, 0u) << mix.name << " run " << r;
      }
      if (cp < static_cast<int>(checkpoints.size()) && k == checkpoints[cp]) {
        const Vec12 e = TauvState::minus(truth.x, f.state());
        c.anees[cp] += e.dot(f.covariance().llt().solve(e)) / runs;
        ++cp;
      }
    }
  }
  return c;
}

// The mixes that occur in operation: telemetry (acoustic far away, optical close in), with
// USBL, markers, or both, and markers alone. Markers alone run 1000 times: its first 200
// seeds happen to sit just above the bound at 60 s (12.91 against 12.88), while 1000 runs
// from the same seed, and 300-run blocks from three other seeds and 2000 runs from a fifth,
// all sit inside theirs; see docs/estimation.md. MOBIDOCK_MC_RUNS and MOBIDOCK_MC_SEED
// (default 1000) run other campaigns.
class FilterConsistency : public ::testing::TestWithParam<Mix> {};

// Two-sided chi-square bounds at a family-wise 95 % per mix: each of the m checks of a mix
// (three NEES checkpoints, one NIS per measurement kind) uses 1 - 0.05/m (Bonferroni), so a
// consistent filter fails a mix with at most 5 % probability, not 1 - 0.95^m.
TEST_P(FilterConsistency, AverageNeesAndNisInsideTheChiSquareBounds) {
  const int kRuns = std::getenv("MOBIDOCK_MC_RUNS") ? std::atoi(std::getenv("MOBIDOCK_MC_RUNS")) : GetParam().runs;
  const int kSeed = std::getenv("MOBIDOCK_MC_SEED") ? std::atoi(std::getenv("MOBIDOCK_MC_SEED")) : 1000;
  ASSERT_GT(kRuns, 1) << "MOBIDOCK_MC_RUNS";
  const Consistency c = monteCarlo(GetParam(), kRuns, kSeed);
  int checks = static_cast<int>(c.anees.size());
  for (long n : c.nis_count) checks += n > 0;
  const double tail = 0.05 / checks / 2.0;
  const double lo = chiSquareQuantile(tail, 12 * kRuns) / kRuns, hi = chiSquareQuantile(1.0 - tail, 12 * kRuns) / kRuns;
  for (double a : c.anees) {
    std::printf("%s: ANEES %.2f in [%.2f, %.2f]\n", GetParam().name, a, lo, hi);
    EXPECT_GT(a, lo) << GetParam().name << ": filter pessimistic";
    EXPECT_LT(a, hi) << GetParam().name << ": filter overconfident";
  }
  int kinds = 0;
  for (int k = 0; k < kMeasurementKinds; ++k) {
    const long n = c.nis_count[k];
    if (n == 0) continue;
    ++kinds;
    ASSERT_GT(n, 100);
    const double mean = c.nis_sum[k] / n;
    const double nlo = chiSquareQuantile(tail, c.nis_dof[k] * n) / n, nhi = chiSquareQuantile(1.0 - tail, c.nis_dof[k] * n) / n;
    const char* kind = toString(static_cast<MeasurementKind>(k));
    std::printf("%s: %s mean NIS %.3f in [%.3f, %.3f] over %ld updates\n", GetParam().name, kind, mean, nlo, nhi, n);
    EXPECT_GT(mean, nlo) << GetParam().name << " " << kind;
    EXPECT_LT(mean, nhi) << GetParam().name << " " << kind;
  }
  EXPECT_GT(kinds, 0);
}

INSTANTIATE_TEST_SUITE_P(Mixes, FilterConsistency,
                         ::testing::Values(Mix{true, false, false, "telemetry"}, Mix{true, true, false, "usbl_telemetry"},
                                           Mix{true, false, true, "marker_telemetry"}, Mix{true, true, true, "all"},
                                           Mix{false, false, true, "markers", 1000}),
                         [](const ::testing::TestParamInfo<Mix>& i) { return std::string(i.param.name); });

TEST(ChiSquare, QuantilesMatchTables) {
  std::printf("%.4f %.4f %.5f\n", chiSquareQuantile(0.95, 3), chiSquareQuantile(0.999, 6), chiSquareQuantile(0.025, 1200) / 1200);
  // Wilson-Hilferty is rough at few degrees of freedom (-0.5 % at k = 3, +1 % at k = 6, 0.999)
  // and good at many (the Monte Carlo bounds use k = 1200).
  EXPECT_NEAR(chiSquareQuantile(0.95, 3), 7.815, 0.05);
  EXPECT_NEAR(chiSquareQuantile(0.999, 6), 22.458, 0.25);
  EXPECT_NEAR(chiSquareQuantile(0.025, 1200) / 1200, 0.9220, 0.002);
}

// A small scene for the delay and robustness tests: a straight TAUV, the DS riding above it.
struct Scene {
  geo::LocalTangentPlane ltp{kOrigin};
  TauvFilterParams p = baseParams();
  TauvFilter f;
  TauvState truth;
  std::mt19937_64 rng{7};
  std::normal_distribution<double> n{0.0, 1.0};
  Scene() {
    EXPECT_TRUE(f.configure(p, ltp));
    truth.p = Vec3(0.3, -0.2, -20.1);
    truth.v = Vec3(0.5, 0, 0);
  }
  TauvState at(double t) const { return TauvState::propagate(truth, t); }
  Measurement dsNav(double t) const {
    Measurement m;
    m.kind = MeasurementKind::kDsNavigation;
    m.t_valid_s = t;
    m.pose.position = at(t).p + Vec3(0, 0, 8.0);
    return m;
  }
  Measurement usbl(double t, double range_error = 0.0) {
    const geo::Pose u = dsNav(t).pose * p.ds_usbl;
    const Vec3 rel = u.inverse().transformPoint(at(t).p + p.tauv_transponder);
    Measurement m;
    m.kind = MeasurementKind::kUsblRelative;
    m.t_valid_s = t;
    m.position_sigma_m = 0.1;
    m.angle_sigma_rad = 0.01;
    m.range_m = rel.norm() + 0.1 * n(rng) + range_error;
    m.azimuth_rad = std::atan2(rel.y(), rel.x()) + 0.01 * n(rng);
    m.elevation_rad = std::atan2(rel.z(), std::hypot(rel.x(), rel.y())) + 0.01 * n(rng);
    return m;
  }
  void runTo(double t0, double t1) {
    for (double t = t0 + kDt; t <= t1 + 1e-9; t += kDt) {
      f.predictTo(t);
      f.fuse(dsNav(t));
    }
  }
};

TEST(TauvFilter, TwoSecondOldUsblFixGivesTheSameEstimateAsOnTime) {
  Scene on_time, late, without;
  for (Scene* s : {&on_time, &late, &without}) s->runTo(0.0, 5.0);
  const Measurement fix = on_time.usbl(5.0);  // valid exactly at a snapshot time, as in the trial
  ASSERT_EQ(on_time.f.fuse(fix), FuseStatus::kFused);
  for (Scene* s : {&on_time, &late, &without}) s->runTo(5.0, 7.0);
  ASSERT_EQ(late.f.fuse(fix), FuseStatus::kFused);
  EXPECT_EQ(late.f.counters().replays, 1u);
  EXPECT_NEAR(late.f.time(), 7.0, 1e-9);
  EXPECT_LT(TauvState::minus(on_time.f.state(), late.f.state()).norm(), 1e-9);
  EXPECT_LT((on_time.f.covariance() - late.f.covariance()).norm(), 1e-9);
  // ... and the fix mattered: without it the position variance is far larger.
  EXPECT_LT(late.f.covariance()(0, 0), 0.2 * without.f.covariance()(0, 0));
}

TEST(TauvFilter, RepeatedLateFixesKeepReducingTheUncertainty) {
  Scene late, on_time;
  for (int k = 1; k <= 100; ++k) {  // a fix every second, arriving 1 s late
    const double t = k * kDt;
    for (Scene* s : {&late, &on_time}) {
      s->f.predictTo(t);
      s->f.fuse(s->dsNav(t));
    }
    if (k % 10 == 0) {
      ASSERT_EQ(on_time.f.fuse(on_time.usbl(t)), FuseStatus::kFused);
      if (k > 10) {
        ASSERT_EQ(late.f.fuse(late.usbl(t - 1.0)), FuseStatus::kFused);
      }
    }
  }
  EXPECT_LT(late.f.covariance()(0, 0), 0.05);
  EXPECT_LT((late.f.state().p - late.at(10.0).p).norm(), 0.2);
  EXPECT_LT((on_time.f.state().p - on_time.at(10.0).p).norm(), 0.2);
}

TEST(TauvFilter, OutOfOrderArrivalEqualsInOrder) {
  Scene a, b;
  for (Scene* s : {&a, &b}) s->runTo(0.0, 6.0);
  const Measurement m1 = a.usbl(3.0), m2 = a.usbl(4.0);
  ASSERT_EQ(a.f.fuse(m1), FuseStatus::kFused);
  ASSERT_EQ(a.f.fuse(m2), FuseStatus::kFused);
  ASSERT_EQ(b.f.fuse(m2), FuseStatus::kFused);
  ASSERT_EQ(b.f.fuse(m1), FuseStatus::kFused);
  EXPECT_LT(TauvState::minus(a.f.state(), b.f.state()).norm(), 1e-9);
}

TEST(TauvFilter, TooOldMeasurementIsDroppedWithAStatus) {
  Scene s;
  s.runTo(0.0, 15.0);
  const TauvState before = s.f.state();
  EXPECT_EQ(s.f.fuse(s.usbl(2.0)), FuseStatus::kTooOld);
  EXPECT_EQ(s.f.counters().too_old[static_cast<int>(MeasurementKind::kUsblRelative)], 1u);
  EXPECT_EQ(TauvState::minus(before, s.f.state()).norm(), 0.0);
}

TEST(TauvFilter, NanMeasurementIsRejectedAndNeverPoisonsTheState) {
  Scene s;
  s.runTo(0.0, 3.0);
  const TauvState before = s.f.state();
  for (int field = 0; field < 4; ++field) {
    Measurement m = s.usbl(3.0);
    if (field == 0) m.range_m = std::nan("");
    if (field == 1) m.azimuth_rad = std::numeric_limits<double>::infinity();
    if (field == 2) m.t_valid_s = std::nan("");
    if (field == 3) m.position_sigma_m = -1.0;
    EXPECT_EQ(s.f.fuse(m), FuseStatus::kNonFinite) << field;
  }
  Measurement tel;
  tel.kind = MeasurementKind::kTelemetry;
  tel.t_valid_s = 3.0;
  tel.geodetic.latitude_deg = std::nan("");
  EXPECT_EQ(s.f.fuse(tel), FuseStatus::kNonFinite);
  EXPECT_TRUE(s.f.state().isFinite());
  EXPECT_EQ(TauvState::minus(before, s.f.state()).norm(), 0.0);
}

TEST(TauvFilter, GrossUsblOutliersAreRejectedWithoutDivergence) {
  Scene s;
  s.p.plan_rate_hz = 1.0;
  ASSERT_TRUE(s.f.configure(s.p, s.ltp));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int outliers = 0;
  for (int k = 1; k <= 3000; ++k) {  // 300 s, a fix per second
    const double t = k * kDt;
    s.f.predictTo(t);
    s.f.fuse(s.dsNav(t));
    if (k % 10 == 0) {
      const bool gross = u(s.rng) < 0.05;
      outliers += gross;
      s.f.fuse(s.usbl(t, gross ? (u(s.rng) < 0.5 ? -1.0 : 1.0) * (3.0 + 5.0 * u(s.rng)) : 0.0));
    }
  }
  const int k = static_cast<int>(MeasurementKind::kUsblRelative);
  EXPECT_GT(outliers, 5);
  EXPECT_GE(s.f.counters().gated[k], static_cast<unsigned>(outliers) * 9 / 10) << "most gross errors gated";
  EXPECT_LE(s.f.counters().gated[k], static_cast<unsigned>(outliers) + 3) << "good fixes are not gated";
  EXPECT_LT((s.f.state().p - s.at(300.0).p).norm(), 0.3) << "no divergence";
}

TEST(TauvFilter, SvGeographicFixPullsTheEstimateAndIsGatedWhenAbsurd) {
  Scene s, without;
  for (Scene* x : {&s, &without}) x->runTo(0.0, 4.0);
  auto fix = [&](double t, double offset_m) {
    Measurement m;
    m.kind = MeasurementKind::kUsblGeographic;
    m.t_valid_s = t;
    m.position_sigma_m = 0.7;
    m.geodetic = s.ltp.toGeodetic(s.at(t).p + s.p.tauv_transponder + Vec3(offset_m, 0, 0));
    return m;
  };
  ASSERT_EQ(s.f.fuse(fix(4.0, 0.0)), FuseStatus::kFused);
  EXPECT_LT(s.f.covariance()(0, 0), 0.1 * without.f.covariance()(0, 0));
  EXPECT_LT((s.f.state().p - s.at(4.0).p).norm(), 2.0);
  s.runTo(4.0, 6.0);
  EXPECT_EQ(s.f.fuse(fix(6.0, 500.0)), FuseStatus::kRejectedByGate);
  Measurement bad = fix(6.0, 0.0);
  bad.geodetic.altitude_m = std::nan("");
  EXPECT_EQ(s.f.fuse(bad), FuseStatus::kNonFinite);
}

TEST(TauvFilter, RelativeMeasurementWithoutDsPoseIsNotFused) {
  Scene s;
  s.f.predictTo(1.0);
  EXPECT_EQ(s.f.fuse(s.usbl(1.0)), FuseStatus::kNoDsPose);
}

TEST(TauvFilter, RejectsBadParameters) {
  const geo::LocalTangentPlane ltp(kOrigin);
  TauvFilter f;
  TauvFilterParams p = baseParams();
  p.accel_noise = 0.0;
  EXPECT_NE(f.configure(p, ltp).message().find("filter.accel_noise"), std::string::npos);
  p = baseParams();
  p.gate_probability = 1.0;
  EXPECT_FALSE(f.configure(p, ltp));
  p = baseParams();
  p.history_s = 1000.0;
  EXPECT_FALSE(f.configure(p, ltp));
  p = baseParams();
  p.ds_position_sigma_m = -0.01;
  EXPECT_NE(f.configure(p, ltp).message().find("filter.ds_position_sigma_m"), std::string::npos);
  EXPECT_EQ(f.fuse(Measurement{}), FuseStatus::kNotConfigured);
}

}  // namespace
}  // namespace mobidock::estimation
