// SPDX-License-Identifier: Apache-2.0
// The safety envelope: exact answers from the rule in safety_envelope.hpp, worked by hand
// with the default profiles (closing: 0.10 m/s within 0.25 m, +0.2 m/s per m, cap 1.0;
// relative: 0.15 m/s within 1 m, +0.2 m/s per m, cap 1.5; tau = 1 s).
#include "mobidock/config/params_yaml.hpp"
#include "mobidock/guidance/safety_envelope.hpp"
#include "mobidock/guidance/wayline_guidance.hpp"

#include "plant.hpp"

#include <gtest/gtest.h>

namespace mobidock::guidance {
namespace {

constexpr double kTol = 1e-12;
const Vec3 kZero = Vec3::Zero();

void expectVecNear(const Vec3& a, const Vec3& b, double tol = kTol) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}

TEST(SafetyEnvelope, ProfileIsTheStatedClampedRamp) {
  const SafetyEnvelopeParams p;
  EXPECT_NEAR(p.closing.limit(0.0), 0.10, kTol);
  EXPECT_NEAR(p.closing.limit(0.25), 0.10, kTol);
  EXPECT_NEAR(p.closing.limit(2.0), 0.10 + 0.2 * 1.75, kTol);  // 0.45
  EXPECT_NEAR(p.closing.limit(4.75), 1.0, kTol);               // ramp ends at 0.25 + 0.9/0.2
  EXPECT_NEAR(p.closing.limit(50.0), 1.0, kTol);
  EXPECT_NEAR(p.relative.limit(0.5), 0.15, kTol);
  EXPECT_NEAR(p.relative.limit(2.0), 0.35, kTol);
  EXPECT_NEAR(p.relative.limit(100.0), 1.5, kTol);
  EXPECT_EQ(p.closing.derivative(0.1), 0.0);
  EXPECT_EQ(p.closing.derivative(2.0), 0.2);
  EXPECT_EQ(p.closing.derivative(10.0), 0.0);
}

TEST(SafetyEnvelope, ClosingAtOneMetrePerSecondAtTwoMetresGetsTheRuleDeceleration) {
  const SafetyEnvelopeParams p;
  // Docking point 2 m ahead (+x), DS closing at 1 m/s, no command. Bounds on a_x:
  //   closing:  (0.45 - 1)/1 - 0.2 * 1 = -0.75;   relative: (0.35 - 1)/1 - 0.2 * 1 = -0.85.
  const EnvelopeResult r = applySafetyEnvelope(p, kZero, Vec3(2, 0, 0), Vec3(1, 0, 0), kZero, 10.0);
  EXPECT_EQ(r.status, EnvelopeStatus::kLimited);
  expectVecNear(r.linear_acc, Vec3(-0.85, 0, 0));
  EXPECT_NEAR(r.closing_speed_mps, 1.0, kTol);
  EXPECT_NEAR(r.closing_limit_mps, 0.45, kTol);
  EXPECT_NEAR(r.relative_limit_mps, 0.35, kTol);
  // Within the 0.3 m/s^2 clamp the braking is clipped, and it says so.
  const EnvelopeResult s = applySafetyEnvelope(p, Vec3(0, 0.2, 0), Vec3(2, 0, 0), Vec3(1, 0, 0), kZero, 0.3);
  EXPECT_EQ(s.status, EnvelopeStatus::kSaturated);
  expectVecNear(s.linear_acc, Vec3(-0.3, 0, 0));
}

TEST(SafetyEnvelope, ADsInsideTheLimitsIsUntouched) {
  const SafetyEnvelopeParams p;
  // At 2 m closing at 0.2 m/s: a_x <= (0.45-0.2) - 0.04 = 0.21 and (0.35-0.2) - 0.04 = 0.11.
  const Vec3 a(0.05, 0.1, -0.02);
  const EnvelopeResult r = applySafetyEnvelope(p, a, Vec3(2, 0, 0), Vec3(0.2, 0, 0), kZero, 0.3);
  EXPECT_EQ(r.status, EnvelopeStatus::kInactive);
  EXPECT_EQ(r.linear_acc, a);  // bit for bit
  // Just beyond the relative bound (0.11) it is projected to exactly the bound.
  const EnvelopeResult q = applySafetyEnvelope(p, Vec3(0.2, 0.1, 0), Vec3(2, 0, 0), Vec3(0.2, 0, 0), kZero, 0.3);
  EXPECT_EQ(q.status, EnvelopeStatus::kLimited);
  expectVecNear(q.linear_acc, Vec3(0.11, 0.1, 0));
}

TEST(SafetyEnvelope, RecedingIsUntouchedByTheClosingLimit) {
  const SafetyEnvelopeParams p;
  // Receding at 0.3 m/s from 2 m (inside the relative limit 0.35), commanded to recede faster:
  // closing bound (0.45 + 0.3) + 0.06 > 0 holds for any a_x >= 0; relative bound on -a_x:
  // (0.35 - 0.3) - 0.2 * (-0.3) = 0.11, so a_x >= -0.11 is allowed: -0.1 is untouched.
  const Vec3 a(-0.1, 0.05, 0);
  const EnvelopeResult r = applySafetyEnvelope(p, a, Vec3(2, 0, 0), Vec3(-0.3, 0, 0), kZero, 0.3);
  EXPECT_EQ(r.status, EnvelopeStatus::kInactive);
  EXPECT_EQ(r.linear_acc, a);
  EXPECT_NEAR(r.closing_speed_mps, -0.3, kTol);
  // Far away nothing acts on a fast receding DS (relative cap 1.5 m/s).
  const EnvelopeResult f = applySafetyEnvelope(p, Vec3(-0.2, 0, 0), Vec3(30, 0, 0), Vec3(-1.2, 0, 0), kZero, 0.3);
  EXPECT_EQ(f.status, EnvelopeStatus::kInactive);
}

TEST(SafetyEnvelope, TwoActiveLimitsProjectOnTheirCorner) {
  const SafetyEnvelopeParams p;
  // At 2 m, w = (0.3, 0.4, 0): c = 0.3, s = 0.5. Closing: a_x <= (0.45-0.3) - 0.06 = 0.09.
  // Relative, n = (0.6, 0.8, 0): n.a <= (0.35-0.5) - 0.06 = -0.21. Corner: a_x = 0.09,
  // a_y = (-0.21 - 0.054)/0.8 = -0.33. A command corner + 0.5 n_c + 0.5 n_r (+ z) lies in the
  // normal cone of the corner: its projection is the corner, z untouched.
  const Vec3 corner(0.09, -0.33, 0.0);
  const Vec3 a = corner + 0.5 * Vec3(1, 0, 0) + 0.5 * Vec3(0.6, 0.8, 0) + Vec3(0, 0, 0.1);
  const EnvelopeResult r = applySafetyEnvelope(p, a, Vec3(2, 0, 0), Vec3(0.3, 0.4, 0), kZero, 10.0);
  EXPECT_EQ(r.status, EnvelopeStatus::kLimited);
  expectVecNear(r.linear_acc, corner + Vec3(0, 0, 0.1), 1e-12);
  // One active limit: (0.2, 0.2, 0) violates both, but its projection on the relative plane,
  // a - (0.28 + 0.21) n = (-0.094, -0.192, 0), satisfies the closing one.
  const EnvelopeResult o = applySafetyEnvelope(p, Vec3(0.2, 0.2, 0), Vec3(2, 0, 0), Vec3(0.3, 0.4, 0), kZero, 10.0);
  expectVecNear(o.linear_acc, Vec3(-0.094, -0.192, 0), 1e-12);
}

TEST(SafetyEnvelope, TheAccelerationLimitShortensTheSidewaysPartFirst) {
  const SafetyEnvelopeParams p;
  // At 2 m closing at 0.5: a_x <= min((0.45-0.5) - 0.1, (0.35-0.5) - 0.1) = -0.25. The command
  // (0, 0.3, 0) becomes (-0.25, 0.3, 0), |.| > 0.3: the braking stays, the sideways part
  // shrinks to sqrt(0.3^2 - 0.25^2).
  const EnvelopeResult r = applySafetyEnvelope(p, Vec3(0, 0.3, 0), Vec3(2, 0, 0), Vec3(0.5, 0, 0), kZero, 0.3);
  EXPECT_EQ(r.status, EnvelopeStatus::kLimited);
  expectVecNear(r.linear_acc, Vec3(-0.25, std::sqrt(0.09 - 0.0625), 0), 1e-12);
}

// A review found that shortening the sideways part of the projected command could break the
// limit that was not active, though a command within max_acc kept both. At 2 m with
// w = (0.7, 0.3, 0): closing c = 0.7, |w| = sqrt(0.58); by hand
//   closing:  a_x        <= (0.45 - 0.7) - 0.2 * 0.7         = -0.39
//   relative: w/|w| . a  <= (0.35 - sqrt(0.58)) - 0.2 * 0.7  = -0.551577
// and (w/|w|) * 0.5516 (norm 0.5516 < 0.6) keeps both, so a command within 0.6 exists.
TEST(SafetyEnvelope, TheAccelerationLimitKeepsTheLimitThatWasNotActive) {
  const SafetyEnvelopeParams p;
  const Vec3 w(0.7, 0.3, 0);
  const Vec3 wn = w / std::sqrt(0.58);
  const double b_closing = (0.45 - 0.7) - 0.2 * 0.7, b_relative = (0.35 - std::sqrt(0.58)) - 0.2 * 0.7;
  const EnvelopeResult r = applySafetyEnvelope(p, Vec3(0, -0.5, 0), Vec3(2, 0, 0), w, kZero, 0.6);
  EXPECT_EQ(r.status, EnvelopeStatus::kLimited);
  EXPECT_LE(r.linear_acc.norm(), 0.6 + 1e-12);
  EXPECT_LE(r.linear_acc.x(), b_closing + 1e-9);
  EXPECT_LE(wn.dot(r.linear_acc), b_relative + 1e-9) << r.linear_acc.transpose();
  // Where even the smallest braking exceeds the bound, it is clipped and says so.
  const EnvelopeResult s = applySafetyEnvelope(p, Vec3(0, -0.5, 0), Vec3(2, 0, 0), w, kZero, 0.5);
  EXPECT_EQ(s.status, EnvelopeStatus::kSaturated);
  EXPECT_NEAR(s.linear_acc.norm(), 0.5, 1e-12);
}

TEST(SafetyEnvelope, AHugeFiniteSpeedBrakesAtTheBoundInsteadOfGivingNaN) {
  const SafetyEnvelopeParams p;
  const EnvelopeResult r = applySafetyEnvelope(p, kZero, Vec3(2, 0, 0), Vec3(1e200, 1e200, 0), kZero, 0.3);
  ASSERT_TRUE(r.linear_acc.allFinite()) << r.linear_acc.transpose();
  EXPECT_EQ(r.status, EnvelopeStatus::kSaturated);
  EXPECT_NEAR(r.linear_acc.norm(), 0.3, 1e-12);
  EXPECT_LT(r.linear_acc.dot(Vec3(1, 1, 0)), 0.0) << "brakes against the motion";
}

TEST(SafetyEnvelope, LimitsAreOnTheMotionRelativeToTheDockingPoint) {
  const SafetyEnvelopeParams p;
  // The docking point accelerates at (0.1, 0.05, 0): the bound on a_x moves by 0.1.
  const EnvelopeResult r = applySafetyEnvelope(p, kZero, Vec3(2, 0, 0), Vec3(1, 0, 0), Vec3(0.1, 0.05, 0), 10.0);
  expectVecNear(r.linear_acc, Vec3(-0.75, 0, 0));
  // Moving with the docking point (w = 0) is inside any limit, at any distance.
  const EnvelopeResult m = applySafetyEnvelope(p, Vec3(0.02, 0, 0), Vec3(0.01, 0, 0), kZero, kZero, 0.3);
  EXPECT_EQ(m.status, EnvelopeStatus::kInactive);
  // Disabled: untouched even when ramming.
  SafetyEnvelopeParams off;
  off.enabled = false;
  EXPECT_EQ(applySafetyEnvelope(off, Vec3(0.3, 0, 0), Vec3(0.5, 0, 0), Vec3(1, 0, 0), kZero, 0.3).linear_acc, Vec3(0.3, 0, 0));
}

TEST(SafetyEnvelope, ValidationNamesTheField) {
  SafetyEnvelopeParams p;
  p.closing.min_mps = 0.01;  // below the docking criterion's 0.05 m/s: could never close
  Status s = p.validate();
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("guidance.envelope.closing.min_mps"), std::string::npos) << s.message();
  p = SafetyEnvelopeParams{};
  p.relative.max_mps = 0.1;  // below min
  s = p.validate();
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("guidance.envelope.relative.max_mps"), std::string::npos) << s.message();
  p = SafetyEnvelopeParams{};
  p.time_constant_s = std::nan("");
  EXPECT_FALSE(p.validate());
  GuidanceParams g = GuidanceParams::paperDefault(Vec3(0, 0, 0.6));
  g.envelope.closing.slope_per_s = 0.0;
  EXPECT_FALSE(g.validate());
}

