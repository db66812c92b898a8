// SPDX-License-Identifier: Apache-2.0
// Allocation with failed thrusters and asymmetric limits on the shipped DS geometry
// (urdf/ds.urdf). Independent answers: B built here from the file's positions and axes, the
// minimum-norm solution of the remaining seven columns by SVD (Eigen's JacobiSVD, not the
// allocator's regularised LDLT), and hand-computed limits.
#include "mobidock/control/ds_controller.hpp"
#include "mobidock/sim/urdf_loader.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>

#include "counting_new.hpp"  // the counting operator new of this executable

namespace mobidock::control {
namespace {

using Alloc = ThrusterAllocator<8>;
using Thrusts = Alloc::Thrusts;

sim::VehicleDescription ds() { return sim::loadVehicleUrdf(std::string(MOBIDOCK_SOURCE_DIR) + "/urdf/ds.urdf"); }

std::array<Alloc::Thruster, 8> dsThrusters() {
  const sim::VehicleDescription v = ds();
  std::array<Alloc::Thruster, 8> t;
  for (int i = 0; i < 8; ++i)
    t[i] = {v.thrusters[i].position, v.thrusters[i].axis, v.thrusters[i].min_thrust_n, v.thrusters[i].max_thrust_n};
  return t;
}

// B without the allocator: column i = [d_i; r_i x d_i], column `failed` zeroed.
Eigen::Matrix<double, 6, 8> independentB(int failed) {
  const auto t = dsThrusters();
  Eigen::Matrix<double, 6, 8> B;
  for (int i = 0; i < 8; ++i) {
    B.col(i) << t[i].axis, t[i].position.cross(t[i].axis);
    if (i == failed) B.col(i).setZero();
  }
  return B;
}

// Minimum-norm thrusts of the seven working columns (the failed one exactly zero).
Thrusts minimumNorm(int failed, const Vec6& tau) {
  const Eigen::Matrix<double, 6, 8> B = independentB(failed);
  const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 8>> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Thrusts f = svd.solve(tau);
  f(failed) = 0.0;
  return f;
}

bool withinLimits(const Alloc& a, const Thrusts& f) {
  return f.allFinite() && (f.array() <= a.maxThrust().array()).all() && (f.array() >= a.minThrust().array()).all();
}

TEST(ThrusterFailure, ShippedDsLimitsAreAsymmetricAsTheT200Curve) {
  Alloc a;
  ASSERT_TRUE(a.configure(dsThrusters()));
  for (int i = 0; i < 8; ++i) {
    EXPECT_DOUBLE_EQ(a.maxThrust()(i), 809.4);
    EXPECT_DOUBLE_EQ(a.minThrust()(i), -635.6);
  }
  // Huge heave each way: the four verticals at their own limit, 4 x 809.4 up, 4 x 635.6 down.
  Vec6 got;
  Thrusts f = a.allocate(1e6 * Vec6::Unit(2), &got);
  for (int i = 4; i < 8; ++i) EXPECT_NEAR(f(i), 809.4, 1e-9);
  EXPECT_NEAR(got(2), 3237.6, 0.05);
  f = a.allocate(-1e6 * Vec6::Unit(2), &got);
  for (int i = 4; i < 8; ++i) EXPECT_NEAR(f(i), -635.6, 1e-9);
  EXPECT_NEAR(got(2), -2542.4, 0.05);
}

// Every single failure, 200 random feasible wrenches each: B f equals the request with B
// built independently, the failed thrust is exactly zero, the thrusts are the seven-column
// minimum-norm solution (SVD), and the status is ok.
TEST(ThrusterFailure, FeasibleWrenchIsReproducedByTheRemainingSeven) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int failed = 0; failed < 8; ++failed) {
    Alloc a;
    ASSERT_TRUE(a.configure(dsThrusters()));
    ASSERT_TRUE(a.setFailed(failed, true));
    EXPECT_TRUE(a.failed(failed));
    EXPECT_EQ(a.failedCount(), 1);
    EXPECT_TRUE(a.spansAllDofs()) << "thruster " << failed + 1;
    const Eigen::Matrix<double, 6, 8> B = independentB(failed);
    for (int k = 0; k < 200; ++k) {
      Vec6 tau;
      tau << 150 * u(rng), 150 * u(rng), 150 * u(rng), 30 * u(rng), 30 * u(rng), 30 * u(rng);
      Vec6 got;
      AllocationStatus st = AllocationStatus::kNumericalFailure;
      const Thrusts f = a.allocate(tau, &got, &st);
      ASSERT_EQ(st, AllocationStatus::kOk) << "thruster " << failed + 1 << ", tau " << tau.transpose();
      EXPECT_EQ(f(failed), 0.0);
      EXPECT_FALSE(std::signbit(f(failed)));
      EXPECT_TRUE(withinLimits(a, f));
      EXPECT_LT((B * f - tau).norm(), 1e-6 * (1.0 + tau.norm()));
      EXPECT_LT((f - minimumNorm(failed, tau)).norm(), 1e-6 * (1.0 + f.norm()));
    }
  }
}

