#!/usr/bin/env python3
"""How far two sets of golden records (tests/data/golden as folders) differ: per scenario and
file, the largest absolute difference of each numeric field (array indices and pose numbers
folded together), the fields that differ most first, and any field found in one set only.

    tools/golden_diff.py OLD_DIR NEW_DIR [--top N]
"""
import argparse
import json
import math
import os
import re
import sys

SKIP = re.compile(r"(ms|wall_s)$|^(processed_now|threads|scenario|campaign|model)$")


def leaves(o, path, out):
    if isinstance(o, dict):
        for k, v in o.items():
            if not SKIP.search(k):
                leaves(v, f"{path}.{k}" if path else k, out)
    elif isinstance(o, list):
        for i, v in enumerate(o):
            leaves(v, f"{path}[{i}]", out)
    else:
        out[path] = o


def load(path):
    if path.endswith(".jsonl"):
        with open(path) as f:
            return {str(json.loads(l)["pose"]): json.loads(l) for l in f if l.strip()}
    if path.endswith(".csv"):
        with open(path) as f:
            rows = [r.rstrip("\n").split(",") for r in f]
        return {str(i): [float(x) if re.fullmatch(r"[-+0-9.eE]+", x) else x for x in r]
                for i, r in enumerate(rows)}
    with open(path) as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--top", type=int, default=8)
    a = ap.parse_args()
    for scenario in sorted(os.listdir(a.new)):
        d_new = os.path.join(a.new, scenario)
        if not os.path.isdir(d_new):
            continue
        for name in sorted(os.listdir(d_new)):
            old_file = os.path.join(a.old, scenario, name)
            if not os.path.exists(old_file):
                print(f"{scenario}/{name}: new")
                continue
            lo, ln = {}, {}
            leaves(load(old_file), "", lo)
            leaves(load(os.path.join(d_new, name)), "", ln)
            worst, only = {}, set()
            for k in set(lo) | set(ln):
                field = re.sub(r"\[\d+\]", "[]", re.sub(r"^\d+\.", "", k))
                if k not in lo or k not in ln:
                    only.add(field)
                    continue
                x, y = lo[k], ln[k]
                if isinstance(x, bool) or isinstance(y, bool) or not all(
                        isinstance(v, (int, float)) for v in (x, y)):
                    diff = 0.0 if x == y else math.inf
                else:
                    diff = abs(x - y)
                worst[field] = max(worst.get(field, 0.0), diff)
            changed = sorted(((v, k) for k, v in worst.items() if v > 0), reverse=True)
            print(f"{scenario}/{name}: {len(changed)} of {len(worst)} fields differ"
                  + (f"; in one set only: {', '.join(sorted(only))}" if only else ""))
            for v, k in changed[:a.top]:
                print(f"    {k}: {'not equal' if math.isinf(v) else f'{v:.3g}'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