// A DS closing fast on the docking point under the PID law: with the envelope it arrives
// within the relative limit; without it (the code before the envelope) it rams.
double fastestWithinOneMetre(bool envelope) {
  const Vec3 kDock(0, 0, 0.6);
  GuidanceParams gp = GuidanceParams::paperDefault(kDock, LawType::kPid);
  gp.envelope.enabled = envelope;
  gp.waypoints[2].pid.kp = 1.0;  // a hot law, as a wrong estimate or a strong current can make any law
  gp.waypoints[2].pid.kd = 0.3;
  WaylineGuidance g;
  EXPECT_TRUE(g.configure(gp));
  geo::KinematicState tauv, ds;
  tauv.twist.linear = Vec3(0.5, 0, 0);
  ds.pose.position = kDock + Vec3(0, 0, 3.0);
  ds.twist.linear = Vec3(0.5, 0, -0.6);  // descending at 0.6 m/s relative
  double fastest = 0.0;
  for (int k = 0; k < 600; ++k) {
    const GuidanceOutput out = g.step(ds, tauv, 0.1);
    for (int j = 0; j < 10; ++j) {
      test::integratePlant(ds, out.command.linear_acc, out.command.angular_acc, 0.01);
      test::integratePlant(tauv, Vec3::Zero(), Vec3::Zero(), 0.01);
      const Vec3 q = tauv.pose.transformPoint(kDock);
      if ((q - ds.pose.position).norm() < 1.0) fastest = std::max(fastest, (ds.twist.linear - tauv.twist.linear).norm());
    }
  }
  if (envelope) {
    EXPECT_GT(g.envelopeCounters().limited + g.envelopeCounters().saturated, 0u);
    EXPECT_EQ(g.envelopeCounters().steps, 600u);
  }
  return fastest;
}

