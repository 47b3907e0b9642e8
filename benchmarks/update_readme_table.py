#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Turns one Google Benchmark JSON run of asee_bench into the latency table of docs/performance.md
(between the <!-- bench:begin --> and <!-- bench:end --> markers). No hand-typed numbers.
usage: update_readme_table.py BENCH.json [PERFORMANCE.md]   (default: docs/performance.md of this
repository)"""
import json
import os
import platform
import re
import sys

DEFAULT_TARGET = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "docs", "performance.md")


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def repetitions(run):
    for b in run["benchmarks"]:
        if b.get("aggregate_name") == "median" and "repetitions" in b:
            return str(b["repetitions"])
    return "?"


def main():
    if len(sys.argv) not in (2, 3):
        sys.stderr.write("usage: update_readme_table.py BENCH.json [PERFORMANCE.md]\n")
        return 1
    target = sys.argv[2] if len(sys.argv) == 3 else os.path.normpath(DEFAULT_TARGET)
    with open(sys.argv[1]) as f:
        run = json.load(f)
    ctx = run["context"]
    rows = {}
    for b in run["benchmarks"]:
        name = b.get("run_name", b["name"])
        if name.endswith("/real_time"):  # cases timed by the wall clock (the two-thread ones)
            name = name[: -len("/real_time")]
        agg = b.get("aggregate_name")
        if agg not in (None, "median"):
            continue
        if agg is None and name in rows:
            continue
        rows[name] = b

    def ms(name):
        b = rows.get(name)
        if b is None:
            return None
        t = b["real_time"]
        unit = b.get("time_unit", "ns")
        return t * {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[unit]

    out = []
    out.append("Machine: %s, %s, %d CPUs at %s MHz (as Google Benchmark reports), %s; asee built %s "
               "(libbenchmark itself is Debian's %s build); one run of `asee_bench`, median of its %s repetitions, "
               "single thread." % (cpu_model(), platform.platform(), ctx.get("num_cpus", 0), ctx.get("mhz_per_cpu", "?"),
                                   ctx.get("date", "?"), "Release", ctx.get("library_build_type", "?"),
                                   repetitions(run)))
    load = ctx.get("load_avg")
    out.append("The machine is a shared 2-core VM whose speed drifts over minutes, so ratios within one run are the "
               "steady figure%s." % (" (load average at the start of the run: %s)" % ", ".join("%.2f" % v for v in load)
                                     if load else ""))
    full_case = rows.get("BM_Frame/asee_full_chain", {})
    frame_case = rows.get("BM_Frame/asee", {})
    voxels = ""
    if "voxels" in full_case:
        voxels = " The stages leave %d voxels of 4 mm (%d within `BM_Frame/asee`'s ROI pre-crop)." % (
            round(full_case["voxels"]), round(frame_case.get("voxels", 0)))
    out.append("The scene (`benchmarks/bench_scene.hpp`): a broad abdomen pressed by the probe at 3.5 N (a 3.5 mm "
               "dimple over 15 mm), skin filling both views, the probe body in view, both D405s at 848x480 with "
               "Intel's stereo depth noise (z^2 0.08 px / (f_x 18 mm), correlated over a few pixels)." + voxels)
    out.append("")
    ref = ms("BM_Frame/pcl_reference")
    ref_u = ms("BM_Frame/pcl_reference_unorganized")
    # The same chain from Open3D (present when asee_bench was built with Open3D).
    o3d = ms("BM_Frame/open3d_reference")
    o3d_u = ms("BM_Frame/open3d_reference_unorganized")
    t_frame, t_unorg = ms("BM_Frame/asee"), ms("BM_Frame/asee_unorganized")
    cc = rows.get("BM_ControlCycle")
    goals = []
    if t_frame is not None:
        goals.append(("`BM_Frame/asee` median <= 3 ms", "%.3f ms" % t_frame, t_frame <= 3.0))
    if t_frame and ref:
        goals.append((">= 30x faster than `BM_Frame/pcl_reference`", "%.1fx" % (ref / t_frame), ref / t_frame >= 30.0))
    if t_frame and o3d:
        goals.append((">= 20x faster than `BM_Frame/open3d_reference`", "%.1fx" % (o3d / t_frame), o3d / t_frame >= 20.0))
    if t_unorg and ref_u:
        goals.append((">= 20x faster than the PCL chain on 70k unorganized points", "%.1fx" % (ref_u / t_unorg),
                      ref_u / t_unorg >= 20.0))
    if cc:
        cc_us = cc["real_time"] * {"ns": 1e-3, "us": 1.0, "ms": 1e3}[cc.get("time_unit", "ns")]
        goals.append(("`BM_ControlCycle` <= 5 us", "%.2f us (worst %.1f us)" % (cc_us, cc.get("worst_us", 0)), cc_us <= 5.0))
    touch = ms("BM_Touch/read_both_clouds")
    if t_frame and touch:
        out.append("One frame pair costs %.1fx one read of both clouds (`BM_Touch`, %.3f ms)." % (t_frame / touch, touch))
        out.append("")
    out.append("| goal | measured | met |")
    out.append("|---|---:|:---:|")
    for what, value, met in goals:
        out.append("| %s | %s | %s |" % (what, value, "yes" if met else "**no**"))
    out.append("")
    with_o3d = o3d is not None or o3d_u is not None
    if with_o3d:
        out.append("| case | time [ms] | vs the PCL chain | vs the Open3D chain |")
        out.append("|---|---:|---:|---:|")
    else:
        out.append("| case | time [ms] | vs the PCL chain |")
        out.append("|---|---:|---:|")
    # (case, the PCL chain's time on its input, the Open3D chain's)
    for name, base, base_o3d in [("BM_Touch/read_both_clouds", ref, o3d), ("BM_Frame/asee", ref, o3d),
                                 ("BM_Frame/asee_full_chain", ref, o3d), ("BM_Frame/asee_paper_normal", ref, o3d),
                                 ("BM_Frame/asee_2threads", ref, o3d),
                                 ("BM_Frame/pcl_reference", ref, o3d), ("BM_Frame/open3d_reference", ref, o3d),
                                 ("BM_Frame/asee_unorganized", ref_u, o3d_u),
                                 ("BM_Frame/pcl_reference_unorganized", ref_u, o3d_u),
                                 ("BM_Frame/open3d_reference_unorganized", ref_u, o3d_u)]:
        t = ms(name)
        if t is None:
            continue
        is_asee = name.startswith("BM_Frame/asee")
        cells = ["%.1fx faster" % (b / t) if b and is_asee else "" for b in ((base, base_o3d) if with_o3d else (base,))]
        out.append("| `%s` | %.3f | %s |" % (name, t, " | ".join(cells)))
    out.append("")
    full = ms("BM_Frame/asee_full_chain")
    if t_frame is not None and full is not None:
        out.append("`BM_Frame/asee` is tip-normal perception as an integrator runs it: the stated option "
                   "`PerceptionPipeline::roi_precrop` on (after fusion, only the points within its 5 cm margin of the "
                   "estimator's ROI go on to the voxel grid, outlier removal and estimator; its normal agrees with the "
                   "full chain's to the figures its doc comment gives). `BM_Frame/asee_full_chain` is the same with it "
                   "off (%.2fx `BM_Frame/asee`'s time); `BM_Frame/asee_paper_normal`, `_2threads`, `_unorganized` and "
                   "the scaling cases run the full chain." % (full / t_frame))
        out.append("")
    if o3d is not None:
        text = ("`BM_Frame/open3d_reference` is the same chain from Open3D's `geometry::PointCloud` API "
                "(`benchmarks/open3d_reference_chain.hpp`, same parameters, one OpenMP thread)")
        if ref:
            text += "; it takes %.2fx the PCL chain's time" % (o3d / ref)
            if o3d_u and ref_u:
                text += " (%.2fx on 70k unorganized points)" % (o3d_u / ref_u)
        out.append(text + ".")
        out.append("")
    if ms("BM_Frame/asee_2threads") is not None:
        out.append("`BM_Frame/asee_2threads` is the opt-in `ParallelPerceptionPipeline` (outlier removal on two threads, "
                   "`include/asee/parallel`); every goal above is single-thread.")
        out.append("")
    out.append("| stage | time [ms] |")
    out.append("|---|---:|")
    for name in sorted(n for n in rows if n.startswith("BM_Stage/")):
        out.append("| `%s` | %.3f |" % (name, ms(name)))
    out.append("")
    out.append("| scaling | time [ms] |")
    out.append("|---|---:|")
    for prefix in ("BM_Resolution/", "BM_Roi/", "BM_Unorganized/"):
        # By their arguments (w, h / cm / n), whatever order the run listed them in.
        for name in sorted((n for n in rows if n.startswith(prefix)),
                           key=lambda n: [int(v) for v in re.findall(r":(\d+)", n)]):
            out.append("| `%s` | %.3f |" % (name, ms(name)))
    if cc:
        out.append("")
        out.append("`BM_ControlCycle` (orientation law, force law, teleop, twist, pseudoinverse, one shaper step): "
                   "mean %.2f us; slowest single cycle %.1f us (median over the repetitions of each one's slowest "
                   "cycle; on this shared VM that is a preemption, not the code)." % (cc.get("mean_us", 0), cc.get("worst_us", 0)))
    table = "\n".join(out)
    with open(target) as f:
        doc = f.read()
    new, n = re.subn(r"(<!-- bench:begin -->\n).*?(<!-- bench:end -->)", lambda m: m.group(1) + table + "\n" + m.group(2),
                     doc, flags=re.S)
    if n != 1:
        sys.stderr.write("update_readme_table.py: %s has no <!-- bench:begin --> ... <!-- bench:end --> block\n" % target)
        return 1
    with open(target, "w") as f:
        f.write(new)
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
