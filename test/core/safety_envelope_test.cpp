// SPDX-License-Identifier: Apache-2.0
// The safety envelope: exact answers from the rule in safety_envelope.hpp, worked by hand
// with the default profiles (closing: 0.10 m/s within 0.25 m, +0.2 m/s per m, cap 1.0;
// relative: 0.15 m/s within 1 m, +0.2 m/s per m, cap 1.5; tau = 1 s).
#include "mobidock/config/params_yaml.hpp"
#include "mobidock/guidance/safety_envelope.hpp"
#include "mobidock/guidance/wayline_guidance.hpp"

#include "plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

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

// ---- Keep-clear limit against the TAUV hull (hullClearance and the third half-space) ----
// Default hulls: DS box half-extents (0.645, 0.815, 0.35) about its CG; TAUV axis from
// x = +0.611 to -0.719 (body frame), radius 0.0955.

geo::Pose poseAt(const Vec3& p, double yaw = 0.0) {
  geo::Pose x;
  x.position = p;
  x.orientation = geo::quatFromRpy(0, 0, yaw);
  return x;
}

TEST(HullClearance, ATauvBelowTheBoxIsTheGapLessTheRadius) {
  const HullGeometry g;
  // Axis 0.5 m below the CG, box bottom at -0.35: gap 0.15, clearance 0.15 - 0.0955.
  const HullClearance c = hullClearance(g, poseAt(Vec3::Zero()), poseAt(Vec3(0, 0, -0.5)));
  EXPECT_NEAR(c.clearance_m, 0.0545, kTol);
  expectVecNear(c.normal, Vec3(0, 0, 1));  // from the TAUV towards the DS: up
  EXPECT_NEAR(c.ds_point_in_ds.z(), -0.35, kTol);
  // The docked pose (urdf: DS interface 0.40 below its CG, TAUV interface 0.0955 above its
  // axis): the DS CG 0.4955 above the TAUV's, the hull clears it by the stated 5 cm.
  EXPECT_NEAR(hullClearance(g, poseAt(Vec3(0, 0, 0.4955)), poseAt(Vec3::Zero())).clearance_m, 0.05, kTol);
}

TEST(HullClearance, ATauvBesideAndAcrossIsMeasuredToItsNearEnd) {
  const HullGeometry g;
  // TAUV 2 m to the left, pointing left (yaw 90 deg): its aft end at y = 2 - 0.719 = 1.281,
  // the box side at 0.815: clearance 0.466 - 0.0955, normal -y, the aft end (t = 1).
  const HullClearance c = hullClearance(g, poseAt(Vec3::Zero()), poseAt(Vec3(0, 2, 0), M_PI / 2));
  EXPECT_NEAR(c.clearance_m, 0.3705, 1e-12);
  expectVecNear(c.normal, Vec3(0, -1, 0), 1e-12);
  EXPECT_NEAR(c.axis_param, 1.0, kTol);
  expectVecNear(c.ds_point_in_ds, Vec3(0, 0.815, 0), 1e-12);
  expectVecNear(c.tauv_point_in_tauv, Vec3(-0.719, 0, 0), 1e-12);
  // Off a corner: TAUV axis along x at y = 1.815, aft end x = 1.645 - 0.719 = 0.926; the box
  // edge x = 0.645, y = 0.815: distance sqrt(0.281^2 + 1^2).
  const HullClearance k = hullClearance(g, poseAt(Vec3::Zero()), poseAt(Vec3(1.645, 1.815, 0)));
  const double d = std::sqrt(0.281 * 0.281 + 1.0);
  EXPECT_NEAR(k.clearance_m, d - 0.0955, 1e-12);
  expectVecNear(k.normal, Vec3(-0.281, -1.0, 0) / d, 1e-12);
}

TEST(HullClearance, AnInteriorMinimumPastAnEdgeIsExactAndFrameFree) {
  // Box half 0.5, segment (2,0,0)-(0,2,0) past the edge x = y = 0.5: on t in [0.25, 0.75]
  // d^2 = (1.5 - 2t)^2 + (2t - 0.5)^2, least at t = 0.5: P = (1,1,0), Q = (0.5,0.5,0).
  HullGeometry g;
  g.ds_box_half_extents_m = Vec3(0.5, 0.5, 0.5);
  g.tauv_axis_fore_m = Vec3(2, 0, 0);
  g.tauv_axis_aft_m = Vec3(0, 2, 0);
  g.tauv_radius_m = 0.1;
  const HullClearance c = hullClearance(g, poseAt(Vec3::Zero()), poseAt(Vec3::Zero()));
  EXPECT_NEAR(c.clearance_m, std::sqrt(0.5) - 0.1, 1e-12);
  EXPECT_NEAR(c.axis_param, 0.5, 1e-12);
  expectVecNear(c.normal, Vec3(-1, -1, 0) / std::sqrt(2.0), 1e-12);
  // Move and turn both vehicles together: the clearance stays, the normal turns with them.
  geo::Pose a, b;
  a.orientation = b.orientation = geo::quatFromRpy(0.3, -0.2, 1.1);
  a.position = b.position = Vec3(10, -4, 7);
  const HullClearance m = hullClearance(g, a, b);
  EXPECT_NEAR(m.clearance_m, c.clearance_m, 1e-12);
  expectVecNear(m.normal, a.orientation * c.normal, 1e-12);
  // An axis through the box: clearance -r, and a unit normal all the same.
  const HullClearance o = hullClearance(HullGeometry{}, poseAt(Vec3::Zero()), poseAt(Vec3(0.2, 0.1, 0.0)));
  EXPECT_NEAR(o.clearance_m, -0.0955, kTol);
  EXPECT_NEAR(o.normal.norm(), 1.0, 1e-12);
}

