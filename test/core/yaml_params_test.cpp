// SPDX-License-Identifier: Apache-2.0
#include "mobidock/config/params_yaml.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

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

// Issue #10 item 7: the first kp won silently.
TEST(GuidanceYaml, DuplicatedKeyNamesTheKeyAndBothLines) {
  expectContains(errorOf("duplicate_key.yaml"), "duplicate_key.yaml: key 'pid.kp' appears twice (lines 2 and 4)");
}

std::string errorOfText(const std::string& yaml) {
  try {
    const MapReader m = MapReader::fromString(yaml, "inline.yaml");
    loadGuidanceParams(m, kDock, guidance::LawType::kPid);
    m.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << yaml;
  return "";
}

TEST(GuidanceYaml, DuplicatesInsideWaypointListsAreFound) {
  expectContains(errorOfText("waypoints:\n  - {offset_from_dock: {x: 0, y: 0, z: 2}, threshold_m: 1.0, law: pid, law: zem}\n"
                             "  - {offset_from_dock: {x: 0, y: 0, z: 0}, threshold_m: 0.5, law: pid}\n"),
                 "key 'waypoints[0].law' appears twice");
}

// Keys whose struct validate() asked only for a finite or positive value (1e300 passed).
TEST(GuidanceYaml, FormerlyUnboundedKeysHaveRanges) {
  expectContains(errorOfText("attitude: {kp: 1e300}\n"), "'attitude.kp' must be in [0, 100], got 1e+300 (line 1)");
  expectContains(errorOfText("pid: {integral_limit: 1e300}\n"), "'pid.integral_limit' must be in [0, 1000] m s");
  expectContains(errorOfText("mpc: {w_input: 1e300}\n"), "'mpc.w_input' must be in (0, 1e+06]");
  expectContains(errorOfText("zem: {t_go_max: 1e300}\n"), "'zem.t_go_max' must be in (0, 86400] s");
  expectContains(errorOfText("waypoints:\n  - {offset_from_dock: {x: 1e308, y: 0, z: 2}, threshold_m: 1.0, law: pid}\n"
                             "  - {offset_from_dock: {x: 0, y: 0, z: 0}, threshold_m: 0.5, law: pid}\n"),
                 "'waypoints[0].offset_from_dock.x' must be in [-1000, 1000] m");
}

// The paper's default waypoints use zem and pid: an mpc block was never validated.
TEST(GuidanceYaml, ABlockIsValidatedEvenWhenNoWaypointUsesItsLaw) {
  expectContains(errorOfText("mpc: {dt: -1}\n"), "mpc.dt must be");
  expectContains(errorOfText("mpc: {dt: -1}\n"), "(line 1)");
}

TEST(GuidanceYaml, ValidationErrorsGiveTheLineOfTheKey) {
  expectContains(errorOfText("brake_gain: 0.5\npid:\n  kp: -3\n"), "(line 3)");
}

// Every numeric key of config/guidance.yaml: non-finite, +-1e308, a word and a list each give
// an error naming the key.
TEST(GuidanceYaml, EveryNumericKeyRejectsNonFiniteHugeAndWrongTypedValues) {
  const std::vector<std::string> keys = {
      "max_linear_acc", "max_angular_acc", "brake_gain", "attitude.kp", "attitude.kd", "attitude.feedforward",
      "attitude.max_angular_acc", "metric.attitude_length_m", "metric.velocity_time_s", "zem.navigation_constant",
      "zem.closing_speed", "zem.closing_gain", "zem.brake_acc", "zem.min_closing_speed", "zem.t_go_min", "zem.t_go_max",
      "zem.max_acc", "pid.navigation_constant", "pid.kp", "pid.ki", "pid.kd", "pid.integral_limit", "pid.max_acc",
      "mpc.horizon", "mpc.dt", "mpc.w_dist", "mpc.w_vrel", "mpc.w_input", "mpc.max_acc", "mpc.max_evaluations", "mpc.ftol_rel"};
  for (const std::string& key : keys) {
    for (const char* value : {".nan", ".inf", "-.inf", "1e308", "-1e308", "fast", "[1, 2]"}) {
      const std::size_t dot = key.find('.');
      const std::string yaml = dot == std::string::npos ? key + ": " + value + "\n"
                                                        : key.substr(0, dot) + ": {" + key.substr(dot + 1) + ": " + value + "}\n";
      SCOPED_TRACE(yaml);
      expectContains(errorOfText(yaml), key.substr(key.find('.') + 1));
    }
  }
  for (const char* key : {"target_acc_feedforward", "split_axes"}) {
    expectContains(errorOfText(std::string(key[0] == 't' ? "zem" : "mpc") + ": {" + key + ": 3}\n"), "expected true or false");
  }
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
