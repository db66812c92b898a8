// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file The square-root form of Ukf (Van der Merwe & Wan 2001, "The square-root unscented
/// Kalman filter for state and parameter estimation"), on the same manifold states, sigma
/// points and weights, with the same interface and statuses.
///
/// It carries a lower-triangular S with P = S S^T instead of P: sigma points come straight
/// from S (no factorisation per step); predict forms S from a Householder QR of the weighted
/// deviations stacked on a square root of Q (a Cholesky down-date when the central weight is
/// negative); update forms the innovation covariance's root the same way and removes the
/// whitened cross-covariance from S by M Cholesky down-dates. P is never formed by
/// subtraction, so it stays symmetric positive semi-definite by construction, and a down-date
/// that would make it indefinite is reported (kNotPositiveDefinite) with nothing applied.
///
/// Cost: the QR of a (3N + 1) x N matrix per predict is about twice the flops of Ukf's
/// rank-one sums plus Cholesky; measured in docs/estimation.md, with what the extra
/// robustness buys. Allocation-free: every matrix has a fixed size.

#include "mobidock/estimation/ukf.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/QR>

#include <array>
#include <cmath>

namespace mobidock::estimation {

namespace detail {

/// L L^T + sign * u u^T in place (sign = +1 update, -1 down-date) for lower-triangular L with
/// a positive diagonal; u is destroyed. Returns false, with L partly modified, if a down-date
/// would leave the product indefinite: callers work on a copy.
template <typename Mat, typename VecT>
bool choleskyRankOne(Mat& L, VecT u, double sign) noexcept {
  const int n = static_cast<int>(L.rows());
  for (int k = 0; k < n; ++k) {
    const double lkk = L(k, k);
    const double r2 = lkk * lkk + sign * u(k) * u(k);
    if (!(r2 > 0.0) || !std::isfinite(r2)) return false;
    const double r = std::sqrt(r2);
    const double c = r / lkk, s = u(k) / lkk;
    L(k, k) = r;
    for (int i = k + 1; i < n; ++i) {
      L(i, k) = (L(i, k) + sign * s * u(i)) / c;
      u(i) = c * u(i) - s * L(i, k);
    }
  }
  return true;
}

/// The lower-triangular R^T of A = Q R (A tall, K x n), with a positive diagonal, so that
/// R^T R = A^T A. False if a diagonal entry is zero (A^T A singular).
template <int K, int Nn>
bool lowerRootOfGram(const Eigen::Matrix<double, K, Nn>& A, Eigen::HouseholderQR<Eigen::Matrix<double, K, Nn>>& qr,
                     Eigen::Matrix<double, Nn, Nn>& L) noexcept {
  qr.compute(A);
  L = qr.matrixQR().template topRows<Nn>().template triangularView<Eigen::Upper>().transpose();
  for (int j = 0; j < Nn; ++j) {
    if (!(L(j, j) != 0.0) || !std::isfinite(L(j, j))) return false;
    if (L(j, j) < 0.0) L.col(j) = -L.col(j);  // flip a row of R: R^T R unchanged
  }
  return true;
}

}  // namespace detail

template <typename S, int N>
class SrUkf {
 public:
  static constexpr int kSigma = 2 * N + 1;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Cov = Eigen::Matrix<double, N, N>;

  bool configure(const UkfParams& p) { return w_.configure(p); }

  /// False (nothing changed) if P is not positive definite.
  bool reset(const S& x, const Cov& P) {
    const Eigen::LLT<Cov> llt(0.5 * (P + P.transpose()));
    if (llt.info() != Eigen::Success) return false;
    x_ = x;
    S_ = llt.matrixL();
    return true;
  }

  const S& state() const { return x_; }
  /// P = S S^T, formed on demand.
  Cov covariance() const { return S_ * S_.transpose(); }
  /// The lower-triangular root S (positive diagonal).
  const Cov& sqrtCovariance() const { return S_; }

