#!/usr/bin/env python3
"""Writes a scenario with N followers on a ring (each follower has two neighbours, the
leader is linked to follower 1): the topology of the raw DDS ring baseline.
Usage: make_scenario.py N [DURATION] [EXTRA_YAML] [DIMENSION]. With DIMENSION d > 1 every axis
is a copy of the scalar problem (the same starts, inputs and disturbances on each axis)."""
import sys

n = int(sys.argv[1])
duration = float(sys.argv[2]) if len(sys.argv) > 2 else 0.03
extra = sys.argv[3] if len(sys.argv) > 3 else ""
d = int(sys.argv[4]) if len(sys.argv) > 4 else 1


def axes(value):
    return value if d == 1 else "[" + ", ".join([value] * d) + "]"


edges = ", ".join("[%d, %d]" % (i, i % n + 1) for i in range(1, n + 1)) if n > 2 else "[1, 2]"
print("name: ring-%d" % n)
if d > 1:
    print("dimension: %d" % d)
    print("leader:\n  x: %s\n  v: %s\n  input: %s\n  u_max: 4.0" %
          (axes("-1.0"), axes("0.0"), axes("{type: cosine, amplitude: 4.0, omega: 2.0}")))
print("graph:\n  edges: [%s]\n  leader_links: {1: 1.0}" % edges)
print("followers:")
for i in range(1, n + 1):
    print("  - {x: %s, v: %s, xhat: %s, vhat: %s, disturbance: %s, delta: 1.0}"
          % (axes("%.1f" % (i - n / 2.0)), axes("0.0"), axes("%.1f" % (-i / 2.0)), axes("0.0"),
             axes("{type: sine, amplitude: 1.0, omega: 40.0, phase: %.1f}" % (0.1 * i))))
print("simulation:\n  dt: 1.0e-5\n  duration: %g" % duration)
if extra:
    print(extra)
