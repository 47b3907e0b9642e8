#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""docs/perception.md's skin-family table and its two figures, from the CSV that
SkinFamily.TipNormalHoldsOnEveryProfileAndAxis writes (ASEE_FAMILY_CSV): one row per target,
profile and axis; the error against the dimple's depth per profile; the error against the stated
uncertainty. Usage: skin_family_doc.py CSV PERCEPTION_MD FIGURE_DIR"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

GOALS = {"plane": (0.5, 0.8), "torso": (1.2, 2.5), "forearm": (1.5, 3.0)}
BEGIN, END = "<!-- skin_family:begin -->", "<!-- skin_family:end -->"


def main():
    if len(sys.argv) != 4:
        sys.stderr.write("usage: skin_family_doc.py CSV PERCEPTION_MD FIGURE_DIR\n")
        return 1
    csv_path, md_path, fig_dir = sys.argv[1:]
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.stderr.write(f"skin_family_doc.py: {csv_path} holds no frame\n")
        return 1
    members = []
    for r in rows:
        key = (r["target"], r["profile"], r["axis"])
        if key not in members:
            members.append(key)
    lines = ["| target | profile | dimple axis | frames | kOk | declined | mean [deg] | max [deg] | goal mean / max "
             "[deg] | mean sigma [deg] |", "|---|---|---|---|---|---|---|---|---|---|"]
    ok_all, covered = 0, 0
    for key in members:
        m = [r for r in rows if (r["target"], r["profile"], r["axis"]) == key]
        ok = [r for r in m if r["status"] == "ok"]
        err = [float(r["error_deg"]) for r in ok]
        sig = [float(r["sigma_deg"]) for r in ok]
        ok_all += len(ok)
        covered += sum(1 for e, s in zip(err, sig) if e <= 3 * s)
        g = GOALS[key[0]]
        mean = sum(err) / len(err) if err else float("nan")
        lines.append(f"| {key[0]} | {key[1]} | {key[2]} | {len(m)} | {len(ok)} | {len(m) - len(ok)} | {mean:.2f} | "
                     f"{max(err, default=float('nan')):.2f} | {g[0]} / {g[1]} | {sum(sig) / max(len(sig), 1):.2f} |")
    worst = max(float(r["error_deg"]) for r in rows if r["status"] == "ok")
    lines.append("")
    lines.append(f"Over the family's {ok_all} kOk frames the error is at most {worst:.2f} deg and within 3 sigma in "
                 f"{covered} ({100.0 * covered / ok_all:.2f} %).")
    with open(md_path) as f:
        text = f.read()
    if BEGIN not in text or END not in text:
        sys.stderr.write(f"skin_family_doc.py: {md_path} has no {BEGIN} ... {END} block\n")
        return 1
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    with open(md_path, "w") as f:
        f.write(head + BEGIN + "\n" + "\n".join(lines) + "\n" + END + tail)

    ok = [r for r in rows if r["status"] == "ok"]
    colours = {"plane": "tab:blue", "torso": "tab:green", "forearm": "tab:red"}
    profiles = []
    for r in ok:
        if r["profile"] not in profiles:
            profiles.append(r["profile"])
    fig, axes = plt.subplots(1, len(profiles), figsize=(4 * len(profiles), 3.4), sharey=True)
    for ax, p in zip(axes, profiles):
        for t, c in colours.items():
            sel = [r for r in ok if r["profile"] == p and r["target"] == t]
            ax.scatter([1e3 * float(r["depth_m"]) for r in sel], [float(r["error_deg"]) for r in sel], s=9, c=c,
                       label=t, alpha=0.7)
        ax.set_title(p)
        ax.set_xlabel("dimple depth [mm]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("normal error [deg]")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "fig_family_error_vs_depth.png"), dpi=110)

    fig, ax = plt.subplots(figsize=(5, 4))
    for t, c in colours.items():
        sel = [r for r in ok if r["target"] == t]
        ax.scatter([float(r["sigma_deg"]) for r in sel], [float(r["error_deg"]) for r in sel], s=9, c=c, label=t,
                   alpha=0.7)
    top = max(float(r["sigma_deg"]) for r in ok)
    ax.plot([0, top], [0, 3 * top], "k--", lw=1, label="3 sigma")
    ax.set_xlabel("stated uncertainty sigma [deg]")
    ax.set_ylabel("normal error [deg]")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "fig_family_error_vs_sigma.png"), dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