TEST(KeepClear, ProfileIsTheStatedRamp) {
  const SafetyEnvelopeParams p;
  EXPECT_NEAR(p.keep_clear.limit(-0.05), 0.10, kTol);  // overlapping: still the floor
  EXPECT_NEAR(p.keep_clear.limit(0.30), 0.10, kTol);
  EXPECT_NEAR(p.keep_clear.limit(1.00), 0.205, kTol);
  EXPECT_NEAR(p.keep_clear.limit(2.00), 0.355, kTol);
  EXPECT_NEAR(p.keep_clear.limit(6.30), 1.0, kTol);
  EXPECT_NEAR(p.keep_clear.limit(20.0), 1.0, kTol);
  EXPECT_EQ(p.keep_clear.derivative(0.2), 0.0);
  EXPECT_EQ(p.keep_clear.derivative(1.0), 0.15);
  EXPECT_EQ(p.keep_clear.derivative(7.0), 0.0);
}

// A TAUV turning into a DS that holds still. TAUV at (1.5, 1.2, 0), heading +x at 0.3 m/s,
// yawing left at 0.5 rad/s: its aft end P = (0.781, 1.2, 0) swings towards the DS at
// -0.719 x 0.5 = 0.3595 m/s in -y. Closest box point Q = (0.645, 0.815, 0), d = |Q - P| =
// sqrt(0.136^2 + 0.385^2) = 0.4083148, h = d - 0.0955. u = (P - Q)/d (towards the TAUV);
// c = -u . v_P = (0.385 x 0.3595 - 0.136 x 0.3)/d = 0.2390496; Vh(h) = 0.1 + 0.15 (h - 0.3)
// = 0.1019222; a_P = w x (w x r) = (0.17975, 0, 0); bound u . a <= (Vh - c) - 0.15 c + u . a_P
// = -0.1131144. The command 0 becomes b u: an acceleration away from the TAUV.
struct TurningTauv {
  KinematicState ds, tauv;
  Vec3 u;
  double h, c, vh, b;
  TurningTauv() {
    tauv.pose = poseAt(Vec3(1.5, 1.2, 0));
    tauv.twist.linear = Vec3(0.3, 0, 0);
    tauv.twist.angular = Vec3(0, 0, 0.5);
    const Vec3 pq(0.781 - 0.645, 1.2 - 0.815, 0);
    const double d = pq.norm();
    u = pq / d;
    h = d - 0.0955;
    c = -u.dot(Vec3(0.3, -0.3595, 0));
    vh = 0.1 + 0.15 * (h - 0.3);
    b = (vh - c) - 0.15 * c + u.dot(Vec3(0.17975, 0, 0));
  }
};

TEST(KeepClear, ATauvTurningIntoTheDsMakesItAccelerateAway) {
  const SafetyEnvelopeParams p;
  const TurningTauv s;
  ASSERT_NEAR(s.b, -0.1131144, 1e-7);  // the hand figure above
  const EnvelopeResult r =
      applySafetyEnvelope(p, kZero, kZero, kZero, kZero, 10.0, s.ds, s.tauv, /*dock_limits=*/false);
  EXPECT_EQ(r.status, EnvelopeStatus::kLimited);
  EXPECT_TRUE(r.keep_clear_active);
  EXPECT_NEAR(r.clearance_m, s.h, 1e-12);
  EXPECT_NEAR(r.hull_closing_mps, s.c, 1e-12);
  EXPECT_NEAR(r.hull_limit_mps, s.vh, 1e-12);
  expectVecNear(r.linear_acc, s.b * s.u, 1e-12);
  EXPECT_LT(r.linear_acc.dot(s.u), 0.0);  // away
  // A command that already backs off harder is left alone; one that closes is cut back.
  const Vec3 away = -0.2 * s.u + Vec3(0, 0, 0.05);
  EXPECT_EQ(applySafetyEnvelope(p, away, kZero, kZero, kZero, 10.0, s.ds, s.tauv, false).linear_acc, away);
  const Vec3 closing = 0.2 * s.u + Vec3(0, 0, 0.05);
  expectVecNear(applySafetyEnvelope(p, closing, kZero, kZero, kZero, 10.0, s.ds, s.tauv, false).linear_acc,
                s.b * s.u + Vec3(0, 0, 0.05), 1e-12);
  // Disabled: untouched.
  SafetyEnvelopeParams off;
  off.keep_clear_enabled = false;
  EXPECT_EQ(applySafetyEnvelope(off, closing, kZero, kZero, kZero, 10.0, s.ds, s.tauv, false).linear_acc, closing);
}

TEST(KeepClear, IsAppliedByTheGuidanceAfterTheBlendAndCounted) {
  // The same geometry under the paper's wayline guidance: whatever the laws command, the
  // output keeps u . a <= b (to the clamp) and the counters say the keep-clear limit acted.
  const TurningTauv s;
  GuidanceParams gp = GuidanceParams::paperDefault(Vec3(0, 0, 0.4955), LawType::kPid);
  WaylineGuidance g;
  ASSERT_TRUE(g.configure(gp));
  const GuidanceOutput out = g.step(s.ds, s.tauv, 0.1);
  EXPECT_TRUE(out.envelope.keep_clear_active);
  EXPECT_LE(out.command.linear_acc.dot(s.u), s.b + 1e-9) << out.command.linear_acc.transpose();
  EXPECT_EQ(g.envelopeCounters().keep_clear, 1u);
  EXPECT_EQ(g.envelopeCounters().hold_steps, 0u);
  EXPECT_NEAR(g.envelopeCounters().min_clearance_m, s.h, 1e-12);
  EXPECT_NEAR(g.envelopeCounters().max_hull_excess_mps, s.c - s.vh, 1e-12);
  // A hold's brake (here: none) gets the keep-clear limit alone, counted as a hold step.
  const EnvelopeResult h = g.holdKeepClear(s.ds, s.tauv, kZero);
  expectVecNear(h.linear_acc, s.b * s.u, 1e-12);
  EXPECT_EQ(g.envelopeCounters().hold_steps, 1u);
  EXPECT_EQ(g.envelopeCounters().steps, 2u);
  // resetLaws keeps the counters.
  g.resetLaws();
  EXPECT_EQ(g.envelopeCounters().steps, 2u);
}

