// SPDX-License-Identifier: Apache-2.0
#include "mobidock/guidance/mpc.hpp"

#include "plant.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace mobidock::guidance {
namespace {

using test::TargetMotion;

MpcProblem randomProblem(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MpcProblem pb;
  pb.p0 = Vec3(u(rng), u(rng), u(rng)) * 3.0;
  pb.v0 = Vec3(u(rng), u(rng), u(rng)) * 0.5;
  pb.r0 = Vec3(u(rng), u(rng), u(rng));
  pb.rv0 = Vec3(u(rng), u(rng), u(rng)) * 0.7;
  pb.ra0 = Vec3(u(rng), u(rng), u(rng)) * 0.02;
  return pb;
}

TEST(MpcCost, AnalyticGradientMatchesFiniteDifferences) {
  MpcParams p;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    const MpcProblem pb = randomProblem(rng);
    std::vector<double> x(3 * p.horizon), g(x.size());
    for (double& xi : x) xi = u(rng);
    mpcCost(p, pb, x.data(), g.data());
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double h = 1e-6;
      std::vector<double> xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      const double num = (mpcCost(p, pb, xp.data(), nullptr) - mpcCost(p, pb, xm.data(), nullptr)) / (2 * h);
      EXPECT_NEAR(g[i], num, 1e-5 * std::max(1.0, std::abs(num))) << "component " << i;
    }
  }
}

TEST(MpcCost, ZeroWhenAlreadyOnTheReferenceWithoutInput) {
  MpcParams p;
  MpcProblem pb;
  pb.p0 = pb.r0 = Vec3(1, 2, 3);
  pb.v0 = pb.rv0 = Vec3(0.5, 0, 0);
  std::vector<double> x(3 * p.horizon, 0.0);
  EXPECT_NEAR(mpcCost(p, pb, x.data(), nullptr), 0.0, 1e-15);
}

TEST(Mpc, SolutionRespectsBoundsAndBeatsTheWarmStart) {
  MpcLaw law;
  ASSERT_TRUE(law.configure(MpcParams{}, AttitudeParams{}));
  std::mt19937 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    const MpcProblem pb = randomProblem(rng);
    law.reset();
    const Vec3 u0 = law.solve(pb);
    EXPECT_NE(law.lastStatus(), StepStatus::kSolverFailed);
    EXPECT_LE(u0.cwiseAbs().maxCoeff(), MpcParams{}.max_acc + 1e-12);
    std::vector<double> zeros(3 * MpcParams{}.horizon, 0.0);
    EXPECT_LT(law.lastCost(), mpcCost(MpcParams{}, pb, zeros.data(), nullptr));
  }
}

TEST(Mpc, SplitAxesReachTheSameOptimumAsTheJointProblem) {
  MpcParams joint;
  joint.split_axes = false;
  joint.max_evaluations = 2000;
  joint.ftol_rel = 1e-14;
  MpcParams split = joint;
  split.split_axes = true;
  MpcLaw a, b;
  ASSERT_TRUE(a.configure(joint, AttitudeParams{}));
  ASSERT_TRUE(b.configure(split, AttitudeParams{}));
  std::mt19937 rng(21);
  for (int trial = 0; trial < 10; ++trial) {
    const MpcProblem pb = randomProblem(rng);
    a.reset();
    b.reset();
    const Vec3 ua = a.solve(pb), ub = b.solve(pb);
    EXPECT_NEAR(a.lastCost(), b.lastCost(), 1e-6 * std::max(1.0, a.lastCost()));
    EXPECT_LT((ua - ub).norm(), 1e-3);
  }
}

TEST(Mpc, BudgetExhaustionReturnsABoundedCommandAndSaysSo) {
  MpcParams p;
  p.max_evaluations = 2;
  MpcLaw law;
  ASSERT_TRUE(law.configure(p, AttitudeParams{}));
  MpcProblem pb;
  pb.r0 = Vec3(5, -3, 2);
  const Vec3 u0 = law.solve(pb);
  EXPECT_EQ(law.lastStatus(), StepStatus::kSolverBudgetExhausted);
  EXPECT_TRUE(u0.allFinite());
  EXPECT_LE(u0.cwiseAbs().maxCoeff(), p.max_acc + 1e-12);
}

class MpcEscort : public ::testing::TestWithParam<TargetMotion> {};

TEST_P(MpcEscort, ConvergesBelowOneCentimetreWithMatchedVelocity) {
  MpcLaw law;
  ASSERT_TRUE(law.configure(MpcParams{}, AttitudeParams{}));
  const test::LoopStats st = test::runEscortLoop(law, GetParam(), 120.0, Vec3(-1.0, 0.8, 2.0));
  ASSERT_TRUE(st.finite);
  EXPECT_LT(st.rms_err_last, 0.01);
  EXPECT_LT(st.max_err_last, 0.01);
  EXPECT_LT(st.rel_speed_end, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Targets, MpcEscort,
                         ::testing::Values(TargetMotion::kStraight, TargetMotion::kSpeedVarying, TargetMotion::kTurning),
                         test::motionName);

TEST(Mpc, RejectsBadParameters) {
  MpcLaw law;
  MpcParams p;
  p.horizon = 0;
  EXPECT_FALSE(law.configure(p, AttitudeParams{}));
  p = MpcParams{};
  p.horizon = 51;
  EXPECT_FALSE(law.configure(p, AttitudeParams{}));
  p = MpcParams{};
  p.w_input = 0.0;
  EXPECT_FALSE(law.configure(p, AttitudeParams{}));
  p = MpcParams{};
  p.dt = -0.1;
  EXPECT_FALSE(law.configure(p, AttitudeParams{}));
}

}  // namespace
}  // namespace mobidock::guidance
