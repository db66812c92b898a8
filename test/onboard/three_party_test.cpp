// SPDX-License-Identifier: Apache-2.0
// The DS's machine (with negotiate), TauvOnboard and SvOnboard over a lossy link, no
// simulator (three_party_harness.hpp). Set-points are checked against the LOS law computed
// here by hand from the agreed segment and the TAUV's position (path_follower.hpp's law:
// yaw_d = yaw_path + atan(-e / Delta), Fossen 2011, Sec. 10.3.2).
#include "three_party_harness.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace mobidock::onboard {
namespace {

using protocol::MsgType;
using protocol::Outcome;
using protocol::Party;
using protocol::Reason;
using testing::openWater;
using testing::PeerResult;
using testing::PeerScript;
using testing::runPeers;

constexpr double kPi = geo::kPi;
constexpr double kLookaheadM = 20.0;  // PathFollowerParams default, used by every script here

std::string describe(const PeerResult& r) {
  char b[400];
  std::snprintf(b, sizeof b, "settled %d t %.1f states %s/%s/%s outcomes %s/%s/%s attempts %d/%d/%d reasons %s/%s/%s",
                r.settled, r.t_s, toString(r.state[0]), toString(r.state[1]), toString(r.state[2]),
                toString(r.outcome[0]), toString(r.outcome[1]), toString(r.outcome[2]), r.attempt[0], r.attempt[1],
                r.attempt[2], toString(r.reason[0]), toString(r.reason[1]), toString(r.reason[2]));
  return b;
}

// The hand-computed LOS yaw on one segment of the agreed trajectory at (x, y).
double expectedYaw(const protocol::PathSegment& seg, double x, double y, double* cross_track = nullptr) {
  if (seg.kind == protocol::SegmentKind::kLine) {
    const double cx = std::cos(seg.heading_rad), cy = std::sin(seg.heading_rad);
    const double e = cx * (y - seg.start_y_m) - cy * (x - seg.start_x_m);  // + left of travel
    if (cross_track) *cross_track = e;
    return geo::wrapAngle(seg.heading_rad + std::atan(-e / kLookaheadM));
  }
  const double r = seg.radius_m;
  const double xc = seg.start_x_m - r * std::sin(seg.heading_rad);  // centre: to the left for r > 0
  const double yc = seg.start_y_m + r * std::cos(seg.heading_rad);
  const double d = std::hypot(x - xc, y - yc);
  const double e = (r > 0 ? 1.0 : -1.0) * (std::fabs(r) - d);
  if (cross_track) *cross_track = e;
  const double tangent = std::atan2(y - yc, x - xc) + (r > 0 ? 0.5 * kPi : -0.5 * kPi);
  return geo::wrapAngle(tangent + std::atan(-e / kLookaheadM));
}

struct PathChecks {
  int line = 0, arc = 0, line_offset = 0, arc_offset = 0;
  double worst = 0.0;
  int mission_before = 0, path_in_approach = 0, not_path_in_approach = 0;
};

PeerScript withPathChecks(PeerScript s, PathChecks& c) {
  s.observe = [&c](double, const TauvOutputs& to, const TauvNavigation& nav, const SvOutputs&, const protocol::Outputs&,
                   const protocol::Trajectory& tr) {
    const protocol::State st = to.exec.protocol_state;
    if (st == protocol::State::kRequestSent || st == protocol::State::kAccepted ||
        st == protocol::State::kTrajectoryAcked) {
      if (to.setpoints.source == SetpointSource::kMission) ++c.mission_before;
    }
    if (st != protocol::State::kApproach) return;
    if (to.setpoints.source != SetpointSource::kPath) {
      ++c.not_path_in_approach;
      return;
    }
    ++c.path_in_approach;
    const auto i = static_cast<std::size_t>(to.follower.segment);
    if (i >= tr.count || to.follower.status != planning::FollowerStatus::kFollowing) return;
    double e = 0.0;
    const double want = expectedYaw(tr.segments[i], nav.x_m, nav.y_m, &e);
    const double err = std::fabs(geo::wrapAngle(to.setpoints.yaw_rad - want));
    c.worst = std::max(c.worst, err);
    const bool line = tr.segments[i].kind == protocol::SegmentKind::kLine;
    (line ? c.line : c.arc) += 1;
    if (std::fabs(e) > 0.5) (line ? c.line_offset : c.arc_offset) += 1;
    EXPECT_NEAR(to.setpoints.speed_mps, 1.0, 1e-12);
    EXPECT_NEAR(to.setpoints.depth_m, tr.segments[i].depth_m, 1e-12);
  };
  return s;
}

void expectAgreed(const PeerResult& r, protocol::State state, Outcome outcome) {
  EXPECT_TRUE(r.agreed()) << describe(r);
  for (std::size_t p = 0; p < 3; ++p) {
    EXPECT_EQ(r.state[p], state) << "party " << p << ": " << describe(r);
    EXPECT_EQ(r.outcome[p], outcome) << "party " << p << ": " << describe(r);
  }
}

PeerScript lossy(PeerScript s, std::uint64_t seed) {
  s.seed = seed;
  s.link.loss_probability = 0.2;
  s.link.duplicate_probability = 0.15;
  s.link.latency_min_s = 0.3;
  s.link.latency_max_s = 6.0;  // messages overtake each other
  s.link.max_consecutive_losses = 3;
  return s;
}

TEST(ThreePartyPeers, OpenWaterDocksAndTheTauvFollowsTheNegotiatedLine) {
  PathChecks c;
  const PeerResult r = runPeers(withPathChecks(lossy(openWater(), 11), c));
  std::printf("open water: %s; line checks %d (%d off the line by > 0.5 m), worst %.3g rad; lost %u, duplicated %u\n",
              describe(r).c_str(), c.line, c.line_offset, c.worst, r.link.lost, r.link.duplicated);
  expectAgreed(r, protocol::State::kDone, Outcome::kDone);
  ASSERT_EQ(r.plans, 1);
  EXPECT_EQ(r.negotiations[0].kind, planning::PathKind::kLine);
  EXPECT_TRUE(r.visited(Party::kTauv, protocol::State::kApproach));
  EXPECT_GT(c.mission_before, 0);      // mission set-points until the approach
  EXPECT_GT(c.path_in_approach, 100);  // the path during it
  EXPECT_EQ(c.not_path_in_approach, 0);
  EXPECT_GT(c.line_offset, 20);  // the current keeps it off the line: the law is exercised
  EXPECT_LT(c.worst, 1e-9);
  EXPECT_GT(r.link.lost, 0u);
  EXPECT_GT(r.link.duplicated, 0u);
  EXPECT_EQ(r.tauv_last.setpoints.source, SetpointSource::kMission);  // back on its mission after the release
}

TEST(ThreePartyPeers, BoxedInAreaGivesCirclesAndTheTauvFollowsTheArc) {
  PeerScript s = lossy(openWater(), 12);
  s.sv.tether_length_m = 150.0;  // a 290 m chord at most, the 480 m run does not fit
  s.negotiation.expected_docking_time_s = 300.0;
  s.approach_duration_s = 400.0;
  PathChecks c;
  const PeerResult r = runPeers(withPathChecks(s, c));
  std::printf("boxed in: %s; arc checks %d (%d off the circle by > 0.5 m), worst %.3g rad\n", describe(r).c_str(),
              c.arc, c.arc_offset, c.worst);
  expectAgreed(r, protocol::State::kDone, Outcome::kDone);
  ASSERT_EQ(r.plans, 1);
  EXPECT_EQ(r.negotiations[0].kind, planning::PathKind::kCircles);
  EXPECT_GT(c.arc, 100);
  EXPECT_GT(c.arc_offset, 10);
  EXPECT_LT(c.worst, 1e-9);
}

TEST(ThreePartyPeers, SvDenyWithAReasonRejectsTheAttemptEverywhere) {
  PeerScript s = lossy(openWater(), 13);
  s.sv.trajectory = SvPolicyRule{SvPolicy::kDeny, Reason::kTether};
  const PeerResult r = runPeers(s);
  expectAgreed(r, protocol::State::kAwaitOperator, Outcome::kRejected);
  for (std::size_t p = 0; p < 3; ++p) {
    EXPECT_EQ(r.reason[p], Reason::kTether) << p;
    EXPECT_EQ(r.ended_by[p], Party::kSv) << p;
  }
  EXPECT_FALSE(r.visited(Party::kDs, protocol::State::kApproach));
}

TEST(ThreePartyPeers, SvCheckDeniesATrajectoryBeyondTheTetherOnceTheSvHasMoved) {
  PeerScript s = lossy(openWater(), 14);
  s.sv_moves_to_x_m = -200.0;  // after approving the request; the line runs to x = 180 m: 380 m away
  const PeerResult r = runPeers(s);
  expectAgreed(r, protocol::State::kAwaitOperator, Outcome::kRejected);
  EXPECT_TRUE(r.sv_last.last_check.done);
  EXPECT_FALSE(r.sv_last.last_check.passed);
  EXPECT_EQ(r.sv_last.last_check.reason, Reason::kTether);
  // The first sample farther than the tether less half the sample spacing (SvCheck::spacing_m).
  EXPECT_GT(std::hypot(r.sv_last.last_check.worst_x_m + 200.0, r.sv_last.last_check.worst_y_m),
            300.0 - 0.5 * r.sv_last.last_check.spacing_m);
  EXPECT_EQ(r.sv_last.counters.denied_auto, 1u);
  // The check's reason reaches every party (SvOnboard.MachineOperatorDenyCarriesTheGivenReason).
  for (std::size_t p = 0; p < protocol::kPartyCount; ++p) EXPECT_EQ(r.reason[p], Reason::kTether) << p;
  EXPECT_FALSE(r.visited(Party::kDs, protocol::State::kApproach));
}

TEST(ThreePartyPeers, SvAskWaitsForTheOperatorBeforeTheDsSeesTheRequest) {
  PeerScript s = lossy(openWater(), 15);
  s.sv.docking_request = SvPolicyRule{SvPolicy::kAsk, Reason::kOperator};
  s.operator_delay_s = 80.0;
  int pending = 0;
  double first_pending = -1.0;
  s.observe = [&](double t, const TauvOutputs&, const TauvNavigation&, const SvOutputs& so, const protocol::Outputs&,
                  const protocol::Trajectory&) {
    if (!so.exec.operator_question_pending) return;
    ++pending;
    if (first_pending < 0.0) first_pending = t;
    EXPECT_EQ(so.exec.question_subject, MsgType::kDockingRequest);
    EXPECT_EQ(so.exec.question_reason, Reason::kNone);  // the policy asks; no failed check
  };
  const PeerResult r = runPeers(s);
  expectAgreed(r, protocol::State::kDone, Outcome::kDone);
  ASSERT_GE(first_pending, 0.0);
  EXPECT_GE(pending, static_cast<int>(80.0 / 0.5) - 1);
  // The DS acts on the request only once the SV approved it, after the operator's delay.
  EXPECT_GE(r.firstEntry(Party::kDs, protocol::State::kRequestReceived), first_pending + 80.0);
}

TEST(ThreePartyPeers, OperatorDenialOfTheAskedRequestRejects) {
  PeerScript s = lossy(openWater(), 16);
  s.sv.docking_request = SvPolicyRule{SvPolicy::kAsk, Reason::kOperator};
  s.operator_approves = false;
  const PeerResult r = runPeers(s);
  expectAgreed(r, protocol::State::kAwaitOperator, Outcome::kRejected);
  EXPECT_EQ(r.reason[1], Reason::kOperator);
  EXPECT_FALSE(r.visited(Party::kDs, protocol::State::kRequestReceived));
}

// A path whose segments do not join (a 5 m gap) is refused before anyone acknowledges it:
// by the SV's check, or, with the SV approving every trajectory, by the TAUV's feasibility
// guard (Machine::trajectoryFeasible checks the joins to the wire's tolerance). It used to be
// acknowledged by the TAUV and then cancelled, when its follower refused it.
TEST(ThreePartyPeers, ATrajectoryWhoseSegmentsDoNotJoinIsRefusedBeforeItsAcknowledgement) {
  for (const bool sv_checks : {true, false}) {
    PeerScript s = lossy(openWater(), 17);
    if (!sv_checks) s.sv.trajectory = SvPolicyRule{SvPolicy::kApprove, Reason::kOperator};
    protocol::Trajectory& tr = s.trajectory_override;
    tr.id = 9;
    tr.count = 2;
    tr.segments[0] = protocol::PathSegment{protocol::SegmentKind::kLine, 0.0, 0.0, 0.0, 100.0, 0.0, 10.0};
    tr.segments[1] = protocol::PathSegment{protocol::SegmentKind::kLine, 100.0, 5.0, 0.0, 80.0, 0.0, 10.0};
    const PeerResult r = runPeers(s);
    expectAgreed(r, protocol::State::kAwaitOperator, Outcome::kRejected);
    for (std::size_t p = 0; p < 3; ++p) {
      EXPECT_EQ(r.reason[p], Reason::kTrajectoryInfeasible) << p;
      EXPECT_EQ(r.ended_by[p], sv_checks ? Party::kSv : Party::kTauv) << p;
    }
    EXPECT_FALSE(r.visited(Party::kTauv, protocol::State::kTrajectoryAcked)) << sv_checks;
    EXPECT_EQ(r.tauv_last.counters.paths_loaded, 0u);
    if (sv_checks) {
      EXPECT_EQ(r.sv_last.last_check.reason, Reason::kTrajectoryInfeasible);
    }
  }
}

// The SV's trajectory check spread over its steps (kCheckBudgetPerStep): 16 bracket polygons
// of 256 vertices about a 250 m line put every sample in every bounding box, so each of the
// 51 samples (5 m apart) costs 1 + 16 + 16 * 256 = 4,113 units; a step stops once it has spent
// 65,536, after 16 samples: 16 + 16 + 16 + 3, so the verdict comes in the 4th step, and the
// docking goes on as with a check done at once.
TEST(ThreePartyPeers, SvCheckSpreadOverStepsApprovesInTheFourthStepAndTheTauvDocks) {
  PeerScript s = lossy(openWater(), 31);
  s.ds_ignores_no_go = true;  // the DS's planner is not under test here
  const double end = 250.0;
  for (std::size_t i = 0; i < kMaxNoGoPolygons; ++i) {
    const double y0 = 50.0 + 10.0 * static_cast<double>(i);
    planning::NoGoPolygon g;
    g.name = "bracket";
    const std::size_t along = kMaxNoGoVertices - 7;
    for (std::size_t k = 0; k < along; ++k)
      g.vertices_in_local.emplace_back(-100.0 + (end + 300.0) * static_cast<double>(k) / (along - 1), -y0);
    for (const auto& [x, y] : {std::pair{end + 200.0, -y0}, {end + 200.0, y0}, {-100.0, y0}, {-100.0, y0 + 5.0},
                               {end + 205.0, y0 + 5.0}, {end + 205.0, -y0 - 5.0}, {-100.0, -y0 - 5.0}})
      g.vertices_in_local.emplace_back(x, y);
    s.sv.no_go.push_back(g);
  }
  protocol::Trajectory& tr = s.trajectory_override;
  tr.id = 5;
  tr.count = 1;
  tr.segments[0] = protocol::PathSegment{protocol::SegmentKind::kLine, 0.0, 0.0, 0.0, end, 0.0, 10.0};
  const PeerResult r = runPeers(s);
  expectAgreed(r, protocol::State::kDone, Outcome::kDone);
  EXPECT_EQ(r.sv_last.last_check.subject, protocol::MsgType::kTrajectory);
  EXPECT_TRUE(r.sv_last.last_check.passed);
  EXPECT_EQ(r.sv_last.last_check.steps, 4u);
}

TEST(ThreePartyPeers, CancelByEachPartyInApproachDisengagesToTheSameFinalState) {
  for (Party p : {Party::kDs, Party::kTauv, Party::kSv}) {
    PeerScript s = lossy(openWater(), 20 + static_cast<int>(p));
    s.cancel_by = p;
    s.cancel_in_state = protocol::State::kApproach;
    s.cancel_after_s = 15.0;
    s.cancel_reason = Reason::kOperator;
    const PeerResult r = runPeers(s);
    SCOPED_TRACE(toString(p));
    expectAgreed(r, protocol::State::kAwaitOperator, Outcome::kAborted);
    EXPECT_TRUE(r.visited(Party::kDs, protocol::State::kDisengaging));
    EXPECT_FALSE(r.visited(Party::kDs, protocol::State::kDocked));
    for (std::size_t q = 0; q < 3; ++q) {
      EXPECT_EQ(r.ended_by[q], p) << q;
      EXPECT_EQ(r.reason[q], Reason::kOperator) << q;
    }
    // After the disengage the TAUV is back on its mission.
    EXPECT_EQ(r.tauv_last.setpoints.source, SetpointSource::kMission);
  }
}

// A cancel after the TAUV acknowledged the path but before the approach began: the disengage
// keeps the TAUV on its mission (it never started on the path).
TEST(ThreePartyPeers, CancelBeforeTheApproachKeepsTheTauvOnItsMission) {
  PeerScript s = openWater();  // an ideal link, so the approach start cannot come first
  s.cancel_by = Party::kTauv;
  s.cancel_in_state = protocol::State::kTrajectoryAcked;
  s.cancel_after_s = 1.0;  // the path is loaded; the approach start needs three hops of >= 0.5 s
  int path_steps = 0, disengage_steps = 0;
  s.observe = [&](double, const TauvOutputs& to, const TauvNavigation&, const SvOutputs&, const protocol::Outputs&,
                  const protocol::Trajectory&) {
    if (to.setpoints.source == SetpointSource::kPath) ++path_steps;
    if (to.exec.protocol_state == protocol::State::kDisengaging) {
      ++disengage_steps;
      EXPECT_EQ(to.setpoints.source, SetpointSource::kMission);
    }
  };
  const PeerResult r = runPeers(s);
  expectAgreed(r, protocol::State::kAwaitOperator, Outcome::kAborted);
  EXPECT_FALSE(r.visited(Party::kTauv, protocol::State::kApproach));
  EXPECT_GT(disengage_steps, 0);
  EXPECT_EQ(path_steps, 0);
}

TEST(ThreePartyPeers, AutoRestartTriesNTimesThenWaitsForTheOperator) {
  PeerScript s = lossy(openWater(), 30);
  s.sv.tether_length_m = 15.0;  // 5 m of area after the clearance: neither a line nor a circle fits
  s.protocol.failure_policy = protocol::FailurePolicy::kAutoRestart;
  s.protocol.max_restarts = 2;
  s.protocol.restart_delay_s = 10.0;
  const PeerResult r = runPeers(s);
  expectAgreed(r, protocol::State::kAwaitOperator, Outcome::kRejected);
  EXPECT_EQ(r.attempt[0], 3);  // the first and two restarts
  EXPECT_EQ(r.plans, 3);
  EXPECT_EQ(r.plans_failed, 3);
  for (std::size_t p = 0; p < 3; ++p) EXPECT_EQ(r.reason[p], Reason::kNoPath) << p;
}

TEST(ThreePartyPeers, ReportAndWaitThenTheOperatorRestartsAndTheSecondAttemptDocks) {
  PeerScript s = lossy(openWater(), 31);
  s.cancel_by = Party::kDs;
  s.cancel_in_state = protocol::State::kApproach;
  s.cancel_reason = Reason::kFault;
  s.restart_after_s = 30.0;
  const PeerResult r = runPeers(s);
  expectAgreed(r, protocol::State::kDone, Outcome::kDone);
  EXPECT_EQ(r.attempt[0], 2);
  EXPECT_TRUE(r.visited(Party::kTauv, protocol::State::kAwaitOperator));
  EXPECT_EQ(r.plans, 2);
}

TEST(ThreePartyPeers, LoiterPolicySendsTheTauvToCircleTheLoiterPoint) {
  PeerScript s = lossy(openWater(), 32);
  s.protocol.failure_policy = protocol::FailurePolicy::kLoiter;
  s.cancel_by = Party::kTauv;
  s.cancel_in_state = protocol::State::kApproach;
  s.run_at_least_s = 2500.0;  // long enough to get there (about 600 m at 1 m/s) and circle
  const double lx = s.tauv.loiter_x_m, ly = s.tauv.loiter_y_m, R = s.tauv.loiter_radius_m;
  int far = 0, loiter_steps = 0, on_circle = 0;
  double worst = 0.0, last_distance = 0.0;
  s.observe = [&](double, const TauvOutputs& to, const TauvNavigation& nav, const SvOutputs&, const protocol::Outputs&,
                  const protocol::Trajectory&) {
    if (to.exec.protocol_state != protocol::State::kLoiter) return;
    ++loiter_steps;
    EXPECT_EQ(to.setpoints.source, SetpointSource::kLoiter);
    const double dx = nav.x_m - lx, dy = nav.y_m - ly, d = std::hypot(dx, dy);
    // On the circle (|d - R| < 1 m) the set-point is within atan(1 / Delta) of the
    // counter-clockwise tangent, phi + pi/2.
    if (std::fabs(d - R) < 1.0) {
      worst = std::max(worst, std::fabs(geo::wrapAngle(to.setpoints.yaw_rad - std::atan2(dy, dx) - 0.5 * kPi)));
      ++on_circle;
    }
    if (d > R + 200.0) {
      // Far away it heads for the point, within atan(Delta / (d - R)).
      const double bearing_to_point = std::atan2(-dy, -dx);
      EXPECT_LE(std::fabs(geo::wrapAngle(to.setpoints.yaw_rad - bearing_to_point)), std::atan(20.0 / (d - R)) + 1e-12);
      ++far;
    }
    last_distance = d;
  };
  const PeerResult r = runPeers(s);
  std::printf("loiter: %s; %d loiter steps, %d far, %d on the circle, last distance %.2f m, worst %.3g rad\n",
              describe(r).c_str(), loiter_steps, far, on_circle, last_distance, worst);
  expectAgreed(r, protocol::State::kLoiter, Outcome::kAborted);
  EXPECT_GT(far, 100);
  EXPECT_GT(loiter_steps, 1000);
  EXPECT_GT(on_circle, 50);
  EXPECT_LE(worst, std::atan(1.0 / 20.0) + 1e-12);
  EXPECT_NEAR(last_distance, R, 10.0);  // circling (the current sets it a few metres off)
}

// ---- the seeded loop ----

PeerScript randomPeers(std::uint64_t seed) {
  std::mt19937_64 g(seed * 0x9E3779B97F4A7C15ull + 7);
  const auto u = [&g]() { return static_cast<double>(g() >> 11) * 0x1.0p-53; };
  PeerScript s = openWater();
  s.seed = seed;
  s.link.latency_min_s = 0.2 + u();
  s.link.latency_max_s = s.link.latency_min_s + 6.0 * u();
  s.link.loss_probability = 0.3 * u();
  s.link.duplicate_probability = 0.2 * u();
  s.link.max_consecutive_losses = 3;
  const double pol = u();
  s.protocol.failure_policy = pol < 0.4   ? protocol::FailurePolicy::kAutoRestart
                              : pol < 0.7 ? protocol::FailurePolicy::kReportAndWait
                                          : protocol::FailurePolicy::kLoiter;
  s.protocol.max_restarts = static_cast<int>(3 * u());
  s.protocol.restart_delay_s = 5.0 + 10.0 * u();
  s.protocol.link_lost_state = u() < 0.5 ? protocol::LinkLostState::kLoiter : protocol::LinkLostState::kAwaitOperator;
  s.protocol.operator_timeout_s = 120.0;
  const auto policy = [&](double v) {
    return v < 0.05 ? SvPolicy::kDeny : v < 0.15 ? SvPolicy::kAsk : SvPolicy::kApprove;
  };
  s.sv.docking_request = SvPolicyRule{u() < 0.5 ? SvPolicy::kCheck : policy(u()), Reason::kBorder};
  s.sv.modalities = SvPolicyRule{policy(u()), Reason::kMissionSite};
  s.sv.accept = SvPolicyRule{policy(u()), Reason::kTether};
  s.sv.trajectory = SvPolicyRule{u() < 0.5 ? SvPolicy::kCheck : policy(u()), Reason::kTether};
  s.sv.trajectory_ack = SvPolicyRule{policy(u()), Reason::kBorder};
  s.sv.ask_when_check_fails = u() < 0.3;
  if (u() < 0.1) s.sv_moves_to_x_m = -200.0;
  if (u() < 0.1) s.sv.tether_length_m = 15.0;  // no path
  s.operator_delay_s = 1.0 + 40.0 * u();
  s.operator_approves = u() < 0.7;
  s.operator_silent = u() < 0.1;
  s.approach_duration_s = 20.0 + 150.0 * u();
  s.release_after_s = u() < 0.05 ? -1.0 : 5.0 + 50.0 * u();
  s.protocol.docked_timeout_s = 300.0;
  s.never_latch = u() < 0.04;
  if (u() < 0.15) s.restart_after_s = 5.0 + 60.0 * u();
  if (u() < 0.4) {
    s.cancel_by = static_cast<Party>(static_cast<int>(3 * u()) % 3);
    static constexpr protocol::State kStates[] = {protocol::State::kApproach, protocol::State::kDocked,
                                                  protocol::State::kRequestSent, protocol::State::kNegotiation,
                                                  protocol::State::kModalitiesProposed};
    const protocol::State want = kStates[static_cast<int>(5 * u()) % 5];
    // A state the canceller has; otherwise its approach.
    const bool has = (want == protocol::State::kRequestSent && s.cancel_by == Party::kTauv) ||
                     (want == protocol::State::kNegotiation && s.cancel_by == Party::kSv) ||
                     (want == protocol::State::kModalitiesProposed && s.cancel_by == Party::kDs) ||
                     want == protocol::State::kApproach || want == protocol::State::kDocked;
    s.cancel_in_state = has ? want : protocol::State::kApproach;
    s.cancel_after_s = 20.0 * u();
    s.cancel_reason = u() < 0.5 ? Reason::kFault : Reason::kOperator;
  }
  // The TAUV's lifecycle and navigation: a pause at a random point, or its navigation lost
  // for a while (long enough to go stale in some runs, navigation_timeout_s 10 s).
  if (u() < 0.12) {
    static constexpr protocol::State kPauseIn[] = {protocol::State::kRequestSent, protocol::State::kTrajectoryAcked,
                                                   protocol::State::kApproach, protocol::State::kAwaitOperator};
    s.tauv_pause_in_state = kPauseIn[static_cast<int>(4 * u()) % 4];
    s.tauv_pause_after_s = 30.0 * u();
  }
  if (u() < 0.12) {
    static constexpr protocol::State kDropIn[] = {protocol::State::kRequestSent, protocol::State::kAccepted,
                                                  protocol::State::kApproach, protocol::State::kLoiter};
    s.nav_drop_in_state = kDropIn[static_cast<int>(4 * u()) % 4];
    s.nav_drop_after_s = 30.0 * u();
    s.nav_drop_for_s = 5.0 + 60.0 * u();
  }
  s.t_end_s = 20000.0;
  return s;
}

// Safety invariants checked in every step of a run (besides the agreement at its end).
struct Invariants {
  std::uint16_t ack_approved_attempt = 0;  // the SV sent its approval of this attempt's TrajectoryAck
  int path_without_approval = 0;           // a path set-point before that approval
  int path_not_running = 0;                // a path set-point while the lifecycle is not running
  int not_finite = 0;                      // a non-finite set-point
  int active_while_paused_or_blind = 0;    // the machine in an attempt while not running or blind
  double nav_t = -1.0;
  std::string first;
  void note(const char* what, double t) {
    if (first.empty()) first = std::string(what) + " at t " + std::to_string(t);
  }
  int violations() const {
    return path_without_approval + path_not_running + not_finite + active_while_paused_or_blind;
  }
};

PeerScript withInvariants(PeerScript s, Invariants& inv) {
  const double nav_timeout = s.tauv.navigation_timeout_s;
  s.observe = [&inv, nav_timeout](double t, const TauvOutputs& to, const TauvNavigation&, const SvOutputs& so,
                                  const protocol::Outputs&, const protocol::Trajectory&) {
    for (std::size_t i = 0; i < so.message_count; ++i) {
      const protocol::Message& m = so.messages[i].message;
      if (m.type() == MsgType::kSvApproval && std::get<protocol::SvApproval>(m.body).subject == MsgType::kTrajectoryAck)
        inv.ack_approved_attempt = std::max(inv.ack_approved_attempt, m.header.attempt);
    }
    const TauvSetpoints& sp = to.setpoints;
    if (sp.source == SetpointSource::kPath) {
      if (to.exec.attempt != inv.ack_approved_attempt) {
        ++inv.path_without_approval;
        inv.note("path set-point before the SV approved the acknowledgement", t);
      }
      if (to.exec.lifecycle != lifecycle::State::kRunning) {
        ++inv.path_not_running;
        inv.note("path set-point while not running", t);
      }
    }
    if (sp.source != SetpointSource::kNone &&
        !(std::isfinite(sp.yaw_rad) && std::isfinite(sp.heading_rad) && std::isfinite(sp.speed_mps) &&
          std::isfinite(sp.depth_m) && std::isfinite(sp.yaw_rate_feedforward_radps))) {
      ++inv.not_finite;
      inv.note("non-finite set-point", t);
    }
    if (to.status != TauvStatus::kNoNavigation) inv.nav_t = t;  // fresh (or not needed) until then
    const protocol::State st = to.exec.protocol_state;
    const bool blind = to.status == TauvStatus::kNoNavigation && t - inv.nav_t > nav_timeout;
    if ((to.exec.lifecycle != lifecycle::State::kRunning || blind) && !protocol::isResting(st) &&
        st != protocol::State::kDisengaging) {
      ++inv.active_while_paused_or_blind;
      inv.note("in an attempt while not running or blind", t);
    }
  };
  return s;
}

struct LoopSummary {
  int runs = 0, agreed = 0;
  int auto_denied = 0, asked = 0, path_followed = 0, multi_attempt = 0;
  int safe = 0, paused = 0, blinded = 0;
  std::array<int, 4> outcomes{};
  std::string failures;
};

LoopSummary loop(int n, std::uint64_t seed0, testing::Broken broken) {
  LoopSummary sum;
  for (int i = 0; i < n; ++i) {
    PeerScript s = randomPeers(seed0 + static_cast<std::uint64_t>(i));
    s.broken = broken;
    Invariants inv;
    const PeerResult r = runPeers(withInvariants(s, inv));
    ++sum.runs;
    if (inv.violations() == 0) {
      ++sum.safe;
    } else if (sum.failures.size() < 1500) {
      sum.failures += "seed " + std::to_string(seed0 + static_cast<std::uint64_t>(i)) + ": " + inv.first + "\n";
    }
    if (r.tauv_paused_at_s >= 0.0) ++sum.paused;
    if (r.nav_dropped_at_s >= 0.0) ++sum.blinded;
    if (r.agreed()) {
      ++sum.agreed;
    } else if (sum.failures.size() < 1500) {
      sum.failures += "seed " + std::to_string(seed0 + static_cast<std::uint64_t>(i)) + ": " + describe(r) + "\n";
    }
    ++sum.outcomes[static_cast<std::size_t>(r.outcome[1])];
    if (r.sv_last.counters.denied_auto > 0) ++sum.auto_denied;
    if (r.sv_last.counters.asked > 0) ++sum.asked;
    if (r.tauv_last.counters.paths_loaded > 0) ++sum.path_followed;
    if (r.attempt[1] > 1) ++sum.multi_attempt;
  }
  return sum;
}

long envOr(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::strtol(v, nullptr, 10) : fallback;
}

TEST(ThreePartyPeers, SeededLoopAlwaysEndsInAgreedStates) {
  const int n = static_cast<int>(envOr("MOBIDOCK_PEER_LOOP_RUNS", 300));
  const LoopSummary s = loop(n, 1000, testing::Broken::kNone);
  std::printf(
      "peer loop: %d runs, %d agreed; outcomes done %d, rejected %d, aborted %d, none %d; "
      "runs with an automatic SV denial %d, an operator question %d, a path loaded %d, "
      "more than one attempt %d; safe %d, TAUV paused %d, navigation lost %d\n",
      s.runs, s.agreed, s.outcomes[1], s.outcomes[2], s.outcomes[3], s.outcomes[0], s.auto_denied, s.asked,
      s.path_followed, s.multi_attempt, s.safe, s.paused, s.blinded);
  EXPECT_EQ(s.agreed, s.runs) << s.failures;
  EXPECT_EQ(s.safe, s.runs) << s.failures;
  EXPECT_GT(s.paused, 0);
  EXPECT_GT(s.blinded, 0);
  // The loop covers every outcome, or it would prove less than it claims.
  EXPECT_GT(s.outcomes[1], 0);
  EXPECT_GT(s.outcomes[2], 0);
  EXPECT_GT(s.outcomes[3], 0);
  EXPECT_GT(s.auto_denied, 0);
  EXPECT_GT(s.asked, 0);
  EXPECT_GT(s.multi_attempt, 0);
}

// The invariants can fail: a TAUV that takes the path already in trajectory_acked (before the
// SV approved its acknowledgement) is caught in the runs that get that far.
TEST(ThreePartyPeers, SeededLoopCatchesATauvThatFollowsBeforeTheApproval) {
  const LoopSummary s = loop(20, 1000, testing::Broken::kTauvFollowsEarly);
  std::printf("broken peer loop (TAUV follows in trajectory_acked): %d runs, %d safe\n%s", s.runs, s.safe,
              s.failures.c_str());
  EXPECT_LT(s.safe, s.runs);
}

TEST(ThreePartyPeers, SeededLoopCatchesAnSvThatNeverAnswers) {
  const LoopSummary s = loop(20, 1000, testing::Broken::kSvNeverAnswers);
  std::printf("broken peer loop (SV never answers): %d runs, %d agreed\n%s", s.runs, s.agreed, s.failures.c_str());
  EXPECT_LT(s.agreed, s.runs);
}

}  // namespace
}  // namespace mobidock::onboard

