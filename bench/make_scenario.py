#!/usr/bin/env python3
"""Writes a scenario with N followers on a ring (each follower has two neighbours, the
leader is linked to follower 1): the topology of the raw DDS ring baseline."""
import sys

n = int(sys.argv[1])
duration = float(sys.argv[2]) if len(sys.argv) > 2 else 0.03
extra = sys.argv[3] if len(sys.argv) > 3 else ""
edges = ", ".join("[%d, %d]" % (i, i % n + 1) for i in range(1, n + 1)) if n > 2 else "[1, 2]"
print("name: ring-%d" % n)
print("graph:\n  edges: [%s]\n  leader_links: {1: 1.0}" % edges)
print("followers:")
for i in range(1, n + 1):
    print("  - {x: %.1f, v: 0.0, xhat: %.1f, vhat: 0.0, disturbance: {type: sine, amplitude: 1.0, omega: 40.0, phase: %.1f}, delta: 1.0}"
          % (i - n / 2.0, -i / 2.0, 0.1 * i))
print("simulation:\n  dt: 1.0e-5\n  duration: %g" % duration)
if extra:
    print(extra)
