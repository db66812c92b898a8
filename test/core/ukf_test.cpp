// SPDX-License-Identifier: Apache-2.0
// The generic UKF against the Kalman filter it must reduce to on a linear-Gaussian model, and
// the TAUV state's attitude chart and exponential map.
#include "mobidock/estimation/tauv_state.hpp"
#include "mobidock/estimation/sr_ukf.hpp"
#include "mobidock/estimation/ukf.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <random>
#include <utility>

namespace mobidock::estimation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A plain vector state: the UKF on it is the textbook one.
template <int N>
struct VecState {
  Eigen::Matrix<double, N, 1> x = Eigen::Matrix<double, N, 1>::Zero();
  static VecState plus(const VecState& s, const Eigen::Matrix<double, N, 1>& d) { return {s.x + d}; }
  static Eigen::Matrix<double, N, 1> minus(const VecState& a, const VecState& b) { return a.x - b.x; }
};

using S4 = VecState<4>;
using V4 = Eigen::Matrix<double, 4, 1>;
using M4 = Eigen::Matrix<double, 4, 4>;
using V2 = Eigen::Vector2d;
using M2 = Eigen::Matrix2d;

// On a linear model with Gaussian noise the unscented transform is exact, so the UKF must
// reproduce the Kalman filter's mean, covariance and NIS to rounding, whatever alpha, beta,
// kappa are, including a non-symmetric Q (only its symmetric part is noise).
template <typename Filter>
void expectKalmanOnALinearModel() {
  const double dt = 0.1;
  M4 F = M4::Identity();
  F.topRightCorner<2, 2>() = dt * M2::Identity();
  Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
  H(0, 0) = 1.0;
  H(1, 1) = 1.0;
  H(1, 3) = 0.3;
  M4 Q = 1e-3 * M4::Identity();
  Q(0, 2) = 2e-4;  // the symmetric part is 1e-4 on both sides
  const M2 R = (M2() << 0.04, 0.01, 0.01, 0.09).finished();
  for (const UkfParams& p : {UkfParams{}, UkfParams{0.5, 2.0, 1.0}, UkfParams{1e-2, 2.0, 0.0}}) {
    Filter ukf;
    ASSERT_TRUE(ukf.configure(p));
    V4 x(1.0, -2.0, 0.5, 0.1);
    M4 P = M4::Identity();
    P(0, 1) = P(1, 0) = 0.3;
    ukf.reset(S4{x}, P);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> n(0.0, 1.0);
    for (int k = 0; k < 50; ++k) {
      ASSERT_EQ(ukf.predict([&](const S4& s) { return S4{F * s.x}; }, Q), UkfStatus::kOk);
      x = F * x;
      P = F * P * F.transpose() + 0.5 * (Q + Q.transpose());
      const V2 z(n(rng), n(rng));
      double nis = 0.0;
      ASSERT_EQ(ukf.template update<2>([&](const S4& s) { return V2(H * s.x); },
                                       [](const V2& a, const V2& b) { return V2(a - b); }, z, R, kInf, &nis),
                UkfStatus::kOk);
      const M2 Sz = H * P * H.transpose() + R;
      const Eigen::Matrix<double, 4, 2> K = P * H.transpose() * Sz.inverse();  // test only
      const V2 nu = z - H * x;
      x += K * nu;
      P = (M4::Identity() - K * H) * P;
      P = 0.5 * (P + P.transpose());
      EXPECT_NEAR(nis, nu.dot(Sz.inverse() * nu), 1e-9) << "alpha " << p.alpha << " step " << k;
    }
    EXPECT_LT((ukf.state().x - x).norm(), 1e-9) << "alpha " << p.alpha;
    EXPECT_LT((ukf.covariance() - P).norm(), 1e-10) << "alpha " << p.alpha;
    EXPECT_EQ(ukf.covariance(), ukf.covariance().transpose()) << "exactly symmetric";
  }
}

// alpha = 0.01 makes the central weight negative: a Cholesky down-date in SrUkf.
TEST(Ukf, EqualsTheKalmanFilterOnALinearModel) { expectKalmanOnALinearModel<Ukf<S4, 4>>(); }
TEST(SrUkf, EqualsTheKalmanFilterOnALinearModel) { expectKalmanOnALinearModel<SrUkf<S4, 4>>(); }

