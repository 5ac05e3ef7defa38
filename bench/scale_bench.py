#!/usr/bin/env python3
"""Scale (issue 17): `ftc run` on the N-follower ring (bench/make_scenario.py) with one agent per
process (K = 1) and with the followers in two agent hosts (K = N/2, two ftc-agents processes
plus the leader and the plant), beside the raw DDS ring of N processes (ftc-bench-ring, ftc's
bus and QoS), all in one run on this machine. Discovery is `ftc run`'s default (--discovery
auto: a local Discovery Server from 52 processes on, simple discovery below).

For each N and K it prints:
  - lock-step (implicit scheme, 1000 periods): exit code, discovery time (launch to every
    process matched, as `ftc run` measured it), periods/s, its ratio to the raw ring at the same
    N, and the resident memory of the processes (the peak of each, sampled every 0.2 s from
    /proc/PID/status): median and largest per process, and their sum;
  - real time at 1 kHz for 1 s (implicit scheme, dt 1e-4): exit code and the largest deadline
    overrun ratio of any agent (records/*.loop.json); ftc run marks a run above 5 % overloaded.

Usage: bench/scale_bench.py BIN_DIR [N ...]   (default N: 5 20 50 100 200)
Everything stays on 127.0.0.1. A run is given 60 s to discover (--discovery-timeout)."""
import glob
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

BIN = sys.argv[1]
NS = [int(n) for n in sys.argv[2:]] or [5, 20, 50, 100, 200]
HERE = os.path.dirname(os.path.abspath(__file__))
LOCKSTEP_PERIODS = 1000


def rss_kib(pid):
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def scenario(tmp, n, duration):
    path = os.path.join(tmp, "ring-%d-%g.yaml" % (n, duration))
    with open(path, "w") as f:
        f.write(subprocess.run([sys.executable, os.path.join(HERE, "make_scenario.py"), str(n), str(duration)],
                               capture_output=True, text=True, check=True).stdout)
    return path


def ftc_run(tmp, name, path, args):
    """Runs ftc run; returns (rc, summary or {}, peak RSS per process [KiB], out dir, stderr)."""
    out = os.path.join(tmp, name)
    cmd = [os.path.join(BIN, "ftc"), "run", path, "--out", out, "--no-progress", "--quiet", "--discovery-timeout",
           "60", "--scheme", "implicit"] + args
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    peak, pids = {}, {}
    while proc.poll() is None:
        if not pids:
            try:
                with open(os.path.join(out, "run.json")) as f:
                    pids = {k: v for k, v in json.load(f)["pids"].items() if v}
            except (OSError, ValueError, KeyError):
                pass
        for p, pid in pids.items():
            r = rss_kib(pid)
            if r is not None:
                peak[p] = max(peak.get(p, 0), r)
        time.sleep(0.2)
    stderr = proc.stderr.read()
    try:
        with open(os.path.join(out, "summary.json")) as f:
            s = json.load(f)
    except (OSError, ValueError):
        s = {}
    return proc.returncode, s, sorted(peak.values()), out, stderr


def why(rc, stderr):
    if rc == 0:
        return ""
    lines = [l for l in stderr.splitlines() if "error" in l.lower()]
    return (lines[-1] if lines else "")[-90:]


def ring_rate(n):
    r = subprocess.run([os.path.join(BIN, "ftc-bench-ring"), str(n), "2000"], capture_output=True, text=True)
    try:
        return float(r.stdout.split()[0])
    except (IndexError, ValueError):
        return None


def main():
    print("== Scale: the N ring in lock-step and at 1 kHz, K agents per process, beside the raw DDS ring ==")
    print("   K = 1: one process per agent; K = N/2: two ftc-agents hosts + leader + plant. Discovery: auto.")
    hdr = ("N", "ring p/s", "K", "procs", "rc", "disc [s]", "lock-step p/s", "vs ring", "RSS med", "RSS max",
           "RSS sum", "rt rc", "rt overrun")
    print("%-4s %9s %4s %5s %3s %8s %13s %7s %8s %8s %8s %5s %10s" % hdr)
    print("%-4s %9s %4s %5s %3s %8s %13s %7s %8s %8s %8s %5s %10s" % (("", "", "", "", "", "", "", "", "[MiB]",
                                                                      "[MiB]", "[MiB]", "", "worst")))
    with tempfile.TemporaryDirectory() as tmp:
        for n in NS:
            ring = ring_rate(n)
            lock = scenario(tmp, n, LOCKSTEP_PERIODS * 1e-5)
            rt = scenario(tmp, n, 1.0)
            for k in sorted({1, max(1, n // 2)}):
                rc, s, rss, _, err = ftc_run(tmp, "ls-%d-%d" % (n, k), lock, ["--agents-per-process", str(k)])
                d = s.get("distributed", {})
                disc = d.get("discovery_seconds")
                rate = None if s.get("partial", True) else d.get("periods_per_second")
                mib = [r / 1024.0 for r in rss]
                rrc, rs, _, rout, rerr = ftc_run(tmp, "rt-%d-%d" % (n, k), rt, [
                    "--agents-per-process", str(k), "--mode", "realtime", "--rate", "1000", "--dt", "1e-4"])
                ratios = []
                for f in glob.glob(os.path.join(rout, "records", "*.loop.json")):
                    try:
                        with open(f) as fh:
                            ratios.append(json.load(fh)["deadline_overrun_ratio"])
                    except (OSError, ValueError, KeyError):
                        pass
                shown = "-" if disc is None else ("> 60" if disc == 0.0 and rc != 0 else "%.2f" % disc)
                print("%-4d %9s %4d %5d %3d %8s %13s %7s %8s %8s %8s %5d %10s%s" % (
                    n, "%.0f" % ring if ring else "-", k, 2 + (n if k == 1 else -(-n // k)), rc, shown,
                    "%.0f" % rate if rate else "-", "%.2f" % (rate / ring) if rate and ring else "-",
                    "%.1f" % statistics.median(mib) if mib else "-", "%.1f" % max(mib) if mib else "-",
                    "%.0f" % sum(mib) if mib else "-", rrc, "%.2f %%" % (100 * max(ratios)) if ratios else "-",
                    ("  " + (why(rc, err) or why(rrc, rerr))) if rc or rrc else ""))
                sys.stdout.flush()


if __name__ == "__main__":
    main()
