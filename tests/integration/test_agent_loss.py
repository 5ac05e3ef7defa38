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

from ftc_it import FTC, SCENARIOS, FtcRun, alive, main, read_file, recorded_periods, run, shm_entries, wait_for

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

    def lose_follower(self, i, sig, extra=(), args=ARGS, lose_at=LOSE_AT):
        r = FtcRun(list(args) + list(extra))
        pids = r.pids()
        leader = os.path.join(r.out, "records", "leader.bin")
        wait_for(lambda: recorded_periods(leader) >= lose_at, 120, "period %d" % lose_at)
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

    def test_in_space_a_lost_follower_is_absent_on_every_axis(self):
        # The tetrahedron (4 followers on the ring 1-2-3-4-1, b1 = b3 = 1, three axes): without
        # follower 2, 1 and 3 hear the leader and 4 hears both. Each axis's gain conditions are
        # judged on what remains; the other three still take their places in the formation.
        scenario = os.path.join(SCENARIOS, "tetrahedron-3d.yaml")
        args = [scenario] + ARGS[:2] + ["--rate", "100"] + ARGS[4:]
        r, pids, rc = self.lose_follower(2, signal.SIGKILL, args=args, lose_at=100)  # t = 1 s at 100 Hz
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        self.assertFalse(s["partial"], s.get("partial_reason"))
        self.assertEqual([l["name"] for l in s["lost"]], ["follower-2"])
        self.assertEqual(s["judged_followers"], [1, 3, 4])
        conditions = s["remaining_graph"]["theorem3_gain_conditions"]
        self.assertEqual(sorted({c["name"][-8:] for c in conditions}), ["(axis 1)", "(axis 2)", "(axis 3)"])
        self.assertTrue(s["remaining_graph"]["theorem3_gain_conditions_hold"])
        last = rows(r.out)[-1]
        for a in (1, 2, 3):
            self.assertTrue(math.isnan(float(last["x2_%d" % a])), last)
        self.assertLess(s["steady_state"]["position"], TOL, s["steady_state"])

    def test_on_a_switching_graph_the_phases_to_come_judge_a_loss(self):
        # scenarios/switching-example.yaml: from 0.5 s a star around follower 5, which the
        # leader and follower 1 hear. At t = 1 s the earlier phases are over: without follower 1
        # everyone still hears 5, so the run goes on; without 5, followers 2, 3 and 4 hear nobody.
        args = [os.path.join(SCENARIOS, "switching-example.yaml")] + ARGS
        r, pids, rc = self.lose_follower(1, signal.SIGKILL, args=args)
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        self.assertEqual([l["name"] for l in s["lost"]], ["follower-1"])
        self.assertTrue(s["remaining_graph"]["theorem3_gain_conditions_hold"])
        self.assertLess(s["steady_state"]["position"], TOL, s["steady_state"])
        r, pids, rc = self.lose_follower(5, signal.SIGKILL, args=args)
        self.assertEqual(rc, 3, r.stderr)
        self.assertIn("follower-2, follower-3, follower-4 would have no path to the leader",
                      r.summary()["partial_reason"])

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
