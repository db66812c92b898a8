// SPDX-License-Identifier: Apache-2.0
// mobidock_ukf_robustness [RUNS]: is the square-root UKF more robust than the plain one?
//
// On a linear-Gaussian model both must equal the Kalman filter, so against a long-double
// Kalman filter (Joseph form) on the same data their difference is rounding and nothing else.
// 6-D constant-velocity state, 3-D position fixes with sigma 1 mm, 300 steps of 0.1 s; the
// prior position sigma is 1 mm x RATIO (the conditioning), with the usual process noise or
// almost none (x 1e-12), and alpha = 1 (our default) or 1e-3 (a negative central weight).
// Prints, per case and filter: the runs whose step failed (a covariance that lost
// definiteness: kNotPositiveDefinite), the worst relative covariance error ||P - P_ref|| /
// ||P_ref|| and the worst state error in reference sigmas, over RUNS seeded runs (50).
#include "mobidock/estimation/sr_ukf.hpp"
#include "mobidock/estimation/ukf.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>

namespace {

using namespace mobidock::estimation;
using V3 = Eigen::Vector3d;
using V6 = Eigen::Matrix<double, 6, 1>;
using M3 = Eigen::Matrix3d;
using M6 = Eigen::Matrix<double, 6, 6>;
using LD = long double;

struct Vec6State {
  V6 x = V6::Zero();
  static Vec6State plus(const Vec6State& s, const V6& d) { return {s.x + d}; }
  static V6 minus(const Vec6State& a, const Vec6State& b) { return a.x - b.x; }
};

struct Outcome {
  int failed = 0;
  double cov_error = 0.0;    // worst ||P - P_ref|| / ||P_ref||
  double state_sigmas = 0.0;  // worst sqrt((x - x_ref)^T P_ref^-1 (x - x_ref))
};

template <typename Filter>
Outcome run(double alpha, double ratio, double q_scale, int runs) {
  constexpr int kSteps = 300;
  const double dt = 0.1, sm = 1e-3, s0 = sm * ratio;
  M6 A = M6::Identity();
  A.topRightCorner<3, 3>() = dt * M3::Identity();
  M6 Q = M6::Zero();
  for (int i = 0; i < 3; ++i) {
    Q(i, i) = dt * dt * dt / 3.0;
    Q(i, i + 3) = Q(i + 3, i) = dt * dt / 2.0;
    Q(i + 3, i + 3) = dt;
  }
  Q *= q_scale;
  const M3 R = sm * sm * M3::Identity();
  Eigen::Matrix<LD, 3, 6> H = Eigen::Matrix<LD, 3, 6>::Zero();
  H.leftCols<3>().setIdentity();
  const auto f = [&A](const Vec6State& s) { return Vec6State{A * s.x}; };
  const auto h = [](const Vec6State& s) { return V3(s.x.head<3>()); };
  const auto diff = [](const V3& a, const V3& b) { return V3(a - b); };
  Outcome o;
  for (int r = 0; r < runs; ++r) {
    std::mt19937_64 rng(r);
    std::normal_distribution<double> n(0.0, 1.0);
    Filter filter;
    if (!filter.configure(UkfParams{alpha, 2.0, 0.0})) std::abort();
    V6 sd;
    sd << s0, s0, s0, 1.0, 1.0, 1.0;
    const M6 P0 = sd.cwiseAbs2().asDiagonal();
    filter.reset(Vec6State{}, P0);
    Eigen::Matrix<LD, 6, 1> x_ref = Eigen::Matrix<LD, 6, 1>::Zero();
    Eigen::Matrix<LD, 6, 6> P_ref = P0.cast<LD>();
    bool ok = true;
    for (int k = 0; k < kSteps && ok; ++k) {
      ok = filter.predict(f, Q) == UkfStatus::kOk;
      x_ref = A.cast<LD>() * x_ref;
      P_ref = A.cast<LD>() * P_ref * A.cast<LD>().transpose() + Q.cast<LD>();
      const V3 z(0.01 * s0 * n(rng), n(rng), n(rng));
      ok = ok && filter.template update<3>(h, diff, z, R, std::numeric_limits<double>::infinity()) == UkfStatus::kOk;
      const Eigen::Matrix<LD, 3, 3> Sz = H * P_ref * H.transpose() + R.cast<LD>();
      const Eigen::Matrix<LD, 6, 3> K = P_ref * H.transpose() * Sz.inverse();  // reference only
      x_ref += K * (z.cast<LD>() - H * x_ref);
      const Eigen::Matrix<LD, 6, 6> IKH = Eigen::Matrix<LD, 6, 6>::Identity() - K * H;
      P_ref = IKH * P_ref * IKH.transpose() + K * R.cast<LD>() * K.transpose();
    }
    if (!ok) {
      ++o.failed;
      continue;
    }
    const Eigen::Matrix<LD, 6, 6> dP = filter.covariance().template cast<LD>() - P_ref;
    o.cov_error = std::max(o.cov_error, static_cast<double>(dP.norm() / P_ref.norm()));
    const Eigen::Matrix<LD, 6, 1> dx = filter.state().x.template cast<LD>() - x_ref;
    o.state_sigmas = std::max(o.state_sigmas, static_cast<double>(std::sqrt(dx.dot(P_ref.llt().solve(dx)))));
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::atoi(argv[1]) : 50;
  if (runs < 1) {
    std::fprintf(stderr, "usage: mobidock_ukf_robustness [RUNS >= 1]\n");
    return 2;
  }
  std::printf("%-6s %-6s %-6s | %-32s | %-32s\n", "alpha", "Q x", "ratio", "Ukf: failed  cov err  state err", "SrUkf: failed  cov err  state err");
  for (const double alpha : {1.0, 1e-3}) {
    for (const double q : {1.0, 1e-12}) {
      for (const double ratio : {1e2, 1e4, 1e6, 1e8, 1e10}) {
        const Outcome a = run<Ukf<Vec6State, 6>>(alpha, ratio, q, runs);
        const Outcome b = run<SrUkf<Vec6State, 6>>(alpha, ratio, q, runs);
        std::printf("%-6g %-6g %-6.0e | %6d/%d  %8.1e  %8.1e     | %6d/%d  %8.1e  %8.1e\n", alpha, q, ratio, a.failed, runs,
                    a.cov_error, a.state_sigmas, b.failed, runs, b.cov_error, b.state_sigmas);
      }
    }
  }
  return 0;
}
