// SPDX-License-Identifier: Apache-2.0
#include "mobidock/guidance/escort_pid.hpp"

#include "plant.hpp"

#include <gtest/gtest.h>

namespace mobidock::guidance {
namespace {

using test::TargetMotion;

class EscortConverges : public ::testing::TestWithParam<TargetMotion> {};

TEST_P(EscortConverges, BelowOneCentimetreWithMatchedVelocityAndAttitude) {
  EscortPidLaw law;
  ASSERT_TRUE(law.configure(EscortPidParams{}, AttitudeParams{}));
  const test::LoopStats st = test::runEscortLoop(law, GetParam(), 200.0, Vec3(-1.0, 0.8, 2.0));
  ASSERT_TRUE(st.finite);
  EXPECT_LT(st.rms_err_last, 0.01);
  EXPECT_LT(st.max_err_last, 0.01);
  EXPECT_LT(st.rel_speed_end, 0.01);
  EXPECT_LT(st.att_err_end, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Targets, EscortConverges,
                         ::testing::Values(TargetMotion::kStraight, TargetMotion::kSpeedVarying,
                                           TargetMotion::kTurning, TargetMotion::kStationary),
                         test::motionName);

TEST(EscortPid, IntegralRemovesSteadyErrorFromUnmodelledDrag) {
  // A drag the law does not know leaves a P-only steady error of c v / kp; the integral removes it.
  EscortPidParams p;
  EscortPidLaw with_i;
  ASSERT_TRUE(with_i.configure(p, AttitudeParams{}));
  const auto st_i = test::runEscortLoop(with_i, TargetMotion::kStraight, 400.0, Vec3(0, 0, 1), 20.0, 0.02);
  p.ki = 0.0;
  EscortPidLaw without_i;
  ASSERT_TRUE(without_i.configure(p, AttitudeParams{}));
  const auto st_p = test::runEscortLoop(without_i, TargetMotion::kStraight, 400.0, Vec3(0, 0, 1), 20.0, 0.02);
  EXPECT_NEAR(st_p.rms_err_last, 0.02 * 0.5 / 0.16, 0.01);  // c v / kp = 6 cm
  EXPECT_LT(st_i.rms_err_last, 0.005);
}

TEST(EscortPid, AntiWindupBoundsTheIntegralUnderSaturation) {
  EscortPidParams p;
  p.ki = 0.5;
  p.integral_limit = 1.0;
  EscortPidLaw law;
  ASSERT_TRUE(law.configure(p, AttitudeParams{}));
  geo::KinematicState ds;
  Reference far;
  far.position = Vec3(100, 0, 0);  // saturates for a long time
  for (int i = 0; i < 1000; ++i) {
    const Command6 c = law.compute(ds, far, 0.1);
    EXPECT_LE(c.linear_acc.norm(), p.max_acc + 1e-12);
  }
  EXPECT_LE(law.integral().cwiseAbs().maxCoeff(), 1.0);
  EXPECT_LT(law.integral().norm(), 1e-9) << "integrated while saturated";
}

TEST(EscortPid, NoDerivativeKickWhenTheReferenceJumps) {
  EscortPidLaw law;
  EscortPidParams p;
  p.max_acc = 10.0;
  ASSERT_TRUE(law.configure(p, AttitudeParams{}));
  geo::KinematicState ds;
  Reference ref;
  const Command6 before = law.compute(ds, ref, 0.1);
  ref.position = Vec3(1, 0, 0);  // step of 1 m
  const Command6 after = law.compute(ds, ref, 0.1);
  // Only P (and a tiny I) respond: kp * 1 m, no kd/dt spike.
  EXPECT_NEAR((after.linear_acc - before.linear_acc).x(), p.kp * 1.0 + p.ki * 0.1, 1e-12);
}

TEST(EscortPid, AccelerationFeedForwardScalesWithNavigationConstant) {
  EscortPidParams p;
  p.navigation_constant = 2.0;
  EscortPidLaw law;
  ASSERT_TRUE(law.configure(p, AttitudeParams{}));
  geo::KinematicState ds;
  Reference ref;
  ref.acceleration = Vec3(0.01, -0.02, 0.0);
  EXPECT_TRUE(law.compute(ds, ref, 0.1).linear_acc.isApprox(2.0 * ref.acceleration, 1e-12));
}

TEST(EscortPid, RejectsBadParameters) {
  EscortPidLaw law;
  EscortPidParams p;
  p.kp = 0.0;
  EXPECT_FALSE(law.configure(p, AttitudeParams{}));
  p = EscortPidParams{};
  p.kd = -1.0;
  EXPECT_FALSE(law.configure(p, AttitudeParams{}));
  AttitudeParams a;
  a.max_angular_acc = 0.0;
  EXPECT_FALSE(law.configure(EscortPidParams{}, a));
}

}  // namespace
}  // namespace mobidock::guidance