TEST(KeepClear, AFarOrMatchedTauvLeavesTheCommandAlone) {
  const SafetyEnvelopeParams p;
  KinematicState ds, tauv;
  // Matching the TAUV's motion (c_h = 0) at the docked pose: inside.
  ds.pose = poseAt(Vec3(0, 0, 0.4955));
  ds.twist.linear = tauv.twist.linear = Vec3(1.0, 0, 0);
  const Vec3 a(0.01, 0.02, -0.01);
  EnvelopeResult r = applySafetyEnvelope(p, a, kZero, kZero, kZero, 0.3, ds, tauv, false);
  EXPECT_EQ(r.status, EnvelopeStatus::kInactive);
  EXPECT_EQ(r.linear_acc, a);
  // Descending on it at 0.05 m/s from 0.25 m clearance: Vh = 0.10, bound 0.10 - 0.05 > u . a.
  ds.pose = poseAt(Vec3(0, 0, 0.6955));
  ds.twist.linear = Vec3(1.0, 0, -0.05);
  r = applySafetyEnvelope(p, a, kZero, kZero, kZero, 0.3, ds, tauv, false);
  EXPECT_EQ(r.status, EnvelopeStatus::kInactive);
  EXPECT_NEAR(r.clearance_m, 0.25, 1e-12);
  EXPECT_NEAR(r.hull_closing_mps, 0.05, 1e-12);
}

// DS CG 1.0 m above the TAUV axis (box bottom 0.65, hull top 0.0955: h = 0.5545), rising at
// 1 m/s, the TAUV rising under it at 1.5 m/s: u = -z, c_h = 0.5, Vh = 0.1 + 0.15 x 0.2545 =
// 0.138175, so -a_z <= (0.138175 - 0.5) - 0.15 x 0.5, i.e. a_z >= 0.436825.
struct RisingTauv {
  KinematicState ds, tauv;
  RisingTauv() {
    ds.pose = poseAt(Vec3(0, 0, 1.0));
    ds.twist.linear = Vec3(0, 0, 1.0);
    tauv.twist.linear = Vec3(0, 0, 1.5);
  }
};
constexpr double kRisingBound = 0.436825;

TEST(KeepClear, HoldsForHugeCommandsInEveryDirection) {
  // A projected command must pass the envelope's own check however large the command: with
  // an absolute tolerance, rounding in n . x at |a| ~ 1e4-1e5 failed it in a few percent of
  // directions and the raw command came back. Seeded directions, |a| = 1e5.
  const SafetyEnvelopeParams p;
  const TurningTauv s;
  std::uint64_t state = 12345;
  auto uniform = [&state]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  };
  int violations = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3 d(uniform(), uniform(), uniform());
    if (d.norm() < 1e-3) continue;
    const Vec3 a = 1e5 * d.normalized() + 10.0 * s.u;  // closing, plus a large tangential part
    const EnvelopeResult r = applySafetyEnvelope(p, a, kZero, kZero, kZero, 10.0, s.ds, s.tauv, false);
    if (!(r.linear_acc.dot(s.u) <= s.b + 1e-9)) ++violations;
  }
  EXPECT_EQ(violations, 0);
}

TEST(KeepClear, ParallelLimitsGiveTheTightest) {
  // Docking point 0.5045 below the DS CG, moving with the TAUV: w = -0.5 z. Closing: c = 0.5,
  // Vc = 0.1 + 0.2 x 0.2545 = 0.1509 -> a_z >= 0.5 - 0.1509 + 0.2 x 0.5 = 0.4491; relative:
  // Vr = 0.15 -> a_z >= 0.35; keep-clear 0.436825. The tightest, the closing one, holds.
  const RisingTauv s;
  const EnvelopeResult r =
      applySafetyEnvelope(SafetyEnvelopeParams{}, kZero, Vec3(0, 0, -0.5045), Vec3(0, 0, -0.5), kZero, 10.0, s.ds, s.tauv, true);
  expectVecNear(r.linear_acc, Vec3(0, 0, 0.4491), 1e-12);
  EXPECT_TRUE(r.keep_clear_active);  // the command (0) broke it too
  EXPECT_NEAR(r.hull_limit_mps, 0.138175, 1e-12);
}

TEST(KeepClear, WhereTheLimitsHaveNoCommonPointKeepingClearWins) {
  // The same hulls, but a docking point 2 m above closed on at w = +1 m/s z (as a rotating
  // TAUV's docking point can move differently from its closest hull point): closing
  // a_z <= (0.45 - 1) - 0.2 = -0.75, relative a_z <= (0.35 - 1) - 0.2 = -0.85, keep-clear
  // a_z >= 0.436825: no common point. Relative dropped, then closing: keep-clear alone.
  const RisingTauv s;
  const EnvelopeResult r =
      applySafetyEnvelope(SafetyEnvelopeParams{}, kZero, Vec3(0, 0, 2.0), Vec3(0, 0, 1.0), kZero, 10.0, s.ds, s.tauv, true);
  expectVecNear(r.linear_acc, Vec3(0, 0, kRisingBound), 1e-12);
  EXPECT_EQ(r.status, EnvelopeStatus::kLimited);
  // Without the keep-clear limit the old answer (both docking limits) stands: a_z = -0.85.
  SafetyEnvelopeParams off;
  off.keep_clear_enabled = false;
  expectVecNear(applySafetyEnvelope(off, kZero, Vec3(0, 0, 2.0), Vec3(0, 0, 1.0), kZero, 10.0, s.ds, s.tauv, true).linear_acc,
                Vec3(0, 0, -0.85), 1e-12);
}

