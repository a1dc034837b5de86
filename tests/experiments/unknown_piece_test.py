#!/usr/bin/env python3
"""Every experiment that takes --pieces refuses a name that is no built-in test piece: exit 2, one line on
stderr naming the option and the name, and no output folder.
  unknown_piece_test.py --work DIR EXPERIMENT...
"""
import argparse
import os
import shutil
import subprocess
import sys


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--work", required=True)
    parser.add_argument("experiments", nargs="+")
    args = parser.parse_args()
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    failures = 0
    for exe in args.experiments:
        name = os.path.basename(exe)
        out = os.path.join(args.work, name)
        run = subprocess.run([exe, "--pieces", "no_such_piece", "--out", out], capture_output=True, text=True,
                             timeout=120)
        lines = run.stderr.strip().splitlines()
        expected = f"{name}: --pieces: unknown piece 'no_such_piece'"
        problems = []
        if run.returncode != 2:
            problems.append(f"exit {run.returncode}, expected 2")
        if lines != [expected]:
            problems.append(f"stderr {lines!r}, expected [{expected!r}]")
        if os.path.exists(out):
            problems.append(f"{out} was created")
        if problems:
            failures += 1
            print(f"FAIL {name}: " + "; ".join(problems))
        else:
            print(f"ok   {name}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