namespace mobidock::onboard {
namespace {

// The SV's navigation stops once it approved the request (its timeout 1 s; the DS plans for
// 10 s): the trajectory is asked about (reason fault, no position to check the tether
// against), the operator's approve 20 s later is refused, and only when navigation is back
// (60 s after it stopped) is the trajectory checked and approved.
TEST(ThreePartyPeers, ATrajectoryAskedForWantOfSvNavigationIsNotApprovedBlind) {
  PeerScript s = openWater();
  s.sv.navigation_timeout_s = 1.0;
  s.plan_delay_s = 10.0;
  s.sv_nav_gap_s = 60.0;
  s.operator_delay_s = 20.0;
  int asked_for_nav = 0;
  s.observe = [&](double, const TauvOutputs&, const TauvNavigation&, const SvOutputs& so, const protocol::Outputs&,
                  const protocol::Trajectory&) {
    if (so.exec.operator_question_pending && so.exec.question_subject == MsgType::kTrajectory &&
        so.exec.question_reason == Reason::kFault)
      ++asked_for_nav;
  };
  const PeerResult r = runPeers(s);
  ASSERT_GE(r.sv_nav_dropped_at_s, 0.0);
  EXPECT_GT(asked_for_nav, 0);
  ASSERT_FALSE(r.operator_replies.empty());
  EXPECT_EQ(r.operator_replies.front().second, ExecReply::kNotInThisState);
  EXPECT_GE(r.firstEntry(Party::kDs, protocol::State::kApproach), r.sv_nav_dropped_at_s + s.sv_nav_gap_s);
  expectAgreed(r, protocol::State::kDone, Outcome::kDone);
}

// The SV's check reads the message the machine holds for the decision, not the latest copy
// it saw: a forged trajectory of another protocol version (a later sequence, a harmless 10 m
// line), which the machine drops, arrives with each real one; the real one, beyond the tether
// of the SV that moved, is still denied (the old copy-based check approved it).
TEST(ThreePartyPeers, SvCheckReadsTheHeldMessageNotAForgedCopy) {
  PeerScript s = openWater();
  s.sv_moves_to_x_m = -200.0;
  s.forge_trajectory_for_sv = true;
  const PeerResult r = runPeers(s);
  expectAgreed(r, protocol::State::kAwaitOperator, Outcome::kRejected);
  EXPECT_EQ(r.sv_last.last_check.reason, Reason::kTether);
  EXPECT_FALSE(r.visited(Party::kDs, protocol::State::kApproach));
}

// The SV approves the request at (0, 0) and then moves 400 m east; the DS's trajectory (an
// override here) runs from x = 300 to 650 m: within the 300 m tether of where the SV is now,
// but up to 650 m from where it was when it approved the request, around which the DS
// planned. Checked against both, it is denied (tether).
TEST(ThreePartyPeers, SvCheckUsesBothItsPositionNowAndAtTheRequestApproval) {
  PeerScript s = openWater();
  s.sv.tether_length_m = 300.0;
  s.sv_moves_to_x_m = 400.0;
  protocol::Trajectory t;
  t.id = 9;
  t.count = 1;
  t.segments[0] = protocol::PathSegment{protocol::SegmentKind::kLine, 300.0, 0.0, 0.0, 200.0, 0.0, 10.0};
  s.trajectory_override = t;
  const PeerResult r = runPeers(s);
  expectAgreed(r, protocol::State::kAwaitOperator, Outcome::kRejected);
  EXPECT_EQ(r.sv_last.last_check.reason, Reason::kTether);
  EXPECT_FALSE(r.visited(Party::kDs, protocol::State::kApproach));
}

}  // namespace
}  // namespace mobidock::onboard