// Pure surge, sway and heave both ways with each thruster failed. The largest pure magnitude
// this allocator reaches (bisection on its ok status) is printed for docs/vehicles.md; each
// must stay above a quarter of the intact one.
TEST(ThrusterFailure, EverySingleFailureKeepsPureSurgeSwayAndHeave) {
  const char* kAxis[] = {"surge", "sway", "heave"};
  auto largest = [](const Alloc& a, const Vec6& dir) {
    double lo = 0.0, hi = 1e4;
    for (int k = 0; k < 60; ++k) {
      const double m = 0.5 * (lo + hi);
      AllocationStatus st = AllocationStatus::kOk;
      a.allocate(m * dir, nullptr, &st);
      (st == AllocationStatus::kOk ? lo : hi) = m;
    }
    return lo;
  };
  Alloc intact;
  ASSERT_TRUE(intact.configure(dsThrusters()));
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {1.0, -1.0}) {
      const Vec6 dir = sign * Vec6::Unit(axis);
      const double full = largest(intact, dir);
      std::cout << kAxis[axis] << (sign > 0 ? " +" : " -") << ": intact " << full << " N; with thruster 1..8 failed:";
      for (int failed = 0; failed < 8; ++failed) {
        Alloc a;
        ASSERT_TRUE(a.configure(dsThrusters()));
        ASSERT_TRUE(a.setFailed(failed, true));
        Vec6 got;
        AllocationStatus st = AllocationStatus::kSaturated;
        const Thrusts f = a.allocate(100.0 * dir, &got, &st);
        EXPECT_EQ(st, AllocationStatus::kOk) << kAxis[axis] << " with thruster " << failed + 1 << " failed";
        EXPECT_LT((independentB(failed) * f - 100.0 * dir).norm(), 1e-6);
        EXPECT_EQ(f(failed), 0.0);
        const double m = largest(a, dir);
        std::cout << " " << std::round(m);
        EXPECT_GT(m, 0.25 * full) << kAxis[axis] << " with thruster " << failed + 1 << " failed";
      }
      std::cout << "\n";
    }
  }
}

// Beyond reach with a thruster failed: kSaturated, finite, within limits, the failed one zero.
// And what cannot be kept: two failed horizontal thrusters leave two for surge, sway and yaw,
// so the layout no longer spans six DOF and a pure surge plus yaw is not reachable.
TEST(ThrusterFailure, UnreachableWrenchIsReportedAsSaturated) {
  Alloc a;
  ASSERT_TRUE(a.configure(dsThrusters()));
  ASSERT_TRUE(a.setFailed(2, true));
  std::mt19937 rng(21);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    Vec6 d;
    for (int j = 0; j < 6; ++j) d(j) = n(rng);
    const double m = std::pow(10.0, 4.0 + 300.0 * std::abs(n(rng)) / 3.0);
    const Vec6 tau = d / d.cwiseAbs().maxCoeff() * std::min(m, 1e300);
    AllocationStatus st = AllocationStatus::kOk;
    const Thrusts f = a.allocate(tau, nullptr, &st);
    EXPECT_EQ(st, AllocationStatus::kSaturated) << tau.transpose();
    EXPECT_TRUE(withinLimits(a, f)) << f.transpose();
    EXPECT_EQ(f(2), 0.0);
  }
  Alloc two;
  ASSERT_TRUE(two.configure(dsThrusters()));
  ASSERT_TRUE(two.setFailed(0, true));
  ASSERT_TRUE(two.setFailed(1, true));
  EXPECT_FALSE(two.spansAllDofs());
  Vec6 tau = Vec6::Zero();
  tau(0) = 50.0;
  tau(5) = 20.0;
  AllocationStatus st = AllocationStatus::kOk;
  const Thrusts f = two.allocate(tau, nullptr, &st);
  EXPECT_EQ(st, AllocationStatus::kSaturated);
  EXPECT_TRUE(withinLimits(two, f));
  EXPECT_EQ(f(0), 0.0);
  EXPECT_EQ(f(1), 0.0);
}

