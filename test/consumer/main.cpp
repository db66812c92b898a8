// SPDX-License-Identifier: Apache-2.0
// Links mobidock::core, mobidock::io and mobidock::sim from an installed prefix: one guidance
// step, a JSON summary and CSV written, and a short simulated trial whose scenario, URDFs and
// guidance parameters come from the installed data directory.
//   consumer PREFIX OUT_DIR   (exit 0 only if every check passes)
#include <mobidock/geo/geodetic.hpp>
#include <mobidock/guidance/wayline_guidance.hpp>
#include <mobidock/io/result_writer.hpp>
#include <mobidock/sim/scenario.hpp>
#include <mobidock/sim/trial.hpp>
#include <mobidock/sim/trial_output.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace {

bool check(bool ok, const std::string& what) {
  std::printf("consumer: %-62s %s\n", what.c_str(), ok ? "ok" : "FAILED");
  return ok;
}

// `p` lies inside `dir` (both made canonical, so symlinks and ".." cannot fake it).
bool inside(const std::filesystem::path& p, const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  const fs::path a = fs::weakly_canonical(p), d = fs::weakly_canonical(dir);
  auto it = a.begin();
  for (const auto& part : d) {
    if (it == a.end() || *it != part) return false;
    ++it;
  }
  return true;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mobidock;
  if (argc != 3) {
    std::fprintf(stderr, "usage: consumer PREFIX OUT_DIR\n");
    return 2;
  }
  const std::string prefix = argv[1], out = argv[2];
  const std::string data = CONSUMER_DATA_DIR;
  bool ok = true;

  // mobidock::core
  guidance::WaylineGuidance g;
  if (Status s = g.configure(guidance::GuidanceParams::paperDefault(geo::Vec3(0, 0, 0.6))); !s) {
    std::printf("configure failed: %s\n", s.message().c_str());
    return 1;
  }
  geo::KinematicState ds, tauv;
  ds.pose.position = geo::Vec3(-20, 15, 15);
  tauv.twist.linear = geo::Vec3(0.5, 0, 0);
  const guidance::GuidanceOutput step = g.step(ds, tauv, 0.1);
  const geo::LocalTangentPlane ltp({53.1, 8.8, 0.0});
  const geo::Vec3 p = ltp.toLocal(ltp.toGeodetic(geo::Vec3(100, 200, -20)));
  ok &= check(step.status == guidance::StepStatus::kOk && step.command.isFinite(), "core: guidance step ok and finite");
  ok &= check((p - geo::Vec3(100, 200, -20)).norm() < 1e-6, "core: geodetic round trip (GeographicLib)");

  // mobidock::io (needs nlohmann_json and yaml-cpp at link time)
  io::JsonSummary j;
  j.set("seed", std::numeric_limits<std::uint64_t>::max());
  ok &= check(j.dump(-1) == R"({"seed":18446744073709551615})", "io: JSON summary");

  // mobidock::sim (Bullet, urdfdom, tinyxml2) on the installed data
  ok &= check(inside(data, prefix), "sim: mobidock_DATA_DIR " + data + " inside the prefix");
  try {
    sim::Scenario sc = sim::loadScenario(data + "/sim/scenarios/constant_velocity.yaml");
    sc.duration_s = 5.0;  // short: this checks the linking and the data, not the docking
    sim::TrialOptions opt;
    opt.data_dir = data;
    sim::Trial trial(sc, opt);
    sim::TrialRecorder rec;
    ok &= check(static_cast<bool>(rec.open(out + "/timeseries.csv", sc.log_dt_s)), "sim: recorder opened");
    int samples = 0;
    const sim::TrialResult& r = trial.run([&](const sim::TrialSample& s) {
      ++samples;
      rec.record(s, trial.result().outcome != sim::Outcome::kRunning);
    });
    ok &= check(static_cast<bool>(rec.close()), "sim: timeseries.csv written");
    ok &= check(r.outcome == sim::Outcome::kTimeout && std::abs(r.sim_time_s - 5.0) < 0.1 && samples > 0,
                "sim: 5 s trial ran to its time limit");
    ok &= check(std::isfinite(r.terminal_error_m) && r.terminal_error_m > 0.0, "sim: terminal error finite");
    ok &= check(static_cast<bool>(sim::summaryJson(r, 1.0).write(out + "/summary.json")), "sim: summary.json written");
    ok &= check(slurp(out + "/summary.json").find("\"scenario\": \"constant_velocity\"") != std::string::npos,
                "sim: summary names the scenario");
  } catch (const std::exception& e) {
    std::printf("consumer: the trial threw: %s\n", e.what());
    ok = false;
  }
  std::printf("consumer: %s\n", ok ? "all checks passed" : "SOME CHECKS FAILED");
  return ok ? 0 : 1;
}
