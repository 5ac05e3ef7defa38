"""`ftc run --mode lockstep` computes exactly what `ftc simulate` computes: the same
trajectory.csv to the last bit (17 significant digits, byte-equal files) and the same metrics,
with N + 2 agent processes, each follower subscribed only to its neighbours' topics."""
import os
import time
import re
import unittest

from ftc_it import FTC, SCENARIOS, FtcRun, load_json, main, read_file, run, shm_entries, tmpdir

WEIGHTED = """
name: weighted-4
protocol: non-autonomous
leader:
  x: 0.5
  v: -1.0
  input: {type: piecewise, segments: [{value: 1.0, until: 0.01}, {value: -2.0, until: 0.02}, {value: 0.5}]}
graph:
  edges: [[1, 2, 0.5], [2, 3, 2.0], [3, 4, 1.5], [1, 4]]
  leader_links: {3: 2.0}
followers:
  - {x: 3.0, v: 1.0, xhat: 0.0, vhat: 0.0, disturbance: {type: cosine, amplitude: 0.5, omega: 7.0}}
  - {x: -2.0, v: 0.0, xhat: 1.0, vhat: -1.0}
  - {x: 1.0, v: 2.0, xhat: -1.0, vhat: 2.0, disturbance: 0.3}
  - {x: 0.0, v: -3.0, xhat: 2.0, vhat: 1.0}
simulation:
  dt: 1.0e-5
  duration: 0.03
  sample_period: 1.0e-4
"""

IMPLICIT = """
simulation:
  scheme: implicit
  dt: 1.0e-4
  period: 1.0e-3
  duration: 0.8
  sample_period: 1.0e-3
"""

# Three graphs in 0.03 s (graph.schedule): the paper's, a path heard by 3 only from 0.01 s, a
# star around 5 from 0.02 s. Follower 2 hears 1 only in the second, 4 hears the leader in none.
SWITCHING = """
name: switching-3
graph:
  edges: [[1, 3], [1, 4], [1, 5], [2, 5]]
  leader_links: {1: 1.0, 2: 1.0}
  schedule:
    - {from: 0.01, edges: [[1, 2], [2, 3], [3, 4], [4, 5]], leader_links: {3: 1.0}}
    - {from: 0.02, edges: [[5, 1], [5, 2], [5, 3], [5, 4]], leader_links: {5: 1.0, 1: 1.0}}
followers:
  - {x: -10.0, v: 0.0, xhat: -5.81, vhat: 5.57, disturbance: {type: sine, amplitude: 1.0, omega: 40.0, phase: 0.1}}
  - {x: -5.0, v: 0.0, xhat: -7.82, vhat: -6.42, disturbance: {type: sine, amplitude: 1.0, omega: 40.0, phase: 0.2}}
  - {x: 0.0, v: 0.0, xhat: 4.57, vhat: 4.91, disturbance: {type: sine, amplitude: 1.0, omega: 40.0, phase: 0.3}}
  - {x: 5.0, v: 0.0, xhat: 9.22, vhat: 8.39, disturbance: {type: sine, amplitude: 1.0, omega: 40.0, phase: 0.4}}
  - {x: 10.0, v: 0.0, xhat: 5.94, vhat: -7.87, disturbance: {type: sine, amplitude: 1.0, omega: 40.0, phase: 0.5}}
simulation:
  duration: 0.03
  sample_period: 1.0e-4
"""


