// SPDX-License-Identifier: Apache-2.0
// The protocol's real-time calls allocate nothing: a counting global operator new (the
// pattern of realtime_test.cpp) around receive, command, planReady, operatorCommand, step
// and the lossy link's send and pop, over whole dockings on a lossy, duplicating link.
#include "mobidock/protocol/lossy_link.hpp"
#include "mobidock/protocol/machine.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <new>

#include "counting_new.hpp"  // the counting operator new of this executable

namespace mobidock::protocol {
namespace {

struct World {
  std::array<Machine, kPartyCount> m;
  LossyLink link;
};

/// One docking, every machine call counted. Returns the allocations; `final_state` gets
/// the TAUV's state so the caller can check the paths really ran.
long countedDocking(std::uint64_t seed, bool cancel, State& final_state) {
  auto w = std::make_unique<World>();
  ProtocolParams p;
  p.sv_rules[static_cast<std::size_t>(MsgType::kTrajectoryAck)].verdict = Verdict::kAsk;  // the operator path too
  EXPECT_TRUE(w->m[0].configure(Party::kDs, p));
  EXPECT_TRUE(w->m[1].configure(Party::kTauv, p));
  EXPECT_TRUE(w->m[2].configure(Party::kSv, p));
  LinkParams lp;
  lp.loss_probability = 0.2;
  lp.duplicate_probability = 0.2;
  lp.latency_max_s = 6.0;
  lp.max_consecutive_losses = 3;
  EXPECT_TRUE(w->link.configure(lp, seed));
  Trajectory traj;
  traj.id = 1;
  traj.count = 1;
  traj.segments[0] = PathSegment{SegmentKind::kLine, 0, 0, 0, 300, 0, 10};

  g_allocations = 0;
  g_counting = true;
  Delivery d;
  double approach_since = -1.0, docked_since = -1.0;
  bool cancelled = false;
  for (int k = 0; k < 4000; ++k) {
    const double t = 0.5 * k;
    while (w->link.pop(t, d)) w->m[static_cast<std::size_t>(d.to)].receive(d.message, t);
    Machine& ds = w->m[0];
    Machine& sv = w->m[2];
    if (k == 0) (void)w->m[1].command(LocalCommand::kStart, t);
    if (ds.state() == State::kRequestReceived) (void)ds.planReady(Modalities{}, traj, t);
    if (ds.state() == State::kApproach) {
      if (approach_since < 0) approach_since = t;
      if (t - approach_since > 30.0) (void)ds.command(LocalCommand::kLatched, t);
      if (cancel && !cancelled && t - approach_since > 10.0) cancelled = w->m[1].command(LocalCommand::kCancel, t);
    }
    if (sv.state() == State::kDocked) {
      if (docked_since < 0) docked_since = t;
      if (t - docked_since > 10.0) (void)sv.operatorCommand(OperatorAction::kRelease, t);
    }
    if (ds.state() == State::kDisengaging || ds.state() == State::kReleasing) (void)ds.command(LocalCommand::kClear, t);
    for (std::size_t i = 0; i < kPartyCount; ++i) {
      const Outputs& o = w->m[i].step(t);
      if (i == 2 && o.operator_decision_needed) (void)w->m[2].operatorCommand(OperatorAction::kApprove, t);
      for (std::size_t j = 0; j < o.message_count; ++j) w->link.send(o.messages[j], t);
    }
  }
  (void)w->m[1].receive(Message{}, std::nan(""));  // the refusal paths too
  (void)w->m[0].step(std::nan(""));
  g_counting = false;
  final_state = w->m[1].state();
  return g_allocations.load();
}

TEST(ProtocolRealtime, WholeDockingOverALossyLinkAllocatesNothing) {
  State s = State::kIdle;
  EXPECT_EQ(countedDocking(5, false, s), 0);
  EXPECT_EQ(s, State::kDone);
}

TEST(ProtocolRealtime, CancelledDockingAllocatesNothing) {
  State s = State::kIdle;
  EXPECT_EQ(countedDocking(6, true, s), 0);
  EXPECT_EQ(s, State::kLoiter) << "aborted, then the operator timeout (600 s) sends it to loiter";
}

TEST(ProtocolRealtime, TheCounterSeesAnAllocation) {
  // The counting hook itself works (or the zeros above would prove nothing).
  g_allocations = 0;
  g_counting = true;
  auto p = std::make_unique<int>(3);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 1);
  EXPECT_EQ(*p, 3);
}

}  // namespace
}  // namespace mobidock::protocol