// The square root with a positive diagonal is P's Cholesky factor, so both forms draw the same
// sigma points: on the nonlinear 12-D TAUV model they agree to rounding.
TEST(SrUkf, AgreesWithUkfOnTheTauvModel) {
  Ukf<TauvState, 12> a;
  SrUkf<TauvState, 12> b;
  ASSERT_TRUE(a.configure(UkfParams{}));
  ASSERT_TRUE(b.configure(UkfParams{}));
  TauvState x;
  x.v = Vec3(0.5, 0.0, 0.0);
  x.w = Vec3(0.0, 0.0, 0.05);
  Vec12 sd;
  sd << 1, 1, 1, 0.1, 0.1, 0.2, 0.1, 0.1, 0.1, 0.01, 0.01, 0.01;
  a.reset(x, sd.cwiseAbs2().asDiagonal());
  ASSERT_TRUE(b.reset(x, sd.cwiseAbs2().asDiagonal()));
  const double dt = 0.1;
  const Mat12 Q = processNoise(0.02, 0.005, dt);
  const auto f = [dt](const TauvState& s) { return TauvState::propagate(s, dt); };
  // A lever-arm position fix: nonlinear in the attitude.
  const auto h = [](const TauvState& s) { return Vec3(s.p + s.q * Vec3(0.45, 0.0, 0.1)); };
  const auto diff = [](const Vec3& u, const Vec3& v) { return Vec3(u - v); };
  const Eigen::Matrix3d R = 0.01 * Eigen::Matrix3d::Identity();
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(a.predict(f, Q), UkfStatus::kOk);
    ASSERT_EQ(b.predict(f, Q), UkfStatus::kOk);
    const Vec3 z(0.05 * k, 0.01 * std::sin(0.1 * k), 0.0);
    double nis_a = 0.0, nis_b = 0.0;
    ASSERT_EQ(a.update<3>(h, diff, z, R, kInf, &nis_a), UkfStatus::kOk);
    ASSERT_EQ(b.update<3>(h, diff, z, R, kInf, &nis_b), UkfStatus::kOk);
    ASSERT_NEAR(nis_a, nis_b, 1e-9 * (1.0 + nis_a)) << k;
  }
  EXPECT_LT(TauvState::minus(a.state(), b.state()).norm(), 1e-9);
  EXPECT_LT((a.covariance() - b.covariance()).norm(), 1e-9 * a.covariance().norm());
  EXPECT_TRUE(b.sqrtCovariance().isLowerTriangular(0.0));
  EXPECT_GT(b.sqrtCovariance().diagonal().minCoeff(), 0.0);
}

template <typename Filter>
void expectGateAndBadInputLeaveTheStateUntouched() {
  Filter ukf;
  ASSERT_TRUE(ukf.configure(UkfParams{}));
  ukf.reset(S4{V4::Zero()}, M4::Identity());
  const auto h = [](const S4& s) { return V2(s.x.head<2>()); };
  const auto diff = [](const V2& a, const V2& b) { return V2(a - b); };
  double nis = 0.0;
  // 10 sigma away: beyond a chi-square(2) 0.999 gate (13.8).
  EXPECT_EQ(ukf.template update<2>(h, diff, V2(10.0, 0.0), M2::Identity(), 13.8, &nis), UkfStatus::kRejectedByGate);
  EXPECT_NEAR(nis, 50.0, 1e-9);
  EXPECT_EQ(ukf.template update<2>(h, diff, V2(std::nan(""), 0.0), M2::Identity(), kInf), UkfStatus::kNonFinite);
  EXPECT_EQ(ukf.template update<2>(h, diff, V2::Zero(), -4.0 * M2::Identity(), kInf), UkfStatus::kNotPositiveDefinite);
  // An indefinite R is refused even where the innovation covariance P_zz + R would still be
  // positive definite (here I - 0.5 I): it is not a noise model.
  EXPECT_EQ(ukf.template update<2>(h, diff, V2::Zero(), -0.5 * M2::Identity(), kInf), UkfStatus::kNotPositiveDefinite);
  M2 r_indefinite;
  r_indefinite << 0.1, 0.2, 0.2, 0.1;  // eigenvalues 0.3 and -0.1
  EXPECT_EQ(ukf.template update<2>(h, diff, V2::Zero(), r_indefinite, kInf), UkfStatus::kNotPositiveDefinite);
  M4 q_bad = M4::Zero();
  q_bad(2, 2) = kInf;
  EXPECT_EQ(ukf.predict([](const S4& s) { return s; }, q_bad), UkfStatus::kNonFinite);
  EXPECT_EQ(ukf.state().x, V4::Zero());
  EXPECT_EQ(ukf.covariance(), M4::Identity());
  EXPECT_FALSE(ukf.configure(UkfParams{1.0, 2.0, -4.0}));  // N + lambda = 0
}

