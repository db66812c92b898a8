#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Compares mobidock's UKF with filterpy's UnscentedKalmanFilter on the identical model and
data, in the same run: the 12-D TAUV state (position, attitude, velocity, angular velocity),
the constant-turn process model with integrated white-noise process noise, one predict and
one 3-D position update per 0.1 s sample, Van der Merwe sigma points (alpha 1, beta 2,
kappa 0). filterpy carries the attitude as a rotation vector with a residual that wraps it
through quaternions; mobidock as a quaternion error state. Prints both medians of a
predict+update, their ratio and the largest difference between the position estimates.

  bench/ukf_filterpy_reference.py [--bin PATH] [--n 2000]
  bench/ukf_filterpy_reference.py --export test/data/ukf_filterpy_reference.txt [--n 150]

--export runs filterpy alone (no mobidock binary, no timing) on the first --n samples, from an
initial estimate that is off the truth, and writes the inputs and filterpy's estimate and
covariance diagonal after every update as a plain-text table: the reference data of the test
UkfFilterpyReference (test/core/ukf_filterpy_test.cpp), which does not need filterpy.

filterpy is installed from PyPI into a virtualenv under build/venv-filterpy (with Debian's
numpy and scipy visible) the first time. Exit code 1 below 100x or if the estimates differ by
more than 1 mm."""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
VENV = os.path.join(HERE, "..", "build", "venv-filterpy")


def ensure_filterpy():
    try:
        import filterpy  # noqa: F401
        return
    except ImportError:
        pass
    py = os.path.join(VENV, "bin", "python3")
    if os.environ.get("MOBIDOCK_IN_VENV"):
        sys.exit("ukf_filterpy_reference: filterpy is still missing inside the virtualenv")
    if not os.path.exists(py):
        subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", VENV], check=True)
    subprocess.run([py, "-m", "pip", "install", "--quiet", "filterpy==1.4.5"], check=True)
    os.environ["MOBIDOCK_IN_VENV"] = "1"
    os.execv(py, [py] + sys.argv)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(HERE, "..", "build-core", "bench", "mobidock_ukf_reference"))
    ap.add_argument("--n", type=int, default=None)
    ap.add_argument("--export", default=None, help="write a reference data file for the test instead")
    args = ap.parse_args()
    if args.n is None:
        args.n = 150 if args.export else 2000
    if not args.export and not os.path.exists(args.bin):
        sys.exit(f"ukf_filterpy_reference: {args.bin} not found; build the ROS-free tree first")
    ensure_filterpy()
    import numpy as np
    from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter
    from scipy.spatial.transform import Rotation

    dt, sa, sw, r = 0.1, 0.02, 0.005, 0.1

    def expq(v):  # rotation vector -> Rotation
        return Rotation.from_rotvec(v)

    def fx(x, dt):
        p, th, v, w = x[0:3], x[3:6], x[6:9], x[9:12]
        half = expq(0.5 * dt * w)
        full = half * half
        out = np.empty(12)
        out[0:3] = p + dt * half.apply(v)
        out[3:6] = (full * expq(th)).as_rotvec()
        out[6:9] = full.apply(v)
        out[9:12] = w
        return out

    def residual_x(a, b):
        d = a - b
        d[3:6] = (expq(a[3:6]) * expq(b[3:6]).inv()).as_rotvec()
        return d

    def hx(x):
        return x[0:3]

    def Q_of(dt):
        Q = np.zeros((12, 12))
        for i in range(3):
            for (pi, vi, s2) in ((i, 6 + i, sa * sa), (3 + i, 9 + i, sw * sw)):
                Q[pi, pi] = s2 * dt ** 3 / 3
                Q[pi, vi] = Q[vi, pi] = s2 * dt ** 2 / 2
                Q[vi, vi] = s2 * dt
        return Q

    # Data: a turning TAUV, positions measured with 0.1 m noise.
    rng = np.random.default_rng(42)
    x = np.zeros(12)
    x[6] = 0.5
    x[11] = 0.02
    zs = []
    for _ in range(args.n):
        x = fx(x, dt)
        zs.append((x[0:3] + r * rng.standard_normal(3)).tolist())
    x0 = np.zeros(12)
    x0[6] = 0.5
    p0 = [1, 1, 1, 0.01, 0.01, 0.04, 0.01, 0.01, 0.01, 1e-4, 1e-4, 1e-4]
    if args.export:
        return export(args, dt, sa, sw, r, zs, p0, fx, hx, residual_x, Q_of)

    with tempfile.TemporaryDirectory() as d:
        inp, out = os.path.join(d, "in.json"), os.path.join(d, "out.json")
        with open(inp, "w") as fh:
            json.dump({"dt": dt, "accel_noise": sa, "angular_accel_noise": sw, "position_sigma": r, "alpha": 1.0,
                       "beta": 2.0, "kappa": 0.0, "x0": x0.tolist(), "P0_diag": p0, "z": zs}, fh)
        subprocess.run([args.bin, inp, out], check=True)
        with open(out) as fh:
            ours = json.load(fh)

    pts = MerweScaledSigmaPoints(12, alpha=1.0, beta=2.0, kappa=0.0, subtract=residual_x)
    ukf = UnscentedKalmanFilter(dim_x=12, dim_z=3, dt=dt, fx=fx, hx=hx, points=pts, residual_x=residual_x)
    ukf.x = x0.copy()
    ukf.P = np.diag(p0)
    ukf.Q = Q_of(dt)
    ukf.R = r * r * np.eye(3)
    times, est = [], []
    for z in zs:
        t0 = time.perf_counter()
        ukf.predict()
        ukf.update(np.array(z))
        times.append(time.perf_counter() - t0)
        est.append(ukf.x[0:3].copy())
    med_ours, med_fp = statistics.median(ours["times_s"]), statistics.median(times)
    diff = max(float(np.linalg.norm(np.array(a) - b)) for a, b in zip(ours["p"], est))
    ratio = med_fp / med_ours
    import filterpy
    print(f"samples: {len(zs)} (predict + 3-D position update, 12-D state, 25 sigma points)")
    print(f"mobidock UKF: median {1e6 * med_ours:.2f} us")
    print(f"filterpy {filterpy.__version__} UnscentedKalmanFilter: median {1e6 * med_fp:.1f} us")
    print(f"speed-up: {ratio:.0f}x")
    print(f"largest difference of the position estimates: {1e3 * diff:.3f} mm")
    ok = ratio >= 100.0 and diff <= 1e-3
    print("PASS" if ok else "FAIL", "(needs >= 100x and estimates within 1 mm)")
    return 0 if ok else 1


def export(args, dt, sa, sw, r, zs, p0, fx, hx, residual_x, Q_of):
    """filterpy alone on the first samples; writes inputs and estimates as a table."""
    import numpy as np
    import filterpy
    from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter
    # Start off the truth (position 1 m, yaw 0.1 rad, speed 0.1 m/s wrong), so the updates
    # and the attitude chart do real work.
    x0 = np.zeros(12)
    x0[0:3] = [0.8, -0.6, 0.3]
    x0[5] = 0.1
    x0[6] = 0.6
    pts = MerweScaledSigmaPoints(12, alpha=1.0, beta=2.0, kappa=0.0, subtract=residual_x)
    ukf = UnscentedKalmanFilter(dim_x=12, dim_z=3, dt=dt, fx=fx, hx=hx, points=pts, residual_x=residual_x)
    ukf.x = x0.copy()
    ukf.P = np.diag(p0)
    ukf.Q = Q_of(dt)
    ukf.R = r * r * np.eye(3)
    fmt = lambda v: " ".join("%.12g" % float(a) for a in v)  # noqa: E731
    with open(args.export, "w") as fh:
        fh.write("# Reference estimates of filterpy %s UnscentedKalmanFilter (MerweScaledSigmaPoints,\n" % filterpy.__version__)
        fh.write("# alpha 1, beta 2, kappa 0; attitude as a rotation vector with a wrapping residual) on the\n")
        fh.write("# 12-D constant-turn TAUV model, one predict and one 3-D position update per sample.\n")
        fh.write("# Made by: bench/ukf_filterpy_reference.py --export %s --n %d\n" % (args.export, args.n))
        fh.write("# State order: p(3) rotvec(3) v(3) w(3). Keys, then one row per sample:\n")
        fh.write("#   z(3) x_after_update(12) diag(P_after_update)(12)\n")
        fh.write("dt %r\naccel_noise %r\nangular_accel_noise %r\nposition_sigma %r\n" % (dt, sa, sw, r))
        fh.write("x0 %s\nP0_diag %s\nsamples %d\n" % (fmt(x0), fmt(p0), args.n))
        for z in zs[:args.n]:
            ukf.predict()
            ukf.update(np.array(z))
            fh.write("%s %s %s\n" % (fmt(z), fmt(ukf.x), fmt(np.diag(ukf.P))))
    print(f"wrote {args.n} samples to {args.export}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