TEST(SafetyEnvelope, GuidanceKeepsAFastDsWithinTheRelativeLimitNearTheDock) {
  // Limit 0.15 m/s within 1 m of the docking point; the discrete step may overshoot a little.
  EXPECT_LT(fastestWithinOneMetre(true), 0.17);
  EXPECT_GT(fastestWithinOneMetre(false), 0.25);  // the same approach without it: faster than a collision
}

TEST(SafetyEnvelope, GuidanceReportsWhatTheEnvelopeDid) {
  const Vec3 kDock(0, 0, 0.6);
  WaylineGuidance g;
  ASSERT_TRUE(g.configure(GuidanceParams::paperDefault(kDock, LawType::kPid)));
  geo::KinematicState tauv, ds;
  ds.pose.position = kDock + Vec3(0, 0, 2.0);
  ds.twist.linear = Vec3(0, 0, -1.0);  // 1 m/s down onto the docking point from 2 m
  const GuidanceOutput out = g.step(ds, tauv, 0.1);
  EXPECT_EQ(out.status, StepStatus::kOk);
  EXPECT_EQ(out.envelope.status, EnvelopeStatus::kSaturated);  // needs 0.85 m/s^2, has 0.3
  expectVecNear(out.command.linear_acc, Vec3(0, 0, 0.3), 1e-12);
  EXPECT_NEAR(out.envelope.closing_speed_mps, 1.0, 1e-12);
  EXPECT_EQ(g.envelopeCounters().saturated, 1u);
  g.reset();
  EXPECT_EQ(g.envelopeCounters().saturated, 0u);
}

