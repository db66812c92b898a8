// SPDX-License-Identifier: Apache-2.0
#include "mobidock/io/result_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

namespace mobidock::io {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string tmpPath(const std::string& name) {
  return ::testing::TempDir() + "/mobidock_" + name;
}

TEST(JsonSummary, KeepsInsertionOrderAndWritesNonFiniteAsNull) {
  JsonSummary s;
  s.set("scenario", "constant_velocity");
  s.set("seed", 7);
  s.set("terminal_error_m", 0.012);
  s.set("time_to_dock_s", std::nan(""));
  s.set("docked", true);
  const std::string j = s.dump(-1);
  EXPECT_EQ(j, R"({"scenario":"constant_velocity","seed":7,"terminal_error_m":0.012,"time_to_dock_s":null,"docked":true})");
  const std::string path = tmpPath("summary.json");
  ASSERT_TRUE(s.write(path));
  EXPECT_NE(slurp(path).find("\"seed\": 7"), std::string::npos);
}

TEST(JsonSummary, WritesEveryUint64Exactly) {
  // A seed is a uint64; through int64 the largest ones came out as -1.
  JsonSummary s;
  s.set("max", std::numeric_limits<std::uint64_t>::max());
  s.set("two63", std::uint64_t{1} << 63);
  s.set("zero", std::uint64_t{0});
  EXPECT_EQ(s.dump(-1), R"({"max":18446744073709551615,"two63":9223372036854775808,"zero":0})");
}

TEST(JsonSummary, WritesExtremeDoublesShortAndNonFiniteAsNull) {
  JsonSummary s;
  s.set("big", 1e308);
  s.set("max", -std::numeric_limits<double>::max());
  s.set("denorm", std::numeric_limits<double>::denorm_min());
  s.set("third", 1.0 / 3.0);
  s.set("inf", std::numeric_limits<double>::infinity());
  s.set("minus_inf", -std::numeric_limits<double>::infinity());
  EXPECT_EQ(s.dump(-1),
            R"({"big":1e+308,"max":-1.7976931348623157e+308,"denorm":5e-324,"third":0.3333333333333333,"inf":null,"minus_inf":null})");
}

TEST(JsonSummary, WriteToMissingDirectoryFails) {
  JsonSummary s;
  const Status st = s.write("/nonexistent_dir_mobidock/x.json");
  EXPECT_EQ(st.code(), StatusCode::kIoError);
}

TEST(CsvWriter, WritesHeaderAndRows) {
  CsvWriter w;
  const std::string path = tmpPath("series.csv");
  ASSERT_TRUE(w.open(path, {"t", "d"}));
  ASSERT_TRUE(w.writeRow({0.0, 1.5}));
  ASSERT_TRUE(w.writeRow({0.1, std::nan("")}));
  ASSERT_TRUE(w.close());
  EXPECT_EQ(slurp(path), "t,d\n0,1.5\n0.1,nan\n");
  EXPECT_EQ(w.rows(), 2u);
}

TEST(CsvWriter, WritesShortestRoundTripFormNeverThreeHundredDigits) {
  CsvWriter w;
  const std::string path = tmpPath("extreme.csv");
  ASSERT_TRUE(w.open(path, {"a", "b", "c", "d", "e", "f"}));
  const double kMax = std::numeric_limits<double>::max();
  ASSERT_TRUE(w.writeRow({1e308, -kMax, 5e-324, 0.1, 1.0 / 3.0, -0.0}));
  ASSERT_TRUE(w.writeRow({std::nan(""), -std::nan(""), std::numeric_limits<double>::infinity(),
                          -std::numeric_limits<double>::infinity(), 2.0, 123456789012.0}));
  ASSERT_TRUE(w.close());
  EXPECT_EQ(slurp(path),
            "a,b,c,d,e,f\n"
            "1e+308,-1.7976931348623157e+308,5e-324,0.1,0.3333333333333333,-0\n"
            "nan,nan,inf,-inf,2,123456789012\n");
}

TEST(CsvWriter, EveryFiniteValueReadsBackExactly) {
  // Random bit patterns cover every exponent; strtod is the independent reader.
  std::mt19937_64 rng(42);
  std::vector<double> values;
  while (values.size() < 2000) {
    const std::uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (std::isfinite(v)) values.push_back(v);
  }
  CsvWriter w;
  const std::string path = tmpPath("roundtrip.csv");
  ASSERT_TRUE(w.open(path, {"v"}));
  for (double v : values) ASSERT_TRUE(w.writeRow({v}));
  ASSERT_TRUE(w.close());
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "v");
  for (double v : values) {
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_LE(line.size(), 24u) << line;
    char* end = nullptr;
    const double back = std::strtod(line.c_str(), &end);
    EXPECT_EQ(*end, '\0') << line;
    EXPECT_EQ(std::memcmp(&back, &v, sizeof v), 0) << line << " for " << v;
  }
}

TEST(CsvWriter, RejectsWrongRowLengthAndBadColumns) {
  CsvWriter w;
  EXPECT_FALSE(w.open(tmpPath("bad.csv"), {"a,b"}));
  ASSERT_TRUE(w.open(tmpPath("ok.csv"), {"a", "b"}));
  const Status s = w.writeRow({1.0});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("1 values for 2 columns"), std::string::npos);
}

}  // namespace
}  // namespace mobidock::io
