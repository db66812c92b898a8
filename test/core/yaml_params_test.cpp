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

// Issue 10, item 7: a second document after "---" was parsed and dropped unread.
TEST(MapReader, SecondDocumentIsAnErrorNamingFileAndLine) {
  try {
    MapReader::fromString("name: q\n---\nname: second\n", "two.yaml");
    FAIL() << "a second document was accepted";
  } catch (const ConfigError& e) {
    expectContains(e.what(), "two.yaml: a second YAML document");
    expectContains(e.what(), "first key 'name' (line 3)");
  }
  EXPECT_THROW(MapReader::fromString("a: 1\n---\n", "empty_second.yaml"), ConfigError);
  expectContains(errorOfText("brake_gain: 0.5\n---\nbrake_gain: 0.6\n"), "second YAML document");
  // One document, with or without its "---" / "..." markers, is fine.
  EXPECT_NO_THROW(MapReader::fromString("---\na: 1\n...\n", "marked.yaml"));
}

// Issue 10, item 7: yaml-cpp converts the string "0.5" to the number 0.5. A number, integer
// or flag must be written plain (tag "?") or with its own core tag (!!float, !!int, !!bool).
TEST(MapReader, QuotedOrStringTaggedNumbersAndFlagsAreRejectedNamingTheKey) {
  const MapReader m = MapReader::fromString(
      "d1: \"0.5\"\nd2: '0.5'\nd3: !!str 0.5\ni1: \"3\"\nb1: \"true\"\nb2: !!str false\n"
      "ok_f: !!float 0.25\nok_i: !!int 7\nok_d: 2\nok_b: !!bool true\ns1: \"text\"\n",
      "typed.yaml");
  auto messageOf = [&m](auto read) -> std::string {
    try {
      read();
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  double d = 0.0;
  int i = 0;
  bool b = false;
  expectContains(messageOf([&] { m.read("d1", d); }), "key 'd1' expects a number, got the string '0.5'");
  expectContains(messageOf([&] { m.read("d2", d); }), "key 'd2' expects a number, got the string '0.5'");
  expectContains(messageOf([&] { m.read("d3", d); }), "key 'd3' expects a number, got the string '0.5'");
  expectContains(messageOf([&] { m.read("i1", i); }), "key 'i1' expects an integer, got the string '3'");
  expectContains(messageOf([&] { m.read("b1", b); }), "key 'b1' expects true or false, got the string 'true'");
  expectContains(messageOf([&] { m.read("b2", b); }), "key 'b2' expects true or false, got the string 'false'");
  m.read("ok_f", d);
  EXPECT_EQ(d, 0.25);
  m.read("ok_d", d);
  EXPECT_EQ(d, 2.0);
  m.read("ok_i", i);
  EXPECT_EQ(i, 7);
  m.read("ok_b", b);
  EXPECT_TRUE(b);
  std::string s;
  m.read("s1", s);  // strings may be quoted
  EXPECT_EQ(s, "text");
  // In a guidance file, through the loaders.
  expectContains(errorOfText("pid: {kp: \"0.5\"}\n"), "key 'pid.kp' expects a number, got the string '0.5'");
  expectContains(errorOfText("mpc: {horizon: \"20\"}\n"), "key 'mpc.horizon' expects an integer");
  expectContains(errorOfText("mpc: {split_axes: 'true'}\n"), "key 'mpc.split_axes' expects true or false");
}

// Issue 10, item 7: a number near 1e308 in a message takes 6 significant digits, not 300.
TEST(GuidanceYaml, HugeValuesArePrintedShortNamingTheKey) {
  const std::string e = errorOfText("attitude: {kp: 1.7e308}\n");
  expectContains(e, "attitude.kp");
  expectContains(e, "got 1.7e+308");
  EXPECT_LT(e.size(), 200u) << e;
}

}  // namespace
}  // namespace mobidock::config
