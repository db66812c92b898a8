// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file A generic unscented Kalman filter on a manifold, with compile-time sizes.
///
/// The state type S lives on a manifold of dimension N and provides
///   static S plus(const S& x, const Eigen::Matrix<double, N, 1>& delta);   // x [+] delta
///   static Eigen::Matrix<double, N, 1> minus(const S& a, const S& b);     // a [-] b
/// (for a quaternion part: exp(delta) * q and log(q_a * q_b^-1)), so orientation is handled as
/// an error state, never as wrapping Euler angles. Scaled sigma points (Van der Merwe:
/// alpha, beta, kappa), Cholesky by llt() with a status on failure, no matrix inverse (the gain
/// comes from llt().solve()). Sigma points and scratch are members: predict and update are
/// noexcept and allocate nothing. A failed step leaves the state and covariance unchanged.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>

namespace mobidock::estimation {

enum class UkfStatus : std::uint8_t {
  kOk = 0,
  kRejectedByGate,       ///< innovation beyond the Mahalanobis gate: not fused
  kNonFinite,            ///< NaN/Inf in the input or the result: not fused
  kNotPositiveDefinite,  ///< a covariance lost positive definiteness: step not applied
};

inline const char* toString(UkfStatus s) {
  switch (s) {
    case UkfStatus::kOk: return "ok";
    case UkfStatus::kRejectedByGate: return "rejected_by_gate";
    case UkfStatus::kNonFinite: return "non_finite";
    case UkfStatus::kNotPositiveDefinite: return "not_positive_definite";
  }
  return "unknown";
}

struct UkfParams {
  double alpha = 1.0;  ///< sigma-point spread
  double beta = 2.0;   ///< prior knowledge of the distribution (2: Gaussian)
  double kappa = 0.0;  ///< secondary scaling
};

template <typename S, int N>
class Ukf {
 public:
  static constexpr int kSigma = 2 * N + 1;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Cov = Eigen::Matrix<double, N, N>;

  /// Returns false if the weights are unusable (N + lambda <= 0).
  bool configure(const UkfParams& p) {
    const double lambda = p.alpha * p.alpha * (N + p.kappa) - N;
    if (!(N + lambda > 0.0) || !std::isfinite(lambda)) return false;
    gamma_ = std::sqrt(N + lambda);
    wm_[0] = lambda / (N + lambda);
    wc_[0] = wm_[0] + (1.0 - p.alpha * p.alpha + p.beta);
    for (int i = 1; i < kSigma; ++i) wm_[i] = wc_[i] = 0.5 / (N + lambda);
    return true;
  }

  void reset(const S& x, const Cov& P) {
    x_ = x;
    P_ = 0.5 * (P + P.transpose());
  }

  const S& state() const { return x_; }
  const Cov& covariance() const { return P_; }

  /// x <- f(x) for every sigma point, P <- spread + Q. f: S(const S&). Real-time safe.
  template <typename F>
  UkfStatus predict(F&& f, const Cov& Q) noexcept {
    if (!Q.allFinite()) return UkfStatus::kNonFinite;
    if (UkfStatus s = drawSigmaPoints(); s != UkfStatus::kOk) return s;
    for (int i = 0; i < kSigma; ++i) sigma_[i] = f(sigma_[i]);
    // Mean on the manifold in one pass about the central point (as USQUE does): exact for
    // the vector parts of the state, second order in the spread for a rotation part. The
    // deviations from the mean reuse that pass: d_i - mean_offset.
    Vec d = Vec::Zero();
    for (int i = 0; i < kSigma; ++i) {
      dx_[i] = S::minus(sigma_[i], sigma_[0]);
      d += wm_[i] * dx_[i];
    }
    const S mean = S::plus(sigma_[0], d);
    Cov P = Q;
    for (int i = 0; i < kSigma; ++i) {
      dx_[i] -= d;
      P.noalias() += wc_[i] * dx_[i] * dx_[i].transpose();
    }
    P = 0.5 * (P + P.transpose());
    if (!P.allFinite() || !dx_[0].allFinite()) return UkfStatus::kNonFinite;
    x_ = mean;
    P_ = P;
    return UkfStatus::kOk;
  }