class LockstepEqualsSimulate(unittest.TestCase):
    def compare(self, args, scenario_text=None, n=5, run_args=()):
        d = tmpdir("eq")
        scen = []
        if scenario_text is not None:
            path = os.path.join(d, "scenario.yaml")
            with open(path, "w") as f:
                f.write(scenario_text)
            scen = [path]
        sim_out = os.path.join(d, "simulate")
        r = run([FTC, "simulate"] + scen + args + ["--out", sim_out, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        lock = FtcRun(scen + args + ["--mode", "lockstep"] + list(run_args), os.path.join(d, "lockstep"))
        rc = lock.wait()
        self.assertEqual(rc, 0, lock.stderr)
        a = read_file(os.path.join(sim_out, "trajectory.csv"))
        b = read_file(os.path.join(lock.out, "trajectory.csv"))
        self.assertGreater(len(a.splitlines()), 10)
        self.assertEqual(a, b, "lock-step trajectory differs from simulate")
        sa = load_json(os.path.join(sim_out, "summary.json"))
        sb = lock.summary()
        for key in ("settling_time", "steady_state", "bounds_met", "gains", "periods_recorded"):
            self.assertEqual(sa[key], sb[key], key)
        self.assertEqual(sb["mode"], "lockstep")
        self.assertFalse(sb["partial"])
        procs = sb["processes"]
        self.assertEqual(len(procs), n + 2)
        self.assertEqual(len({p["pid"] for p in procs}), n + 2)
        self.assertTrue(all(p["exit"] == "exited with code 0" for p in procs), procs)
        return lock

    def assert_subscriptions(self, lock, expected):
        """Each follower i of `expected` logged that it subscribes to exactly these topics."""
        for i, topics in expected.items():
            log = read_file(os.path.join(lock.out, "logs", "follower-%d.log" % i))
            m = re.search(r"subscribes to (.*)$", log, re.M)
            self.assertIsNotNone(m, log)
            self.assertEqual(m.group(1).strip(), topics)

    def test_autonomous_paper_example(self):
        lock = self.compare(["--duration", "0.03"])
        # Each follower reads only its neighbours' estimates (edges 1-3, 1-4, 1-5, 2-5; b1 = b2 = 1).
        expected = {1: "ftc/est/3 ftc/est/4 ftc/est/5 ftc/plant/1 ftc/leader", 2: "ftc/est/5 ftc/plant/2 ftc/leader",
                    3: "ftc/est/1 ftc/plant/3", 4: "ftc/est/1 ftc/plant/4", 5: "ftc/est/1 ftc/est/2 ftc/plant/5"}
        self.assert_subscriptions(lock, expected)

    def test_shared_memory_by_default_and_udp_on_request(self):
        # A run whose processes all share this machine sends its data through Fast DDS's
        # shared-memory transport (segments in /dev/shm while it runs, none after); --transport
        # udp keeps UDP alone (no segment at all). Both are simulate's, bit for bit.
        for transport, want_segments in (("auto", True), ("udp", False)):
            shm_before = shm_entries()
            seen = set()
            d = tmpdir("eq")
            sim_out = os.path.join(d, "simulate")
            r = run([FTC, "simulate", "--duration", "0.3", "--out", sim_out, "--quiet"])
            self.assertEqual(r.returncode, 0, r.stderr)
            lock = FtcRun(["--duration", "0.3", "--transport", transport], os.path.join(d, "lockstep"))
            lock.pids()
            while lock.proc.poll() is None:
                seen |= {e for e in shm_entries() - shm_before if e.startswith("fastrtps_")}
                time.sleep(0.05)
            self.assertEqual(lock.wait(), 0, lock.stderr)
            self.assertEqual(read_file(os.path.join(sim_out, "trajectory.csv")),
                             read_file(os.path.join(lock.out, "trajectory.csv")), transport)
            self.assertEqual(lock.summary()["distributed"]["transport"], "shm" if want_segments else "udp")
            self.assertEqual(bool(seen), want_segments, "%s: /dev/shm entries during the run: %s" % (transport, seen))
            self.assertEqual(shm_entries() - shm_before, set(), transport)

    def test_through_a_local_discovery_server(self):
        # `--discovery server`: ftc starts a Discovery Server on 127.0.0.1 (a free port), the agents
        # discover through it, and the run is still simulate's, bit for bit. The server is gone
        # afterwards (stopped with SIGINT: the only signal on which it removes its /dev/shm
        # segments), and its port was on loopback.
        shm_before = shm_entries()
        lock = self.compare(["--duration", "0.03"], run_args=["--discovery", "server"])
        self.assertEqual(shm_entries() - shm_before, set())
        s = lock.summary()
        self.assertEqual(s["distributed"]["discovery"], "server")
        log = read_file(os.path.join(lock.out, "logs", "discovery-server.log"))
        # It ran from the profile ftc wrote (discovery-server.xml: larger receive buffers), as a
        # server: a profile without <discoveryProtocol> had made it a SIMPLE participant.
        self.assertIn("Participant Type:   SERVER", log)
        self.assertIn("<receiveBufferSize>", read_file(os.path.join(lock.out, "discovery-server.xml")))
        m = re.search(r"Server Addresses:\s+UDPv4:\[127\.0\.0\.1\]:(\d+)", log)
        self.assertIsNotNone(m, log)
        left = run(["pgrep", "-f", "fast-discovery-server .*-p %s" % m.group(1)])
        self.assertNotEqual(left.returncode, 0, "the discovery server outlived the run: " + left.stdout)

    def test_directed_graph(self):
        # scenarios/directed-example.yaml: [i, j] = i hears j. Edges [3,1] [4,3] [5,4] [5,2] [1,5],
        # b1 = b2 = 1: each follower subscribes to the estimates of those it hears, not to those
        # that hear it, and the run is still simulate's, bit for bit.
        lock = self.compare([os.path.join(SCENARIOS, "directed-example.yaml"), "--duration", "0.03"])
        expected = {1: "ftc/est/5 ftc/plant/1 ftc/leader", 2: "ftc/plant/2 ftc/leader", 3: "ftc/est/1 ftc/plant/3",
                    4: "ftc/est/3 ftc/plant/4", 5: "ftc/est/2 ftc/est/4 ftc/plant/5"}
        self.assert_subscriptions(lock, expected)
        s = lock.summary()
        # No theorem covers a directed graph: bounds_met is null with the reason, whatever the run did.
        self.assertEqual(s["bounds_met"], {"observer_velocity": None, "observer_position": None, "tracking": None,
                                           "all": None})
        self.assertIn("directed", s["bounds_met_reason"])
        self.assertFalse(s["conditions_hold"])

    def test_formation_platoon(self):
        # scenarios/formation-platoon.yaml: offsets d_i = -i m. The controllers act on x_i - d_i,
        # the observers are untouched, and lock-step is still simulate's, bit for bit. Implicit at
        # 1 kHz so that tracking settles within a short run (2000 periods).
        lock = self.compare([os.path.join(SCENARIOS, "formation-platoon.yaml"), "--scheme", "implicit", "--period",
                             "1e-3", "--dt", "1e-4", "--duration", "2", "--tolerance", "1e-2"])
        s = lock.summary()
        self.assertEqual(s["formation_offsets"], [-1.0, -2.0, -3.0, -4.0, -5.0])
        self.assertIsNotNone(s["settling_time"]["tracking"])
        # Independent of ftc's meters: the last row of trajectory.csv has x_i - x0 = d_i.
        rows = read_file(os.path.join(lock.out, "trajectory.csv")).splitlines()
        head, last = rows[0].split(","), [float(v) for v in rows[-1].split(",")]
        col = {name: k for k, name in enumerate(head)}
        for i in range(1, 6):
            self.assertAlmostEqual(last[col["x%d" % i]] - last[col["x0"]], -float(i), delta=1e-2)

    def test_switching_schedule_of_three_graphs(self):
        lock = self.compare([], SWITCHING)
        # Each follower reads the union of its neighbours over the three graphs.
        expected = {1: "ftc/est/2 ftc/est/3 ftc/est/4 ftc/est/5 ftc/plant/1 ftc/leader",
                    2: "ftc/est/1 ftc/est/3 ftc/est/5 ftc/plant/2 ftc/leader",
                    4: "ftc/est/1 ftc/est/3 ftc/est/5 ftc/plant/4"}
        self.assert_subscriptions(lock, expected)
        s = lock.summary()
        self.assertEqual([w["period"] for w in s["graph_switches"]], [1000, 2000])
        # The bounds count from the last switch (docs/switching.md): 0.02 + T_c1 = 0.12 s.
        self.assertAlmostEqual(s["bound"]["observer_velocity"], 0.12, places=12)

    def test_non_autonomous_paper_example(self):
        self.compare(["--protocol", "non-autonomous", "--duration", "0.03"])

    def test_weighted_graph_piecewise_leader(self):
        self.compare([], WEIGHTED, n=4)

    def test_implicit_scheme_sampled_data(self):
        self.compare([], IMPLICIT)


if __name__ == "__main__":
    main()
