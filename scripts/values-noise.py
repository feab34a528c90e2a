#!/usr/bin/env python3
"""How far apart two builds' values are, against the measurement's own noise.

    scripts/values-noise.py BASE_DIR NEW_DIR

BASE_DIR and NEW_DIR hold the same outputs of two builds in the same layout (as
scripts/values-check.sh --noise keeps them). For every frames.csv pair: the rows whose status
changed, and per value the median, 95th percentile and largest difference over the rows both
builds measured, beside the frame-to-frame spread of that value in the base build (the standard
deviation over the frames of one tree, its median over the trees with three frames or more):
the noise a difference is to be read against. For every accuracy.csv pair: each figure of both
builds side by side where they differ.
"""
import csv
import math
import os
import statistics
import sys

VALUES = ["d030_cm", "dbh_cm", "d270_cm", "dbh_circle_fit_cm", "straightness", "lean_deg",
          "max_sagitta_cm", "volume_m3"]


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text):
    try:
        x = float(text)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def key_of(row):
    return (row.get("frame", ""), row.get("tree_id", ""), row.get("method", ""))


def percentile(xs, q):
    xs = sorted(xs)
    if not xs:
        return float("nan")
    return xs[min(len(xs) - 1, int(round(q * (len(xs) - 1))))]


def frame_spread(rows, column):
    """Per (file, tree, method): the standard deviation over its frames; their median."""
    groups = {}
    for f, row in rows:
        x = number(row.get(column))
        if x is None or row.get("status") != "ok":
            continue
        groups.setdefault((f, row.get("tree_id"), row.get("method")), []).append(x)
    sds = [statistics.stdev(xs) for xs in groups.values() if len(xs) >= 3]
    return statistics.median(sds) if sds else float("nan"), len(sds)


def files_named(root, name):
    out = []
    for d, _, files in os.walk(root):
        if name in files:
            out.append(os.path.relpath(os.path.join(d, name), root))
    return sorted(out)


def compare_frames(base, new):
    diffs = {c: [] for c in VALUES}
    base_rows = []
    changed = []
    only_one = 0
    compared = 0
    for rel in files_named(base, "frames.csv"):
        b_path, n_path = os.path.join(base, rel), os.path.join(new, rel)
        if not os.path.exists(n_path):
            print(f"  {rel}: written by the base build only")
            continue
        b = {key_of(r): r for r in read_rows(b_path)}
        n = {key_of(r): r for r in read_rows(n_path)}
        base_rows += [(rel, r) for r in b.values()]
        only_one += len(set(b) ^ set(n))
        for k in sorted(set(b) & set(n)):
            rb, rn = b[k], n[k]
            compared += 1
            if rb.get("status") != rn.get("status"):
                changed.append((rel, k, rb.get("status"), rn.get("status"), rb.get("dbh_cm"),
                                rn.get("dbh_cm")))
                continue
            for c in VALUES:
                xb, xn = number(rb.get(c)), number(rn.get(c))
                if xb is not None and xn is not None:
                    diffs[c].append(abs(xn - xb))
    print(f"frames.csv: {compared} rows in both builds, {only_one} in one only, "
          f"{len(changed)} with another status")
    for rel, k, sb, sn, db, dn in changed[:20]:
        print(f"  {rel} frame {k[0]} tree {k[1]} {k[2]}: {sb} -> {sn} (dbh {db} -> {dn})")
    if len(changed) > 20:
        print(f"  ... and {len(changed) - 20} more")
    print("| value | rows | differ | median diff | p95 diff | max diff | frame-to-frame sd "
          "(base, median over trees) |")
    print("|---|---|---|---|---|---|---|")
    for c in VALUES:
        xs = diffs[c]
        if not xs:
            continue
        sd, trees = frame_spread(base_rows, c)
        print(f"| {c} | {len(xs)} | {sum(1 for x in xs if x > 0)} | {statistics.median(xs):.4g} "
              f"| {percentile(xs, 0.95):.4g} | {max(xs):.4g} | {sd:.4g} ({trees} trees) |")


def compare_accuracy(base, new):
    for rel in files_named(base, "accuracy.csv"):
        n_path = os.path.join(new, rel)
        if not os.path.exists(n_path):
            continue
        b, n = read_rows(os.path.join(base, rel)), read_rows(n_path)
        if not b:
            continue
        columns = list(b[0].keys())
        text = [c for c in columns if all(number(r[c]) is None for r in b if r[c] != "")]
        nb = {tuple(r[c] for c in text): r for r in b}
        nn = {tuple(r[c] for c in text): r for r in n}
        print(f"\n{rel}: base -> new where they differ")
        print("| " + " | ".join(text) + " | figure | base | new |")
        print("|" + "---|" * (len(text) + 3))
        for k in nb:
            if k not in nn:
                print("| " + " | ".join(k) + " | (row missing in the new build) | | |")
                continue
            for c in columns:
                if c in text or nb[k][c] == nn[k][c]:
                    continue
                print("| " + " | ".join(k) + f" | {c} | {nb[k][c]} | {nn[k][c]} |")


def main():
    if len(sys.argv) != 3:
        print("usage: " + __doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    base, new = sys.argv[1], sys.argv[2]
    for d in (base, new):
        if not os.path.isdir(d):
            print(f"values-noise: {d} is not a folder", file=sys.stderr)
            return 2
    compare_frames(base, new)
    compare_accuracy(base, new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
