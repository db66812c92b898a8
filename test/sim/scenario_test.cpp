// SPDX-License-Identifier: Apache-2.0
#include "mobidock/config/yaml_reader.hpp"
#include "mobidock/sim/scenario.hpp"

#include <gtest/gtest.h>

namespace mobidock::sim {
namespace {

const std::string kScenarios = std::string(MOBIDOCK_SOURCE_DIR) + "/sim/scenarios/";

std::string errorOf(const std::string& yaml) {
  try {
    parseScenario(yaml, "edited.yaml");
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << yaml;
  return "";
}

void expectContains(const std::string& s, const std::string& needle) {
  EXPECT_NE(s.find(needle), std::string::npos) << "'" << needle << "' not in: " << s;
}

TEST(Scenario, AllShippedScenariosLoad) {
  for (const char* n : {"constant_velocity", "varying_speed", "curved", "lateral_current", "stationary"}) {
    const Scenario s = loadScenario(kScenarios + n + ".yaml");
    EXPECT_EQ(s.name, n);
    EXPECT_NEAR(s.ds.start_offset.norm(), 30.0, 2.0) << "DS starts about 30 m away";
  }
}

TEST(Scenario, IssueExampleKeysMapToFields) {
  const Scenario s = loadScenario(kScenarios + "lateral_current.yaml");
  EXPECT_DOUBLE_EQ(s.current.mean.y(), 0.5);
  EXPECT_DOUBLE_EQ(s.sensors.usbl.latency_s, 1.0);
  EXPECT_NEAR(s.sensors.usbl.bearing_sigma_rad, geo::degToRad(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(s.sensors.marker.max_range_m, 6.0);
  EXPECT_DOUBLE_EQ(s.success.max_distance_m, 0.05);
  EXPECT_NEAR(s.ds.yaw_rad, geo::degToRad(30), 1e-12);
  const Scenario v = loadScenario(kScenarios + "varying_speed.yaml");
  ASSERT_TRUE(v.tauv.speed_profile.has_value());
  EXPECT_DOUBLE_EQ(v.tauv.speed_profile->step_mps, 0.02);
  EXPECT_NEAR(loadScenario(kScenarios + "curved.yaml").tauv.rudder_rad, geo::degToRad(13.6), 1e-12);
}

TEST(Scenario, MalformedFilesGiveClearErrors) {
  expectContains(errorOf("name: x\ntauv: {speed_mps: 0.5\n"), "malformed YAML");
  expectContains(errorOf("duration_s: 10\n"), "'name' is required");
  expectContains(errorOf("name: x\ntauv: {speed_mps: fast}\n"), "'tauv.speed_mps' = 'fast'");
  expectContains(errorOf("name: x\ntauv: {sped_mps: 0.5}\n"), "unknown key 'tauv.sped_mps'");
  expectContains(errorOf("name: x\ntauv: {speed_mps: -1}\n"), "tauv.speed_mps must be in [0, 2.5]");
  expectContains(errorOf("name: x\ntauv: {start: {z: 5}}\n"), "under water");
  expectContains(errorOf("name: x\nguidance: {close_range: lqr}\n"), "'guidance.close_range' = 'lqr'");
  expectContains(errorOf("name: x\nsensors: {usbl: {rate_hz: 0}}\n"), "sensors.usbl.rate_hz");
  expectContains(errorOf("name: x\nsensors: {usbl: {latency_s: -1}}\n"), "latency_s");
  expectContains(errorOf("name: x\nsensors: {usbl: {bearing_sigma_deg: -0.5}}\n"), "usbl.bearing_sigma_deg must be >= 0, got -0.5");
  expectContains(errorOf("name: x\nsensors: {telemetry: {velocity_sigma_mps: -1}}\n"), "telemetry.velocity_sigma_mps");
  expectContains(errorOf("name: x\ncurrent: {north_mps: .nan}\n"), "current.north_mps");
  expectContains(errorOf("name: x\nsimulation: {physics_dt_s: 0.01, control_dt_s: 0.015}\n"), "whole multiple");
  expectContains(errorOf("name: x\ntauv: {speed_mps: 0.9, speed_profile: {min_mps: 0.2, max_mps: 0.7}}\n"), "inside the speed_profile");
  expectContains(errorOf("name: x\ncurrent: [1, 2]\n"), "'current' must be a mapping");
}

TEST(Scenario, MissingFileIsReported) {
  EXPECT_THROW(loadScenario("/nonexistent/x.yaml"), config::ConfigError);
}

}  // namespace
}  // namespace mobidock::sim
