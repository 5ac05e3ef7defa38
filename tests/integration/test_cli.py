"""ftc's command line: validate, design, simulate and their errors."""
import os
import re
import subprocess
import time
import unittest

from ftc_it import FTC, SCENARIOS, FtcRun, load_json, main, read_file, run, tmpdir


class Cli(unittest.TestCase):
    def test_help(self):
        r = run([FTC, "--help"])
        self.assertEqual(r.returncode, 0)
        # Each subcommand is listed on a line of its own ("  run   run the scenario ..."): a bare
        # substring test would pass on another command's description.
        listed = re.findall(r"^\s+([a-z]+)\s{2,}\S", r.stdout, re.M)
        for sub in ("simulate", "design", "validate", "scenario", "report", "run"):
            self.assertIn(sub, listed, r.stdout)
        self.assertIn("Exit codes: 0 done", r.stdout)

    def test_version_names_the_commit(self):
        r = run([FTC, "--version"])
        self.assertEqual(r.returncode, 0, r.stderr)
        # It names a commit of the checkout ftc was built from (this test runs in that
        # checkout): git itself must know it. (Not necessarily HEAD: a build older than the
        # last commit names the commit it was built from.)
        m = re.match(r"^ftc \d+\.\d+\.\d+ \(git ([0-9a-f]{12})(-dirty)?\)$", r.stdout.strip())
        self.assertIsNotNone(m, r.stdout)
        known = subprocess.run(["git", "-C", os.path.dirname(__file__), "cat-file", "-e", m.group(1) + "^{commit}"],
                               capture_output=True, text=True)
        self.assertEqual(known.returncode, 0, "ftc --version names %s, which is no commit here" % m.group(1))

    def test_unknown_command_is_named(self):
        r = run([FTC, "frobnicate"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("unknown command 'frobnicate'", r.stderr)
        self.assertIn("simulate", r.stderr)

    def test_bad_flag_is_a_usage_error(self):
        r = run([FTC, "simulate", "--no-such-flag"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("--no-such-flag", r.stderr)

    def test_validate_paper_example(self):
        r = run([FTC, "validate", os.path.join(SCENARIOS, "paper-example.yaml")])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("valid (N = 5", r.stdout)

    def test_validate_reports_every_error_with_key_and_line(self):
        d = tmpdir("cli")
        path = os.path.join(d, "bad.yaml")
        with open(path, "w") as f:
            f.write("protocol: autonomous\nobserver:\n  alpah: 1\nsimulation:\n  dt: .nan\n")
        r = run([FTC, "validate", path])
        self.assertEqual(r.returncode, 2)
        self.assertIn("observer.alpah: unknown key", r.stderr)
        self.assertIn("(line 3)", r.stderr)
        self.assertIn("simulation.dt: must be a finite number", r.stderr)

    def test_bad_scenario_files_fail_fast_naming_key_and_line(self):
        # Each case of a bad scenario gets exit 2 within 5 s from validate and simulate alike,
        # with a message naming what is wrong and where.
        d = tmpdir("badscen")
        empty = os.path.join(d, "empty.yaml")
        open(empty, "w").close()
        big = os.path.join(d, "big.yaml")
        with open(big, "w") as f:  # 100 000 followers, 3 MB: refused before it is parsed
            f.write("followers:\n" + "  - {x: 0, v: 0, xhat: 0, vhat: 0}\n" * 100000)
        many = os.path.join(d, "many.yaml")
        with open(many, "w") as f:  # small enough to parse, over the limit on N
            f.write("followers:\n" + "  - {x: 0, v: 0, xhat: 0, vhat: 0}\n" * 1001 + "graph: {leader_links: {1: 1}}\n")
        nostate = os.path.join(d, "nostate.yaml")
        with open(nostate, "w") as f:
            f.write("followers:\n  - {x: 0, v: 0, xhat: 0, vhat: 0}\n  - {x: 1}\ngraph:\n  edges: [[1, 2]]\n"
                    "  leader_links: {1: 1}\n")
        edges = os.path.join(d, "edges.yaml")
        with open(edges, "w") as f:
            f.write("followers:\n" + "  - {x: 0, v: 0, xhat: 0, vhat: 0}\n" * 5 +
                    "graph:\n  edges:\n    - [1, 2]\n    - [2, 2]\n    - [1, 9]\n    - [2, 3, -1]\n    - [2, 1]\n"
                    "  leader_links: {1: 1, 7: 1}\n")
        cases = [(d, ["is a directory"]),
                 (empty, ["the scenario is empty"]),
                 ("/dev/null", ["is not a regular file"]),
                 (big, ["larger than 2 MiB"]),
                 (many, ["1001 followers: at most 1000", "(line 2)"]),
                 (nostate, ["followers[2].v: missing (required) (line 3)", "followers[2].xhat: missing"]),
                 (edges, ["self-loop on follower 2 (line 10)", "out of range 1..5 (line 11)",
                          "weight must be finite and > 0 (got -1) (line 12)", "duplicate edge", "(line 13)",
                          "follower 4 is not reachable", "graph.leader_links.7: follower index out of range"])]
        for path, expect in cases:
            for cmd in ("validate", "simulate"):
                t = time.monotonic()
                r = run([FTC, cmd, path, "--out", tmpdir("badscen-out")] if cmd == "simulate" else [FTC, cmd, path],
                        timeout=30)
                self.assertLess(time.monotonic() - t, 5.0, (cmd, path))
                self.assertEqual(r.returncode, 2, (cmd, path, r.stdout, r.stderr))
                for text in expect:
                    self.assertIn(text, r.stderr, (cmd, path))

    def test_an_unreachable_ssh_host_fails_with_ssh_s_own_reason(self):
        # Port 1 on loopback: nothing listens, so ssh fails at once; its words reach the user.
        d = tmpdir("ssh")
        inv = os.path.join(d, "inv.yaml")
        with open(inv, "w") as f:
            f.write("dds: {discovery: peers}\nhosts:\n  h1: {address: 127.0.0.1, launcher: ssh, ssh: nobody@127.0.0.1, "
                    "ssh_options: [-p, '1']}\nplacement: {default: h1}\n")
        t = time.monotonic()
        r = run([FTC, "run", "--hosts", inv, "--duration", "0.01", "--out", os.path.join(d, "out")], timeout=60)
        self.assertLess(time.monotonic() - t, 15.0)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("cannot prepare", r.stderr)
        self.assertIn("over ssh (exit 255): ", r.stderr)
        self.assertIn("Connection refused", r.stderr)

    def test_missing_scenario_file(self):
        r = run([FTC, "simulate", "/nonexistent.yaml"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("/nonexistent.yaml: cannot open the scenario file", r.stderr)

    def test_bad_overrides_name_the_flag(self):
        r = run([FTC, "simulate", "--protocol", "bogus"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("--protocol: 'bogus' is not one of autonomous, non-autonomous", r.stderr)
        r = run([FTC, "simulate", "--dt", "-1"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("simulation.dt: must be a finite number > 0", r.stderr)
        r = run([FTC, "simulate", "--dt", "abc"])
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("--dt", r.stderr)

    def test_bad_run_flags_say_what_is_wrong(self):
        # Rejected before any process starts, naming the flag and the problem in words.
        for flag, value, expect in [("--stale-after", "-1", "--stale-after: must be a finite number of seconds > 0, got -1"),
                                    ("--stale-after", "abc", "--stale-after: 'abc' is not a number of seconds"),
                                    ("--stall-timeout", "inf", "--stall-timeout: must be a finite number of seconds > 0"),
                                    ("--discovery-timeout", "0", "--discovery-timeout: must be a finite number of seconds > 0"),
                                    ("--heartbeat-period", "-0.1", "--heartbeat-period: must be a finite number of seconds > 0"),
                                    # a choice: the accepted spellings, from the one table of them (modes.h)
                                    ("--mode", "fast", "--mode: 'fast' is not one of lockstep, realtime"),
                                    ("--transport", "tcp", "--transport: 'tcp' is not one of auto, udp, shm"),
                                    # peers is an inventory's: ftc run has no list of peers to give
                                    ("--discovery", "peers", "--discovery: 'peers' is not one of auto, loopback, "
                                     "multicast, server"),
                                    ("--naming", "dds", "--naming: 'dds' is not one of ftc, ros2"),
                                    ("--plant", "robot", "--plant: 'robot' is not one of builtin, external"),
                                    ("--on-agent-loss", "ignore", "--on-agent-loss: 'ignore' is not one of stop, "
                                     "continue"),
                                    ("--control-lead", "7", "--control-lead: must be auto or a whole number of "
                                     "periods from 0 to 6, got '7'"),
                                    # the flag named once, every fault of the model in one line
                                    ("--network", "loss=2,delay=x", "--network: loss: 2 loses every datagram; it must be "
                                     "below 1 (100%); delay: expected a duration")]:
            r = run([FTC, "run", flag, value, "--out", tmpdir("badflag")])
            self.assertNotEqual(r.returncode, 0, flag)
            self.assertIn(expect, r.stderr, flag)
            self.assertNotIn(flag + ": " + flag, r.stderr)  # the flag is named once
            self.assertLess(len(r.stderr), 200, r.stderr)  # one line, not the range of a double

    def test_a_refused_inventory_leaves_no_run_directory(self):
        # Every error of the inventory, labelled as the inventory's, exit 2, and nothing created.
        inv = os.path.join(tmpdir("badinv"), "hosts.yaml")
        with open(inv, "w") as f:
            f.write("hosts:\n  - name: a\n    address: 127.0.0.1\n")
        out = os.path.join(tmpdir("badinv-out"), "run")
        r = run([FTC, "run", "--hosts", inv, "--out", out])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("ftc: invalid inventory: " + inv + ": hosts: expected a mapping", r.stderr)
        self.assertNotIn("invalid scenario", r.stderr)
        self.assertFalse(os.path.exists(out), "a refused inventory left " + out)

    def test_shared_memory_where_it_cannot_reach_is_refused(self):
        inv = os.path.join(tmpdir("inv"), "hosts.yaml")
        with open(inv, "w") as f:
            f.write("hosts:\n  - name: a\n    address: 127.0.0.1\n")
        for args, expect in [(["--network", "loss=0.01"], "--transport shm with --network loss=0.01: the link model "
                              "drops and delays UDP datagrams"),
                             (["--hosts", inv], "--transport shm with --hosts " + inv + ": shared memory reaches the "
                              "processes of one machine only"),
                             (["--discovery", "multicast"], "--transport shm with --discovery multicast")]:
            r = run([FTC, "run", "--transport", "shm", "--out", tmpdir("shm")] + args)
            self.assertEqual(r.returncode, 2, args)  # invalid input, before any process starts
            self.assertIn(expect, r.stderr, args)

    def test_mute_estimate_is_checked_before_anything_starts(self):
        # Each refused with the reason, exit 2, and no process started (no records written).
        for args, expect in [
                (["--mode", "realtime", "--mute-estimate", "2:1.5:1.0"],
                 "'2:1.5:1.0': FROM must be >= 0 and below TO (I:FROM:TO, seconds)"),
                (["--mode", "realtime", "--mute-estimate", "9:1:2"],
                 "--mute-estimate 9:1:2 with the scenario's N = 5: follower 9 is out of range"),
                (["--mute-estimate", "2:1:2"], "conflicting options: --mute-estimate 2:1:2 with --mode lockstep")]:
            out = tmpdir("badmute")
            r = run([FTC, "run"] + args + ["--out", out])
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn(expect, r.stderr)
            self.assertFalse(os.path.exists(os.path.join(out, "records", "leader.bin")), args)

    def test_heartbeat_period_reaches_every_agent(self):
        # Every agent is started with the flag, and takes it: one that refused it would exit at
        # once and the run would not complete.
        r = FtcRun(["--duration", "0.02", "--heartbeat-period", "0.02"])
        try:
            for name, pid in r.pids().items():
                try:
                    with open("/proc/%d/cmdline" % pid, "rb") as f:
                        argv = f.read().split(b"\0")
                except FileNotFoundError:
                    argv = [b""]
                if argv == [b""]:
                    continue  # already done (or a zombie): the completed run below shows it took the flag
                self.assertIn(b"--heartbeat-period", argv, name)
                self.assertEqual(argv[argv.index(b"--heartbeat-period") + 1], b"0.02", name)
            self.assertEqual(r.wait(120), 0, r.stderr)
        finally:
            r.kill()
        self.assertFalse(load_json(os.path.join(r.out, "summary.json"))["partial"])

    def test_design_reports_theorem_gains(self):
        r = run([FTC, "design"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("kappa_x = 95.48", r.stdout)
        self.assertIn("kappa_v = 859.37", r.stdout)
        self.assertNotIn("FAIL", r.stdout)

    def test_design_flags_the_printed_gains(self):
        d = tmpdir("cli")
        path = os.path.join(d, "printed.yaml")
        with open(path, "w") as f:
            f.write("observer:\n  kappa_x: 3.53\n  kappa_v: 31.82\n  zeta_v: 0.0678\n")
        r = run([FTC, "design", path])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("[FAIL] kappa_v zeta_v >= u0max", r.stdout)
        self.assertIn("[FAIL] kappa_v >= N gamma(rho) / (lambda_min T_c1)", r.stdout)
        self.assertIn("WARNING: some theorem conditions do not hold", r.stdout)

    def test_simulate_writes_trajectory_and_summary(self):
        out = tmpdir("sim")
        r = run([FTC, "simulate", "--duration", "0.2", "--out", out])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("s(v~) observer vel.", r.stdout)
        lines = read_file(os.path.join(out, "trajectory.csv")).splitlines()
        self.assertTrue(lines[0].startswith("t,x0,v0,x1,x2,x3,x4,x5,v1"))
        self.assertEqual(len(lines), 1 + 201)
        s = load_json(os.path.join(out, "summary.json"))
        self.assertFalse(s["partial"])
        self.assertEqual(s["mode"], "simulate")
        self.assertAlmostEqual(s["settling_time"]["observer_velocity"], 0.0099, places=4)
        self.assertTrue(s["bounds_met"]["observer_velocity"])

    def test_divergence_is_reported_and_marked_partial(self):
        out = tmpdir("div")
        r = run([FTC, "simulate", "--dt", "1e-3", "--duration", "1", "--out", out])
        self.assertEqual(r.returncode, 3)
        self.assertIn("diverged at t = ", r.stderr)
        s = load_json(os.path.join(out, "summary.json"))
        self.assertTrue(s["partial"])
        self.assertIn("diverged", s["partial_reason"])
        for line in read_file(os.path.join(out, "trajectory.csv")).splitlines()[1:]:
            self.assertNotIn("nan", line.lower())
            self.assertNotIn("inf", line.lower())


if __name__ == "__main__":
    main()
