// SPDX-License-Identifier: Apache-2.0
#include "mobidock/io/result_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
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
