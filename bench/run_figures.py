"""What the lock-step benches read from a run directory of `ftc run` (docs/outputs.md): its
rate from summary.json, and how often its agents resent (each agent logs, at the end, "NAME:
wrote its last samples again N times", docs/dds.md "Loss").

Usage as a command: bench/run_figures.py RUN_DIR  prints "periods/s resends" ("nan" for a
partial run or one without summary.json)."""
import glob
import json
import os
import re
import sys

_RESENT = re.compile(r"wrote its last samples again (\d+) times")


def resends(run_dir):
    """The resends of every agent of the run, summed over their logs."""
    total = 0
    for path in glob.glob(os.path.join(run_dir, "logs", "*.log")):
        with open(path, errors="replace") as f:
            total += sum(int(m.group(1)) for m in _RESENT.finditer(f.read()))
    return total


def rate(run_dir):
    """Periods/s of a complete run, None for a partial one or one without summary.json."""
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            s = json.load(f)
    except (OSError, ValueError):
        return None
    return None if s["partial"] else s["distributed"]["periods_per_second"]


if __name__ == "__main__":
    r = rate(sys.argv[1])
    print("nan" if r is None else r, resends(sys.argv[1]))
