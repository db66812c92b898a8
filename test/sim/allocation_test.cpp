// SPDX-License-Identifier: Apache-2.0
#include "mobidock/control/ds_controller.hpp"
#include "mobidock/sim/urdf_loader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace mobidock::control {
namespace {

using Alloc = ThrusterAllocator<8>;

std::array<Alloc::Thruster, 8> dsThrusters() {
  const sim::VehicleDescription v = sim::loadVehicleUrdf(std::string(MOBIDOCK_SOURCE_DIR) + "/urdf/ds.urdf");
  std::array<Alloc::Thruster, 8> t;
  for (int i = 0; i < 8; ++i) t[i] = {v.thrusters[i].position, v.thrusters[i].axis, v.thrusters[i].min_thrust_n, v.thrusters[i].max_thrust_n};
  return t;
}

TEST(ThrusterAllocation, ReproducesReachableWrenchesExactly) {
  Alloc a;
  ASSERT_TRUE(a.configure(dsThrusters()));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    Vec6 tau;
    tau << 300 * u(rng), 300 * u(rng), 300 * u(rng), 60 * u(rng), 60 * u(rng), 60 * u(rng);
    Vec6 got;
    AllocationStatus st = AllocationStatus::kNumericalFailure;
    const auto f = a.allocate(tau, &got, &st);
    EXPECT_LT((got - tau).norm(), 1e-6 * (1 + tau.norm()));
    EXPECT_TRUE((f.array() <= a.maxThrust().array() + 1e-9).all() && (f.array() >= a.minThrust().array() - 1e-9).all());
    EXPECT_EQ(st, AllocationStatus::kOk) << toString(st);
  }
}

TEST(ThrusterAllocation, SaturationKeepsLimitsAndBeatsPlainClipping) {
  Alloc a;
  ASSERT_TRUE(a.configure(dsThrusters()));
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int better = 0;
  for (int i = 0; i < 200; ++i) {
    Vec6 tau;
    tau << 3000 * u(rng), 3000 * u(rng), 4000 * u(rng), 300 * u(rng), 300 * u(rng), 300 * u(rng);
    Vec6 got;
    const auto f = a.allocate(tau, &got);
    EXPECT_TRUE((f.array() <= a.maxThrust().array() + 1e-9).all() && (f.array() >= a.minThrust().array() - 1e-9).all());
    // Plain pseudo-inverse then clipping, the naive alternative.
    const Eigen::Matrix<double, 8, 1> naive = (a.matrix().transpose() * (a.matrix() * a.matrix().transpose()).ldlt().solve(tau))
                                                  .cwiseMax(a.minThrust())
                                                  .cwiseMin(a.maxThrust());
    const double e_ours = (got - tau).norm(), e_naive = (a.matrix() * naive - tau).norm();
    EXPECT_LE(e_ours, e_naive + 1e-6 * (1.0 + tau.norm()));  // never worse, to numerical precision
    if (e_ours < 0.99 * e_naive) ++better;
  }
  EXPECT_GT(better, 20) << "redistribution should often recover authority clipping wastes";
}

TEST(ThrusterAllocation, NonFiniteWrenchGivesZeroThrust) {
  Alloc a;
  ASSERT_TRUE(a.configure(dsThrusters()));
  Vec6 tau = Vec6::Zero();
  tau(2) = std::nan("");
  AllocationStatus st = AllocationStatus::kOk;
  EXPECT_TRUE(a.allocate(tau, nullptr, &st).isZero());
  EXPECT_EQ(st, AllocationStatus::kNonFiniteInput);
  tau(2) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(a.allocate(tau, nullptr, &st).isZero());
  EXPECT_EQ(st, AllocationStatus::kNonFiniteInput);
  Alloc unconfigured;
  EXPECT_TRUE(unconfigured.allocate(Vec6::Ones(), nullptr, &st).isZero());
  EXPECT_EQ(st, AllocationStatus::kNotConfigured);
}

// [N] every DS thruster forward and reverse (urdf/ds.urdf: the T200's 12 V figures x 22.2)
constexpr double kMax = 809.4;
constexpr double kMin = -635.6;
constexpr double kBig = std::numeric_limits<double>::max();

void expectFiniteWithinLimits(const Eigen::Matrix<double, 8, 1>& f, const Vec6& tau) {
  EXPECT_TRUE(f.allFinite()) << "tau = " << tau.transpose() << "\nf = " << f.transpose();
  EXPECT_LE(f.maxCoeff(), kMax) << "tau = " << tau.transpose();
  EXPECT_GE(f.minCoeff(), kMin) << "tau = " << tau.transpose();
}

