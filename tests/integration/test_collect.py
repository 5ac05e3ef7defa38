"""`ftc collect RUN_DIR` rebuilds a run's trajectory.csv and summary.json from its records: the
same bytes `ftc run` wrote for a complete run, and partial results for a run whose orchestrator
was killed (SIGKILL: it wrote neither file), with exactly the periods the records hold."""
import os
import signal
import time
import unittest

from ftc_it import FTC, FtcRun, alive, load_json, main, read_file, recorded_periods, run, wait_for


class Collect(unittest.TestCase):
    def test_rebuilds_a_complete_run_byte_for_byte(self):
        r = FtcRun(["--duration", "0.05"])
        self.assertEqual(r.wait(300), 0, r.stderr)
        csv = os.path.join(r.out, "trajectory.csv")
        before = read_file(csv)
        summary = r.summary()
        os.remove(csv)
        os.remove(os.path.join(r.out, "summary.json"))
        c = run([FTC, "collect", r.out])
        self.assertEqual(c.returncode, 0, c.stderr)
        self.assertEqual(read_file(csv), before)
        rebuilt = r.summary()
        for key in ("settling_time", "steady_state", "bounds_met", "periods_recorded", "partial"):
            self.assertEqual(rebuilt[key], summary[key], key)
        self.assertEqual(rebuilt["collected"]["by"], "ftc collect")

    def test_restores_a_run_whose_orchestrator_was_killed(self):
        r = FtcRun(["--duration", "2"])
        pids = r.pids()
        files = [os.path.join(r.out, "records", f)
                 for f in ["leader.bin"] + ["follower-%d.bin" % i for i in range(1, 6)]]
        # Every agent, not only the leader, must have recorded 300 periods before the kill:
        # followers trail the leader by a period or more.
        wait_for(lambda: min(recorded_periods(f) for f in files) >= 300, 120, "300 periods in every record")
        os.kill(r.proc.pid, signal.SIGKILL)
        r.proc.wait()
        # The agents get SIGTERM when the orchestrator dies (PR_SET_PDEATHSIG) and end.
        wait_for(lambda: not any(alive(p) for p in pids.values()), 30, "the agents to end")
        self.assertTrue(load_json(os.path.join(r.out, "summary.json"))["partial"])  # the placeholder
        c = run([FTC, "collect", r.out])
        self.assertEqual(c.returncode, 3, c.stdout + c.stderr)
        s = r.summary()
        self.assertTrue(s["partial"])
        self.assertIn("rebuilt by ftc collect from the records", s["partial_reason"])
        in_records = min(recorded_periods(f) for f in files)
        self.assertGreaterEqual(in_records, 300)
        self.assertEqual(s["periods_recorded"], in_records)
        rows = read_file(os.path.join(r.out, "trajectory.csv")).splitlines()
        self.assertEqual(len(rows) - 1, (in_records - 1) // 100 + 1)  # a row every 100th period

    def test_a_directory_that_is_no_run_is_named(self):
        c = run([FTC, "collect", "/tmp"])
        self.assertEqual(c.returncode, 1)
        self.assertIn("/tmp/run.json: cannot read it", c.stderr)


if __name__ == "__main__":
    main()
