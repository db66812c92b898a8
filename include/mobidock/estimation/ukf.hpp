// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file A generic unscented Kalman filter on a manifold, with compile-time sizes.
///
/// The state type S lives on a manifold of dimension N and provides
///   static S plus(const S& x, const Eigen::Matrix<double, N, 1>& delta);   // x [+] delta
///   static Eigen::Matrix<double, N, 1> minus(const S& a, const S& b);     // a [-] b
/// (for a quaternion part: a chart such as exp/log or USQUE's Rodrigues parameters), so
/// orientation is handled as an error state, never as wrapping Euler angles. Scaled sigma
/// points (Van der Merwe: alpha, beta, kappa), Cholesky by llt() with a status on failure, no
/// matrix inverse (the update whitens the innovation and the cross-covariance with the
/// innovation covariance's Cholesky factor). Sigma points and scratch are members: predict and
/// update are noexcept and allocate nothing. A failed step leaves the state and covariance
/// unchanged.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>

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

namespace detail {

/// The scaled unscented transform's spread and weights for 2N + 1 points.
template <int N>
struct SigmaWeights {
  static constexpr int kSigma = 2 * N + 1;
  double gamma = std::sqrt(static_cast<double>(N));
  std::array<double, kSigma> wm{}, wc{};

  /// Returns false if the weights are unusable (N + lambda <= 0).
  bool configure(const UkfParams& p) {
    const double lambda = p.alpha * p.alpha * (N + p.kappa) - N;
    if (!(N + lambda > 0.0) || !std::isfinite(lambda)) return false;
    gamma = std::sqrt(N + lambda);
    wm[0] = lambda / (N + lambda);
    wc[0] = wm[0] + (1.0 - p.alpha * p.alpha + p.beta);
    for (int i = 1; i < kSigma; ++i) wm[i] = wc[i] = 0.5 / (N + lambda);
    return true;
  }
};

/// A square root L (L L^T = A) of a symmetric positive semi-definite matrix: its Cholesky
/// factor when it is definite (the usual case: one factorisation), else V sqrt(D) from the
/// eigen-decomposition; false if it has an eigenvalue below -1e-12 of the largest.
template <int Nn>
bool lowerRootOfPsd(const Eigen::Matrix<double, Nn, Nn>& A, Eigen::Matrix<double, Nn, Nn>& L) noexcept {
  using M = Eigen::Matrix<double, Nn, Nn>;
  const M As = 0.5 * (A + A.transpose());
  const Eigen::LLT<M> llt(As);
  if (llt.info() == Eigen::Success) {
    L = llt.matrixL();
    return true;
  }
  const Eigen::SelfAdjointEigenSolver<M> es(As);
  if (es.info() != Eigen::Success) return false;
  const double tol = 1e-12 * std::max(1.0, es.eigenvalues().cwiseAbs().maxCoeff());
  if (es.eigenvalues().minCoeff() < -tol) return false;
  // A = V D V^T = (V sqrt(D)) (V sqrt(D))^T.
  L = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  return true;
}

/// The update's gain, whitened by the innovation covariance's Cholesky factor L (only its
/// lower triangle is read): e = L^-1 nu, NIS = |e|^2 (into `nis` if given), gated; then
/// Wt = W^T = Pxz L^-T, so K nu = Wt e and K Pzz K^T = Wt Wt^T, symmetric as computed. Wt by
/// forward substitution on its contiguous columns (Eigen's matrix-right-hand-side triangular
/// solve takes its general, dynamic-size path here).
template <int N, int M>
UkfStatus whitenedGain(const Eigen::Matrix<double, M, M>& L, const Eigen::Matrix<double, N, M>& Pxz,
                       const Eigen::Matrix<double, M, 1>& nu, double gate, double* nis,
                       Eigen::Matrix<double, N, M>& Wt, Eigen::Matrix<double, N, 1>& dx) noexcept {
  const Eigen::Matrix<double, M, 1> e = L.template triangularView<Eigen::Lower>().solve(nu);
  const double d2 = e.squaredNorm();
  if (nis != nullptr) *nis = d2;
  if (!(d2 <= gate)) return std::isfinite(d2) ? UkfStatus::kRejectedByGate : UkfStatus::kNonFinite;
  Wt = Pxz;
  for (int r = 0; r < M; ++r) {
    for (int k = 0; k < r; ++k) Wt.col(r) -= L(r, k) * Wt.col(k);
    Wt.col(r) /= L(r, r);
  }
  dx = Wt * e;
  return UkfStatus::kOk;
}

/// True if S offers plusPair(x, d, a, b): a = x [+] d and b = x [+] (-d) in one call, cheaper
/// than two plus() calls (optional; the symmetric sigma points come in such pairs).
template <typename S, typename Vec, typename = void>
struct HasPlusPair : std::false_type {};
template <typename S, typename Vec>
struct HasPlusPair<S, Vec, std::void_t<decltype(S::plusPair(std::declval<const S&>(), std::declval<const Vec&>(),
                                                            std::declval<S&>(), std::declval<S&>()))>>
    : std::true_type {};

/// Sigma points x [+] (+-G e_j) from the columns of G = gamma * (a lower-triangular square
/// root of the covariance), with their offsets.
template <typename S, int N, typename Vec, typename Cov, std::size_t K>
void drawFromRoot(const S& x, const Cov& G, std::array<S, K>& sigma, std::array<Vec, K>& dx) noexcept {
  sigma[0] = x;
  dx[0].setZero();
  for (int j = 0; j < N; ++j) {
    dx[1 + j] = G.col(j);
    dx[1 + N + j] = -G.col(j);
  }
  // A second pass, so the offsets are read back after their stores have left the store
  // buffer (reading one right after writing it stalled on store-to-load forwarding).
  for (int j = 0; j < N; ++j) {
    if constexpr (HasPlusPair<S, Vec>::value) {
      S::plusPair(x, dx[1 + j], sigma[1 + j], sigma[1 + N + j]);
    } else {
      sigma[1 + j] = S::plus(x, dx[1 + j]);
      sigma[1 + N + j] = S::plus(x, dx[1 + N + j]);
    }
  }
}

/// to[i] = f(from[i]), each result built in place: f's return value is constructed straight
/// into to[i] (guaranteed elision), where an assignment would copy a temporary whose stores
/// are still in flight (a store-to-load forwarding stall per point, measured).
template <typename S, typename F, std::size_t K>
void mapInto(F& f, const std::array<S, K>& from, std::array<S, K>& to) noexcept {
  static_assert(std::is_trivially_destructible_v<S>, "the state type must be trivially destructible");
  for (std::size_t i = 0; i < K; ++i) ::new (static_cast<void*>(&to[i])) S(f(from[i]));
}

/// Mean on the manifold in one pass about the central point (as USQUE does): exact for the
/// vector parts of the state, second order in the spread for a rotation part. dx receives
/// each point's deviation from the mean (reusing that pass: d_i - mean_offset).
template <typename S, typename Vec, std::size_t K>
S manifoldMean(const std::array<S, K>& sigma, const std::array<double, K>& wm, std::array<Vec, K>& dx) noexcept {
  // Separate passes (see drawFromRoot): each chart difference is read well after its store.
  for (std::size_t i = 0; i < K; ++i) dx[i] = S::minus(sigma[i], sigma[0]);
  Vec d = Vec::Zero();
  for (std::size_t i = 0; i < K; ++i) d += wm[i] * dx[i];
  for (std::size_t i = 0; i < K; ++i) dx[i] -= d;
  return S::plus(sigma[0], d);
}

/// The predicted measurement's mean under diff (which wraps angles on the measurement space).
template <typename ZVec, typename D, std::size_t K>
ZVec measurementMean(const std::array<ZVec, K>& Z, const std::array<double, K>& wm, D& diff) noexcept {
  ZVec d = ZVec::Zero();
  for (std::size_t i = 0; i < K; ++i) d += wm[i] * diff(Z[i], Z[0]);
  return Z[0] + d;
}

}  // namespace detail