// Issue #10 item 4: a finite but huge wrench gave eight NaN thrusts.
TEST(ThrusterAllocation, HugeFiniteWrenchesGiveFiniteThrustsWithinLimits) {
  Alloc a;
  ASSERT_TRUE(a.configure(dsThrusters()));
  std::vector<Vec6> cases;
  for (double m : {1e150, 1e300, kBig, -1e150, -1e300, -kBig}) {
    cases.push_back(Vec6::Constant(m));
    for (int j = 0; j < 6; ++j) cases.push_back(m * Vec6::Unit(j));
  }
  Vec6 mixed;
  mixed << kBig, -kBig, 1e300, -1e-300, 1.0, -1e150;
  cases.push_back(mixed);
  mixed << -1e200, 3.0, kBig, kBig, -kBig, 0.0;
  cases.push_back(mixed);
  for (const Vec6& tau : cases) {
    Vec6 got;
    AllocationStatus st = AllocationStatus::kOk;
    const auto f = a.allocate(tau, &got, &st);
    expectFiniteWithinLimits(f, tau);
    EXPECT_TRUE(got.allFinite());
    EXPECT_EQ(st, AllocationStatus::kSaturated) << tau.transpose();
  }
}

// Hand computation for the DS layout (urdf/ds.urdf): the four vertical thrusters (axis +z,
// at x = +-0.337, y = +-0.613) are the only ones with heave authority and their roll and
// pitch moments cancel, so the largest pure heave is 4 x 809.4 = 3237.6 N up and
// 4 x 635.6 = 2542.4 N down with all four at the limit. The horizontal ones (yaw +-45, +-135
// deg at x = +-0.438, y = +-0.312) give a pure yaw moment with thrusts (f1, f2, f2, f1): X, Y,
// roll and pitch cancel for any f1, f2, and each arm is (0.438 + 0.312) sin 45 deg, so the
// largest pure yaw moment is 2 (809.4 + 635.6) x 0.75 / sqrt(2) = 1532.7 N m either way, with
// one pair at the forward and the other at the reverse limit. Tolerance 0.05 N or N m:
// the solve's 1e-9 regularisation leaks a part of the unreachable residual into the other
// axes (measured: 0.009 N m of pitch at the scaled magnitude).
TEST(ThrusterAllocation, HugePureHeaveAndYawSaturateAtTheHandComputedLimit) {
  constexpr double kTol = 0.05;
  Alloc a;
  ASSERT_TRUE(a.configure(dsThrusters()));
  for (double m : {1e6, 1e150, 1e300, kBig}) {
    for (double sign : {1.0, -1.0}) {
      Vec6 got;
      auto f = a.allocate(sign * m * Vec6::Unit(2), &got);
      Vec6 want = Vec6::Zero();
      const double limit = sign > 0 ? kMax : kMin;
      want(2) = 4 * limit;
      EXPECT_LT((got - want).norm(), kTol) << "heave " << sign * m << ": " << got.transpose();
      for (int i = 4; i < 8; ++i) EXPECT_NEAR(f(i), limit, 1e-9);
      f = a.allocate(sign * m * Vec6::Unit(5), &got);
      want.setZero();
      want(5) = sign * 2 * (kMax - kMin) * 0.75 / std::sqrt(2.0);
      EXPECT_LT((got - want).norm(), kTol) << "yaw " << sign * m << ": " << got.transpose();
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(f(i), (sign > 0) == (i == 0 || i == 3) ? kMax : kMin, 1e-9);
    }
  }
}

// Random directions at magnitudes 1e4 .. 1e308. Checked: finite thrusts within limits; the
// achieved wrench has a positive component along the requested one (it never pushes the
// other way; the smallest cosine over 10000 directions was 0.175); every magnitude past the
// scaling threshold S gets exactly the answer at S; and just below S (solved unscaled, the
// original algorithm) the answer equals the one just above (continuity at the threshold).
TEST(ThrusterAllocation, RandomHugeWrenchesAcrossMagnitudesStayFiniteAndPointTheRightWay) {
  Alloc a;
  ASSERT_TRUE(a.configure(dsThrusters()));
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> expo(4.0, 308.0);
  const double reach = (a.matrix().cwiseAbs() * a.maxThrust()).maxCoeff();  // max > |min| here
  const double S = Alloc::kScaleLimit * reach;
  int aligned = 0;
  for (int i = 0; i < 500; ++i) {
    Vec6 d;
    for (int j = 0; j < 6; ++j) d(j) = n(rng);
    d /= d.cwiseAbs().maxCoeff();
    const double m = std::pow(10.0, expo(rng));
    const Vec6 tau = d * m;  // |tau_j| <= m < max double
    Vec6 got;
    const auto f = a.allocate(tau, &got);
    expectFiniteWithinLimits(f, tau);
    if (got.dot(d) > 0.0) ++aligned;
    Vec6 at_s, below, huge;
    a.allocate(d * S, &at_s);
    a.allocate(d * (0.99 * S), &below);
    a.allocate(d * 1e300, &huge);
    if (m > S) {
      EXPECT_LT((got - at_s).cwiseAbs().maxCoeff(), 1e-9 * reach) << d.transpose();
    }
    EXPECT_LT((huge - at_s).cwiseAbs().maxCoeff(), 1e-9 * reach) << d.transpose();
    EXPECT_LT((below - at_s).cwiseAbs().maxCoeff(), 1e-3 * reach) << d.transpose();
  }
  EXPECT_EQ(aligned, 500);
}