  /// Fuses measurement z with noise R. h: Eigen::Matrix<double,M,1>(const S&) predicts it;
  /// diff(a, b) is the residual a - b on the measurement space (wrap angles there).
  /// Rejected (state unchanged) if the normalized innovation squared exceeds `gate`
  /// (pass infinity to disable). `nis` (optional) receives it. Real-time safe.
  template <int M, typename H, typename D>
  UkfStatus update(H&& h, D&& diff, const Eigen::Matrix<double, M, 1>& z, const Eigen::Matrix<double, M, M>& R,
                   double gate, double* nis = nullptr) noexcept {
    using ZVec = Eigen::Matrix<double, M, 1>;
    using ZCov = Eigen::Matrix<double, M, M>;
    if (!z.allFinite() || !R.allFinite()) return UkfStatus::kNonFinite;
    if (UkfStatus s = drawSigmaPoints(); s != UkfStatus::kOk) return s;
    std::array<ZVec, kSigma> Z;
    for (int i = 0; i < kSigma; ++i) Z[i] = h(sigma_[i]);
    ZVec zbar = Z[0];
    {
      ZVec d = ZVec::Zero();
      for (int i = 0; i < kSigma; ++i) d += wm_[i] * diff(Z[i], Z[0]);
      zbar = Z[0] + d;
    }
    ZCov Szz = R;
    Eigen::Matrix<double, N, M> Pxz = Eigen::Matrix<double, N, M>::Zero();
    for (int i = 0; i < kSigma; ++i) {
      const ZVec dz = diff(Z[i], zbar);
      Szz.noalias() += wc_[i] * dz * dz.transpose();
      Pxz.noalias() += wc_[i] * dx_[i] * dz.transpose();
    }
    const ZVec nu = diff(z, zbar);
    if (!nu.allFinite() || !Szz.allFinite()) return UkfStatus::kNonFinite;
    const Eigen::LLT<ZCov> llt(Szz);
    if (llt.info() != Eigen::Success) return UkfStatus::kNotPositiveDefinite;
    const double d2 = nu.dot(llt.solve(nu));
    if (nis != nullptr) *nis = d2;
    if (!(d2 <= gate)) return std::isfinite(d2) ? UkfStatus::kRejectedByGate : UkfStatus::kNonFinite;
    const Eigen::Matrix<double, N, M> K = llt.solve(Pxz.transpose()).transpose();  // Pxz Szz^-1
    const Vec dx = K * nu;
    Cov P = P_ - K * Szz * K.transpose();
    P = 0.5 * (P + P.transpose());
    if (!dx.allFinite() || !P.allFinite()) return UkfStatus::kNonFinite;
    // Cheap necessary condition here; the next sigma-point draw factorises P and reports a
    // covariance that lost definiteness without applying anything.
    if (!(P.diagonal().minCoeff() > 0.0)) return UkfStatus::kNotPositiveDefinite;
    x_ = S::plus(x_, dx);
    P_ = P;
    return UkfStatus::kOk;
  }

 private:
  // Sigma points about (x_, P_); dx_[i] = their offsets (for the cross-covariance).
  UkfStatus drawSigmaPoints() noexcept {
    llt_.compute(P_);
    if (llt_.info() != Eigen::Success) return UkfStatus::kNotPositiveDefinite;
    const Cov& L = llt_.matrixLLT();  // lower triangle holds L
    sigma_[0] = x_;
    dx_[0].setZero();
    for (int j = 0; j < N; ++j) {
      Vec d = Vec::Zero();
      d.tail(N - j) = gamma_ * L.col(j).tail(N - j);
      sigma_[1 + j] = S::plus(x_, d);
      sigma_[1 + N + j] = S::plus(x_, -d);
      dx_[1 + j] = d;
      dx_[1 + N + j] = -d;
    }
    return UkfStatus::kOk;
  }

  S x_{};
  Cov P_ = Cov::Identity();
  double gamma_ = std::sqrt(static_cast<double>(N));
  std::array<double, kSigma> wm_{}, wc_{};
  std::array<S, kSigma> sigma_{};
  std::array<Vec, kSigma> dx_{};
  Eigen::LLT<Cov> llt_;
};

}  // namespace mobidock::estimation