template <typename S, int N>
class Ukf {
 public:
  static constexpr int kSigma = 2 * N + 1;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Cov = Eigen::Matrix<double, N, N>;

  /// Returns false if the weights are unusable (N + lambda <= 0).
  bool configure(const UkfParams& p) { return w_.configure(p); }

  void reset(const S& x, const Cov& P) {
    x_ = x;
    P_ = 0.5 * (P + P.transpose());
  }

  const S& state() const { return x_; }
  const Cov& covariance() const { return P_; }

  /// x <- f(x) for every sigma point, P <- spread + Q. f: S(const S&). Real-time safe.
  /// Q must be positive semi-definite; it is not checked here (an N x N factorisation, about a
  /// tenth of a step's time, for a matrix that rarely changes): check it once where it is built, as
  /// TauvFilter does through its validated noise parameters. An indefinite Q that leaves P
  /// indefinite is reported by the next step's factorisation, with nothing applied.
  template <typename F>
  UkfStatus predict(F&& f, const Cov& Q) noexcept {
    if (!Q.allFinite()) return UkfStatus::kNonFinite;
    if (UkfStatus s = drawSigmaPoints(); s != UkfStatus::kOk) return s;
    detail::mapInto(f, sigma_, propagated_);
    const S mean = detail::manifoldMean(propagated_, w_.wm, dx_);
    Cov P = Cov::Zero();
    for (int i = 0; i < kSigma; ++i) addLowerOuter<0>(P, dx_[i], w_.wc[i] * dx_[i]);
    // The spread's lower triangle, mirrored, plus the symmetric part of Q.
    for (int j = 0; j < N; ++j)
      for (int i = j; i < N; ++i) P(j, i) = P(i, j) = P(i, j) + 0.5 * (Q(i, j) + Q(j, i));
    if (!P.allFinite() || !dx_[0].allFinite()) return UkfStatus::kNonFinite;
    x_ = mean;
    P_ = P;
    return UkfStatus::kOk;
  }

