// SPDX-License-Identifier: Apache-2.0
// Protocol keys in a scenario whose protocol is off are refused, naming the key (the trial
// would otherwise silently ignore them; docs/scenarios.md, "Protocol").
#include "mobidock/config/yaml_reader.hpp"
#include "mobidock/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <string>

namespace mobidock::sim {
namespace {

std::string errorOf(const std::string& yaml) {
  try {
    parseScenario(yaml, "edited.yaml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioProtocolKeys, ProtocolKeysWithoutTheProtocolAreRefusedByName) {
  const std::string off = "is given but protocol.enabled is false";
  struct Case {
    const char* yaml;
    const char* key;
  };
  const Case cases[] = {
      {"name: x\nprotocol: {failure_policy: auto_restart}\n", "'protocol.failure_policy'"},
      {"name: x\nprotocol: {enabled: false, max_restarts: 3}\n", "'protocol.max_restarts'"},
      {"name: x\nprotocol: {expected_docking_time_s: 200}\n", "'protocol.expected_docking_time_s'"},
      {"name: x\nprotocol: {sv_trajectory_policy: ask}\n", "'protocol.sv_trajectory_policy'"},
      {"name: x\nrestrictions: {tether_length_m: 100}\n", "'restrictions'"},
      {"name: x\nevents:\n  - {t_s: 5, party: ds, action: cancel}\n", "'events'"},
  };
  for (const Case& c : cases) {
    const std::string e = errorOf(c.yaml);
    EXPECT_NE(e.find(c.key), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_NE(e.find(off), std::string::npos) << c.yaml << " -> " << e;
  }
  // The same keys with the protocol on are accepted; the protocol off alone is fine.
  EXPECT_EQ(errorOf("name: x\nprotocol: {enabled: true, failure_policy: auto_restart, max_restarts: 3}\n"
                    "restrictions: {tether_length_m: 100}\n"
                    "events:\n  - {t_s: 5, party: ds, action: cancel}\n"),
            "");
  EXPECT_EQ(errorOf("name: x\nprotocol: {enabled: false}\n"), "");
}

}  // namespace
}  // namespace mobidock::sim