TEST(KeepClear, ValidationNamesTheField) {
  SafetyEnvelopeParams p;
  p.keep_clear.min_mps = 0.0;
  Status st = p.validate();
  ASSERT_FALSE(st);
  EXPECT_NE(st.message().find("guidance.envelope.keep_clear.min_mps"), std::string::npos) << st.message();
  p = SafetyEnvelopeParams{};
  p.hull.tauv_radius_m = -1.0;
  st = p.validate();
  ASSERT_FALSE(st);
  EXPECT_NE(st.message().find("guidance.envelope.hull.tauv_radius_m"), std::string::npos) << st.message();
  const config::MapReader m = config::MapReader::fromString(
      "envelope: {keep_clear_enabled: false, keep_clear: {min_mps: 0.2, slope_per_s: 0.1}}\n", "test");
  const GuidanceParams h = config::loadGuidanceParams(m, Vec3(0, 0, 0.6), LawType::kPid);
  EXPECT_FALSE(h.envelope.keep_clear_enabled);
  EXPECT_EQ(h.envelope.keep_clear.min_mps, 0.2);
  EXPECT_EQ(h.envelope.keep_clear.slope_per_s, 0.1);
}

TEST(WaylineGuidance, ResetLawsForgetsTheIntegralButKeepsTheCounters) {
  // A PID at the dock waypoint builds an integral over 50 steps; after resetLaws the next
  // command is bit for bit that of a freshly configured guidance, and the counters stay.
  const Vec3 kDock(0, 0, 0.6);
  GuidanceParams gp = GuidanceParams::paperDefault(kDock, LawType::kPid);
  gp.waypoints[2].pid.ki = 0.2;
  WaylineGuidance used, fresh;
  ASSERT_TRUE(used.configure(gp));
  ASSERT_TRUE(fresh.configure(gp));
  KinematicState tauv, ds;
  ds.pose.position = kDock + Vec3(0.1, 0.05, 0.1);
  for (int k = 0; k < 50; ++k) used.step(ds, tauv, 0.1);
  const std::uint64_t steps = used.envelopeCounters().steps;
  ASSERT_EQ(steps, 50u);
  WaylineGuidance copy_without_reset;  // the same history, not reset: differs (the integral)
  ASSERT_TRUE(copy_without_reset.configure(gp));
  for (int k = 0; k < 50; ++k) copy_without_reset.step(ds, tauv, 0.1);
  used.resetLaws();
  EXPECT_EQ(used.envelopeCounters().steps, steps);
  const Vec3 a_reset = used.step(ds, tauv, 0.1).command.linear_acc;
  EXPECT_EQ(a_reset, fresh.step(ds, tauv, 0.1).command.linear_acc);
  EXPECT_NE(copy_without_reset.step(ds, tauv, 0.1).command.linear_acc, a_reset);
}

// ---- The keep-clear limit's uncertainty margin (safety_envelope.hpp, "Uncertainty margin") ----
// RisingTauv: n = +z (TAUV to DS), h = 0.5545, c_h = 0.5, Vh(h) = 0.138175, bound a_z >= 0.436825.
// With the margins the bound is  a_z >= -(Vh(h - m_h) - (c_h + m_c)) + 0.15 (c_h + m_c).

namespace margin {
constexpr int kP = 0, kTheta = 3, kV = 6, kW = 9;  // the filter's tangent blocks
}

TEST(KeepClearMargin, APositionSigmaAlongNShrinksTheClearanceByKSigma) {
  // sigma_z = 0.05 m, k = 2: m_h = 0.1, h' = 0.4545, Vh = 0.1 + 0.15 x 0.1545 = 0.123175, so
  // a_z >= -(0.123175 - 0.5) + 0.075 = 0.451825: 2 x 0.05 x 0.15 = 0.015 above the bound.
  const RisingTauv s;
  KeepClearUncertainty u;
  u.tauv_covariance(margin::kP + 2, margin::kP + 2) = 0.05 * 0.05;
  const EnvelopeResult r =
      applySafetyEnvelope(SafetyEnvelopeParams{}, kZero, kZero, kZero, kZero, 10.0, s.ds, s.tauv, false, &u);
  EXPECT_NEAR(r.position_margin_m, 0.1, 1e-15);
  EXPECT_EQ(r.velocity_margin_mps, 0.0);
  EXPECT_FALSE(r.margin_fallback);
  EXPECT_NEAR(r.clearance_m, 0.5545, 1e-12);  // reported as estimated
  EXPECT_NEAR(r.hull_limit_mps, 0.123175, 1e-12);
  expectVecNear(r.linear_acc, Vec3(0, 0, 0.451825), 1e-12);
}

TEST(KeepClearMargin, AVelocitySigmaAlongNRaisesTheClosingSpeedByKSigma) {
  // sigma_vz = 0.01 m/s: m_c = 0.02, c' = 0.52: a_z >= -(0.138175 - 0.52) + 0.078 = 0.459825
  // (0.02 x (1 + 0.15) above the bound).
  const RisingTauv s;
  KeepClearUncertainty u;
  u.tauv_covariance(margin::kV + 2, margin::kV + 2) = 0.01 * 0.01;
  const EnvelopeResult r =
      applySafetyEnvelope(SafetyEnvelopeParams{}, kZero, kZero, kZero, kZero, 10.0, s.ds, s.tauv, false, &u);
  EXPECT_EQ(r.position_margin_m, 0.0);
  EXPECT_NEAR(r.velocity_margin_mps, 0.02, 1e-15);
  EXPECT_NEAR(r.hull_closing_mps, 0.5, 1e-12);  // the estimate's, without the margin
  EXPECT_NEAR(r.hull_limit_mps, 0.138175, 1e-12);
  expectVecNear(r.linear_acc, Vec3(0, 0, 0.459825), 1e-12);
}

