// SPDX-License-Identifier: Apache-2.0
// mobidock_mpc_instances OUT.json [N] [ALGORITHM]: runs the closed-loop MPC sequence of the benchmark
// (horizon 20, dt 0.1 s, warm-started) and writes each problem instance with our solution,
// its cost and its solve time, for bench/mpc_scipy_reference.py to solve again with scipy.
#include "mpc_sequence.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

int main(int argc, char** argv) {
  using namespace mobidock;
  if (argc < 2) {
    std::fprintf(stderr, "usage: mobidock_mpc_instances OUT.json [N] [slsqp|lbfgs|ccsaq|mma|slsqp-joint]\n");
    return 2;
  }
  const int n = argc > 2 ? std::max(1, std::atoi(argv[2])) : 300;
  guidance::MpcParams p;  // defaults: horizon 20, dt 0.1, the default algorithm, split axes
  if (argc > 3) {
    const std::string a = argv[3];
    if (a == "slsqp") p.algorithm = guidance::MpcAlgorithm::kSlsqp;
    else if (a == "slsqp-joint") {
      p.algorithm = guidance::MpcAlgorithm::kSlsqp;
      p.split_axes = false;
    } else if (a == "lbfgs") p.algorithm = guidance::MpcAlgorithm::kLbfgs;
    else if (a == "ccsaq") p.algorithm = guidance::MpcAlgorithm::kCcsaq;
    else if (a == "mma") p.algorithm = guidance::MpcAlgorithm::kMma;
    else {
      std::fprintf(stderr, "unknown algorithm '%s'\n", a.c_str());
      return 2;
    }
  }
  guidance::MpcLaw law;
  if (Status s = law.configure(p, guidance::AttitudeParams{}); !s) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return 1;
  }
  // Pass 1 records the sequence; pass 2 re-solves it, warm-started in order, and times it
  // (the timing loop does nothing else).
  std::vector<guidance::MpcProblem> seq;
  bench::runMpcSequence(law, n, [&](const guidance::MpcProblem& pb, const geo::Vec3&) { seq.push_back(pb); });
  std::vector<double> times, costs;
  std::vector<std::vector<double>> plans;
  law.reset();
  for (const auto& pb : seq) {
    const auto t0 = std::chrono::steady_clock::now();
    law.solve(pb);
    const auto t1 = std::chrono::steady_clock::now();
    times.push_back(std::chrono::duration<double>(t1 - t0).count());
    costs.push_back(law.lastCost());
    plans.emplace_back(law.plan(), law.plan() + 3 * p.horizon);
  }
  nlohmann::json j;
  j["horizon"] = p.horizon;
  j["dt"] = p.dt;
  j["w_dist"] = p.w_dist;
  j["w_vrel"] = p.w_vrel;
  j["w_input"] = p.w_input;
  j["max_acc"] = p.max_acc;
  j["algorithm"] = std::string("nlopt-") + guidance::toString(p.algorithm) + (p.split_axes ? "-split-axes" : "");
  for (std::size_t i = 0; i < seq.size(); ++i) {
    const auto& pb = seq[i];
    auto v = [](const geo::Vec3& x) { return std::vector<double>{x.x(), x.y(), x.z()}; };
    j["instances"].push_back({{"p0", v(pb.p0)}, {"v0", v(pb.v0)}, {"r0", v(pb.r0)}, {"rv0", v(pb.rv0)}, {"ra0", v(pb.ra0)},
                              {"cost", costs[i]}, {"solve_s", times[i]}, {"plan", plans[i]}});
  }
  std::ofstream(argv[1]) << j.dump() << "\n";
  std::vector<double> sorted = times;
  std::sort(sorted.begin(), sorted.end());
  std::printf("mobidock_mpc_instances: %zu instances, median solve %.1f us -> %s\n", seq.size(), 1e6 * sorted[sorted.size() / 2], argv[1]);
  return 0;
}
