// SPDX-License-Identifier: Apache-2.0
// The scripted link_down event (docs/scenarios.md, "Protocol"): an outage of the links that
// needs no party, and two of them both act (a second one once replaced the first).
#include "mobidock/config/yaml_reader.hpp"
#include "mobidock/sim/trial.hpp"
#include "mobidock/sim/trial_output.hpp"

#include <gtest/gtest.h>

#include <string>

namespace mobidock::sim {
namespace {

const std::string kDir = std::string(MOBIDOCK_SOURCE_DIR) + "/sim/scenarios/protocol/";

TEST(LinkDownEvent, NeedsNoParty) {
  const std::string yaml =
      "name: t\nprotocol: {enabled: true}\nevents:\n  - {t_s: 30, action: link_down, duration_s: 40}\n";
  Scenario s;
  ASSERT_NO_THROW(s = parseScenario(yaml, "t.yaml"));
  ASSERT_EQ(s.events.size(), 1u);
  EXPECT_EQ(s.events[0].action, ScriptedEvent::Action::kLinkDown);
  EXPECT_EQ(s.events[0].duration_s, 40.0);
}

// link_lost.yaml's 60 s outage at 40 s (longer than link_lost_s, 30 s: the attempt ends, link
// lost), and a second, short one at 45 s. Both act: the attempt still ends link lost. (When a
// second link_down replaced the first, the link came back at 46 s and the TAUV docked.)
TEST(LinkDownEvent, ASecondOutageDoesNotCancelTheFirst) {
  Scenario s = loadScenario(kDir + "link_lost.yaml");
  ASSERT_EQ(s.events.size(), 1u);
  ScriptedEvent second = s.events[0];
  second.t_s = 45.0;
  second.duration_s = 1.0;
  s.events.push_back(second);
  Trial trial(s, TrialOptions{});
  const TrialResult& r = trial.run();
  EXPECT_EQ(r.outcome, Outcome::kAborted) << oneLine(r, 0.0);
  EXPECT_EQ(r.protocol.reason, protocol::Reason::kLinkLost);
  EXPECT_EQ(r.protocol.events_applied, 2);
}

}  // namespace
}  // namespace mobidock::sim
