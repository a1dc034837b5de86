#!/usr/bin/python3
"""Compares regenerated exports with the committed ones, for `scripts/notebooks.sh --check`.

usage: compare_exports.py NEW_DIR COMMITTED_DIR     every *.csv under NEW_DIR against the same path
       compare_exports.py --report NEW.md COMMITTED.md   the tables of two test-piece reports, without
                                                         the wall-time column ("scan s")
Prints one line per stale or missing export (how many rows differ) and exits 1 if there is any.
"""
import os
import sys


def differing_rows(new_lines, old_lines):
    n = max(len(new_lines), len(old_lines))
    return sum(1 for i in range(n) if (new_lines[i:i + 1] or [None]) != (old_lines[i:i + 1] or [None])), n


def csv_tables(new_dir, old_dir):
    stale = 0
    for base, _, files in sorted(os.walk(new_dir)):
        for name in sorted(f for f in files if f.endswith(".csv")):
            new = os.path.join(base, name)
            rel = os.path.relpath(new, new_dir)
            old = os.path.join(old_dir, rel)
            if not os.path.exists(old):
                print(f"missing: {old_dir}/{rel} is not committed")
                stale += 1
                continue
            a, b = open(new).read().splitlines(), open(old).read().splitlines()
            diff, total = differing_rows(a, b)
            if diff:
                print(f"stale: {old_dir}/{rel}: {diff} of {total} lines differ")
                stale += 1
            else:
                print(f"current: {old_dir}/{rel}")
    return stale


def report_table(path):
    rows = [line.strip().strip("|").split("|") for line in open(path) if line.startswith("| ")]
    if not rows:
        return []
    header = [c.strip() for c in rows[0]]
    keep = [i for i, c in enumerate(header) if c != "scan s"]
    return ["|".join(r[i].strip() for i in keep) for r in rows]


USAGE = "usage: compare_exports.py NEW_DIR COMMITTED_DIR | --report NEW.md COMMITTED.md"


def main():
    args = sys.argv[1:]
    report = args[:1] == ["--report"]
    if len(args) != (3 if report else 2) or (not report and any(a.startswith("-") for a in args)):
        print(f"compare_exports.py: expected two paths ({USAGE})", file=sys.stderr)
        return 2
    paths = args[1:] if report else args
    missing = [p for p in paths if not os.path.exists(p)]
    if missing:
        print(f"compare_exports.py: {missing[0]}: no such file or folder", file=sys.stderr)
        return 2
    if report:
        new, committed = paths
        diff, total = differing_rows(report_table(new), report_table(committed))
        print(f"stale: {committed}: {diff} of {total} table rows differ" if diff else f"current: {committed}")
        return 1 if diff else 0
    return 1 if csv_tables(*paths) else 0


if __name__ == "__main__":
    sys.exit(main())