  /// As Ukf::predict. Q may be positive semi-definite.
  template <typename F>
  UkfStatus predict(F&& f, const Cov& Q) noexcept {
    if (!Q.allFinite()) return UkfStatus::kNonFinite;
    Cov sqrt_q;
    if (!detail::lowerRootOfPsd<N>(Q, sqrt_q)) return UkfStatus::kNotPositiveDefinite;
    draw();
    detail::mapInto(f, sigma_, propagated_);
    const S mean = detail::manifoldMean(propagated_, w_.wm, dx_);
    // Rows: sqrt(wc_i) dx_i^T for the points with a non-negative weight, then sqrt(Q)^T.
    const bool central_in_qr = w_.wc[0] >= 0.0;
    a_.setZero();
    for (int i = central_in_qr ? 0 : 1; i < kSigma; ++i) a_.row(i) = std::sqrt(w_.wc[i]) * dx_[i].transpose();
    a_.template bottomRows<N>() = sqrt_q.transpose();
    Cov root;
    if (!detail::lowerRootOfGram<3 * N + 1, N>(a_, qr_, root)) return UkfStatus::kNotPositiveDefinite;
    if (!central_in_qr && !detail::choleskyRankOne(root, Vec(std::sqrt(-w_.wc[0]) * dx_[0]), -1.0))
      return UkfStatus::kNotPositiveDefinite;
    if (!root.allFinite() || !dx_[0].allFinite()) return UkfStatus::kNonFinite;
    x_ = mean;
    S_ = root;
    return UkfStatus::kOk;
  }

  /// As Ukf::update.
  template <int M, typename H, typename D>
  UkfStatus update(H&& h, D&& diff, const Eigen::Matrix<double, M, 1>& z, const Eigen::Matrix<double, M, M>& R,
                   double gate, double* nis = nullptr) noexcept {
    using ZVec = Eigen::Matrix<double, M, 1>;
    using ZCov = Eigen::Matrix<double, M, M>;
    if (!z.allFinite() || !R.allFinite()) return UkfStatus::kNonFinite;
    ZCov sqrt_r;
    if (!detail::lowerRootOfPsd<M>(R, sqrt_r)) return UkfStatus::kNotPositiveDefinite;
    draw();
    std::array<ZVec, kSigma> Z;
    for (int i = 0; i < kSigma; ++i) Z[i] = h(sigma_[i]);
    const ZVec zbar = detail::measurementMean(Z, w_.wm, diff);
    const bool central_in_qr = w_.wc[0] >= 0.0;
    Eigen::Matrix<double, kSigma + M, M> b = Eigen::Matrix<double, kSigma + M, M>::Zero();
    Eigen::Matrix<double, N, M> Pxz = Eigen::Matrix<double, N, M>::Zero();
    ZVec dz0 = ZVec::Zero();
    for (int i = 0; i < kSigma; ++i) {
      const ZVec dz = diff(Z[i], zbar);
      if (i == 0) dz0 = dz;
      if (i > 0 || central_in_qr) b.row(i) = std::sqrt(w_.wc[i]) * dz.transpose();
      Pxz.noalias() += w_.wc[i] * dx_[i] * dz.transpose();
    }
    b.template bottomRows<M>() = sqrt_r.transpose();
    const ZVec nu = diff(z, zbar);
    if (!nu.allFinite() || !b.allFinite()) return UkfStatus::kNonFinite;
    Eigen::HouseholderQR<Eigen::Matrix<double, kSigma + M, M>> qr;
    ZCov Sz;
    if (!detail::lowerRootOfGram<kSigma + M, M>(b, qr, Sz)) return UkfStatus::kNotPositiveDefinite;
    if (!central_in_qr && !detail::choleskyRankOne(Sz, ZVec(std::sqrt(-w_.wc[0]) * dz0), -1.0))
      return UkfStatus::kNotPositiveDefinite;
    // Whitened as in Ukf; P+ = S S^T - W^T W by M down-dates.
    Eigen::Matrix<double, N, M> Wt;
    Vec dx;
    if (UkfStatus s = detail::whitenedGain<N, M>(Sz, Pxz, nu, gate, nis, Wt, dx); s != UkfStatus::kOk) return s;
    Cov root = S_;
    for (int k = 0; k < M; ++k)
      if (!detail::choleskyRankOne(root, Vec(Wt.col(k)), -1.0)) return UkfStatus::kNotPositiveDefinite;
    if (!dx.allFinite() || !root.allFinite()) return UkfStatus::kNonFinite;
    x_ = S::plus(x_, dx);
    S_ = root;
    return UkfStatus::kOk;
  }

 private:
  void draw() noexcept {
    const Cov G = w_.gamma * S_;
    detail::drawFromRoot<S, N>(x_, G, sigma_, dx_);
  }

  S x_{};
  Cov S_ = Cov::Identity();
  detail::SigmaWeights<N> w_;
  std::array<S, kSigma> sigma_{};
  std::array<S, kSigma> propagated_{};
  std::array<Vec, kSigma> dx_{};
  Eigen::Matrix<double, 3 * N + 1, N> a_;  // 2N + 1 weighted deviations, then sqrt(Q)^T
  Eigen::HouseholderQR<Eigen::Matrix<double, 3 * N + 1, N>> qr_;
};

}  // namespace mobidock::estimation
