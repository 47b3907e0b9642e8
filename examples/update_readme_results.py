#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Pastes the reference app's table.md (written by asee_reference_app --out DIR) into README.md
between <!-- BLOCK:begin --> and <!-- BLOCK:end -->; BLOCK is "app" (the default run) unless
given, e.g. "app-ideal" for the --ideal run.
usage: update_readme_results.py DIR/table.md README.md [BLOCK]"""
import re
import sys

if len(sys.argv) not in (3, 4):
    sys.stderr.write("usage: update_readme_results.py TABLE.md README.md [BLOCK]\n")
    sys.exit(1)
block = sys.argv[3] if len(sys.argv) == 4 else "app"
table = open(sys.argv[1]).read().strip()
readme = open(sys.argv[2]).read()
pattern = r"(<!-- " + re.escape(block) + r":begin -->\n).*?(<!-- " + re.escape(block) + r":end -->)"
new, n = re.subn(pattern, lambda m: m.group(1) + table + "\n" + m.group(2), readme, flags=re.S)
if n != 1:
    sys.stderr.write(f"update_readme_results.py: README has no <!-- {block}:begin --> ... <!-- {block}:end --> block\n")
    sys.exit(1)
open(sys.argv[2], "w").write(new)
print(table)
