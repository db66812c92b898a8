// SPDX-License-Identifier: Apache-2.0
// mobidock_trial: one headless docking trial, no ROS. Writes summary.json, timeseries.csv
// and (through sim/tools/plot_trial.py) distance.png and tracks.png into --out.
#include "mobidock/config/yaml_reader.hpp"
#include "mobidock/sim/trial.hpp"
#include "mobidock/sim/trial_output.hpp"
#include "mobidock/sim/urdf_loader.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

int usage(const char* why) {
  std::fprintf(stderr,
               "%s%susage: mobidock_trial [--scenario FILE] [--guidance pid|mpc] [--odometry ukf|truth] [--seed N] [--out DIR] [--no-plot]\n"
               "  --scenario  scenario YAML (default sim/scenarios/constant_velocity.yaml)\n"
               "  --guidance  close-range law, overrides the scenario's\n"
               "  --odometry  ukf (the odometry filter, default) or truth (true states, for comparison)\n"
               "  --seed      noise seed, a non-negative integer (default 1)\n"
               "  --out       output directory (default results/<scenario>/)\n",
               why, *why ? "\n" : "");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mobidock;
  namespace fs = std::filesystem;
  std::string scenario_file = sim::defaultDataDir() + "/sim/scenarios/constant_velocity.yaml";
  std::string out_dir;
  bool plot = true;
  sim::TrialOptions opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "mobidock_trial: %s needs a value\n", a.c_str());
        std::exit(usage(""));
      }
      return argv[++i];
    };
    if (a == "--scenario") scenario_file = value();
    else if (a == "--out") out_dir = value();
    else if (a == "--no-plot") plot = false;
    else if (a == "--guidance") {
      const std::string g = value();
      if (g == "pid") opt.close_range = guidance::LawType::kPid;
      else if (g == "mpc") opt.close_range = guidance::LawType::kMpc;
      else return usage(("mobidock_trial: --guidance must be pid or mpc, got '" + g + "'").c_str());
    } else if (a == "--odometry") {
      const std::string o = value();
      if (o == "ukf") opt.odometry = sim::Odometry::kUkf;
      else if (o == "truth") opt.odometry = sim::Odometry::kTruth;
      else return usage(("mobidock_trial: --odometry must be ukf or truth, got '" + o + "'").c_str());
    } else if (a == "--seed") {
      const std::string s = value();
      char* end = nullptr;
      const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
      if (s.empty() || *end != '\0' || s[0] == '-') return usage(("mobidock_trial: --seed must be a non-negative integer, got '" + s + "'").c_str());
      opt.seed = v;
    } else if (a == "--help" || a == "-h") {
      usage("");
      return 0;
    } else {
      return usage(("mobidock_trial: unknown option '" + a + "'").c_str());
    }
  }

  try {
    const sim::Scenario sc = sim::loadScenario(scenario_file);
    if (out_dir.empty()) out_dir = "results/" + sc.name;
    fs::create_directories(out_dir);
    sim::Trial trial(sc, opt);
    sim::TrialRecorder rec;
    if (Status s = rec.open(out_dir + "/timeseries.csv", sc.log_dt_s); !s) {
      std::fprintf(stderr, "mobidock_trial: %s\n", s.message().c_str());
      return 1;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const sim::TrialResult& r = trial.run([&](const sim::TrialSample& s) { rec.record(s, trial.result().outcome != sim::Outcome::kRunning); });
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (Status s = rec.close(); !s) {
      std::fprintf(stderr, "mobidock_trial: %s\n", s.message().c_str());
      return 1;
    }
    if (Status s = sim::summaryJson(r, wall).write(out_dir + "/summary.json"); !s) {
      std::fprintf(stderr, "mobidock_trial: %s\n", s.message().c_str());
      return 1;
    }
    if (plot) {
      const std::string cmd = "/usr/bin/python3 '" + sim::defaultDataDir() + "/sim/tools/plot_trial.py' '" + out_dir + "'";
      if (std::system(cmd.c_str()) != 0) {
        std::fprintf(stderr, "mobidock_trial: plotting failed (%s); summary.json and timeseries.csv are written\n", cmd.c_str());
        return 1;
      }
    }
    std::printf("%s\n  -> %s/{summary.json,timeseries.csv%s}\n", sim::oneLine(r, wall).c_str(), out_dir.c_str(),
                plot ? ",distance.png,tracks.png" : "");
    return r.outcome == sim::Outcome::kDocked ? 0 : 3;
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "mobidock_trial: %s\n", e.what());
  } catch (const sim::UrdfError& e) {
    std::fprintf(stderr, "mobidock_trial: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mobidock_trial: %s\n", e.what());
  }
  return 2;
}
