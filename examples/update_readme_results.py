#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Pastes the reference app's table.md (written by asee_reference_app --out DIR) into README.md
between <!-- app:begin --> and <!-- app:end -->. usage: update_readme_results.py DIR/table.md README.md"""
import re
import sys

if len(sys.argv) != 3:
    sys.stderr.write("usage: update_readme_results.py TABLE.md README.md\n")
    sys.exit(1)
table = open(sys.argv[1]).read().strip()
readme = open(sys.argv[2]).read()
new, n = re.subn(r"(<!-- app:begin -->\n).*?(<!-- app:end -->)", lambda m: m.group(1) + table + "\n" + m.group(2), readme, flags=re.S)
if n != 1:
    sys.stderr.write("update_readme_results.py: README has no <!-- app:begin --> ... <!-- app:end --> block\n")
    sys.exit(1)
open(sys.argv[2], "w").write(new)
print(table)
