// SPDX-License-Identifier: Apache-2.0
#include "mobidock/control/ds_controller.hpp"
#include "mobidock/sim/urdf_loader.hpp"

#include <gtest/gtest.h>

#include <random>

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
    const auto f = a.allocate(tau, &got);
    EXPECT_LT((got - tau).norm(), 1e-6 * (1 + tau.norm()));
    EXPECT_LE(f.cwiseAbs().maxCoeff(), 680.0 + 1e-9);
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
    EXPECT_LE(f.cwiseAbs().maxCoeff(), 680.0 + 1e-9);
    // Plain pseudo-inverse then clipping, the naive alternative.
    const Eigen::Matrix<double, 8, 1> naive =
        (a.matrix().transpose() * (a.matrix() * a.matrix().transpose()).ldlt().solve(tau)).cwiseMax(-680.0).cwiseMin(680.0);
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
  EXPECT_TRUE(a.allocate(tau).isZero());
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
