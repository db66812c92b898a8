// SPDX-License-Identifier: Apache-2.0
// SvOnboard alone: its checks against hand-placed geometry, the policy, the operator hook,
// the restrictions it sends, and the lifecycle gate.
#include "mobidock/onboard/sv_onboard.hpp"

#include "mobidock/geo/frames.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

namespace mobidock::onboard {
namespace {

using protocol::MsgType;
using protocol::Party;
using protocol::Reason;
using protocol::State;
constexpr double kDt = 0.5;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

protocol::Trajectory eastLine(double length_m) {
  protocol::Trajectory t;
  t.id = 1;
  t.count = 1;
  t.segments[0] = protocol::PathSegment{protocol::SegmentKind::kLine, 0.0, 0.0, 0.0, length_m, 0.0, 10.0};
  return t;
}

planning::NoGoPolygon square(double x0, double y0, double x1, double y1) {
  planning::NoGoPolygon p;
  p.vertices_in_local = {planning::Vec2(x0, y0), planning::Vec2(x1, y0), planning::Vec2(x1, y1),
                         planning::Vec2(x0, y1)};
  p.name = "lane";
  return p;
}

std::unique_ptr<SvOnboard> configured(const SvOnboardParams& p, bool run = true) {
  auto s = std::make_unique<SvOnboard>();
  EXPECT_TRUE(s->configure(p).isOk()) << s->configure(p).message();
  EXPECT_TRUE(s->transition(lifecycle::Transition::kConnect, 0.0).isOk());
  if (run) {
    EXPECT_TRUE(s->transition(lifecycle::Transition::kStart, 0.0).isOk());
  }
  return s;
}

// Samples every h = 200 / ceil(200 / 5) = 5 m, each standing for h / 2 = 2.5 m of the line
// either side: the first farther than 150 - 2.5 = 147.5 m from the SV is x = 150 m.
TEST(SvOnboard, TrajectoryCheckFindsTheFirstPointBeyondTheTether) {
  SvOnboardParams p;
  p.tether_length_m = 150.0;
  auto s = configured(p);
  const SvCheck c = s->checkTrajectory(eastLine(200.0), 0.0, 0.0);
  EXPECT_FALSE(c.passed);
  EXPECT_EQ(c.reason, Reason::kTether);
  EXPECT_DOUBLE_EQ(c.worst_x_m, 150.0);
  EXPECT_DOUBLE_EQ(c.spacing_m, 5.0);
  EXPECT_TRUE(s->checkTrajectory(eastLine(200.0), 60.0, 0.0).passed);   // 140 m <= 147.5 m to the far end
  EXPECT_FALSE(s->checkTrajectory(eastLine(200.0), 51.0, 0.0).passed);  // 149 m: within the tether, not the margin
}

TEST(SvOnboard, TrajectoryCheckFindsBordersAndTheMissionSite) {
  SvOnboardParams p;
  p.tether_length_m = 1000.0;
  p.no_go = {square(101.0, -10.0, 120.0, 10.0)};
  auto s = configured(p);
  SvCheck c = s->checkTrajectory(eastLine(200.0), 0.0, 0.0);
  EXPECT_EQ(c.reason, Reason::kBorder);
  EXPECT_DOUBLE_EQ(c.worst_x_m, 100.0);  // the first 5 m sample within 2.5 m of [101, 120]
  p.no_go.clear();
  p.site_radius_m = 122.0;
  auto s2 = configured(p);
  c = s2->checkTrajectory(eastLine(200.0), 0.0, 0.0);
  EXPECT_EQ(c.reason, Reason::kMissionSite);
  EXPECT_DOUBLE_EQ(c.worst_x_m, 120.0);  // the first beyond 122 - 2.5 m
  protocol::Trajectory bad = eastLine(100.0);
  bad.segments[0].length_m = std::nan("");
  EXPECT_EQ(s2->checkTrajectory(bad, 0.0, 0.0).reason, Reason::kTrajectoryInfeasible);
}

TEST(SvOnboard, RequestCheckRefusesATauvInsideANoGoArea) {
  SvOnboardParams p;
  p.no_go = {square(-10.0, -10.0, 10.0, 10.0)};
  auto s = configured(p);
  protocol::DockingRequest r;
  r.tauv.x_m = 2.0;
  r.tauv.y_m = 3.0;
  EXPECT_EQ(s->checkRequest(r).reason, Reason::kBorder);
  r.tauv.x_m = 20.0;
  EXPECT_TRUE(s->checkRequest(r).passed);
}

TEST(SvOnboard, ValidateNamesTheField) {
  SvOnboardParams p;
  p.modalities.policy = SvPolicy::kCheck;
  EXPECT_TRUE(contains(p.validate().message(), "check is a policy for docking_request and trajectory"));
  p = SvOnboardParams();
  p.trajectory = SvPolicyRule{SvPolicy::kDeny, Reason::kNone};
  EXPECT_TRUE(contains(p.validate().message(), "trajectory.deny_reason")) << p.validate().message();
  p = SvOnboardParams();
  p.tether_length_m = 0.0;
  EXPECT_TRUE(contains(p.validate().message(), "tether_length_m")) << p.validate().message();
  p = SvOnboardParams();
  p.no_go = {square(0, 0, 0, 0)};
  EXPECT_TRUE(contains(p.validate().message(), "no_go[0]")) << p.validate().message();
  p = SvOnboardParams();
  p.protocol.link_lost_s = 1.0;
  EXPECT_TRUE(contains(p.validate().message(), "protocol.link_lost_s")) << p.validate().message();
}

// A TAUV machine's request, delivered to the SV.
protocol::Message request(protocol::Machine& tauv, double t) {
  (void)tauv.command(protocol::LocalCommand::kStart, t);
  const protocol::Outputs& o = tauv.step(t);
  return o.messages[0].message;
}

TEST(SvOnboard, AskedRequestWaitsForTheOperatorAndTheApprovalCarriesTheSvPosition) {
  SvOnboardParams p;
  p.docking_request = SvPolicyRule{SvPolicy::kAsk, Reason::kOperator};
  p.tether_length_m = 250.0;
  auto s = configured(p);
  auto tauv = std::make_unique<protocol::Machine>();
  ASSERT_TRUE(tauv->configure(Party::kTauv, protocol::ProtocolParams{}).isOk());
  s->receive(SvNavigation{30.0, -40.0}, 0.0);
  s->receive(request(*tauv, 0.0), 1.0);
  SvOutputs o = s->step(1.0, kDt);
  EXPECT_TRUE(o.exec.operator_question_pending);
  EXPECT_EQ(o.exec.question_subject, MsgType::kDockingRequest);
  EXPECT_DOUBLE_EQ(o.exec.question_since_s, 1.0);
  for (std::size_t i = 0; i < o.message_count; ++i)
    EXPECT_NE(o.messages[i].message.type(), MsgType::kSvApproval);  // nothing approved yet
  o = s->step(20.0, kDt);
  EXPECT_TRUE(o.exec.operator_question_pending);  // still waiting
  s->receive(SvNavigation{35.0, -45.0}, 21.0);
  s->receive(ExecCommand{ExecCommandKind::kApprove, Reason::kNone, {}}, 21.0);
  EXPECT_EQ(s->outputs().exec.last_reply, ExecReply::kAccepted);
  o = s->step(21.0, kDt);
  EXPECT_FALSE(o.exec.operator_question_pending);
  bool approved = false;
  for (std::size_t i = 0; i < o.message_count; ++i) {
    const protocol::Message& m = o.messages[i].message;
    if (m.type() != MsgType::kSvApproval) continue;
    approved = true;
    const auto& a = std::get<protocol::SvApproval>(m.body);
    EXPECT_EQ(a.subject, MsgType::kDockingRequest);
    EXPECT_DOUBLE_EQ(a.sv.x_m, 35.0);  // the SV's position when it approved
    EXPECT_DOUBLE_EQ(a.sv.y_m, -45.0);
    EXPECT_DOUBLE_EQ(a.sv.tether_length_m, 250.0);
  }
  EXPECT_TRUE(approved);
}

TEST(SvOnboard, NotRunningApprovesNothingButDeniesOnCommand) {
  SvOnboardParams p;  // the request's policy is check, which would pass
  auto s = configured(p, false);
  auto tauv = std::make_unique<protocol::Machine>();
  ASSERT_TRUE(tauv->configure(Party::kTauv, protocol::ProtocolParams{}).isOk());
  s->receive(SvNavigation{0.0, 0.0}, 0.0);
  s->receive(request(*tauv, 0.0), 1.0);
  SvOutputs o = s->step(1.0, kDt);
  EXPECT_TRUE(o.exec.operator_question_pending);  // a human decides while not running
  EXPECT_EQ(o.counters.approved_auto, 0u);
  s->receive(ExecCommand{ExecCommandKind::kApprove, Reason::kNone, {}}, 2.0);
  EXPECT_EQ(s->outputs().exec.last_reply, ExecReply::kNotRunning);
  s->receive(ExecCommand{ExecCommandKind::kDeny, Reason::kNone, {}}, 2.0);
  EXPECT_EQ(s->outputs().exec.last_reply, ExecReply::kAccepted);
  o = s->step(2.0, kDt);
  bool denied = false;
  for (std::size_t i = 0; i < o.message_count; ++i)
    if (o.messages[i].message.type() == MsgType::kSvDenial) denied = true;
  EXPECT_TRUE(denied);
  EXPECT_EQ(o.exec.outcome, protocol::Outcome::kRejected);
}

TEST(SvOnboard, NoRequestIsApprovedWithoutTheSvsPosition) {
  SvOnboardParams p;
  p.docking_request = SvPolicyRule{SvPolicy::kApprove, Reason::kOperator};
  auto s = configured(p);
  auto tauv = std::make_unique<protocol::Machine>();
  ASSERT_TRUE(tauv->configure(Party::kTauv, protocol::ProtocolParams{}).isOk());
  s->receive(request(*tauv, 0.0), 1.0);  // no SvNavigation yet
  SvOutputs o = s->step(1.0, kDt);
  EXPECT_TRUE(o.exec.operator_question_pending);
  EXPECT_EQ(o.exec.question_reason, Reason::kFault);
  EXPECT_EQ(o.status, SvStatus::kNoNavigation);
  s->receive(ExecCommand{ExecCommandKind::kApprove, Reason::kNone, {}}, 2.0);
  EXPECT_EQ(s->outputs().exec.last_reply, ExecReply::kNotInThisState);
  s->receive(SvNavigation{5.0, 6.0}, 3.0);
  s->receive(ExecCommand{ExecCommandKind::kApprove, Reason::kNone, {}}, 3.0);
  EXPECT_EQ(s->outputs().exec.last_reply, ExecReply::kAccepted);
  o = s->step(3.0, kDt);
  bool approved = false;
  for (std::size_t i = 0; i < o.message_count; ++i) {
    if (o.messages[i].message.type() != MsgType::kSvApproval) continue;
    approved = true;
    EXPECT_DOUBLE_EQ(std::get<protocol::SvApproval>(o.messages[i].message.body).sv.x_m, 5.0);
  }
  EXPECT_TRUE(approved);
}

TEST(SvOnboard, CommandsForOtherVesselsAreRefused) {
  auto s = configured(SvOnboardParams{});
  for (ExecCommandKind k : {ExecCommandKind::kStartDocking, ExecCommandKind::kSetMission}) {
    s->receive(ExecCommand{k, Reason::kNone, {}}, 0.0);
    EXPECT_EQ(s->outputs().exec.last_reply, ExecReply::kNotForThisVessel) << toString(k);
  }
  s->receive(ExecCommand{ExecCommandKind::kApprove, Reason::kNone, {}}, 0.0);
  EXPECT_EQ(s->outputs().exec.last_reply, ExecReply::kNotInThisState);  // no question
  s->receive(ExecCommand{}, 0.0);                                       // nobody filled it in
  EXPECT_EQ(s->outputs().exec.last_reply, ExecReply::kBadCommand);
}

// Found while building SvOnboard: Machine::operatorCommand(kDeny, t, reason) took a reason,
// but the SvDenial it sent always said kOperator, so an automatic check that denies for the
// tether could not say so on the wire. The reason given is sent.
TEST(SvOnboard, MachineOperatorDenyCarriesTheGivenReason) {
  protocol::ProtocolParams p;
  p.sv_rules[static_cast<std::size_t>(MsgType::kDockingRequest)].verdict = protocol::Verdict::kAsk;
  auto sv = std::make_unique<protocol::Machine>();
  auto tauv = std::make_unique<protocol::Machine>();
  ASSERT_TRUE(sv->configure(Party::kSv, p).isOk());
  ASSERT_TRUE(tauv->configure(Party::kTauv, p).isOk());
  sv->receive(request(*tauv, 0.0), 1.0);
  (void)sv->step(1.0);
  ASSERT_TRUE(sv->operatorCommand(protocol::OperatorAction::kDeny, 2.0, Reason::kTether));
  const protocol::Outputs& o = sv->step(2.0);
  bool found = false;
  for (std::size_t i = 0; i < o.message_count; ++i) {
    if (o.messages[i].message.type() != MsgType::kSvDenial) continue;
    found = true;
    EXPECT_EQ(std::get<protocol::SvDenial>(o.messages[i].message.body).reason, Reason::kTether);
  }
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace mobidock::onboard

namespace mobidock::onboard {
namespace {

// A no-go strip 3 m wide, x in [101, 104], across a 200 m line sampled every 5 m: no sample
// falls inside it (100 and 105 m are outside), so a point-only check passed this line. With
// the margin, the sample at 100 m is 1 m from the strip, within h / 2 = 2.5 m: denied.
TEST(SvOnboard, TrajectoryCheckFindsAThinPolygonBetweenSamples) {
  SvOnboardParams p;
  p.tether_length_m = 1000.0;
  p.no_go = {square(101.0, -50.0, 104.0, 50.0)};
  auto s = configured(p);
  const SvCheck c = s->checkTrajectory(eastLine(200.0), 0.0, 0.0);
  EXPECT_FALSE(c.passed);
  EXPECT_EQ(c.reason, Reason::kBorder);
  EXPECT_DOUBLE_EQ(c.worst_x_m, 100.0);
  // Shifted 3 m north of the strip's end (y = 50): the line passes it 3 m away, clear of 2.5 m.
  protocol::Trajectory north = eastLine(200.0);
  north.segments[0].start_y_m = 53.0;
  EXPECT_TRUE(s->checkTrajectory(north, 0.0, 53.0).passed);
  north.segments[0].start_y_m = 52.0;  // 2 m away: within the margin
  EXPECT_EQ(s->checkTrajectory(north, 0.0, 52.0).reason, Reason::kBorder);
}

// An arc of radius 20 m about (0, 0) from (20, 0), a quarter turn (31.4 m), in 7 intervals
// (h = 4.49 m, samples every 12.86 deg): a 0.6 m no-go square across the arc at 45 deg,
// halfway between two samples, contains no sample (a point-only check passed it) but is
// within h / 2 of one: denied.
TEST(SvOnboard, TrajectoryCheckFindsAPolygonOutsideAnArcBetweenSamples) {
  SvOnboardParams p;
  p.tether_length_m = 1000.0;
  const double c45 = 20.0 * std::cos(0.25 * geo::kPi), s45 = 20.0 * std::sin(0.25 * geo::kPi);
  // Its inner corner 0.3 m inside the arc at 45 deg, its outer one 0.55 m outside.
  const double d = 19.7 / 20.0;
  planning::NoGoPolygon q;
  q.vertices_in_local = {planning::Vec2(c45 * d, s45 * d), planning::Vec2(c45 * d + 0.6, s45 * d),
                         planning::Vec2(c45 * d + 0.6, s45 * d + 0.6), planning::Vec2(c45 * d, s45 * d + 0.6)};
  q.name = "buoy";
  p.no_go = {q};
  auto s = configured(p);
  protocol::Trajectory t;
  t.id = 2;
  t.count = 1;
  t.segments[0] =
      protocol::PathSegment{protocol::SegmentKind::kArc, 20.0, 0.0, 0.5 * geo::kPi, 10.0 * geo::kPi, 20.0, 10.0};
  const SvCheck c = s->checkTrajectory(t, 0.0, 0.0);
  EXPECT_NEAR(c.spacing_m, 10.0 * geo::kPi / 7.0, 1e-12);  // ceil(31.4 / 5) = 7 intervals
  EXPECT_FALSE(c.passed);
  EXPECT_EQ(c.reason, Reason::kBorder);
}

// A 400 m line at check_step_m 5 m would need 80 samples; at most 64 are taken (h = 6.25 m),
// coarser than configured: the check does not approve, it asks a human.
TEST(SvOnboard, TrajectoryCheckCoarserThanConfiguredAsksAHuman) {
  SvOnboardParams p;
  p.tether_length_m = 1000.0;
  auto s = configured(p);
  const SvCheck c = s->checkTrajectory(eastLine(400.0), 0.0, 0.0);
  EXPECT_DOUBLE_EQ(c.spacing_m, 6.25);
  EXPECT_FALSE(c.passed);
  EXPECT_TRUE(c.needs_human);
  EXPECT_TRUE(s->checkTrajectory(eastLine(320.0), 0.0, 0.0).passed);  // 64 samples of 5 m
}

// An arc of radius 1e-310 m passes the message checks (finite, non-zero), but its sample 5 m
// along is at angle 5 / 1e-310 = inf: sin and cos of it are NaN, and every "is it outside?"
// comparison with NaN is false. Such a path was approved; it is refused as infeasible. A NaN
// SV position (checkTrajectory is public) fails the tether test instead of passing it.
TEST(SvOnboard, TrajectoryCheckRefusesANonFiniteSample) {
  SvOnboardParams p;
  p.no_go = {square(500.0, 500.0, 510.0, 510.0)};
  auto s = configured(p);
  protocol::Trajectory t;
  t.id = 3;
  t.count = 1;
  t.segments[0] = protocol::PathSegment{protocol::SegmentKind::kArc, 0.0, 0.0, 0.0, 10.0, 1e-310, 10.0};
  const SvCheck c = s->checkTrajectory(t, 0.0, 0.0);
  EXPECT_TRUE(c.done);
  EXPECT_FALSE(c.passed);
  EXPECT_EQ(c.reason, Reason::kTrajectoryInfeasible);
  EXPECT_TRUE(std::isfinite(c.worst_x_m) && std::isfinite(c.worst_y_m));
  const double nan = std::nan("");
  const SvCheck at_nan = s->checkTrajectory(eastLine(20.0), nan, 0.0);
  EXPECT_FALSE(at_nan.passed);
  EXPECT_EQ(at_nan.reason, Reason::kTether);
  EXPECT_TRUE(s->checkTrajectory(eastLine(20.0), 0.0, 0.0).passed);  // the same line from a real position
}

// advanceCheck() is public and the job's path a plain member: a segment length put in by hand
// that is NaN, infinite or not positive is refused (it once reached static_cast<int>(NaN), and
// the path was approved); the same job with its length restored passes.
TEST(SvOnboard, AdvanceCheckRefusesASegmentLengthThatIsNotFiniteAndPositive) {
  SvOnboardParams p;
  auto s = configured(p);
  SvTetherCentres centre;
  centre.count = 1;
  for (const double len : {std::nan(""), std::numeric_limits<double>::infinity(), 0.0, -5.0, 20.0}) {
    SvCheckJob job;
    s->beginCheck(eastLine(20.0), centre, job);
    ASSERT_FALSE(job.finished);
    job.path.segments[0].length_m = len;
    ASSERT_TRUE(s->advanceCheck(job, std::numeric_limits<std::uint64_t>::max()));
    if (len == 20.0) {
      EXPECT_TRUE(job.result.passed);
    } else {
      EXPECT_FALSE(job.result.passed) << len;
      EXPECT_EQ(job.result.reason, Reason::kTrajectoryInfeasible) << len;
    }
  }
}

}  // namespace
}  // namespace mobidock::onboard