  /// Fuses measurement z with noise R. h: Eigen::Matrix<double,M,1>(const S&) predicts it;
  /// diff(a, b) is the residual a - b on the measurement space (wrap angles there).
  /// Rejected (state unchanged) if the normalized innovation squared exceeds `gate`
  /// (pass infinity to disable). `nis` (optional) receives it. An R that is not positive
  /// semi-definite is refused (kNotPositiveDefinite), even if the innovation covariance
  /// would survive it. Real-time safe.
  template <int M, typename H, typename D>
  UkfStatus update(H&& h, D&& diff, const Eigen::Matrix<double, M, 1>& z, const Eigen::Matrix<double, M, M>& R,
                   double gate, double* nis = nullptr) noexcept {
    using ZVec = Eigen::Matrix<double, M, 1>;
    using ZCov = Eigen::Matrix<double, M, M>;
    if (!z.allFinite() || !R.allFinite()) return UkfStatus::kNonFinite;
    if (ZCov root_r; !detail::lowerRootOfPsd<M>(R, root_r)) return UkfStatus::kNotPositiveDefinite;
    if (UkfStatus s = drawSigmaPoints(); s != UkfStatus::kOk) return s;
    std::array<ZVec, kSigma> Z;
    for (int i = 0; i < kSigma; ++i) Z[i] = h(sigma_[i]);
    const ZVec zbar = detail::measurementMean(Z, w_.wm, diff);
    ZCov Szz = R;
    Eigen::Matrix<double, N, M> Pxz = Eigen::Matrix<double, N, M>::Zero();
    for (int i = 0; i < kSigma; ++i) {
      const ZVec dz = diff(Z[i], zbar);
      Szz.noalias() += w_.wc[i] * dz * dz.transpose();
      Pxz.noalias() += w_.wc[i] * dx_[i] * dz.transpose();
    }
    const ZVec nu = diff(z, zbar);
    if (!nu.allFinite() || !Szz.allFinite()) return UkfStatus::kNonFinite;
    const Eigen::LLT<ZCov> llt(Szz);
    if (llt.info() != Eigen::Success) return UkfStatus::kNotPositiveDefinite;
    Eigen::Matrix<double, N, M> Wt;
    Vec dx;
    if (UkfStatus s = detail::whitenedGain<N, M>(llt.matrixLLT(), Pxz, nu, gate, nis, Wt, dx); s != UkfStatus::kOk)
      return s;
    Cov P = P_;
    P.noalias() -= Wt.lazyProduct(Wt.transpose());
    if (!dx.allFinite() || !P.allFinite()) return UkfStatus::kNonFinite;
    // Cheap necessary condition here; the next sigma-point draw factorises P and reports a
    // covariance that lost definiteness without applying anything.
    if (!(P.diagonal().minCoeff() > 0.0)) return UkfStatus::kNotPositiveDefinite;
    x_ = S::plus(x_, dx);
    P_ = P;
    return UkfStatus::kOk;
  }

 private:
  // P += u a^T on the lower triangle only, in column blocks of up to four (fixed sizes, so
  // the products vectorise; a third fewer flops than the full outer product).
  template <int C>
  static void addLowerOuter(Cov& P, const Vec& u, const Vec& a) noexcept {
    if constexpr (C < N) {
      constexpr int kB = (N - C) >= 4 ? 4 : N - C;
      P.template block<N - C, kB>(C, C).noalias() += u.template tail<N - C>() * a.template segment<kB>(C).transpose();
      addLowerOuter<C + kB>(P, u, a);
    }
  }

  // Sigma points about (x_, P_); dx_[i] = their offsets (for the cross-covariance).
  UkfStatus drawSigmaPoints() noexcept {
    llt_.compute(P_);
    if (llt_.info() != Eigen::Success) return UkfStatus::kNotPositiveDefinite;
    // gamma * L with its upper triangle zeroed (llt_ keeps P's upper triangle there).
    G_.template triangularView<Eigen::Lower>() = w_.gamma * llt_.matrixLLT();
    G_.template triangularView<Eigen::StrictlyUpper>().setZero();
    detail::drawFromRoot<S, N>(x_, G_, sigma_, dx_);
    return UkfStatus::kOk;
  }

  S x_{};
  Cov P_ = Cov::Identity();
  detail::SigmaWeights<N> w_;
  std::array<S, kSigma> sigma_{};
  std::array<S, kSigma> propagated_{};
  std::array<Vec, kSigma> dx_{};
  Eigen::LLT<Cov> llt_;
  Cov G_ = Cov::Zero();
};

}  // namespace mobidock::estimation
