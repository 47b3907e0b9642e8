#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Figures of the reference app from its CSV logs (matplotlib): the normal-positioning error of
expt. A1 over time (like the paper's Fig. 4(a)) and the force profile of the forearm scan (like
Fig. 5(c)). Usage: plot_figures.py RESULTS_DIR"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main():
    if len(sys.argv) != 2:
        sys.stderr.write("usage: plot_figures.py RESULTS_DIR\n")
        return 1
    d = sys.argv[1]
    a1 = read(os.path.join(d, "a1_normal_error.csv"))
    t = [float(r["t_s"]) for r in a1]
    e = [float(r["error_deg"]) for r in a1]
    fig, ax = plt.subplots(figsize=(9, 3.2))
    ax.plot(t, e, lw=1.0, color="tab:blue")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("normal positioning error [deg]")
    ax.set_title("A1: flat-plane tracking (16 planes), simulated A-SEE 2.0")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "fig_a1_normal_error.png"), dpi=130)

    fp = read(os.path.join(d, "force_profile.csv"))
    t = [float(r["t_s"]) for r in fp]
    ft = [float(r["force_true_n"]) for r in fp]
    fm = [float(r["force_measured_n"]) for r in fp]
    fig, ax = plt.subplots(figsize=(9, 3.2))
    ax.plot(t, fm, lw=0.6, color="0.6", label="measured (0.15 N noise)")
    ax.plot(t, ft, lw=1.2, color="tab:red", label="true contact force")
    ax.axhline(3.5, color="k", ls="--", lw=0.8, label="reference 3.5 N")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force along probe z [N]")
    ax.set_title("Force profile: landing, teleoperated forearm scan, return home")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "fig_force_profile.png"), dpi=130)
    print("figures: %s, %s" % (os.path.join(d, "fig_a1_normal_error.png"), os.path.join(d, "fig_force_profile.png")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
