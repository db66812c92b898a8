// SPDX-License-Identifier: Apache-2.0
#pragma once

// The closed-loop MPC problem sequence shared by BM_MpcSolve and mobidock_mpc_instances:
// a point-mass DS starts 2 m above and 1 m beside a reference point moving at 0.5 m/s with
// a gentle turn, and the MPC's first command drives it for 0.1 s per step.

#include "mobidock/guidance/mpc.hpp"

#include <cmath>
#include <vector>

namespace mobidock::bench {

struct SequenceStep {
  guidance::MpcProblem problem;
};

/// Runs `law` in closed loop for n steps, calling f(problem, u0) after each solve.
template <typename F>
void runMpcSequence(guidance::MpcLaw& law, int n, F&& f) {
  using geo::Vec3;
  Vec3 p(-1.0, 1.0, -18.0), v(0.3, 0.0, 0.0);
  const double dt = 0.1, yaw_rate = 0.02, speed = 0.5;
  double yaw = 0.0;
  Vec3 r(0.0, 0.0, -20.0);
  law.reset();
  for (int k = 0; k < n; ++k) {
    guidance::MpcProblem pb;
    pb.p0 = p;
    pb.v0 = v;
    pb.r0 = r;
    pb.rv0 = speed * Vec3(std::cos(yaw), std::sin(yaw), 0.0);
    pb.ra0 = speed * yaw_rate * Vec3(-std::sin(yaw), std::cos(yaw), 0.0);
    const Vec3 u = law.solve(pb);
    f(pb, u);
    p += v * dt + 0.5 * u * dt * dt;
    v += u * dt;
    r += pb.rv0 * dt + 0.5 * pb.ra0 * dt * dt;
    yaw += yaw_rate * dt;
  }
}

}  // namespace mobidock::bench