TEST(KeepClearMargin, AnUncertaintyAcrossNChangesNothing) {
  // Unit variances in x and y for position and velocity: nothing along n = z.
  const RisingTauv s;
  KeepClearUncertainty u;
  for (const int b : {margin::kP, margin::kV})
    for (const int i : {0, 1}) u.tauv_covariance(b + i, b + i) = 1.0;
  u.tauv_covariance(margin::kP, margin::kP + 1) = u.tauv_covariance(margin::kP + 1, margin::kP) = 0.5;
  const SafetyEnvelopeParams p;
  const EnvelopeResult with = applySafetyEnvelope(p, kZero, kZero, kZero, kZero, 10.0, s.ds, s.tauv, false, &u);
  const EnvelopeResult without = applySafetyEnvelope(p, kZero, kZero, kZero, kZero, 10.0, s.ds, s.tauv, false);
  EXPECT_EQ(with.position_margin_m, 0.0);
  EXPECT_EQ(with.velocity_margin_mps, 0.0);
  EXPECT_EQ(with.linear_acc, without.linear_acc);
  EXPECT_EQ(with.hull_limit_mps, without.hull_limit_mps);
  expectVecNear(with.linear_acc, Vec3(0, 0, kRisingBound), 1e-12);
}

TEST(KeepClearMargin, LeverArmsCarryAttitudeAndRateErrors) {
  const KeepClearMargin p;
  KeepClearUncertainty u;
  // TAUV nose 0.611 m ahead (r_P = 0.611 x), n = +z: a pitch error of 0.01 rad moves it
  // 0.00611 m along n, a pitch-rate error of 0.02 rad/s 0.01222 m/s: m_h = 0.01222, m_c = 0.02444.
  u.tauv_covariance(margin::kTheta + 1, margin::kTheta + 1) = 0.01 * 0.01;
  u.tauv_covariance(margin::kW + 1, margin::kW + 1) = 0.02 * 0.02;
  KeepClearMargins m = keepClearMargins(p, &u, Vec3::UnitZ(), Vec3(0.611, 0, 0), kZero, kZero, kZero);
  EXPECT_NEAR(m.position_m, 0.01222, 1e-15);
  EXPECT_NEAR(m.velocity_mps, 0.02444, 1e-15);
  // Yaw errors move it across n: nothing.
  KeepClearUncertainty yaw;
  yaw.tauv_covariance(margin::kTheta + 2, margin::kTheta + 2) = 0.01 * 0.01;
  m = keepClearMargins(p, &yaw, Vec3::UnitZ(), Vec3(0.611, 0, 0), kZero, kZero, kZero);
  EXPECT_EQ(m.position_m, 0.0);
  EXPECT_EQ(m.velocity_mps, 0.0);
  // A TAUV point 1 m ahead, yawing at 1 rad/s, moves at 1 m/s in y; a yaw error of 0.01 rad
  // turns that velocity by 0.01 rad: 0.01 m/s along n = x. m_c = 0.02, m_h = 0 (across).
  m = keepClearMargins(p, &yaw, Vec3::UnitX(), Vec3(1, 0, 0), Vec3(0, 0, 1), kZero, kZero);
  EXPECT_EQ(m.position_m, 0.0);
  EXPECT_NEAR(m.velocity_mps, 0.02, 1e-15);
  // The DS fix's sigmas: position 0.03 m with a TAUV sigma of 0.04 m along n gives
  // k sqrt(0.03^2 + 0.04^2) = 0.1; the DS attitude 0.01 rad at a DS point 0.5 m off n's line
  // adds 0.005 m in quadrature; velocity 0.01 m/s: m_c = 0.02.
  KeepClearUncertainty ds;
  ds.tauv_covariance(margin::kP + 2, margin::kP + 2) = 0.04 * 0.04;
  ds.ds_position_sigma_m = 0.03;
  ds.ds_velocity_sigma_mps = 0.01;
  m = keepClearMargins(p, &ds, Vec3::UnitZ(), kZero, kZero, kZero, kZero);
  EXPECT_NEAR(m.position_m, 0.1, 1e-14);
  EXPECT_NEAR(m.velocity_mps, 0.02, 1e-15);
  ds.ds_angle_sigma_rad = 0.01;
  m = keepClearMargins(p, &ds, Vec3::UnitZ(), kZero, kZero, Vec3(0.5, 0, -0.35), kZero);
  EXPECT_NEAR(m.position_m, 2.0 * std::sqrt(0.05 * 0.05 + 0.005 * 0.005), 1e-14);
}

// Exact hand cases with correlated errors and nonzero DS rate: a sign error in a Jacobian
// changes these answers (the diagonal cases above cannot see one). Error convention (local
// frame, left attitude error): dP = dp + dtheta x r_P, dV_P = dv + dw x r_P + w x (dtheta x r_P).
TEST(KeepClearMargin, CaseACorrelatedHeaveAndPitchPositionMargin) {
  // n = z, r_P = 0.611 x: n . dP = dp_z + dtheta . (r_P x n) = dp_z - 0.611 dtheta_y, so
  // var_h = 0.03^2 + 0.611^2 0.02^2 - 2 x 0.611 x 0.5 x 0.03 x 0.02 = 6.827284e-4,
  // m_h = 2 sqrt(var_h) = 0.0522581 (a flipped r_P x n gives 2 sqrt(1.4159284e-3) = 0.075258).
  KeepClearUncertainty u;
  u.tauv_covariance(margin::kP + 2, margin::kP + 2) = 0.03 * 0.03;
  u.tauv_covariance(margin::kTheta + 1, margin::kTheta + 1) = 0.02 * 0.02;
  u.tauv_covariance(margin::kP + 2, margin::kTheta + 1) = u.tauv_covariance(margin::kTheta + 1, margin::kP + 2) =
      0.5 * 0.03 * 0.02;
  const KeepClearMargins m =
      keepClearMargins(KeepClearMargin{}, &u, Vec3::UnitZ(), Vec3(0.611, 0, 0), kZero, kZero, kZero);
  EXPECT_NEAR(m.position_m, 2.0 * std::sqrt(6.827284e-4), 1e-12);
  EXPECT_NEAR(m.position_m, 0.0522581, 1e-7);
  EXPECT_EQ(m.velocity_mps, 0.0);
  EXPECT_FALSE(m.fallback);
}

