#!/usr/bin/env python3
"""Discovery at scale (issue 17): the N-follower ring (bench/make_scenario.py) in lock-step (1000
periods, implicit scheme) under simple discovery on loopback (`--discovery loopback`) and under
a local Discovery Server (`--discovery server`, which `ftc run` starts on 127.0.0.1), with one
agent per process (K = 1) and with the followers in two agent hosts (K = N/2), one run each.

For each N, K and discovery it prints the exit code, the discovery time (launch to every process
matched, as `ftc run` measured it), periods/s, and the resident memory of the processes (the peak
of each, sampled every 0.2 s): median and largest per process. K = 1 is left out above
`--max-k1` followers (default 100): with Fast DDS's port mapping (7400 + 250 D + 10 + 2 p), a run
of more than about 120 participants runs into the next domain's ports (docs/dds.md).

Usage: bench/discovery_bench.py BIN_DIR [N ...]   (default N: 20 50 100 200)
Everything stays on 127.0.0.1. A run is given 60 s to discover."""
import os
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import scale_bench as sb  # noqa: E402  (its helpers: the scenario, one run, its RSS)

MAX_K1 = 100
NS = [int(a) for a in sys.argv[2:]] or [20, 50, 100, 200]


def main():
    import tempfile
    print("== Discovery at scale: the N ring in lock-step, 1000 periods, simple discovery vs a local Discovery Server ==")
    print("%-4s %4s %5s %-9s %3s %9s %13s %8s %8s" % ("N", "K", "procs", "discovery", "rc", "disc [s]", "lock-step p/s",
                                                     "RSS med", "RSS max"))
    with tempfile.TemporaryDirectory() as tmp:
        for n in NS:
            path = sb.scenario(tmp, n, sb.LOCKSTEP_PERIODS * 1e-5)
            for k in sorted({1, max(1, n // 2)}):
                if k == 1 and n > MAX_K1:
                    continue
                for mode in ("loopback", "server"):
                    rc, s, rss, _, err = sb.ftc_run(tmp, "d-%d-%d-%s" % (n, k, mode), path,
                                                    ["--agents-per-process", str(k), "--discovery", mode])
                    d = s.get("distributed", {})
                    disc = d.get("discovery_seconds")
                    rate = None if s.get("partial", True) else d.get("periods_per_second")
                    mib = [r / 1024.0 for r in rss]
                    shown = "-" if disc is None else ("> 60" if disc == 0.0 and rc != 0 else "%.2f" % disc)
                    print("%-4d %4d %5d %-9s %3d %9s %13s %8s %8s%s" % (
                        n, k, 2 + (n if k == 1 else -(-n // k)), "simple" if mode == "loopback" else "server", rc,
                        shown, "%.0f" % rate if rate else "-", "%.1f" % statistics.median(mib) if mib else "-",
                        "%.1f" % max(mib) if mib else "-", ("  " + sb.why(rc, err)) if rc else ""))
                    sys.stdout.flush()


main()
