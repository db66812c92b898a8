#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Solves the MPC problem instances of mobidock's closed-loop benchmark sequence again with
scipy's SLSQP (the solver of the docking paper) and compares: medians of the solve times,
their ratio, and the relative difference of the optimal costs.

  bench/mpc_scipy_reference.py [--instances-bin PATH] [--n 300] [--algorithm NAME]

It runs mobidock_mpc_instances (built with the ROS-free tree, default build-core/bench/) to
get the instances and our timings in the same run. scipy solves the problem as the paper
states it: one problem in all 3H inputs, with the same analytic gradient, the same bounds,
and the same warm start (its own previous solution shifted by one step). Exit code 1 if the
speed-up is below 10x or a cost differs by more than 1e-4 (relative)."""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.optimize import minimize


def matrices(H, dt):
    k = np.arange(1, H + 1)[:, None]
    j = np.arange(H)[None, :]
    phi = np.where(j < k, ((k - j - 1) + 0.5) * dt * dt, 0.0)  # p_k = ... + phi u
    lo = np.where(j < k, dt, 0.0)                               # v_k = v0 + lo u
    return phi, lo


def make_cost(inst, prm, phi, lo):
    H, dt = prm["horizon"], prm["dt"]
    t = dt * np.arange(1, H + 1)[:, None]
    p0, v0, r0, rv0, ra0 = (np.array(inst[k])[None, :] for k in ("p0", "v0", "r0", "rv0", "ra0"))
    free_p = p0 + t * v0 - (r0 + rv0 * t + 0.5 * ra0 * t * t)   # position error without input
    free_v = v0 - (rv0 + ra0 * t)
    wd, wv, wu = prm["w_dist"], prm["w_vrel"], prm["w_input"]

    def f(x):
        u = x.reshape(H, 3)
        e = free_p + phi @ u
        ev = free_v + lo @ u
        J = wd * np.sum(e * e) + wv * np.sum(ev * ev) + wu * np.sum(u * u)
        g = 2.0 * wd * (phi.T @ e) + 2.0 * wv * (lo.T @ ev) + 2.0 * wu * u
        return J, g.reshape(-1)

    return f


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--instances-bin", default=os.path.join(here, "..", "build-core", "bench", "mobidock_mpc_instances"))
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--algorithm", default=None, help="our NLopt algorithm (default: the library default)")
    args = ap.parse_args()
    if not os.path.exists(args.instances_bin):
        sys.exit(f"mpc_scipy_reference: {args.instances_bin} not found; build the ROS-free tree first "
                 "(cmake -S . -B build-core -DMOBIDOCK_WITH_ROS=OFF && cmake --build build-core)")
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "instances.json")
        cmd = [args.instances_bin, path, str(args.n)] + ([args.algorithm] if args.algorithm else [])
        subprocess.run(cmd, check=True)
        with open(path) as fh:
            prm = json.load(fh)
    H = prm["horizon"]
    phi, lo = matrices(H, prm["dt"])
    bounds = [(-prm["max_acc"], prm["max_acc"])] * (3 * H)
    x = np.zeros(3 * H)
    times, rel = [], []
    active = ours_lower = 0
    for inst in prm["instances"]:
        f = make_cost(inst, prm, phi, lo)
        t0 = time.perf_counter()
        res = minimize(f, x, jac=True, method="SLSQP", bounds=bounds, options={"ftol": 1e-10, "maxiter": 200})
        times.append(time.perf_counter() - t0)
        ours = inst["cost"]
        rel.append(abs(res.fun - ours) / max(abs(res.fun), 1e-12))
        ours_lower += int(ours <= res.fun)
        active += int(np.any(np.abs(res.x) > prm["max_acc"] * (1 - 1e-6)))
        if max(abs(v) for v in inst["plan"]) > prm["max_acc"] * (1 + 1e-9):
            sys.exit("mpc_scipy_reference: our plan violates the bounds")
        x = np.concatenate([res.x[3:], res.x[-3:]])  # same warm-start policy as ours
    ours_t = [i["solve_s"] for i in prm["instances"]]
    med_ours, med_scipy = statistics.median(ours_t), statistics.median(times)
    ratio = med_scipy / med_ours
    worst = max(rel)
    print(f"instances: {len(times)} (horizon {H}, dt {prm['dt']} s, warm-started closed-loop sequence)")
    print(f"mobidock ({prm['algorithm']}): median {1e6 * med_ours:.1f} us")
    print(f"scipy SLSQP {__import__('scipy').__version__} (joint 3H problem): median {1e6 * med_scipy:.1f} us")
    print(f"instances with an active bound: {active}; ours lower or equal in {ours_lower}")
    print(f"speed-up: {ratio:.1f}x")
    print(f"optimal cost, relative difference: median {statistics.median(rel):.2e}, max {worst:.2e}")
    ok = ratio >= 10.0 and worst <= 1e-4
    print("PASS" if ok else "FAIL", "(needs >= 10x and cost agreement within 1e-4)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