TEST(KeepClearMargin, CaseBTurningTauvVelocityMargin) {
  // n = z, r_P = 0.611 x, w_tauv = 0.2 x (rolling): n . dV_P = dv_z + dw . (r_P x n)
  // + dtheta . (r_P x (n x w)) = dv_z - 0.611 dw_y + 0.1222 dtheta_z (n x w = 0.2 y,
  // r_P x 0.2 y = 0.1222 z). Sigmas theta_z 0.02, v_z 0.01, w_y 0.01: diagonal alone
  // var_c = 0.1222^2 0.02^2 + 0.01^2 + 0.611^2 0.01^2 = 1.43305236e-4, m_c = 0.0239420. That
  // part is blind to the sign of the w x (dtheta x r_P) term, so add corr(theta_z, v_z) = 0.5:
  // + 2 x 0.1222 x 0.5 x 0.02 x 0.01 = 2.444e-5, var_c = 1.67745236e-4, m_c = 0.0259032
  // (flipped: 1.18865236e-4, 0.0218051).
  KeepClearUncertainty u;
  u.tauv_covariance(margin::kTheta + 2, margin::kTheta + 2) = 0.02 * 0.02;
  u.tauv_covariance(margin::kV + 2, margin::kV + 2) = 0.01 * 0.01;
  u.tauv_covariance(margin::kW + 1, margin::kW + 1) = 0.01 * 0.01;
  const Vec3 r_p(0.611, 0, 0), w(0.2, 0, 0);
  KeepClearMargins m = keepClearMargins(KeepClearMargin{}, &u, Vec3::UnitZ(), r_p, w, kZero, kZero);
  EXPECT_NEAR(m.velocity_mps, 2.0 * std::sqrt(1.43305236e-4), 1e-12);
  EXPECT_NEAR(m.velocity_mps, 0.0239420, 1e-7);
  EXPECT_EQ(m.position_m, 0.0);  // yaw moves the nose across n
  u.tauv_covariance(margin::kTheta + 2, margin::kV + 2) = u.tauv_covariance(margin::kV + 2, margin::kTheta + 2) =
      0.5 * 0.02 * 0.01;
  m = keepClearMargins(KeepClearMargin{}, &u, Vec3::UnitZ(), r_p, w, kZero, kZero);
  EXPECT_NEAR(m.velocity_mps, 2.0 * std::sqrt(1.67745236e-4), 1e-12);
  EXPECT_NEAR(m.velocity_mps, 0.0259032, 1e-7);
  // The pitch rate's lever arm, correlated with v_z (corr 0.5): + 2 x (-0.611) x 0.5 x 0.01 x 0.01.
  u.tauv_covariance(margin::kW + 1, margin::kV + 2) = u.tauv_covariance(margin::kV + 2, margin::kW + 1) =
      0.5 * 0.01 * 0.01;
  m = keepClearMargins(KeepClearMargin{}, &u, Vec3::UnitZ(), r_p, w, kZero, kZero);
  EXPECT_NEAR(m.velocity_mps, 2.0 * std::sqrt(1.67745236e-4 - 0.611e-4), 1e-12);
}

TEST(KeepClearMargin, CaseCTheDsRateAndLeverArm) {
  // DS only (TAUV covariance zero): n = z, r_Q = (0.3, 0.4, 0), w_ds = (0, 0.5, 0.2),
  // sigmas position 0.02 m, angle 0.05 rad, velocity 0.01 m/s.
  // r_Q x n = (0.4, -0.3, 0), |.|^2 = 0.25: var_h = 0.02^2 + 0.05^2 x 0.25 = 1.025e-3.
  // n x w_ds = (-0.5, 0, 0), r_Q x (n x w_ds) = (0, 0, 0.2), |.|^2 = 0.04:
  // var_c = 0.01^2 + 0.05^2 x 0.04 = 2e-4, m_c = 2 sqrt(2e-4) = 0.0282843. ((r_Q x n) x w_ds
  // would give |.|^2 = 0.05 and 0.03; the TAUV's w in place of the DS's gives 0.02.)
  KeepClearUncertainty u;
  u.ds_position_sigma_m = 0.02;
  u.ds_angle_sigma_rad = 0.05;
  u.ds_velocity_sigma_mps = 0.01;
  const KeepClearMargins m =
      keepClearMargins(KeepClearMargin{}, &u, Vec3::UnitZ(), kZero, kZero, Vec3(0.3, 0.4, 0), Vec3(0, 0.5, 0.2));
  EXPECT_NEAR(m.position_m, 2.0 * std::sqrt(1.025e-3), 1e-12);
  EXPECT_NEAR(m.position_m, 0.0640312, 1e-7);
  EXPECT_NEAR(m.velocity_mps, 2.0 * std::sqrt(2e-4), 1e-12);
  EXPECT_NEAR(m.velocity_mps, 0.0282843, 1e-7);
}

/// One descent of the DS on a still TAUV below it (n = +z, h = z - 0.4455) under a command
/// pushing down at 0.3 m/s^2, the DS's acceleration the envelope's output; the guidance reads
/// a DS estimate biased upwards by `bias_m` and `bias_mps` (clearance too large, closing too
/// small). Returns the largest c_true - Vh(h_true) over the descent (h_true from 1.0 to 0.1 m),
/// Vh by hand: 0.10 + 0.15 (h - 0.30) above 0.30 m, 0.10 below.
double worstTrueExcess(const KeepClearUncertainty* u, double bias_m, double bias_mps) {
  const SafetyEnvelopeParams p;
  const double dt = 0.01;
  double z = 1.4455, vz = 0.0, worst = -1e9;
  for (int k = 0; k < 20000 && z - 0.4455 > 0.1; ++k) {
    KinematicState est, tauv;
    est.pose = poseAt(Vec3(0, 0, z + bias_m));
    est.twist.linear = Vec3(0, 0, vz + bias_mps);
    const EnvelopeResult r =
        applySafetyEnvelope(p, Vec3(0, 0, -0.3), kZero, kZero, kZero, 10.0, est, tauv, false, u);
    const double h = z - 0.4455, c = -vz;
    worst = std::max(worst, c - (0.10 + 0.15 * std::max(0.0, h - 0.30)));
    vz += r.linear_acc.z() * dt;
    z += vz * dt;
  }
  return worst;
}

