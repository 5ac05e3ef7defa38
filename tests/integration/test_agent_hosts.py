"""Agent hosts (docs/processes.md, "Agent hosts"): `ftc run --agents-per-process K` runs the
followers K to an ftc-agents process, on one participant each. Lock-step must still write the
very bytes `ftc simulate` writes; run.json, the summary and the messages must still speak of
agents, each in its host; a host that dies names its agents; real time must converge as with
one process per agent; and `ftc-agents --agents` must refuse a list it cannot run, naming the
item."""
import os
import signal
import subprocess
import sys
import unittest

from ftc_it import BIN, FTC, FtcRun, assert_all_gone, load_json, main, read_file, run, run_json, tmpdir, wait_for

SHORT = ["--duration", "0.05"]  # 5001 lock-step periods of the paper's example


class AgentHosts(unittest.TestCase):
    def simulate(self, args):
        out = tmpdir("hosts-sim")
        self.assertEqual(run([FTC, "simulate"] + args + ["--out", out, "--quiet"]).returncode, 0)
        return read_file(os.path.join(out, "trajectory.csv"))

    def test_lockstep_in_hosts_equals_simulate(self):
        expected = self.simulate(SHORT)
        for k, hosts in ((2, ["agents-1-2", "agents-3-4", "agents-5"]), (5, ["agents-1-5"])):
            with self.subTest(k=k):
                out = tmpdir("hosts-%d" % k)
                r = run([FTC, "run"] + SHORT + ["--agents-per-process", str(k), "--out", out, "--no-progress"])
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertEqual(expected, read_file(os.path.join(out, "trajectory.csv")),
                                 "K = %d: the trajectory differs from ftc simulate's" % k)
                j = run_json(out)
                self.assertEqual(sorted(j["pids"]), sorted(["leader", "plant"] + hosts))
                self.assertEqual(j["agents"]["follower-1"], hosts[0])
                self.assertEqual(j["agents"]["follower-5"], hosts[-1])
                self.assertEqual(j["agents"]["plant"], "plant")
                # Each agent keeps its record; each process its log.
                for i in range(1, 6):
                    self.assertTrue(os.path.isfile(os.path.join(out, "records", "follower-%d.bin" % i)))
                for h in hosts:
                    self.assertIn("agents on one participant", read_file(os.path.join(out, "logs", h + ".log")))
                s = load_json(os.path.join(out, "summary.json"))
                names = [p["name"] for p in s["processes"]]
                self.assertEqual(names, ["leader"] + ["follower-%d" % i for i in range(1, 6)] + ["plant"])
                f5 = s["processes"][5]
                self.assertIn("in " + hosts[-1], f5["host"])
                self.assertEqual(f5["pid"], j["pids"][hosts[-1]])
                self.assertIn("agent hosts", r.stderr)

    def test_200_followers_in_two_hosts_equal_simulate(self):
        # The 200-follower ring (bench/make_scenario.py), 200 periods, in two hosts of 100: four
        # participants where one process per agent needs 202 (which did not discover in 150 s).
        d = tmpdir("hosts-200")
        sc = os.path.join(d, "ring-200.yaml")
        with open(sc, "w") as f:
            f.write(run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench",
                                                  "make_scenario.py"), "200", "0.002"]).stdout)
        sim = os.path.join(d, "simulate")
        self.assertEqual(run([FTC, "simulate", sc, "--scheme", "implicit", "--out", sim, "--quiet"]).returncode, 0)
        out = os.path.join(d, "run")
        r = run([FTC, "run", sc, "--scheme", "implicit", "--agents-per-process", "100", "--out", out,
                 "--no-progress", "--quiet", "--discovery-timeout", "120"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(read_file(os.path.join(sim, "trajectory.csv")), read_file(os.path.join(out, "trajectory.csv")))
        self.assertEqual(sorted(run_json(out)["pids"]), ["agents-1-100", "agents-101-200", "leader", "plant"])

    def test_the_plant_joins_a_host(self):
        # ftc-agents runs the leader and the plant too: here the plant, standing in for an
        # external one (--plant external), beside one host of all five followers.
        expected = self.simulate(SHORT)
        d = tmpdir("hosts-plant")
        r = FtcRun(SHORT + ["--plant", "external", "--agents-per-process", "5"], os.path.join(d, "run"))
        plant = None
        try:
            j = wait_for(lambda: (run_json(r.out) or {}).get("external"), 30, "run.json naming the external plant")
            argv = j["plant"]["argv"]
            argv = [argv[0].replace("ftc-plant", "ftc-agents")] + argv[1:] + ["--agents", "plant"]
            with open(os.path.join(d, "plant.log"), "w") as log:
                plant = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT)
            self.assertEqual(r.wait(300), 0, r.stdout + r.stderr)
            self.assertEqual(plant.wait(timeout=30), 0)
        finally:
            r.kill()
            if plant is not None and plant.poll() is None:
                plant.kill()
                plant.wait()
        self.assertEqual(expected, read_file(os.path.join(r.out, "trajectory.csv")))
        self.assertIn("agents-plant: 1 agents on one participant: plant", read_file(os.path.join(d, "plant.log")))

    def test_divergence_in_a_host_names_an_agent(self):
        # dt = 1e-3 diverges at period 3 (test_cli's divergence case); whichever agent sees it
        # first, the reason names that agent, never only its host.
        out = tmpdir("hosts-div")
        r = run([FTC, "run", "--dt", "1e-3", "--duration", "1", "--agents-per-process", "2", "--out", out,
                 "--no-progress"])
        self.assertEqual(r.returncode, 3, r.stderr)
        s = load_json(os.path.join(out, "summary.json"))
        self.assertTrue(s["partial"])
        reason = s["partial_reason"]
        self.assertRegex(reason, r"^(follower-[1-5]|plant|leader) failed: ")
        self.assertNotIn("agents-", reason.split(":")[0])

    def test_killed_host_names_its_agents(self):
        r = FtcRun(["--duration", "2", "--agents-per-process", "2"])
        pids = r.pids()
        r.wait_running(200)
        os.kill(pids["agents-3-4"], signal.SIGKILL)
        self.assertEqual(r.wait(120), 3)
        s = r.summary()
        self.assertTrue(s["partial"])
        self.assertRegex(s["partial_reason"], r"follower-[34] \(pid \d+, in agents-3-4\) killed by signal 9")
        self.assertIn("see logs/agents-3-4.log", s["partial_reason"])
        assert_all_gone(self, pids)

    def test_realtime_in_hosts_converges(self):
        # The paper's example at 1 kHz, followers 1-3 and 4-5 in two hosts, each host's loops on
        # one thread. Tolerance as in test_hostile: clean runs give 2e-3..6.6e-3, a loaded
        # machine 0.02; 0.05 is below any failure seen (0.156 and above).
        args = ["--mode", "realtime", "--rate", "1000", "--duration", "2.0", "--tolerance", "1e-2",
                "--agents-per-process", "3"]
        out = tmpdir("hosts-rt")
        r = run([FTC, "run"] + args + ["--out", out, "--no-progress"])
        s = load_json(os.path.join(out, "summary.json"))
        if r.returncode == 3 and "overloaded" in s["partial_reason"]:  # a busy machine: once more at 500 Hz
            out = tmpdir("hosts-rt500")
            r = run([FTC, "run"] + args[:2] + ["--rate", "500"] + args[4:] + ["--out", out, "--no-progress"])
            s = load_json(os.path.join(out, "summary.json"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertFalse(s["partial"], s.get("partial_reason"))
        self.assertLess(s["steady_state"]["velocity"], 0.05, s["steady_state"])
        self.assertIn("one thread", read_file(os.path.join(out, "logs", "agents-1-3.log")))
        for i in range(1, 6):  # each follower's own loop statistics
            self.assertTrue(os.path.isfile(os.path.join(out, "records", "follower-%d.loop.json" % i)))

    def test_a_muted_follower_in_a_host_cuts_its_links_only(self):
        # --mute-estimate with agent hosts: the host of followers 1-3 mutes follower 1 alone, so
        # the links from 1 (to 3, 4 and 5 in the paper's graph) drop at 1.0 s and come back at
        # 1.5 s, and no link from 2 or 3, its host mates, drops. Bounds as in test_realtime's
        # cut-link test: absent once the last sample is older than --stale-after (50 periods).
        for rate in (1000, 500):  # a busy machine (overloaded, rc 3): once more at 500 Hz
            out = tmpdir("hosts-mute-%d" % rate)
            r = run([FTC, "run", "--mode", "realtime", "--rate", str(rate), "--duration", "2.5",
                     "--agents-per-process", "3", "--mute-estimate", "1:1.0:1.5", "--out", out, "--no-progress"])
            s = load_json(os.path.join(out, "summary.json"))
            if not (r.returncode == 3 and "overloaded" in s["partial_reason"]):
                break
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertFalse(s["partial"], s.get("partial_reason"))
        cut = {o["process"]: o for o in s["link_outages"] if o["input"] == "ftc/est/1"}
        self.assertEqual(set(cut), {"follower-3", "follower-4", "follower-5"}, s["link_outages"])
        at = lambda t_ms: t_ms * rate // 1000  # the period of t_ms
        for o in cut.values():
            self.assertTrue(at(1000) <= o["dropped_period"] <= at(1060), o)
            self.assertTrue(at(1500) <= o["back_period"] <= at(1560), o)
        others = [o for o in s["link_outages"] if o["input"] in ("ftc/est/2", "ftc/est/3")]
        self.assertEqual(others, [], "a host mate of the muted follower was muted too")

    def test_bad_agent_lists_are_refused(self):
        d = tmpdir("hosts-bad")  # a run directory: the scenario of N = 5
        with open(os.path.join(d, "scenario.yaml"), "w") as f:
            f.write(read_file(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scenarios",
                                           "paper-example.yaml")))
        for bad, what in (("3,9", "'9' is not a follower of N = 5"), ("2-1", "'2-1': the range runs backwards"),
                          ("1,1-2", "names follower 1 twice"), ("1,,2", "an empty item"), ("x", "'x' is not a follower")):
            with self.subTest(bad=bad):
                r = run([os.path.join(BIN, "ftc-agents"), "--run-dir", d, "--agents", bad])
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertIn(what, r.stderr)
        r = run([FTC, "run", "--agents-per-process", "2", "--on-agent-loss", "continue", "--mode", "realtime",
                 "--out", tmpdir("hosts-bad-run")])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("--agents-per-process 2 with --on-agent-loss continue", r.stderr)


if __name__ == "__main__":
    main()
