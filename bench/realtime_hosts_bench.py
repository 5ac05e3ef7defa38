#!/usr/bin/env python3
"""Real time in agent hosts (issue 17): the N-follower ring (bench/make_scenario.py) at 1 kHz with
the followers in agent hosts of K (default N = 20, K = 10: two ftc-agents processes plus the
leader and the plant), RUNS times one after another, beside `ftc simulate --period 1e-3` of the
same scenario (implicit scheme, dt 1e-4).

For each run it prints the exit code, the worst agent's deadline overrun ratio
(records/*.loop.json; ftc run marks a run above 5 % overloaded), the periods in which any
follower finished more than one period after its deadline, and the steady state (summary.json,
the last sixth of the horizon) as a ratio to simulate's: |x - x0|, |v - v0|, |xhat - x0|,
|vhat - v0|. Then the median and the largest overrun over the runs.

Usage: bench/realtime_hosts_bench.py BIN_DIR [RUNS] [N] [K] [SECONDS]   (defaults 8 20 10 4)
Everything stays on 127.0.0.1."""
import csv
import glob
import json
import os
import statistics
import subprocess
import sys
import tempfile

BIN = sys.argv[1]
RUNS = int(sys.argv[2]) if len(sys.argv) > 2 else 8
N = int(sys.argv[3]) if len(sys.argv) > 3 else 20
K = int(sys.argv[4]) if len(sys.argv) > 4 else 10
SECONDS = float(sys.argv[5]) if len(sys.argv) > 5 else 4.0
HERE = os.path.dirname(os.path.abspath(__file__))
FIELDS = ("position", "velocity", "position_estimate", "velocity_estimate")
COMMON = ["--scheme", "implicit", "--dt", "1e-4"]


def late_periods(records):
    """Periods in which some follower's work ended more than one period after its deadline."""
    late = set()
    for f in glob.glob(os.path.join(records, "follower-*.timeline.csv")):
        with open(f) as fh:
            for r in csv.DictReader(fh):
                if float(r["wake_late_us"]) + float(r["input_wait_us"]) + float(r["compute_us"]) > 1000.0:
                    late.add(int(r["k"]))
    return sorted(late)


def main():
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "ring.yaml")
        with open(path, "w") as f:
            f.write(subprocess.run([sys.executable, os.path.join(HERE, "make_scenario.py"), str(N), str(SECONDS)],
                                   capture_output=True, text=True, check=True).stdout)
        sim = os.path.join(tmp, "sim")
        subprocess.run([os.path.join(BIN, "ftc"), "simulate", path, "--period", "1e-3", "--out", sim, "--quiet"] +
                       COMMON, check=True, stdout=subprocess.DEVNULL)
        with open(os.path.join(sim, "summary.json")) as f:
            ref = json.load(f)["steady_state"]
        print("== Real time at 1 kHz: the %d-follower ring, %g s, %d followers per host, %d runs ==" % (N, SECONDS, K, RUNS))
        print("simulate --period 1e-3 steady state: " + ", ".join("%s %.4g" % (k, ref[k]) for k in FIELDS))
        print("%4s %3s %14s %32s  %s" % ("run", "rc", "worst overrun", "steady state / simulate's",
                                         "periods a follower ended > 1 period late"))
        worst = []
        for i in range(1, RUNS + 1):
            out = os.path.join(tmp, "run-%d" % i)
            rc = subprocess.run([os.path.join(BIN, "ftc"), "run", path, "--out", out, "--no-progress", "--quiet",
                                 "--agents-per-process", str(K), "--mode", "realtime", "--rate", "1000"] + COMMON,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
            ratios = [json.load(open(f))["deadline_overrun_ratio"]
                      for f in glob.glob(os.path.join(out, "records", "*.loop.json"))]
            w = max(ratios) if ratios else float("nan")
            worst.append(w)
            try:
                with open(os.path.join(out, "summary.json")) as f:
                    st = json.load(f)["steady_state"]
                steady = " ".join("%.2f" % (st[k] / ref[k]) for k in FIELDS)
            except (OSError, ValueError, KeyError, ZeroDivisionError):
                steady = "-"
            late = late_periods(os.path.join(out, "records"))
            shown = " ".join(str(k) for k in late[:12]) + (" ... (%d)" % len(late) if len(late) > 12 else "")
            print("%4d %3d %13.2f%% %32s  %s" % (i, rc, 100 * w, steady, shown))
        print("worst overrun over the runs: median %.2f %%, largest %.2f %%, runs at or above 1 %%: %d of %d" %
              (100 * statistics.median(worst), 100 * max(worst), sum(1 for w in worst if w >= 0.01), RUNS))


main()
