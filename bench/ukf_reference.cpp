// SPDX-License-Identifier: Apache-2.0
// mobidock_ukf_reference IN.json OUT.json: runs mobidock's UKF (12-D TAUV state, quaternion
// error state) over the data that bench/ukf_filterpy_reference.py wrote: one predict and one
// 3-D position update per sample, each pair timed. Writes the estimates and the times.
#include "mobidock/estimation/tauv_state.hpp"
#include "mobidock/estimation/ukf.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <limits>

int main(int argc, char** argv) {
  using namespace mobidock::estimation;
  if (argc != 3) {
    std::fprintf(stderr, "usage: mobidock_ukf_reference IN.json OUT.json\n");
    return 2;
  }
  nlohmann::json in;
  try {
    std::ifstream(argv[1]) >> in;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mobidock_ukf_reference: %s: %s\n", argv[1], e.what());
    return 1;
  }
  const double dt = in["dt"], sa = in["accel_noise"], sw = in["angular_accel_noise"], r = in["position_sigma"];
  Ukf<TauvState, 12> ukf;
  UkfParams p;
  p.alpha = in["alpha"];
  p.beta = in["beta"];
  p.kappa = in["kappa"];
  if (!ukf.configure(p)) return 1;
  TauvState x0;
  const auto& v = in["x0"];
  x0.p = Vec3(v[0], v[1], v[2]);
  x0.q = expRotation(Vec3(v[3], v[4], v[5]));
  x0.v = Vec3(v[6], v[7], v[8]);
  x0.w = Vec3(v[9], v[10], v[11]);
  Vec12 p0;
  for (int i = 0; i < 12; ++i) p0(i) = in["P0_diag"][i];
  ukf.reset(x0, p0.asDiagonal());
  const Mat12 Q = processNoise(sa, sw, dt);
  const Eigen::Matrix3d R = r * r * Eigen::Matrix3d::Identity();
  nlohmann::json out;
  std::vector<double> times;
  for (const auto& zj : in["z"]) {
    const Eigen::Vector3d z(zj[0], zj[1], zj[2]);
    const auto t0 = std::chrono::steady_clock::now();
    ukf.predict([dt](const TauvState& s) { return TauvState::propagate(s, dt); }, Q);
    ukf.update<3>([](const TauvState& s) { return Eigen::Vector3d(s.p); },
                  [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return Eigen::Vector3d(a - b); }, z, R,
                  std::numeric_limits<double>::infinity());
    const auto t1 = std::chrono::steady_clock::now();
    times.push_back(std::chrono::duration<double>(t1 - t0).count());
    const TauvState& s = ukf.state();
    out["p"].push_back({s.p.x(), s.p.y(), s.p.z()});
  }
  out["times_s"] = times;
  std::ofstream(argv[2]) << out.dump() << "\n";
  return 0;
}
