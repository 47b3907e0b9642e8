#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# A stand-in for asee_reference_app (app.reference_app_goals_check): writes the committed results
# (RESULTS, examples/results) to --out and their summary.json to --json, with one defect named by
# MODE, so that run_reference_app.cmake can be shown to fail on it without running the app.
import json
import os
import shutil
import sys

args = sys.argv[1:]
out, summary = args[args.index("--out") + 1], args[args.index("--json") + 1]
results = os.environ["RESULTS"]
shutil.copytree(results, out, dirs_exist_ok=True)
with open(os.path.join(results, "summary.json")) as f:
    j = json.load(f)
goals = j["goals"]
mode = os.environ.get("MODE", "")
if mode == "missing":
    del goals["torso_indented_max_deg"]
elif mode == "off":
    goals["a2_error_deg"]["value"] = 2.5
elif mode == "figure":
    j["a3"]["chamfer_mm"] = 1.2
elif mode == "limit":
    goals["a1_response_s"]["limit"] = 2.0
elif mode == "extra":
    goals["new_goal"] = {"value": 0.0, "limit": 1.0, "met": True}
elif mode == "null":
    goals["a1_residual_deg"]["value"] = None
elif mode == "force":
    j["force"]["error_n_mean"] = -0.07
elif mode:
    sys.exit("fake_reference_app: unknown MODE " + mode)
with open(summary, "w") as f:
    json.dump(j, f)