TEST(KeepClearMargin, ATwoSigmaBiasAlongNStaysUnderTheTrueLimitOnlyWithTheMargin) {
  // sigma 0.01 m and 0.01 m/s along n (the TAUV's; the DS's would do the same), the estimate
  // wrong by 1.9 sigma on the unsafe side in both. With k = 2 the limit holds for the truth:
  // c_true = c_est + 0.019 <= Vh(h_est - 0.02) - 0.02 + 0.019 <= Vh(h_true) - 0.001. Without
  // the margin the DS closes at up to Vh(h_est) + 0.019 = Vh(h_true) + 0.019 + 0.15 x 0.019
  // (measured: -0.0011 with, +0.023 without; with k_sigma = 0 the first check fails).
  KeepClearUncertainty u;
  u.tauv_covariance(margin::kP + 2, margin::kP + 2) = 0.01 * 0.01;
  u.tauv_covariance(margin::kV + 2, margin::kV + 2) = 0.01 * 0.01;
  const double with = worstTrueExcess(&u, 0.019, 0.019);
  EXPECT_LT(with, 0.0);
  EXPECT_GT(with, -0.01);  // and it does come close to the limit: the descent is not just slow
  const double without = worstTrueExcess(nullptr, 0.019, 0.019);
  EXPECT_GT(without, 0.015);
  EXPECT_LT(worstTrueExcess(nullptr, 0.0, 0.0), 1e-3);  // unbiased, no margin needed
}

TEST(KeepClearMargin, CapsAndNoUncertainty) {
  const KeepClearMargin p;
  EXPECT_EQ(keepClearMargins(p, nullptr, Vec3::UnitZ(), kZero, kZero, kZero, kZero).position_m, 0.0);
  EXPECT_EQ(keepClearMargins(p, nullptr, Vec3::UnitZ(), kZero, kZero, kZero, kZero).velocity_mps, 0.0);
  KeepClearUncertainty big;
  big.tauv_covariance = 25.0 * Mat12::Identity();  // a filter just initialised: 5 m, 5 m/s
  const KeepClearMargins m = keepClearMargins(p, &big, Vec3::UnitZ(), kZero, kZero, kZero, kZero);
  EXPECT_EQ(m.position_m, 0.30);
  EXPECT_EQ(m.velocity_mps, 0.05);
  EXPECT_FALSE(m.fallback);
  EXPECT_TRUE(m.capped);
  KeepClearUncertainty small;
  small.tauv_covariance(2, 2) = 0.01 * 0.01;
  EXPECT_FALSE(keepClearMargins(p, &small, Vec3::UnitZ(), kZero, kZero, kZero, kZero).capped);
  KeepClearMargin k0;
  k0.k_sigma = 0.0;  // switched off
  EXPECT_EQ(keepClearMargins(k0, &big, Vec3::UnitZ(), kZero, kZero, kZero, kZero).position_m, 0.0);
  // ... the fallback too: k = 0 with an unusable covariance gives zero margins, not the caps.
  KeepClearUncertainty nan;
  nan.tauv_covariance(2, 2) = std::nan("");
  const KeepClearMargins off = keepClearMargins(k0, &nan, Vec3::UnitZ(), kZero, kZero, kZero, kZero);
  EXPECT_EQ(off.position_m, 0.0);
  EXPECT_EQ(off.velocity_mps, 0.0);
  EXPECT_FALSE(off.fallback);
  EXPECT_FALSE(off.capped);
}

TEST(KeepClearMargin, ThePsdCheckIsRelativeToTheCovariancesScale) {
  // [[1, 2], [2, 1]] x 1e-13 is indefinite (eigenvalues 3e-13, -1e-13) whatever its scale; an
  // absolute tolerance of 1e-12 took it for PSD.
  KeepClearUncertainty tiny;
  tiny.tauv_covariance(0, 0) = tiny.tauv_covariance(1, 1) = 1e-13;
  tiny.tauv_covariance(0, 1) = tiny.tauv_covariance(1, 0) = 2e-13;
  EXPECT_TRUE(keepClearMargins(KeepClearMargin{}, &tiny, Vec3::UnitZ(), kZero, kZero, kZero, kZero).fallback);
  // The same scale PSD (eigenvalues 3e-13, 1e-13) is usable; so is a zero covariance.
  tiny.tauv_covariance(0, 0) = tiny.tauv_covariance(1, 1) = 2e-13;
  tiny.tauv_covariance(0, 1) = tiny.tauv_covariance(1, 0) = 1e-13;
  EXPECT_FALSE(keepClearMargins(KeepClearMargin{}, &tiny, Vec3::UnitZ(), kZero, kZero, kZero, kZero).fallback);
  const KeepClearUncertainty zero;
  EXPECT_FALSE(keepClearMargins(KeepClearMargin{}, &zero, Vec3::UnitZ(), kZero, kZero, kZero, kZero).fallback);
  // Asymmetry of 1e-14 on entries of 1e-12 is not rounding.
  KeepClearUncertainty skew;
  skew.tauv_covariance(0, 0) = skew.tauv_covariance(1, 1) = 1e-12;
  skew.tauv_covariance(0, 1) = 1e-14;
  EXPECT_TRUE(keepClearMargins(KeepClearMargin{}, &skew, Vec3::UnitZ(), kZero, kZero, kZero, kZero).fallback);
}

