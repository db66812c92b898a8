#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Plots a mobidock trial: distance.png (log distance between the docking interfaces over
time, the dominant guidance law shaded, as the paper's Figs. 7-10) and tracks.png (top and
side views of both tracks). Usage: plot_trial.py RESULT_DIR"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LAWS = {0: ("ZEM", "#f4d58d"), 1: ("PID", "#a8d5ba"), 2: ("MPC", "#a9c5e8")}


def main(out_dir):
    with open(os.path.join(out_dir, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"plot_trial: {out_dir}/timeseries.csv has no rows")
    col = {k: [float(r[k]) for r in rows] for k in rows[0]}
    with open(os.path.join(out_dir, "summary.json")) as f:
        summary = json.load(f)
    t = col["t_s"]

    fig, ax = plt.subplots(figsize=(9, 4.5))
    start = 0
    for i in range(1, len(t) + 1):
        if i == len(t) or col["law"][i] != col["law"][start]:
            name, color = LAWS.get(int(col["law"][start]), ("?", "#dddddd"))
            ax.axvspan(t[start], t[min(i, len(t) - 1)], color=color, alpha=0.6, lw=0)
            start = i
    ax.semilogy(t, [max(d, 1e-4) for d in col["distance_m"]], "k-", lw=1.2, label="interface distance")
    ax.semilogy(t, [max(d, 1e-4) for d in col["metric_m"]], color="#555555", lw=0.8, ls="--", label="docking metric D")
    ax.axhline(0.05, color="r", lw=0.8, ls=":", label="5 cm")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c, alpha=0.6) for _, c in LAWS.values()]
    leg1 = ax.legend(handles, [n for n, _ in LAWS.values()], loc="upper right", title="dominant law")
    ax.add_artist(leg1)
    ax.legend(loc="lower left")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("distance [m]")
    ax.set_title(f"{summary['scenario']} ({summary['guidance']}, seed {summary['seed']}, odometry {summary['odometry']}): "
                 f"{summary['outcome']}")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "distance.png"), dpi=110)
    plt.close(fig)

    fig, (top, side) = plt.subplots(1, 2, figsize=(11, 4.5))
    top.plot(col["tauv_x"], col["tauv_y"], "b-", label="TAUV")
    top.plot(col["ds_x"], col["ds_y"], "r-", label="DS")
    top.plot(col["ds_x"][0], col["ds_y"][0], "ro")
    top.plot(col["tauv_x"][0], col["tauv_y"][0], "bo")
    top.set_xlabel("east [m]")
    top.set_ylabel("north [m]")
    top.set_title("top view")
    top.axis("equal")
    top.legend()
    top.grid(alpha=0.3)
    side.plot(col["tauv_x"], col["tauv_z"], "b-", label="TAUV")
    side.plot(col["ds_x"], col["ds_z"], "r-", label="DS")
    side.set_xlabel("east [m]")
    side.set_ylabel("up [m]")
    side.set_title("side view")
    side.grid(alpha=0.3)
    side.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "tracks.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