TEST(ThrusterFailure, NoNanOutEvenWithEveryThrusterFailed) {
  Alloc a;
  ASSERT_TRUE(a.configure(dsThrusters()));
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(a.setFailed(i, true));
  EXPECT_FALSE(a.spansAllDofs());
  for (const double m : {0.0, 1.0, 1e3, 1e300, std::numeric_limits<double>::max()}) {
    AllocationStatus st = AllocationStatus::kNumericalFailure;
    Vec6 got;
    const Thrusts f = a.allocate(m * Vec6::Ones(), &got, &st);
    EXPECT_TRUE(f.isZero()) << m;
    EXPECT_TRUE(got.isZero());
    EXPECT_EQ(st, m == 0.0 ? AllocationStatus::kOk : AllocationStatus::kSaturated) << m;
  }
  Vec6 nan_tau = Vec6::Zero();
  nan_tau(1) = std::nan("");
  AllocationStatus st = AllocationStatus::kOk;
  EXPECT_TRUE(a.allocate(nan_tau, nullptr, &st).isZero());
  EXPECT_EQ(st, AllocationStatus::kNonFiniteInput);
}

TEST(ThrusterFailure, MarksAreCheckedClearedByConfigureAndReversible) {
  Alloc a;
  ASSERT_TRUE(a.configure(dsThrusters()));
  EXPECT_FALSE(a.setFailed(-1, true));
  EXPECT_FALSE(a.setFailed(8, true));
  EXPECT_EQ(a.failedCount(), 0);
  Vec6 tau;
  tau << 120, -40, 60, 10, -5, 25;
  const Thrusts before = a.allocate(tau);
  ASSERT_TRUE(a.setFailed(4, true));
  EXPECT_NE((a.allocate(tau) - before).norm(), 0.0);
  ASSERT_TRUE(a.setFailed(4, false));
  EXPECT_EQ(a.allocate(tau), before);
  ASSERT_TRUE(a.setFailed(4, true));
  ASSERT_TRUE(a.configure(dsThrusters()));
  EXPECT_EQ(a.failedCount(), 0);
  EXPECT_EQ(a.allocate(tau), before);
}

TEST(ThrusterFailure, DsControllerForwardsTheFailure) {
  DsController<8> c;
  ASSERT_TRUE(c.configure(ds().body, dsThrusters()));
  EXPECT_FALSE(c.setThrusterFailed(9, true));
  ASSERT_TRUE(c.setThrusterFailed(6, true));
  geo::KinematicState s;
  s.twist.linear = Vec3(0.3, -0.1, 0.05);
  Vec6 tau;
  AllocationStatus st = AllocationStatus::kNumericalFailure;
  const Thrusts f = c.thrusts(s, s.twist.linear, Vec3(0.05, 0.02, -0.01), Vec3(0.0, 0.0, 0.01), &tau, &st);
  EXPECT_EQ(st, AllocationStatus::kOk);
  EXPECT_EQ(f(6), 0.0);
  EXPECT_LT((independentB(6) * f - tau).norm(), 1e-6 * (1.0 + tau.norm()));
}

TEST(ThrusterFailure, MarkingAndAllocatingAllocateNothing) {
  Alloc a;
  ASSERT_TRUE(a.configure(dsThrusters()));
  Vec6 tau;
  tau << 3000, -2000, 500, 100, -50, 400;
  Vec6 got;
  AllocationStatus st = AllocationStatus::kOk;
  g_allocations = 0;
  g_counting = true;
  const bool marked = a.setFailed(3, true);
  const Thrusts f = a.allocate(tau, &got, &st);
  const bool cleared = a.setFailed(3, false);
  g_counting = false;
  EXPECT_TRUE(marked && cleared);
  EXPECT_TRUE(f.allFinite());
  EXPECT_EQ(g_allocations.load(), 0);
}

}  // namespace
}  // namespace mobidock::control