TEST(DsController, HugeVelocityGivesFiniteThrustsWithinLimits) {
  const sim::VehicleDescription v = sim::loadVehicleUrdf(std::string(MOBIDOCK_SOURCE_DIR) + "/urdf/ds.urdf");
  DsController<8> c;
  ASSERT_TRUE(c.configure(v.body, dsThrusters()));
  for (double speed : {1e150, -1e150, 1e100, 1e200}) {
    geo::KinematicState s;
    s.pose.orientation = geo::quatFromRpy(0.1, -0.05, 1.0);
    s.twist.linear = Vec3(speed, 0.3, -0.1);
    s.twist.angular = Vec3(0.02, 0.01, -0.05);
    AllocationStatus st = AllocationStatus::kOk;
    Vec6 tau;
    const auto f = c.thrusts(s, s.twist.linear, Vec3(0.1, 0, 0), Vec3::Zero(), &tau, &st);
    expectFiniteWithinLimits(f, tau);
    EXPECT_TRUE(tau.allFinite());
    EXPECT_NE(st, AllocationStatus::kOk) << "a wrench from " << speed << " m/s cannot be reachable";
  }
  // Navigation velocity sigma of 1e150 in the trial: the water velocity is as large.
  geo::KinematicState s;
  AllocationStatus st = AllocationStatus::kOk;
  const auto f = c.thrusts(s, Vec3(1e150, -1e150, 1e150), Vec3::Zero(), Vec3::Zero(), nullptr, &st);
  expectFiniteWithinLimits(f, Vec6::Zero());
}

TEST(ThrusterAllocation, RejectsLayoutsWithoutSixDofAuthority) {
  auto t = dsThrusters();
  for (auto& th : t) th.axis = Vec3::UnitX();  // all pushing forward
  Alloc a;
  EXPECT_FALSE(a.configure(t));
  t = dsThrusters();
  t[3].min_thrust_n = 10;
  EXPECT_FALSE(a.configure(t));
}

TEST(DsController, InverseDynamicsMatchesTheModelForwardDynamics) {
  const sim::VehicleDescription v = sim::loadVehicleUrdf(std::string(MOBIDOCK_SOURCE_DIR) + "/urdf/ds.urdf");
  DsController<8> c;
  ASSERT_TRUE(c.configure(v.body, dsThrusters()));
  geo::KinematicState s;
  s.pose.orientation = geo::quatFromRpy(0.1, -0.05, 1.0);
  s.twist.linear = Vec3(0.4, -0.2, 0.1);
  s.twist.angular = Vec3(0.02, 0.01, -0.05);
  const Vec3 a(0.1, -0.05, 0.02), alpha(0.01, 0.02, -0.03);
  const Vec6 tau = c.wrench(s, s.twist.linear, a, alpha);  // still water: nu_r = nu
  // Forward dynamics with that wrench give back the commanded local accelerations.
  const geo::Mat3 Rt = s.pose.orientation.toRotationMatrix().transpose();
  Vec6 nu;
  nu << Rt * s.twist.linear, Rt * s.twist.angular;
  const Vec6 nu_dot = c.model().acceleration(tau, nu, nu, s.pose.orientation, Vec6::Zero());
  const Vec3 a_back = s.pose.orientation * (nu_dot.head<3>() + nu.tail<3>().cross(nu.head<3>()));
  EXPECT_LT((a_back - a).norm(), 1e-9);
  EXPECT_LT((s.pose.orientation * nu_dot.tail<3>() - alpha).norm(), 1e-9);
}

}  // namespace
}  // namespace mobidock::control
