"""`ftc run --mode realtime` on localhost converges and reports sane loop statistics. CI
machines are noisy: this asserts convergence and sanity, not tight timings (the benchmark
measures those)."""
import csv
import os
import signal
import subprocess
import time
import unittest

from ftc_it import BIN, FTC, SCENARIOS, FtcRun, main, read_file, run, tmpdir, tracking_errors, worst_wake_late_ms


class Realtime(unittest.TestCase):
    def test_converges_with_loop_statistics(self):
        r = FtcRun(["--mode", "realtime", "--rate", "500", "--duration", "2", "--tolerance", "0.3"])
        rc = r.wait(180)
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        self.assertFalse(s["partial"], s.get("partial_reason"))
        self.assertEqual(s["mode"], "realtime")
        self.assertEqual(s["scheme"], "implicit")
        self.assertAlmostEqual(s["period"], 0.002)
        self.assertEqual(s["periods_recorded"], 1001)
        # Converged: tracking within 0.3 before the end, steady-state errors well below the
        # initial ones (10 m, 8 m/s). Loose on purpose: late samples on a loaded 2-core machine
        # cost up to ~0.1 m/s (bench/realtime_bench.sh measures the real figures).
        self.assertIsNotNone(s["settling_time"]["tracking"])
        self.assertLess(s["settling_time"]["tracking"], 2.0)
        self.assertLess(s["steady_state"]["position"], 0.1)
        self.assertLess(s["steady_state"]["velocity"], 1.0)
        # Loop statistics for every process.
        loops = [p["loop"] for p in s["processes"] if "loop" in p]
        self.assertEqual(len(loops), 7)
        for loop in loops:
            self.assertEqual(loop["periods"], 1001)
            self.assertGreaterEqual(loop["jitter_us"]["p50"], 0.0)
            self.assertLess(loop["jitter_us"]["p99"], 20000.0)
            self.assertLess(loop["deadline_overrun_ratio"], 0.5)
            self.assertGreater(len(loop["inputs"]), 0)
            for name, v in loop["inputs"].items():
                # Most samples of a period arrive within its window even on a loaded machine
                # (here: 0-1 % late); a broken schedule or period matching makes nearly all late.
                self.assertLess(v["stale"] + v["missing"], 0.25 * loop["periods"], name)
        # Each process also leaves its per-period timeline, one row per period.
        for p in s["processes"]:
            rows = read_file(os.path.join(r.out, "records", p["name"] + ".timeline.csv")).splitlines()
            self.assertEqual(rows[0], "k,wake_late_us,input_wait_us,compute_us,late_inputs")
            self.assertEqual(len(rows), 1 + 1001, p["name"])
        self.assertIn("deadline_overrun_ratio", s["loop"])
        self.assertIn("overloaded", s["loop"])
        self.assertIn("jitter_p99_us", s["loop"])
        rows = read_file(os.path.join(r.out, "trajectory.csv")).splitlines()
        self.assertEqual(len(rows), 1 + 1001)
        self.assertIn("jitter p50", r.stdout)
        # What the processes were granted is said once for the run (root in CI: FIFO).
        self.assertRegex(r.stdout, r"scheduling: SCHED_FIFO (for all 7 processes|refused for \d+ of 7 processes)")

    def test_a_switching_schedule_converges_at_1khz(self):
        # scenarios/switching-example.yaml: three graphs, switches at 0.05 s and 0.5 s. The real-time
        # followers switch at the same periods (from the scenario alone) and still converge.
        # Tolerance 1e-2: at 1 kHz the sampled laws chatter near 2e-3 m/s (docs/dds.md).
        r = FtcRun([os.path.join(SCENARIOS, "switching-example.yaml"), "--mode", "realtime", "--rate", "1000",
                    "--duration", "2", "--tolerance", "1e-2"])
        rc = r.wait(180)
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        self.assertFalse(s["partial"], s.get("partial_reason"))
        self.assertEqual([w["period"] for w in s["graph_switches"]], [50, 500])
        # Converged by the end (ftc simulate at 1 kHz settles at 1.33 s, bound 3.9 s from the
        # last switch) and stayed converged: at least 95 % of the periods over [1.4, 2] s within
        # 1e-2. Not "the last excursion before 1.9 s": one loop stall on a loaded CI machine
        # (wake-ups tens of ms late) lifts the chatter above 1e-2 for a few periods anywhere.
        self.assertIsNotNone(s["settling_time"]["tracking"])
        after = [e for t, e in tracking_errors(r.out) if t >= 1.4]
        over = sum(1 for e in after if e > 1e-2)
        self.assertLess(over, 0.05 * len(after),
                        "%d of %d periods over 1e-2; latest wake-up %.1f ms" % (over, len(after), worst_wake_late_ms(r.out)))
        self.assertLess(s["steady_state"]["velocity"], 0.05)
        log = read_file(os.path.join(r.out, "logs", "follower-2.log"))
        self.assertIn("subscribes to ftc/est/1 ftc/est/3 ftc/est/5 ftc/plant/2 ftc/leader", log)

    def test_a_formation_converges_at_1khz(self):
        # scenarios/formation-platoon.yaml (offsets d_i = -i m) in real time: tracking, judged on
        # x_i - d_i - x0, settles, and the steady formation error stays at the sampled laws'
        # chatter (about 2e-3 at 1 kHz without a formation, docs/dds.md).
        r = FtcRun([os.path.join(SCENARIOS, "formation-platoon.yaml"), "--mode", "realtime", "--rate", "1000",
                    "--duration", "2", "--tolerance", "1e-2"])
        rc = r.wait(180)
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        self.assertFalse(s["partial"], s.get("partial_reason"))
        self.assertEqual(s["formation_offsets"], [-1.0, -2.0, -3.0, -4.0, -5.0])
        self.assertIsNotNone(s["settling_time"]["tracking"])
        self.assertLess(s["settling_time"]["tracking"], s["bound"]["tracking"])
        self.assertLess(s["steady_state"]["position"], 1e-2, s["steady_state"])

    def test_a_cut_link_is_reported_and_the_followers_converge_again(self):
        # Follower 1 sends no estimate over [1.0, 1.5) s: the links 1 -> 3, 1 -> 4 and 1 -> 5 of the
        # paper's graph are cut for 0.5 s. 3 and 4 hear only 1, so they are cut off from the leader:
        # they say so and hold their estimates (which drift, the leader accelerating), then
        # converge again once the link is back.
        r = FtcRun(["--mode", "realtime", "--rate", "1000", "--duration", "3", "--mute-estimate", "1:1.0:1.5"])
        rc = r.wait(180)
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        self.assertFalse(s["partial"], s.get("partial_reason"))
        cut = {(o["process"], o["input"]): o for o in s["link_outages"] if o["input"] == "ftc/est/1"}
        self.assertEqual(set(cut), {("follower-3", "ftc/est/1"), ("follower-4", "ftc/est/1"),
                                    ("follower-5", "ftc/est/1")}, s["link_outages"])
        for o in cut.values():
            # Absent once its last sample is older than --stale-after (0.05 s), back with the first new one.
            self.assertTrue(1000 <= o["dropped_period"] <= 1060, o)
            self.assertTrue(1500 <= o["back_period"] <= 1560, o)
        self.assertIn("link: follower-3 lost ftc/est/1 at t = 1.0", r.stdout)
        loops = {p["name"]: p["loop"] for p in s["processes"] if "loop" in p}
        # Exactly one isolation covers the cut, from when est/1 went stale to its first new
        # sample. An isolation elsewhere would need est/1 to arrive 50 ms late, a stall of the
        # machine rather than the behaviour under test (seen once in CI: two episodes), so only
        # those overlapping the cut are counted.
        during = [e for e in loops["follower-3"]["isolated"] if e[0] < 1560 and e[1] > 1000]
        self.assertEqual(len(during), 1, loops["follower-3"]["isolated"])
        self.assertTrue(1000 <= during[0][0] <= 1060 and 1500 <= during[0][1] <= 1560, during)
        self.assertNotIn("isolated", loops["follower-5"])  # 5 still hears 2
        self.assertIn("cut off from the leader", read_file(os.path.join(r.out, "logs", "follower-3.log")))
        # The cut mattered (3's estimate drifted) and the run converged again after it.
        rows = [line.split(",") for line in read_file(os.path.join(r.out, "trajectory.csv")).splitlines()]
        col = {name: i for i, name in enumerate(rows[0])}
        err = [(float(x[col["t"]]), abs(float(x[col["xhat3"]]) - float(x[col["x0"]]))) for x in rows[1:]]
        self.assertGreater(max(e for t, e in err if 1.0 <= t < 1.5), 0.05)
        self.assertLess(max(e for t, e in err if t >= 2.0), 0.01)
        self.assertLess(s["steady_state"]["position"], 0.01)

    def test_on_time_samples_give_simulate_exactly(self):
        # Each period uses the samples of that period (a neighbour's estimate of the next period
        # waits in the queue), so the periods of a real-time run before its first late or
        # missing input compute the sampled-data loop of `ftc simulate`, bit for bit. At 100 Hz
        # every process has ~8 ms of input window, so a late input is rare; the periods before
        # the first one (every process's timeline.csv names it) must equal simulate's rows
        # byte for byte, and at least half the run must be compared (up to 3 runs), so a
        # loaded machine cannot make this pass without checking anything.
        args = ["--scheme", "implicit", "--dt", "1e-4", "--duration", "0.6"]
        sim = tmpdir("sim100")
        res = run([FTC, "simulate", "--period", "1e-2", "--out", sim] + args)
        self.assertEqual(res.returncode, 0, res.stderr)
        expected = read_file(os.path.join(sim, "trajectory.csv")).splitlines()
        compared = 0
        for _ in range(3):
            r = FtcRun(["--mode", "realtime", "--rate", "100"] + args)
            self.assertEqual(r.wait(180), 0, r.stderr)
            first_late = 61  # periods 0..60
            for name in os.listdir(os.path.join(r.out, "records")):
                if name.endswith(".timeline.csv"):
                    with open(os.path.join(r.out, "records", name)) as f:
                        for row in csv.DictReader(f):
                            if row["late_inputs"].strip():
                                first_late = min(first_late, int(row["k"]))
            got = read_file(os.path.join(r.out, "trajectory.csv")).splitlines()
            self.assertEqual(got[0], expected[0])
            rows = [i for i in range(1, len(expected)) if float(expected[i].split(",")[0]) < first_late * 1e-2 - 1e-9]
            for i in rows:
                self.assertEqual(got[i], expected[i], "row %d (before the first late input, period %d)" % (i, first_late))
            compared = max(compared, len(rows))
            if first_late * 2 >= 61:
                break
        self.assertGreaterEqual(compared, 30, "every run had a late input in its first half: nothing to compare")

    def test_too_old_samples_are_missing_not_late(self):
        # With --stale-after 1 us every sample is older than the limit when a loop looks at it:
        # each one must count as missing (it is not used), none as late, and have no age.
        r = FtcRun(["--mode", "realtime", "--rate", "200", "--duration", "0.25", "--stale-after", "1e-6"])
        rc = r.wait(180)
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        loops = [p["loop"] for p in s["processes"] if "loop" in p]
        self.assertEqual(len(loops), 7)
        for loop in loops:
            for name, v in loop["inputs"].items():
                self.assertEqual(v["missing"], loop["periods"] - (1 if name.startswith("ftc/control") else 0), name)
                self.assertEqual(v["stale"], 0, name)
                self.assertEqual(v["age_us"]["count"], 0, name)

    def test_hostile_samples_are_dropped_and_counted(self):
        # A forged NaN estimate on ftc/est/3 for every period: real time drops each one (it never
        # reaches the laws), counts it in loop.json, and the run still completes and converges.
        r = FtcRun(["--mode", "realtime", "--rate", "200", "--duration", "3", "--tolerance", "0.3"])
        r.wait_running(50)
        inj = subprocess.Popen([os.path.join(BIN, "ftc-inject"), "--run-dir", r.out, "--agent", "3", "--mode", "realtime",
                                "--seconds", "60"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            rc = r.wait(180)
        finally:
            inj.send_signal(signal.SIGTERM)
            out, _ = inj.communicate(timeout=30)
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        self.assertFalse(s["partial"])
        self.assertIsNotNone(s["settling_time"]["tracking"])
        # Follower 1 reads ftc/est/3: the forged samples come from a writer outside the run, so
        # they are dropped on arrival (never queued, never checked), and counted.
        f1 = next(p for p in s["processes"] if p["name"] == "follower-1")
        self.assertGreater(f1["foreign_samples"], 10, f1)
        self.assertIn("on ftc/est/3", f1["foreign_first"])
        self.assertRegex(out, r"forged [1-9]\d* samples")

    def test_a_frozen_plant_is_named_frozen_within_a_second(self):
        # The plant stopped (SIGSTOP) for 5 s, then continued, in a 1 kHz run of 8 s with the
        # default --stall-timeout (20 s): the liveness window is 0.5 s (run_monitor.h
        # LivenessWindow) and the kernel shows the plant stopped, so it is named within 1 s of
        # its last status (the window plus the orchestrator's 50 ms polling: 0.55 s), and the
        # reason says frozen, not overloaded.
        r = FtcRun(["--mode", "realtime", "--rate", "1000", "--duration", "8"])
        pids = r.pids()
        r.wait_running(300)
        os.kill(pids["plant"], signal.SIGSTOP)
        frozen = time.monotonic()
        try:
            while r.proc.poll() is None and time.monotonic() - frozen < 5.0:  # frozen for 5 s at most
                time.sleep(0.05)
        finally:
            if os.path.exists("/proc/%d" % pids["plant"]):  # ftc run may have ended it already
                os.kill(pids["plant"], signal.SIGCONT)
        rc = r.wait(120)
        self.assertEqual(rc, 3, r.stderr)
        s = r.summary()
        self.assertTrue(s["partial"])
        reason = s["partial_reason"]
        self.assertIn("plant (pid %d) is frozen: stopped (SIGSTOP)" % pids["plant"], reason)
        self.assertNotIn("overloaded", reason)
        silent = float(reason.split("no status for ")[1].split(" s")[0])
        self.assertLessEqual(silent, 1.0, reason)

    def test_overload_is_reported_not_hidden(self):
        # 20 kHz is far beyond what two cores carry for seven processes: the run must still end,
        # write complete records, and say loudly that its figures describe an overload.
        r = FtcRun(["--mode", "realtime", "--rate", "20000", "--duration", "0.2"])
        rc = r.wait(180)
        self.assertEqual(rc, 3, r.stderr)  # an overloaded run is partial: its figures are not the protocol's
        s = r.summary()
        self.assertTrue(s["partial"])
        self.assertIn("overloaded", s["partial_reason"])
        self.assertTrue(s["loop"]["overloaded"], s["loop"])
        self.assertGreater(s["loop"]["deadline_overrun_ratio"], 0.05)
        self.assertIn("WARNING: overloaded:", r.stdout)


if __name__ == "__main__":
    main()
