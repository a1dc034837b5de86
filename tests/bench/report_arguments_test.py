#!/usr/bin/env python3
"""csfa-bench-report answers --help with its usage line and refuses any other argument it does not know
before measuring anything: exit 2, one line on stderr, nothing on stdout.
  report_arguments_test.py REPORT
"""
import subprocess
import sys


def main():
    report = sys.argv[1]
    failures = []
    shown = subprocess.run([report, "--help"], capture_output=True, text=True, timeout=30)
    if shown.returncode != 0 or not shown.stdout.startswith("usage: csfa-bench-report"):
        failures.append(f"--help: exit {shown.returncode}, stdout {shown.stdout!r}")
    for args in (["--bogus"], ["--scan", "--extra"], ["--scale-run"], ["--quick", "--quick"]):
        run = subprocess.run([report, *args], capture_output=True, text=True, timeout=30)
        lines = run.stderr.strip().splitlines()
        if run.returncode != 2 or len(lines) != 1 or "unknown arguments" not in lines[0] or run.stdout:
            failures.append(f"{args}: exit {run.returncode}, stderr {lines!r}, stdout {run.stdout[:80]!r}")
    for failure in failures:
        print("FAIL " + failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
