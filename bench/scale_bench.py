#!/usr/bin/env python3
"""Discovery and memory at scale (issue 17, item 2): `ftc run` lock-step on the N-follower ring
(bench/make_scenario.py, 100 periods) with one agent per process, under Fast DDS's simple
discovery on loopback (ftc's default) and under a Discovery Server that `ftc run` starts on
127.0.0.1 (`--discovery server`). For each N it prints the run's exit code, the discovery
time `ftc run` measured (launch to every process matched), the lock-step rate, and the
resident memory of the agent processes (the peak of each, sampled every 0.2 s from
/proc/PID/status while the run lasts): median and largest per process, and their sum.

Usage: bench/scale_bench.py BIN_DIR [N ...]   (default N: 20 50 100)
Everything stays on 127.0.0.1. Each run is given 120 s to discover."""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

BIN = sys.argv[1]
NS = [int(n) for n in sys.argv[2:]] or [20, 50, 100]
HERE = os.path.dirname(os.path.abspath(__file__))


def rss_kib(pid):
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def one_run(tmp, n, discovery):
    scenario = os.path.join(tmp, "ring-%d.yaml" % n)
    with open(scenario, "w") as f:
        f.write(subprocess.run([sys.executable, os.path.join(HERE, "make_scenario.py"), str(n), "0.001"],
                               capture_output=True, text=True, check=True).stdout)
    out = os.path.join(tmp, "%s-%d" % (discovery, n))
    args = [os.path.join(BIN, "ftc"), "run", scenario, "--out", out, "--no-progress", "--quiet",
            "--discovery-timeout", "120", "--scheme", "implicit"]
    if discovery == "server":
        args += ["--discovery", "server"]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    peak = {}
    pids = {}
    while proc.poll() is None:
        if not pids:
            try:
                with open(os.path.join(out, "run.json")) as f:
                    pids = {k: v for k, v in json.load(f)["pids"].items() if v}
            except (OSError, ValueError, KeyError):
                pass
        for name, pid in pids.items():
            r = rss_kib(pid)
            if r is not None:
                peak[name] = max(peak.get(name, 0), r)
        time.sleep(0.2)
    stderr = proc.stderr.read()
    try:
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
        d = s.get("distributed", {})
        disc = d.get("discovery_seconds")
        rate = None if s.get("partial", True) else d.get("periods_per_second")
    except (OSError, ValueError):
        disc, rate = None, None
    why = ""
    if proc.returncode != 0:
        lines = [l for l in stderr.splitlines() if "error" in l.lower()]
        why = (lines[-1] if lines else stderr.strip().splitlines()[-1] if stderr.strip() else "")[-110:]
    return proc.returncode, disc, rate, sorted(peak.values()), why


def main():
    print("== Discovery and memory at scale: one agent per process, lock-step, 100 periods on the N ring ==")
    print("%-5s %-7s %4s %14s %14s %16s %14s %12s" % ("N", "disc.", "rc", "discovery [s]", "periods/s",
                                                      "RSS median [MiB]", "RSS max [MiB]", "RSS sum [MiB]"))
    with tempfile.TemporaryDirectory() as tmp:
        for n in NS:
            for discovery in ("simple", "server"):
                rc, disc, rate, rss, why = one_run(tmp, n, discovery)
                mib = [r / 1024.0 for r in rss]
                # ftc run reports 0 s when the processes never all matched.
                shown = "-" if disc is None else ("> 120" if disc == 0.0 and rc != 0 else "%.2f" % disc)
                print("%-5d %-7s %4d %14s %14s %16s %14s %12s%s" % (
                    n, discovery, rc, shown, "%.0f" % rate if rate else "-",
                    "%.1f" % statistics.median(mib) if mib else "-", "%.1f" % max(mib) if mib else "-",
                    "%.0f" % sum(mib) if mib else "-", ("  " + why) if why else ""))
                sys.stdout.flush()


if __name__ == "__main__":
    main()
