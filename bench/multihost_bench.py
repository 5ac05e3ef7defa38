#!/usr/bin/env python3
"""Lock-step across hosts, plain and with DDS Security (docs/security.md, "The cost"): the paper's
example on the three network-namespace hosts of tests/integration/test_multihost.py (leader
and plant on h1, followers 1-2 on h2 and 3-5 on h3, initial peers, joined by a bridge), ROUNDS
rounds alternating plain and secure runs of SECONDS of simulated time (1e-5 s periods).

For each run: periods/s (summary.json) and every agent's resends (a period that waited writes
its last samples again, docs/dds.md "Loss"; off loopback lock-step is best effort and repaired
by them). Then the medians and secure/plain. Needs root: it creates the namespaces and deletes
them, also when it fails; no datagram leaves them.

Usage: bench/multihost_bench.py BIN_DIR [ROUNDS] [SECONDS]   (defaults 3 0.01)"""
import os
import statistics
import subprocess
import sys

BIN = os.path.abspath(sys.argv[1])
ROUNDS = int(sys.argv[2]) if len(sys.argv) > 2 else 3
SECONDS = sys.argv[3] if len(sys.argv) > 3 else "0.01"
os.environ["FTC_BIN"] = BIN
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "integration"))
import test_multihost as hosts  # noqa: E402  (the namespaces and the inventory of the test)
from ftc_it import tmpdir  # noqa: E402  (removed at exit)
import run_figures  # noqa: E402  (bench/run_figures.py: rate and resends of a run)


def one_run(keys):
    d = tmpdir("bench-mh")
    inv = os.path.join(d, "inventory.yaml")
    hosts.inventory(inv, "peers", None, keys)
    out = os.path.join(d, "run")
    r = subprocess.run(["ip", "netns", "exec", hosts.HOSTS[0], os.path.join(BIN, "ftc"), "run", "--duration", SECONDS,
                        "--hosts", inv, "--out", out, "--no-progress", "--discovery-timeout", "30"],
                       capture_output=True, text=True, timeout=1800)
    return run_figures.rate(out), run_figures.resends(out), r.returncode


def main():
    if os.geteuid() != 0:
        sys.exit("multihost_bench: network namespaces need root")
    hosts.setup_net()
    try:
        keys = os.path.join(tmpdir("bench-mh-keys"), "keys")
        subprocess.run([os.path.join(BIN, "ftc"), "security", "init", keys], check=True, capture_output=True)
        print("== Lock-step on 3 namespace hosts, paper example, %s s of 1e-5 s periods, %d rounds alternated =="
              % (SECONDS, ROUNDS))
        print("%-6s %-7s %10s %9s %4s" % ("round", "mode", "periods/s", "resends", "rc"))
        rates = {"plain": [], "secure": []}
        for rnd in range(1, ROUNDS + 1):
            for mode in ("plain", "secure"):
                rate, res, rc = one_run(keys if mode == "secure" else None)
                print("%-6d %-7s %10s %9d %4d" % (rnd, mode, "incomplete" if rate is None else "%.0f" % rate, res, rc),
                      flush=True)
                if rate is not None:
                    rates[mode].append(rate)
    finally:
        hosts.teardown_net()
    if rates["plain"] and rates["secure"]:
        p, s = statistics.median(rates["plain"]), statistics.median(rates["secure"])
        print("median: plain %.0f periods/s, secure %.0f periods/s: secure/plain = %.2f" % (p, s, s / p))


if __name__ == "__main__":
    main()
