// SPDX-License-Identifier: Apache-2.0
#include "mobidock/config/params_yaml.hpp"

#include <gtest/gtest.h>

#include <string>

namespace mobidock::config {
namespace {

const geo::Vec3 kDock(0.0, 0.0, 0.6);
const std::string kData = MOBIDOCK_TEST_DATA;

// Loads `file` and returns the ConfigError message (fails the test if none is thrown).
std::string errorOf(const std::string& file) {
  try {
    loadGuidanceFile(kData + "/" + file, kDock, guidance::LawType::kPid);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << file << " was accepted";
  return "";
}

void expectContains(const std::string& haystack, const std::string& needle) {
  EXPECT_NE(haystack.find(needle), std::string::npos) << "'" << needle << "' not in: " << haystack;
}

TEST(GuidanceYaml, ShippedFileLoadsAndMatchesThePaperDefault) {
  const auto g = loadGuidanceFile(std::string(MOBIDOCK_CONFIG_DIR) + "/guidance.yaml", kDock, guidance::LawType::kMpc);
  ASSERT_EQ(g.waypoints.size(), 3u);
  EXPECT_TRUE(g.waypoints[0].offset_in_tauv.isApprox(kDock + geo::Vec3(-1.5, 0, 4)));
  EXPECT_EQ(g.waypoints[0].law, guidance::LawType::kZem);
  EXPECT_EQ(g.waypoints[2].law, guidance::LawType::kMpc);  // close_range resolved
  EXPECT_DOUBLE_EQ(g.waypoints[1].pid.kp, 0.16);
  EXPECT_EQ(g.waypoints[2].mpc.horizon, 20);
}

TEST(GuidanceYaml, MalformedYamlNamesFileAndLine) {
  const std::string e = errorOf("malformed.yaml");
  expectContains(e, "malformed.yaml");
  expectContains(e, "line");
}

TEST(GuidanceYaml, NonNumberNamesKeyAndValue) {
  const std::string e = errorOf("bad_number.yaml");
  expectContains(e, "'pid.kp'");
  expectContains(e, "'fast'");
  expectContains(e, "line 2");
}

TEST(GuidanceYaml, UnknownKeyIsAnErrorNotIgnored) {
  const std::string e = errorOf("unknown_key.yaml");
  expectContains(e, "unknown key 'pid.kq'");
}

TEST(GuidanceYaml, OutOfRangeValueIsRejectedByValidation) {
  const std::string e = errorOf("bad_range.yaml");
  expectContains(e, "pid.kp must be");
  expectContains(e, "-0.2");
}

TEST(GuidanceYaml, NanIsRejected) {
  expectContains(errorOf("nan_value.yaml"), "'zem.navigation_constant'");
}

TEST(GuidanceYaml, UnknownLawNamesTheWaypoint) {
  const std::string e = errorOf("bad_law.yaml");
  expectContains(e, "waypoints[1].law");
  expectContains(e, "'lqr'");
}

TEST(GuidanceYaml, TopLevelMustBeAMapping) { expectContains(errorOf("not_a_map.yaml"), "top level"); }

TEST(GuidanceYaml, MissingFileIsReported) { expectContains(errorOf("does_not_exist.yaml"), "cannot open"); }

TEST(MapReader, RequireReportsMissingKey) {
  const MapReader m = MapReader::fromString("a: 1\n", "inline");
  double x = 0;
  try {
    m.require("b", x);
    FAIL();
  } catch (const ConfigError& e) {
    expectContains(e.what(), "'b' is required");
  }
}

TEST(MapReader, ListWhereScalarExpected) {
  const MapReader m = MapReader::fromString("a: [1, 2]\n", "inline");
  double x = 0;
  EXPECT_THROW(m.read("a", x), ConfigError);
}

}  // namespace
}  // namespace mobidock::config