TEST(Ukf, GateAndBadInputLeaveTheStateUntouched) {
  expectGateAndBadInputLeaveTheStateUntouched<Ukf<S4, 4>>();
  // A covariance that is not positive definite is reported, not factorised into NaN.
  Ukf<S4, 4> ukf;
  ASSERT_TRUE(ukf.configure(UkfParams{}));
  ukf.reset(S4{V4::Zero()}, -M4::Identity());
  EXPECT_EQ(ukf.predict([](const S4& s) { return s; }, M4::Zero()), UkfStatus::kNotPositiveDefinite);
  EXPECT_EQ(ukf.covariance(), -M4::Identity());
}

TEST(SrUkf, GateAndBadInputLeaveTheStateUntouched) {
  expectGateAndBadInputLeaveTheStateUntouched<SrUkf<S4, 4>>();
  SrUkf<S4, 4> ukf;
  ASSERT_TRUE(ukf.configure(UkfParams{}));
  EXPECT_FALSE(ukf.reset(S4{V4::Ones()}, -M4::Identity()));  // refused, nothing changed
  EXPECT_EQ(ukf.state().x, V4::Zero());
  // A positive semi-definite Q (zero here) is a valid process noise for the square root.
  EXPECT_EQ(ukf.predict([](const S4& s) { return s; }, M4::Zero()), UkfStatus::kOk);
  EXPECT_LT((ukf.covariance() - M4::Identity()).norm(), 1e-14);
  M4 q_indefinite = M4::Zero();
  q_indefinite(1, 1) = -1.0;
  EXPECT_EQ(ukf.predict([](const S4& s) { return s; }, q_indefinite), UkfStatus::kNotPositiveDefinite);
  // An indefinite measurement noise has no square root: refused, nothing applied.
  const auto h = [](const S4& s) { return V2(s.x.head<2>()); };
  const auto diff = [](const V2& a, const V2& b) { return V2(a - b); };
  EXPECT_EQ(ukf.template update<2>(h, diff, V2::Zero(), -0.5 * M2::Identity(), kInf), UkfStatus::kNotPositiveDefinite);
  EXPECT_LT((ukf.covariance() - M4::Identity()).norm(), 1e-14);
}

TEST(TauvState, ExpRotationMatchesAngleAxis) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  // All three branches (half angle below 0.0316 rad, below 0.5 rad, above), both sides of
  // each boundary, and the tiny-angle end.
  for (const double angle : {0.0, 1e-9, 1e-4, 0.01, 0.12, 0.1264, 0.1266, 0.13, 0.3, 0.99, 1.0, 1.01, 2.5, 3.1}) {
    for (int i = 0; i < 20; ++i) {
      const Vec3 axis = Vec3(n(rng), n(rng), n(rng)).normalized();
      const Quat ref(Eigen::AngleAxisd(angle, axis));
      const Quat q = expRotation(angle * axis);
      // A few units in the last place: the two compute different (equal) expressions.
      EXPECT_LT((q.coeffs() - ref.coeffs()).norm(), 1e-15) << "angle " << angle;
      EXPECT_NEAR(q.squaredNorm(), 1.0, 4e-16) << "angle " << angle;
    }
  }
}

TauvState randomState(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  TauvState x;
  x.p = Vec3(n(rng), n(rng), n(rng)) * 10.0;
  x.q = expRotation(Vec3(n(rng), n(rng), n(rng)));
  x.v = Vec3(n(rng), n(rng), n(rng));
  x.w = Vec3(n(rng), n(rng), n(rng)) * 0.3;
  return x;
}

