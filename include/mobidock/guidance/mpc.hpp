// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file Model-predictive close-range law (paper Sec. IV-D3, Eq. (3)), solved with NLopt.
///
/// Prediction ("extrapolating their current dynamics"): the DS centre of gravity is a double
/// integrator driven by the decision variables u_0..u_{H-1} (accelerations, held for dt);
/// the reference point moves with its current velocity and acceleration,
/// r(t) = r0 + v_r t + 1/2 a_r t^2 (which includes the centripetal part of a turning TAUV).
///
/// Cost, Eq. (3) made smooth (squared errors, which the paper's "weighted average" of
/// errors becomes for a gradient solver), plus a small input penalty:
///
///   J(u) = sum_{k=1..H} [ w_dist |p_k - r_k|^2 + w_vrel |v_k - v_r,k|^2 ] + w_input sum_k |u_k|^2
///
/// subject to |u_k,axis| <= max_acc. The gradient is analytic and costs O(H) (backward sums),
/// checked against finite differences in the tests. Warm start: the previous solution
/// shifted by one step. The first command u_0 is applied.
///
/// Separability: with the same weights on every axis and per-axis bounds, J is the sum of
/// three independent per-axis costs, so `split_axes` (default) solves three H-variable
/// problems instead of one 3H-variable problem. The optimum is identical (tested); SLSQP's
/// per-iteration work is O(n^3), so this is much faster (measured: docs/guidance.md).
///
/// Budget and failure: NLopt stops at max_evaluations at the latest (no clock is read). If it
/// returns a failure code or a non-finite iterate, the step falls back to the warm start
/// (the last good plan, shifted), clipped to the bounds, and reports kSolverFailed.
///
/// Real-time: configure() allocates (NLopt handle, buffers). compute() allocates nothing in
/// this code; NLopt's C library itself mallocs its SLSQP work arrays inside nlopt_optimize,
/// which a C++ allocation counter does not see. See docs/guidance.md.

#include "mobidock/guidance/attitude.hpp"
#include "mobidock/guidance/types.hpp"
#include "mobidock/status.hpp"

#include <array>
#include <memory>

namespace mobidock::guidance {

enum class MpcAlgorithm { kSlsqp, kLbfgs, kCcsaq, kMma };
const char* toString(MpcAlgorithm a);

struct MpcParams {
  static constexpr int kMaxHorizon = 50;
  int horizon = 20;              ///< H, steps
  double dt = 0.1;               ///< [s] prediction step
  double w_dist = 1.0;           ///< f_dist [1/m^2]
  double w_vrel = 1.0;           ///< f_vrel [s^2/m^2]
  double w_input = 0.1;          ///< [s^4/m^2]
  double max_acc = 0.3;          ///< [m/s^2] per-axis bound
  int max_evaluations = 200;     ///< NLopt objective evaluations per solve
  double ftol_rel = 1e-10;       ///< NLopt relative cost tolerance
  /// L-BFGS by default: on the benchmark sequence it reaches SLSQP's optimum (relative 1e-7,
  /// bounds active in 36 of 300 instances) 25x faster; SLSQP (the paper's) stays selectable.
  MpcAlgorithm algorithm = MpcAlgorithm::kLbfgs;
  bool split_axes = true;        ///< solve the three separable axis problems independently

  Status validate() const;
};

/// One instance of the MPC problem: DS and reference-point states at t = 0.
struct MpcProblem {
  Vec3 p0 = Vec3::Zero(), v0 = Vec3::Zero();                         ///< DS CG
  Vec3 r0 = Vec3::Zero(), rv0 = Vec3::Zero(), ra0 = Vec3::Zero();    ///< reference point
};

/// Cost of `u` (3*H values, u[3k + axis]) for `problem`; fills `grad` (3*H) if not null.
/// Real-time safe.
double mpcCost(const MpcParams& params, const MpcProblem& problem, const double* u, double* grad) noexcept;

/// The part of the cost that depends on one axis: u[k * stride] is that axis's input at
/// step k, grad (if not null) gets the same stride. mpcCost is the sum over the three axes.
double mpcAxisCost(const MpcParams& params, const MpcProblem& problem, int axis, const double* u, int stride,
                   double* grad) noexcept;

class MpcLaw {
 public:
  MpcLaw();
  ~MpcLaw();
  MpcLaw(const MpcLaw&) = delete;
  MpcLaw& operator=(const MpcLaw&) = delete;

  Status configure(const MpcParams& p, const AttitudeParams& a);
  /// Forgets the warm start.
  void reset() noexcept;

  /// Solves from `problem`, warm-started from the shifted previous plan; returns u_0.
  /// Real-time safe in this code (see file comment for NLopt's own allocation).
  Vec3 solve(const MpcProblem& problem) noexcept;

  /// @note Eq. (3) of the docking paper. Linear part from solve(), angular from the
  /// shared attitude term.
  Command6 compute(const KinematicState& ds, const Reference& ref, double dt_s) noexcept;

  StepStatus lastStatus() const { return last_status_; }
  double lastCost() const { return last_cost_; }
  int lastEvaluations() const { return last_evaluations_; }
  const double* plan() const { return plan_.data(); }
  const MpcParams& params() const { return p_; }

 private:
  struct Callback;
  MpcParams p_;
  AttitudeParams att_;
  std::array<void*, 3> opt_{};  // nlopt_opt handles (one, or one per axis), opaque to keep nlopt.h out
  std::array<std::unique_ptr<Callback>, 3> cb_;
  std::array<double, MpcParams::kMaxHorizon> axis_x_{};
  std::array<double, 3 * MpcParams::kMaxHorizon> plan_{};
  std::array<double, 3 * MpcParams::kMaxHorizon> x_{};
  bool have_plan_ = false;
  StepStatus last_status_ = StepStatus::kNotConfigured;
  double last_cost_ = 0.0;
  int last_evaluations_ = 0;
};

}  // namespace mobidock::guidance
