// SPDX-License-Identifier: Apache-2.0
#include "mobidock/guidance/zem.hpp"

#include "plant.hpp"

#include <gtest/gtest.h>

namespace mobidock::guidance {
namespace {

constexpr double kDt = 0.1;      // control period [s]
constexpr double kSubDt = 0.01;  // plant step [s]

Reference refOf(const geo::KinematicState& t) {
  Reference r;
  r.position = t.pose.position;
  r.velocity = t.twist.linear;
  r.acceleration = t.linear_acc;
  r.orientation = t.pose.orientation;
  r.angular_velocity = t.twist.angular;
  return r;
}

TEST(Zem, InterceptsConstantVelocityTargetFrom30m) {
  ZemLaw law;
  ASSERT_TRUE(law.configure(ZemParams{}, AttitudeParams{}));
  test::Target target(test::TargetMotion::kStraight, 0.5);
  geo::KinematicState ds;
  ds.pose.position = Vec3(-20, 15, -5);  // ~30 m away, offset on all axes
  ds.pose.orientation = geo::quatFromRpy(0, 0, 0.5);
  double min_range = 1e9;
  double t = 0.0;
  for (int k = 0; k < 4000; ++k) {  // 400 s
    const Command6 c = law.compute(ds, refOf(target.state()), kDt);
    ASSERT_TRUE(c.isFinite());
    for (int j = 0; j < 10; ++j) {
      test::integratePlant(ds, c.linear_acc, c.angular_acc, kSubDt);
      target.step(t, kSubDt);
      t += kSubDt;
    }
    min_range = std::min(min_range, (ds.pose.position - target.state().pose.position).norm());
  }
  EXPECT_LT(min_range, 0.3);
  // It ends up riding on the target: relative speed small.
  EXPECT_LT((ds.twist.linear - target.state().twist.linear).norm(), 0.05);
}

TEST(Zem, NoLateralCommandOnACollisionCourse) {
  ZemParams p;
  p.target_acc_feedforward = false;
  ZemLaw law;
  ASSERT_TRUE(law.configure(p, AttitudeParams{}));
  geo::KinematicState ds;
  ds.twist.linear = Vec3(0.3, 0, 0);
  Reference ref;
  ref.position = Vec3(10, 0, 0);  // LOS along x, relative velocity along x: ZEM_perp = 0
  const Command6 c = law.compute(ds, ref, kDt);
  EXPECT_NEAR(c.linear_acc.y(), 0.0, 1e-12);
  EXPECT_NEAR(c.linear_acc.z(), 0.0, 1e-12);
}

TEST(Zem, LateralCommandMatchesPalumboForm) {
  ZemParams p;
  p.target_acc_feedforward = false;
  p.max_acc = 10.0;
  ZemLaw law;
  ASSERT_TRUE(law.configure(p, AttitudeParams{}));
  geo::KinematicState ds;
  ds.twist.linear = Vec3(0.5, 0, 0);
  Reference ref;
  ref.position = Vec3(10, 0, 0);
  ref.velocity = Vec3(0, 0.1, 0);
  // r = (10,0,0), v = (-0.5, 0.1, 0), Vc = 0.5, t_go = 20 s, ZEM = (0, 2, 0), ZEM_perp = (0,2,0),
  // a_y = N * 2 / 400 = 0.015 for N = 3.
  const Command6 c = law.compute(ds, ref, kDt);
  EXPECT_NEAR(c.linear_acc.y(), 3.0 * 2.0 / 400.0, 1e-12);
}

TEST(Zem, TimeToGoStaysFiniteForZeroAndNegativeClosingSpeed) {
  ZemLaw law;
  ASSERT_TRUE(law.configure(ZemParams{}, AttitudeParams{}));
  EXPECT_DOUBLE_EQ(law.timeToGo(10.0, 0.0), 10.0 / 0.05);
  EXPECT_DOUBLE_EQ(law.timeToGo(10.0, -1.0), 10.0 / 0.05);  // receding
  EXPECT_DOUBLE_EQ(law.timeToGo(100.0, 0.0), 300.0);        // clamped to t_go_max
  EXPECT_DOUBLE_EQ(law.timeToGo(0.01, 1.0), 2.0);           // clamped to t_go_min
  EXPECT_DOUBLE_EQ(law.timeToGo(10.0, 0.5), 20.0);
}

TEST(Zem, RecedingTargetGivesFiniteCommandTowardsIt) {
  ZemLaw law;
  ASSERT_TRUE(law.configure(ZemParams{}, AttitudeParams{}));
  geo::KinematicState ds;
  Reference ref;
  ref.position = Vec3(10, 0, 0);
  ref.velocity = Vec3(1.0, 0.2, 0);  // running away faster than the closing speed
  const Command6 c = law.compute(ds, ref, kDt);
  ASSERT_TRUE(c.isFinite());
  EXPECT_GT(c.linear_acc.x(), 0.0);
  EXPECT_LE(c.linear_acc.norm(), ZemParams{}.max_acc + 1e-12);
}

TEST(Zem, RejectsBadParameters) {
  ZemLaw law;
  ZemParams p;
  p.navigation_constant = 0.0;
  EXPECT_FALSE(law.configure(p, AttitudeParams{}));
  p = ZemParams{};
  p.closing_speed = std::nan("");
  const Status s = law.configure(p, AttitudeParams{});
  EXPECT_FALSE(s);
  EXPECT_NE(s.message().find("zem.closing_speed"), std::string::npos);
  p = ZemParams{};
  p.t_go_min = 500.0;
  EXPECT_FALSE(law.configure(p, AttitudeParams{}));
}

}  // namespace
}  // namespace mobidock::guidance
