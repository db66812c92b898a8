// SPDX-License-Identifier: Apache-2.0
// Our UKF against a reference implementation: filterpy 1.4.5's UnscentedKalmanFilter on the
// identical 12-D constant-turn TAUV model and data. The reference estimates were computed once
// and committed (test/data/ukf_filterpy_reference.txt, made by
// `bench/ukf_filterpy_reference.py --export test/data/ukf_filterpy_reference.txt`), so this
// test does not need filterpy. filterpy carries the attitude as a rotation vector with a
// wrapping residual, we carry a quaternion with an error-state chart; with the same sigma
// points and weights the two agree in what is measured (position, velocity, rate) and, to
// second order in the attitude spread, in the attitude (see the tolerances below).
#include "mobidock/estimation/tauv_state.hpp"
#include "mobidock/estimation/ukf.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace mobidock::estimation {
namespace {

struct Reference {
  std::map<std::string, std::vector<double>> keys;
  std::vector<std::vector<double>> rows;  // z(3) x(12) diag P(12)
};

Reference load(const std::string& path) {
  Reference ref;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::vector<double> v;
    if (std::isalpha(static_cast<unsigned char>(line[0]))) {
      std::string key;
      ss >> key;
      for (double d; ss >> d;) v.push_back(d);
      ref.keys[key] = v;
    } else {
      for (double d; ss >> d;) v.push_back(d);
      EXPECT_EQ(v.size(), 27u) << line;
      ref.rows.push_back(v);
    }
  }
  return ref;
}

TEST(UkfFilterpyReference, EstimatesAndCovarianceMatchFilterpyOnTheSameModelAndData) {
  const Reference ref = load(std::string(MOBIDOCK_TEST_DATA) + "/ukf_filterpy_reference.txt");
  ASSERT_EQ(ref.rows.size(), static_cast<std::size_t>(ref.keys.at("samples").at(0)));
  ASSERT_GE(ref.rows.size(), 100u);
  const double dt = ref.keys.at("dt")[0], sa = ref.keys.at("accel_noise")[0], sw = ref.keys.at("angular_accel_noise")[0];
  const double r = ref.keys.at("position_sigma")[0];
  const std::vector<double>& x0v = ref.keys.at("x0");
  const std::vector<double>& p0v = ref.keys.at("P0_diag");

  Ukf<TauvState, 12> ukf;
  ASSERT_TRUE(ukf.configure(UkfParams{1.0, 2.0, 0.0}));  // as MerweScaledSigmaPoints(alpha 1, beta 2, kappa 0)
  TauvState x0;
  x0.p = Vec3(x0v[0], x0v[1], x0v[2]);
  x0.q = expRotation(Vec3(x0v[3], x0v[4], x0v[5]));
  x0.v = Vec3(x0v[6], x0v[7], x0v[8]);
  x0.w = Vec3(x0v[9], x0v[10], x0v[11]);
  Vec12 p0;
  for (int i = 0; i < 12; ++i) p0(i) = p0v[i];
  ukf.reset(x0, p0.asDiagonal());
  const Mat12 Q = processNoise(sa, sw, dt);
  const Eigen::Matrix3d R = r * r * Eigen::Matrix3d::Identity();

  double worst_p = 0, worst_v = 0, worst_w = 0, worst_att = 0, worst_cov = 0;
  for (std::size_t k = 0; k < ref.rows.size(); ++k) {
    const std::vector<double>& row = ref.rows[k];
    ASSERT_EQ(ukf.predict([dt](const TauvState& s) { return TauvState::propagate(s, dt); }, Q), UkfStatus::kOk);
    ASSERT_EQ(ukf.update<3>([](const TauvState& s) { return Eigen::Vector3d(s.p); },
                            [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return Eigen::Vector3d(a - b); },
                            Eigen::Vector3d(row[0], row[1], row[2]), R, std::numeric_limits<double>::infinity()),
              UkfStatus::kOk);
    const TauvState& s = ukf.state();
    const Mat12& P = ukf.covariance();
    auto at = [&](int i) { return Vec3(row[3 + i], row[4 + i], row[5 + i]); };
    worst_p = std::max(worst_p, (s.p - at(0)).norm());
    worst_v = std::max(worst_v, (s.v - at(6)).norm());
    worst_w = std::max(worst_w, (s.w - at(9)).norm());
    // Attitude in units of our own attitude standard deviation (largest of its three).
    worst_att = std::max(worst_att, geo::rotationError(expRotation(at(3)), s.q).norm() /
                                        std::sqrt(P.block<3, 3>(3, 3).diagonal().maxCoeff()));
    // Position and velocity variances (the attitude block is in a different chart).
    for (int i : {0, 1, 2, 6, 7, 8, 9, 10, 11}) worst_cov = std::max(worst_cov, std::abs(P(i, i) / row[15 + i] - 1.0));
  }
  std::printf("largest differences to filterpy over %zu samples: position %.3g m, velocity %.3g m/s, rate %.3g rad/s, "
              "attitude %.3g sigma, p/v/w variance %.3g relative\n",
              ref.rows.size(), worst_p, worst_v, worst_w, worst_att, worst_cov);
  // Measured: position 0.1 mm, velocity 0.05 mm/s, rate 1.3e-5 rad/s, variances 0.2 %, attitude
  // 0.3 sigma. Position, velocity and rate are fused the same way by both: they must agree to
  // a small fraction of what the estimate claims to know (position sigma 3-10 cm, velocity
  // 1-10 cm/s, rate 5-10 mrad/s). The attitude is not measured here (it only integrates the
  // rate), and filterpy draws its sigma points additively on the rotation vector while it
  // takes differences multiplicatively, a second-order inconsistency in the spread (sigma
  // points at +-3.5 sigma: 0.35 rad of tilt, 0.7 rad of yaw); so the attitude must agree
  // within half of its own standard deviation, i.e. the two are statistically the same.
  EXPECT_LT(worst_p, 1e-3);
  EXPECT_LT(worst_v, 5e-4);
  EXPECT_LT(worst_w, 1e-4);
  EXPECT_LT(worst_cov, 0.01);
  EXPECT_LT(worst_att, 0.5);
}

}  // namespace
}  // namespace mobidock::estimation
