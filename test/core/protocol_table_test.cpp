// SPDX-License-Identifier: Apache-2.0
// Properties of kTransitions read from the data alone (the model checker checks the same
// table over all interleavings; these are the rules a reader can check by eye), and the
// table in docs/protocol.md, which is generated from kTransitions and must not drift.
#include "mobidock/protocol/transition_table.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace mobidock::protocol {
namespace {

constexpr std::array<Party, 3> kParties{Party::kDs, Party::kTauv, Party::kSv};

std::set<State> reachable(Party p) {
  std::set<State> seen{State::kIdle};
  for (bool grew = true; grew;) {
    grew = false;
    for (const Transition& r : kTransitions)
      if (r.party == p && seen.count(r.from) && !seen.count(r.to)) {
        seen.insert(r.to);
        grew = true;
      }
  }
  return seen;
}

bool hasRow(Party p, State from, Trigger t, State to) {
  for (const Transition& r : kTransitions)
    if (r.party == p && r.from == from && r.trigger == t && r.to == to) return true;
  return false;
}

bool hasTrigger(Party p, State from, Trigger t) {
  for (const Transition& r : kTransitions)
    if (r.party == p && r.from == from && r.trigger == t) return true;
  return false;
}

bool isActive(State s) { return !isResting(s) && s != State::kRejected && s != State::kAborted; }

TEST(ProtocolTable, StructuralRulesHold) {
  EXPECT_EQ(checkTable(), kTransitionCount) << "row " << checkTable();
  EXPECT_GT(kTransitionCount, 100u);
}

TEST(ProtocolTable, EveryRowStartsInAReachableState) {
  for (Party p : kParties) {
    const std::set<State> r = reachable(p);
    for (std::size_t i = 0; i < kTransitionCount; ++i) {
      if (kTransitions[i].party == p) { EXPECT_TRUE(r.count(kTransitions[i].from)) << "row " << i; }
    }
  }
}

TEST(ProtocolTable, EveryActiveStateCanBeCancelledIntoDisengage) {
  for (Party p : kParties) {
    for (State s : reachable(p)) {
      if (!isActive(s) || s == State::kDisengaging || s == State::kRestartWait) continue;
      EXPECT_TRUE(hasRow(p, s, Trigger::kCmdCancel, State::kDisengaging)) << toString(p) << " " << toString(s);
      EXPECT_TRUE(hasRow(p, s, Trigger::kRxCancel, State::kDisengaging)) << toString(p) << " " << toString(s);
    }
  }
  // Between attempts there is nothing to disengage: a cancel stops the restart.
  EXPECT_TRUE(hasRow(Party::kTauv, State::kRestartWait, Trigger::kCmdCancel, State::kIdle));
}

TEST(ProtocolTable, EveryCancelRowSendsACancelToTheOthers) {
  for (const Transition& r : kTransitions) {
    if (r.trigger != Trigger::kCmdCancel || r.to != State::kDisengaging) continue;
    EXPECT_EQ(r.send, MsgType::kCancel);
    EXPECT_EQ(r.dest, Dest::kOthers);
  }
}

TEST(ProtocolTable, HoldingForTheOperatorStartsTheOperatorTimer) {
  for (const Transition& r : kTransitions) {
    if (r.effect != Effect::kHold) continue;
    EXPECT_EQ(r.timer, TimerOp::kOperator);
    EXPECT_TRUE(hasTrigger(r.party, r.to, Trigger::kTimeout));
  }
}

TEST(ProtocolTable, EveryWaitIsBoundedByATimerOrTheLinkLostTime) {
  for (Party p : kParties) {
    for (State s : reachable(p)) {
      if (!isActive(s)) continue;
      const bool timeout = hasTrigger(p, s, Trigger::kTimeout);
      const bool link = hasTrigger(p, s, Trigger::kLinkLost);
      EXPECT_TRUE(timeout || link) << toString(p) << " " << toString(s);
    }
    if (reachable(p).count(State::kAwaitOperator)) {
      EXPECT_TRUE(hasRow(p, State::kAwaitOperator, Trigger::kTimeout, State::kLoiter)) << toString(p);
    }
  }
}

TEST(ProtocolTable, EveryStateWithATimeoutRowIsEnteredWithItsTimerStarted) {
  // (The SV's timeout in kNegotiation belongs to a message held for the operator; the hold
  // starts that timer, so entering kNegotiation without one is right.)
  const auto onlyHeldTimeouts = [](Party p, State s) {
    for (const Transition& q : kTransitions)
      if (q.party == p && q.from == s && q.trigger == Trigger::kTimeout && q.guard != Guard::kHeld) return false;
    return true;
  };
  for (const Transition& r : kTransitions) {
    if (r.to == r.from || !hasTrigger(r.party, r.to, Trigger::kTimeout) || onlyHeldTimeouts(r.party, r.to)) continue;
    EXPECT_NE(r.timer, TimerOp::kStop) << toString(r.party) << " " << toString(r.from) << " -> " << toString(r.to);
    EXPECT_NE(r.timer, TimerOp::kKeep);
  }
}

TEST(ProtocolTable, RetriesAreBoundedWhereverTheyAreOffered) {
  for (const Transition& r : kTransitions) {
    if (r.guard != Guard::kRetriesLeft) continue;
    EXPECT_EQ(r.trigger, Trigger::kTimeout);
    EXPECT_EQ(r.effect, Effect::kResend);
    EXPECT_EQ(r.to, r.from);
    bool exhausted = false;
    for (const Transition& q : kTransitions)
      if (q.party == r.party && q.from == r.from && q.trigger == Trigger::kTimeout &&
          q.guard == Guard::kRetriesExhausted)
        exhausted = q.to != q.from;
    EXPECT_TRUE(exhausted) << toString(r.party) << " " << toString(r.from);
  }
}

TEST(ProtocolTable, NoApproachWithoutTheSvsApproval) {
  for (const Transition& r : kTransitions) {
    if (r.to != State::kApproach || r.from == State::kApproach) continue;
    switch (r.party) {
      case Party::kDs:  // the TAUV's acknowledgement, approved by the SV
        EXPECT_EQ(r.gate, Gate::kSvApproval);
        EXPECT_EQ(r.trigger, Trigger::kRxTrajectoryAck);
        break;
      case Party::kTauv:  // the DS's approach start, sent only on the approved acknowledgement
        EXPECT_EQ(r.trigger, Trigger::kRxApproachStart);
        break;
      case Party::kSv:  // its own approval of the acknowledgement
        EXPECT_EQ(r.guard, Guard::kPolicyApprove);
        EXPECT_EQ(r.send, MsgType::kSvApproval);
        break;
      default: ADD_FAILURE();
    }
  }
  for (const Transition& r : kTransitions) {
    if (r.send == MsgType::kApproachStart) { EXPECT_EQ(r.gate, Gate::kSvApproval); }
  }
}

TEST(ProtocolTable, DockedOnlyAfterApproach) {
  for (const Transition& r : kTransitions) {
    if (r.to == State::kDocked && r.from != State::kDocked) { EXPECT_EQ(r.from, State::kApproach); }
  }
}

TEST(ProtocolTable, DoneOnlyThroughARelease) {
  for (const Transition& r : kTransitions) {
    if (r.to != State::kDone || r.from == State::kDone) continue;
    const bool release_path = r.from == State::kReleasing;
    const bool ds_said_done = r.guard == Guard::kPeerDone;
    EXPECT_TRUE(release_path || ds_said_done) << toString(r.party) << " " << toString(r.from);
  }
}

TEST(ProtocolTable, EveryEnumHasAName) {
  for (std::size_t i = 0; i < kStateCount; ++i) EXPECT_STRNE(toString(static_cast<State>(i)), "unknown");
  for (std::size_t i = 0; i < kTriggerCount; ++i) EXPECT_STRNE(toString(static_cast<Trigger>(i)), "unknown");
  EXPECT_STREQ(toString(static_cast<State>(200)), "unknown");
  EXPECT_STREQ(toString(State::kAwaitOperator), "await_operator");
  EXPECT_STREQ(toString(MsgType::kSvDenial), "sv_denial");
  std::set<std::string> names;
  for (const char* n : kStateNames) EXPECT_TRUE(names.insert(n).second) << n;
}

// ---------------------------------------------------------------- docs/protocol.md

std::string markdownTable() {
  std::ostringstream o;
  o << "| # | party | from | trigger | gate | guard | to | send | reason | timer | effect |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < kTransitionCount; ++i) {
    const Transition& r = kTransitions[i];
    const auto dash = [](const char* s) { return std::string(s) == "none" ? std::string("") : std::string(s); };
    o << "| " << i << " | " << toString(r.party) << " | " << toString(r.from) << " | " << toString(r.trigger) << " | "
      << dash(toString(r.gate)) << " | " << dash(toString(r.guard)) << " | " << toString(r.to) << " | "
      << dash(toString(r.send)) << " | " << dash(toString(r.reason)) << " | " << toString(r.timer) << " | "
      << dash(toString(r.effect)) << " |\n";
  }
  return o.str();
}

TEST(ProtocolTable, DocsTableIsGeneratedFromKTransitions) {
  const std::string path = std::string(MOBIDOCK_SOURCE_DIR) + "/docs/protocol.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream buf;
  buf << in.rdbuf();
  std::string doc = buf.str();
  const std::string begin = "<!-- transition-table:begin -->\n";
  const std::string end = "<!-- transition-table:end -->";
  const std::size_t b = doc.find(begin);
  const std::size_t e = doc.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  const std::string current = doc.substr(b + begin.size(), e - b - begin.size());
  const std::string wanted = markdownTable();
  if (std::getenv("MOBIDOCK_WRITE_PROTOCOL_TABLE") != nullptr && current != wanted) {
    doc.replace(b + begin.size(), e - b - begin.size(), wanted);
    std::ofstream(path) << doc;
    GTEST_SKIP() << "rewrote the table in " << path;
  }
  EXPECT_EQ(current, wanted) << "docs/protocol.md is out of date: run this test with MOBIDOCK_WRITE_PROTOCOL_TABLE=1";
}

}  // namespace
}  // namespace mobidock::protocol