// The sigma-point draw's paired form is the same map as two plus() calls.
TEST(TauvState, PlusPairEqualsPlusOfBothSigns) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const TauvState x = randomState(rng);
    Vec12 d;
    for (int k = 0; k < 12; ++k) d(k) = n(rng) * (i % 3 == 0 ? 1.0 : 0.1);
    if (i % 4 == 1) d.segment<3>(3).setZero();  // the velocity and rate columns' case
    TauvState a, b;
    TauvState::plusPair(x, d, a, b);
    for (const auto& [got, sign] : {std::pair{a, 1.0}, std::pair{b, -1.0}}) {
      const TauvState want = TauvState::plus(x, sign * d);
      EXPECT_EQ(got.p, want.p);
      EXPECT_EQ(got.v, want.v);
      EXPECT_EQ(got.w, want.w);
      EXPECT_LT((got.q.coeffs() - want.q.coeffs()).norm(), 1e-15) << i;
      EXPECT_NEAR(got.q.squaredNorm(), 1.0, 1e-15) << i;
    }
  }
}

// The written-out process model against the same constant turn in Eigen's quaternion algebra.
TEST(TauvState, PropagateIsTheConstantTurnOfItsDocumentation) {
  std::mt19937_64 rng(13);
  for (const double dt : {0.01, 0.1, 1.0, 5.0}) {  // dt |w| from below 0.01 rad to several rad
    for (int i = 0; i < 50; ++i) {
      const TauvState x = randomState(rng);
      const double a = x.w.norm();
      const Quat half(Eigen::AngleAxisd(0.5 * dt * a, x.w / a));
      const Quat full = half * half;
      const TauvState y = TauvState::propagate(x, dt);
      EXPECT_LT((y.p - (x.p + dt * (half * x.v))).norm(), 1e-13 * (1.0 + dt)) << dt;
      EXPECT_LT((y.v - full * x.v).norm(), 1e-14) << dt;
      EXPECT_LT(geo::rotationError(full * x.q, y.q).norm(), 1e-14) << dt;
      EXPECT_NEAR(y.q.squaredNorm(), 1.0, 1e-15) << dt;
      EXPECT_EQ(y.w, x.w);
    }
  }
}

TEST(TauvState, AttitudeChartRoundTripsAndIsTheRotationVectorToSecondOrder) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  TauvState x;
  x.q = expRotation(Vec3(0.3, -1.2, 2.0));
  for (const double angle : {1e-6, 0.01, 0.2, 1.0, 2.5, 3.1}) {
    for (int i = 0; i < 20; ++i) {
      const Vec3 axis = Vec3(n(rng), n(rng), n(rng)).normalized();
      const Vec3 g = 4.0 * std::tan(angle / 4.0) * axis;  // the chart's coordinates of that rotation
      Vec12 d = Vec12::Zero();
      d.segment<3>(3) = g;
      const TauvState y = TauvState::plus(x, d);
      // plus applies exactly the rotation `angle` about `axis` on the left ...
      EXPECT_LT(geo::rotationError(expRotation(angle * axis) * x.q, y.q).norm(), 1e-14) << angle;
      // ... and minus inverts it, for q and -q alike.
      EXPECT_LT((TauvState::minus(y, x) - d).norm(), 1e-12 * (1.0 + g.norm())) << angle;
      TauvState y_neg = y;
      y_neg.q.coeffs() = -y.q.coeffs();
      EXPECT_LT((TauvState::minus(y_neg, x) - d).norm(), 1e-12 * (1.0 + g.norm())) << angle;
      // The chart differs from the rotation vector by angle^3 / 48 (plus higher orders).
      const Vec3 rv = geo::rotationError(x.q, y.q);
      EXPECT_LE((g - rv).norm(), angle * angle * angle / 48.0 * (1.0 + angle) + 1e-15) << angle;
    }
  }
  // The shorter way round: a rotation by more than pi comes back as less than pi.
  TauvState far;
  far.q = expRotation(Vec3(0.0, 0.0, 1.5 * M_PI));
  EXPECT_NEAR(TauvState::minus(far, TauvState{}).segment<3>(3).z(), -4.0 * std::tan(0.5 * M_PI / 4.0), 1e-12);
}

}  // namespace
}  // namespace mobidock::estimation
