#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Turns one Google Benchmark JSON run of asee_bench into the README's table (between the
<!-- bench:begin --> and <!-- bench:end --> markers). No hand-typed numbers.
usage: update_readme_table.py BENCH.json README.md"""
import json
import platform
import re
import sys


def main():
    if len(sys.argv) != 3:
        sys.stderr.write("usage: update_readme_table.py BENCH.json README.md\n")
        return 1
    with open(sys.argv[1]) as f:
        run = json.load(f)
    ctx = run["context"]
    rows = {}
    for b in run["benchmarks"]:
        name = b.get("run_name", b["name"])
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
    out.append("Machine: %s, %d x %s at %s MHz, %s; %s build; one run of `asee_bench` (median of its repetitions), single thread." % (
        platform.platform(), ctx.get("num_cpus", 0), platform.processor() or "cpu", ctx.get("mhz_per_cpu", "?"),
        ctx.get("date", "?"), ctx.get("library_build_type", "?")))
    out.append("")
    out.append("| case | time [ms] | vs `pcl_reference` |")
    out.append("|---|---:|---:|")
    ref = ms("BM_Frame/pcl_reference")
    ref_u = ms("BM_Frame/pcl_reference_unorganized")
    for name, base in [("BM_Touch/read_both_clouds", ref), ("BM_Frame/asee", ref), ("BM_Frame/asee_tip", ref),
                       ("BM_Frame/pcl_reference", ref), ("BM_Frame/asee_unorganized", ref_u),
                       ("BM_Frame/pcl_reference_unorganized", ref_u)]:
        t = ms(name)
        if t is None:
            continue
        ratio = "%.1fx faster" % (base / t) if base and name not in ("BM_Frame/pcl_reference", "BM_Frame/pcl_reference_unorganized") else ""
        out.append("| `%s` | %.3f | %s |" % (name, t, ratio))
    out.append("")
    out.append("| stage | time [ms] |")
    out.append("|---|---:|")
    for name in sorted(n for n in rows if n.startswith("BM_Stage/")):
        out.append("| `%s` | %.3f |" % (name, ms(name)))
    out.append("")
    out.append("| scaling | time [ms] |")
    out.append("|---|---:|")
    for prefix in ("BM_Resolution/", "BM_Roi/", "BM_Unorganized/"):
        for name in [n for n in rows if n.startswith(prefix)]:
            out.append("| `%s` | %.3f |" % (name, ms(name)))
    cc = rows.get("BM_ControlCycle")
    if cc:
        out.append("")
        out.append("`BM_ControlCycle` (orientation law, force law, teleop, twist, pseudoinverse, one shaper step): "
                   "mean %.2f us, worst %.2f us over %d cycles." % (cc.get("mean_us", 0), cc.get("worst_us", 0), cc["iterations"]))
    table = "\n".join(out)
    with open(sys.argv[2]) as f:
        readme = f.read()
    new, n = re.subn(r"(<!-- bench:begin -->\n).*?(<!-- bench:end -->)", lambda m: m.group(1) + table + "\n" + m.group(2),
                     readme, flags=re.S)
    if n != 1:
        sys.stderr.write("update_readme_table.py: README has no <!-- bench:begin --> ... <!-- bench:end --> block\n")
        return 1
    with open(sys.argv[2], "w") as f:
        f.write(new)
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