TEST(KeepClearMargin, TheCountersCountCappedAndFallbackSteps) {
  EnvelopeCounters c;
  EnvelopeResult r;
  r.hull_limit_mps = 0.1;  // the keep-clear limit was evaluated
  r.margin_capped = true;
  r.position_margin_m = 0.30;
  c.add(r, 0.0, false);
  r.margin_capped = false;
  r.margin_fallback = true;
  c.add(r, 0.0, false);
  EXPECT_EQ(c.margin_capped, 1u);
  EXPECT_EQ(c.margin_fallbacks, 1u);
  EXPECT_EQ(c.max_position_margin_m, 0.30);
}

TEST(KeepClearMargin, AnUnusableUncertaintyGivesTheFallbackNeverNaN) {
  const RisingTauv s;
  const SafetyEnvelopeParams p;
  // The fallback margins (0.30 m, 0.05 m/s): h' = 0.2545 is on the flat part, Vh = 0.10,
  // c' = 0.55 (Vh' = 0 on the flat part): a_z >= -(0.10 - 0.55) = 0.45.
  std::vector<KeepClearUncertainty> bad(6);
  bad[0].tauv_covariance(2, 2) = std::nan("");
  bad[1].tauv_covariance(7, 7) = std::numeric_limits<double>::infinity();
  bad[2].tauv_covariance(2, 2) = -1e-4;  // negative variance
  bad[3].tauv_covariance(0, 0) = bad[3].tauv_covariance(1, 1) = 1.0;
  bad[3].tauv_covariance(0, 1) = bad[3].tauv_covariance(1, 0) = 2.0;  // indefinite, diagonal fine
  bad[4].tauv_covariance(0, 1) = 1.0;                                 // not symmetric
  bad[5].ds_velocity_sigma_mps = std::nan("");
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const EnvelopeResult r = applySafetyEnvelope(p, kZero, kZero, kZero, kZero, 10.0, s.ds, s.tauv, false, &bad[i]);
    EXPECT_TRUE(r.margin_fallback) << i;
    EXPECT_EQ(r.position_margin_m, 0.30) << i;
    EXPECT_EQ(r.velocity_margin_mps, 0.05) << i;
    ASSERT_TRUE(r.linear_acc.allFinite()) << i;
    expectVecNear(r.linear_acc, Vec3(0, 0, 0.45), 1e-12);
  }
  // A positive semi-definite (singular) covariance is usable.
  KeepClearUncertainty psd;
  psd.tauv_covariance(2, 2) = 1e-4;
  EXPECT_FALSE(applySafetyEnvelope(p, kZero, kZero, kZero, kZero, 10.0, s.ds, s.tauv, false, &psd).margin_fallback);
}

TEST(KeepClearMargin, DockingStaysAllowedWithTheFullMargins) {
  // At the docked pose (h = 0.05) descending on the TAUV at 0.04 m/s with the largest margins:
  // Vh(h - 0.30) = 0.10, c' = 0.09 < 0.10: inside, and a command easing the descent (bound
  // -n . a <= 0.01) is untouched.
  const SafetyEnvelopeParams p;
  KinematicState ds, tauv;
  ds.pose = poseAt(Vec3(0, 0, 0.4955));
  ds.twist.linear = Vec3(0, 0, -0.04);
  KeepClearUncertainty big;
  big.tauv_covariance = Mat12::Identity();
  const Vec3 a(0.01, 0.02, -0.005);
  const EnvelopeResult r = applySafetyEnvelope(p, a, kZero, kZero, kZero, 0.3, ds, tauv, false, &big);
  EXPECT_EQ(r.position_margin_m, 0.30);
  EXPECT_EQ(r.velocity_margin_mps, 0.05);
  EXPECT_EQ(r.status, EnvelopeStatus::kInactive);
  EXPECT_EQ(r.linear_acc, a);
}

TEST(KeepClearMargin, ValidationAndYamlNameTheField) {
  SafetyEnvelopeParams p;
  p.keep_clear_margin.max_velocity_mps = 0.06;  // above keep_clear.min_mps / 2
  Status st = p.validate();
  ASSERT_FALSE(st);
  EXPECT_NE(st.message().find("guidance.envelope.keep_clear_margin.max_velocity_mps"), std::string::npos)
      << st.message();
  p = SafetyEnvelopeParams{};
  p.keep_clear_margin.k_sigma = std::nan("");
  st = p.validate();
  ASSERT_FALSE(st);
  EXPECT_NE(st.message().find("guidance.envelope.keep_clear_margin.k_sigma"), std::string::npos) << st.message();
  p = SafetyEnvelopeParams{};
  p.keep_clear_margin.max_position_m = -0.1;
  st = p.validate();
  ASSERT_FALSE(st);
  EXPECT_NE(st.message().find("guidance.envelope.keep_clear_margin.max_position_m"), std::string::npos) << st.message();
  const config::MapReader m = config::MapReader::fromString(
      "envelope: {keep_clear_margin: {k_sigma: 3.0, max_position_m: 0.2, max_velocity_mps: 0.04}}\n", "test");
  const GuidanceParams h = config::loadGuidanceParams(m, Vec3(0, 0, 0.6), LawType::kPid);
  EXPECT_EQ(h.envelope.keep_clear_margin.k_sigma, 3.0);
  EXPECT_EQ(h.envelope.keep_clear_margin.max_position_m, 0.2);
  EXPECT_EQ(h.envelope.keep_clear_margin.max_velocity_mps, 0.04);
  const GuidanceParams f =
      config::loadGuidanceFile(std::string(MOBIDOCK_CONFIG_DIR) + "/guidance.yaml", Vec3(0, 0, 0.6), LawType::kPid);
  EXPECT_EQ(f.envelope.keep_clear_margin.k_sigma, 2.0);
}

}  // namespace
}  // namespace mobidock::guidance