TEST(SafetyEnvelope, YamlKeysAreReadAndCheckedByName) {
  const GuidanceParams g = config::loadGuidanceFile(std::string(MOBIDOCK_CONFIG_DIR) + "/guidance.yaml", Vec3(0, 0, 0.6), LawType::kMpc);
  EXPECT_TRUE(g.envelope.enabled);
  EXPECT_EQ(g.envelope.closing.min_mps, 0.10);
  EXPECT_EQ(g.envelope.relative.start_m, 1.0);
  EXPECT_EQ(g.waypoints[2].mpc.max_time_s, 0.02);
  const config::MapReader m = config::MapReader::fromString(
      "envelope: {time_constant_s: 2.0, closing: {min_mps: 0.2, slope_per_s: 0.1}, relative: {max_mps: 0.9}}\n"
      "mpc: {w_envelope: 5.0, max_time_s: 0.0}\n",
      "test");
  const GuidanceParams h = config::loadGuidanceParams(m, Vec3(0, 0, 0.6), LawType::kMpc);
  EXPECT_EQ(h.envelope.time_constant_s, 2.0);
  EXPECT_EQ(h.envelope.closing.min_mps, 0.2);
  EXPECT_EQ(h.envelope.closing.slope_per_s, 0.1);
  EXPECT_EQ(h.envelope.relative.max_mps, 0.9);
  EXPECT_EQ(h.waypoints[2].mpc.w_envelope, 5.0);
  EXPECT_EQ(h.waypoints[2].mpc.max_time_s, 0.0);
  try {
    config::loadGuidanceParams(config::MapReader::fromString("envelope: {closing: {min_mps: 0.01}}\n", "test"), Vec3(0, 0, 0.6),
                               LawType::kPid);
    ADD_FAILURE() << "accepted closing.min_mps 0.01";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("guidance.envelope.closing.min_mps"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mobidock::guidance
