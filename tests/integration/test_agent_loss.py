"""`ftc run --on-agent-loss continue` (real time): a follower that dies or freezes is lost, the
run goes on without it while the remaining graph still connects every other follower to the
leader, and the summary lists who was lost and judges the others. The paper's graph: edges
1-3, 1-4, 1-5, 2-5, b1 = b2 = 1, so follower 4 may go, follower 1 may not (3 and 4 hear the
leader through it only)."""
import csv
import math
import os
import signal
import unittest

from ftc_it import FTC, FtcRun, alive, main, read_file, recorded_periods, run, shm_entries, wait_for

# 500 Hz for 4 s: two cores carry seven processes at this rate without overruns. The loss comes
# at t = 1 s, before the paper's example has settled (tracking bound 2.41 s), so the others must
# converge after it, not merely stay converged.
RATE = 500
LOSE_AT = 500  # periods: t = 1 s
ARGS = ["--mode", "realtime", "--rate", str(RATE), "--duration", "4", "--tolerance", "1e-2",
        "--on-agent-loss", "continue"]
# The settling tolerance: 1e-2, as issue 13's real-time targets; at 500 Hz the sampled
# controller's steady chattering of |v - v0| is a few 1e-3 (docs/sampled-data.md), above the
# default 1e-3. From t = 3 s the four that remain measured max(|x - x0|, |v - v0|) 0.0049-0.0057
# in three runs; the check allows 2e-2 for a loaded machine (one run under a parallel build
# reached 0.0101). A follower cut off from the leader, or fed a wrong estimate, is off by
# tenths within a second.
TOL = 2e-2


def rows(run_dir):
    with open(os.path.join(run_dir, "trajectory.csv")) as f:
        return list(csv.DictReader(f))


class AgentLoss(unittest.TestCase):
    def setUp(self):
        self.shm_before = shm_entries()

    def tearDown(self):
        self.assertEqual(shm_entries() - self.shm_before, set(), "shared-memory segments left behind")

    def lose_follower(self, i, sig, extra=()):
        r = FtcRun(ARGS + list(extra))
        pids = r.pids()
        leader = os.path.join(r.out, "records", "leader.bin")
        wait_for(lambda: recorded_periods(leader) >= LOSE_AT, 120, "period %d" % LOSE_AT)
        os.kill(pids["follower-%d" % i], sig)
        try:
            rc = r.wait(120)
        finally:
            if alive(pids["follower-%d" % i]):
                os.kill(pids["follower-%d" % i], signal.SIGKILL)
        return r, pids, rc

    def check_others_converged(self, r, lost):
        # From trajectory.csv, not from ftc's metrics: the others track the leader at the end,
        # and the lost follower has no data after it was lost.
        table = rows(r.out)
        last = table[-1]
        self.assertAlmostEqual(float(last["t"]), 4.0)
        for i in (1, 2, 3, 4, 5):
            if i == lost:
                self.assertTrue(math.isnan(float(last["x%d" % i])), last)
                continue
            for row in table:
                if float(row["t"]) < 3.0:
                    continue
                self.assertLess(abs(float(row["x%d" % i]) - float(row["x0"])), TOL, (i, row["t"]))
                self.assertLess(abs(float(row["v%d" % i]) - float(row["v0"])), TOL, (i, row["t"]))
        s = r.summary()
        self.assertFalse(s["partial"], s.get("partial_reason"))
        self.assertEqual([l["name"] for l in s["lost"]], ["follower-%d" % lost])
        # The last period it reported: status comes every 250 ms (125 periods at 500 Hz), and
        # its record holds at least that much.
        self.assertGreaterEqual(s["lost"][0]["last_period"], LOSE_AT - 0.3 * RATE)
        self.assertLessEqual(s["lost"][0]["last_period"],
                             recorded_periods(os.path.join(r.out, "records", "follower-%d.bin" % lost)))
        self.assertEqual(s["judged_followers"], [i for i in (1, 2, 3, 4, 5) if i != lost])
        self.assertTrue(s["remaining_graph"]["theorem3_gain_conditions_hold"])
        self.assertIsNotNone(s["settling_time"]["tracking"])
        self.assertTrue(s["bounds_met"]["observer_position"], s["settling_time"])
        self.assertLess(s["steady_state"]["position"], TOL)
        self.assertIn("going on without follower-%d" % lost, r.stderr)
        self.assertIn("the settling times above judge followers", r.stdout)

    def test_killing_follower_4_leaves_the_other_four_converged(self):
        r, pids, rc = self.lose_follower(4, signal.SIGKILL)
        self.assertEqual(rc, 0, r.stderr)
        self.check_others_converged(r, 4)
        self.assertIn("killed by signal 9", r.summary()["lost"][0]["reason"])
        # ftc collect rebuilds the same from the records and run.json's list of the lost.
        before = read_file(os.path.join(r.out, "trajectory.csv"))
        c = run([FTC, "collect", r.out])
        self.assertEqual(c.returncode, 0, c.stderr)
        self.assertEqual(read_file(os.path.join(r.out, "trajectory.csv")), before)
        self.assertEqual(r.summary()["judged_followers"], [1, 2, 3, 5])

    def test_a_frozen_follower_is_lost_within_its_liveness_window_and_ended(self):
        r, pids, rc = self.lose_follower(4, signal.SIGSTOP, [])  # the default 20 s stall timeout
        self.assertEqual(rc, 0, r.stderr)
        self.check_others_converged(r, 4)
        self.assertIn("is frozen: stopped (SIGSTOP)", r.summary()["lost"][0]["reason"])
        self.assertFalse(alive(pids["follower-4"]), "the orchestrator ends the process it went on without")

    def test_losing_follower_1_cuts_3_and_4_off_and_stops_the_run(self):
        r, pids, rc = self.lose_follower(1, signal.SIGKILL)
        self.assertEqual(rc, 3, r.stderr)
        s = r.summary()
        self.assertTrue(s["partial"])
        self.assertIn("follower-3, follower-4 would have no path to the leader", s["partial_reason"])

    def test_without_continue_a_lost_follower_stops_the_run(self):
        r = FtcRun(["--mode", "realtime", "--rate", str(RATE), "--duration", "4"])
        pids = r.pids()
        r.wait_running(LOSE_AT)
        os.kill(pids["follower-4"], signal.SIGKILL)
        rc = r.wait(120)
        self.assertEqual(rc, 3, r.stderr)
        self.assertIn("follower-4 (pid %d) killed by signal 9" % pids["follower-4"], r.summary()["partial_reason"])
        self.assertNotIn("lost", r.summary())

    def test_continue_needs_real_time(self):
        p = run([FTC, "run", "--on-agent-loss", "continue", "--duration", "0.01"])
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("conflicting options: --on-agent-loss continue with --mode lockstep", p.stderr)


if __name__ == "__main__":
    main()
