#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Figures of the reference app from its CSV logs (matplotlib): the normal-positioning error of
expt. A1 over time (like the paper's Fig. 4(a)), the force profile of the forearm scan (like
Fig. 5(c)) and both estimators' normal error against the indentation depth (beyond the paper).
Usage: plot_figures.py RESULTS_DIR"""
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
    plot_indentation(read(os.path.join(d, "normal_vs_indentation.csv")), os.path.join(d, "fig_normal_vs_indentation.png"))
    print("figures: %s" % ", ".join(os.path.join(d, f) for f in
                                      ("fig_a1_normal_error.png", "fig_force_profile.png", "fig_normal_vs_indentation.png")))
    return 0


def plot_indentation(rows, path):
    """Mean error against the depth per estimator and anatomy, the max as a lighter line; log y
    (the paper's estimator is 10-30x the tip's)."""
    fig, ax = plt.subplots(figsize=(9, 3.6))
    colours = {"tip": "tab:blue", "paper": "tab:orange"}
    styles = {"forearm": "-", "torso": "--"}
    for est in ("tip", "paper"):
        for anatomy in ("forearm", "torso"):
            pts = sorted((float(r["depth_mm"]), float(r["mean_deg"]), float(r["max_deg"])) for r in rows
                         if r["estimator"] == est and r["anatomy"] == anatomy and int(r["n"]) > 0)
            if not pts:
                continue
            x, mean, top = zip(*pts)
            c, ls = colours[est], styles[anatomy]
            ax.plot(x, mean, ls, color=c, lw=1.6, marker="o", ms=3, label="%s estimator, %s" % (est, anatomy))
            ax.plot(x, top, ls, color=c, lw=0.8, alpha=0.4)
    ax.plot([], [], color="0.5", lw=0.8, alpha=0.5, label="lighter: the max")
    ax.set_yscale("log")
    ax.set_xlabel("indentation depth at the tip [mm]")
    ax.set_ylabel("normal error [deg]")
    radius = float(rows[0]["radius_mm"]) if rows else float("nan")
    ax.set_title("Normal error against the indentation depth (the dimple fading over %.0f mm)" % radius)
    ax.grid(alpha=0.3, which="both")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


if __name__ == "__main__":
    sys.exit(main())
