"""A process that dies, hangs or is missing at start, and Ctrl-C: `ftc
run` stops with a message naming it, every process ends, and what was recorded is kept and
marked partial. Hostile peers: test_hostile.py."""
import os
import signal
import stat
import subprocess
import time
import unittest

from ftc_it import BIN, FtcRun, alive, assert_all_gone, main, read_file, recorded_periods, shm_entries, tmpdir, wait_for

LONG = ["--duration", "2"]  # 200000 periods: far longer than any of these tests


class Failures(unittest.TestCase):
    def setUp(self):
        self.shm_before = shm_entries()

    def tearDown(self):
        self.assertEqual(shm_entries() - self.shm_before, set(), "shared-memory segments left behind")

    def check_partial(self, r, must_contain):
        s = r.summary()
        self.assertTrue(s["partial"])
        for text in must_contain:
            self.assertIn(text, s["partial_reason"])
            self.assertIn(text, r.stderr)
        rows = read_file(os.path.join(r.out, "trajectory.csv")).splitlines()
        self.assertGreater(len(rows), 1, "the periods recorded before the failure are kept")
        # What the summary counts is what the record files hold, read here from their headers
        # (independently of ftc's merge): in lock-step a period is merged when the leader and
        # every follower recorded it, so the count is the smallest of theirs.
        n = len(s["processes"]) - 2
        files = ["leader.bin"] + ["follower-%d.bin" % i for i in range(1, n + 1)]
        in_records = min(recorded_periods(os.path.join(r.out, "records", f)) for f in files)
        self.assertEqual(s["periods_recorded"], in_records)
        self.assertLess(s["periods_recorded"], s["periods_expected"])
        # ... and trajectory.csv has a row for every 100th of them (sample_period 1e-3 s over the
        # paper's period 1e-5 s), from period 0 on.
        self.assertEqual(len(rows) - 1, (in_records - 1) // 100 + 1)
        return s

    def test_killed_follower(self):
        r = FtcRun(LONG)
        pids = r.pids()
        r.wait_running(200)
        os.kill(pids["follower-3"], signal.SIGKILL)
        self.assertEqual(r.wait(120), 3)
        s = self.check_partial(r, ["follower-3", "killed by signal 9"])
        self.assertGreater(s["periods_recorded"], 150)
        assert_all_gone(self, pids)

    def test_the_next_run_removes_what_a_killed_run_left_in_shared_memory(self):
        # SIGKILL of the orchestrator and of every agent: nobody deletes a participant, so their
        # shared-memory segments and ports stay in /dev/shm. The next ftc run finds them dead
        # (no process holds their locks or maps them) and removes them before it starts.
        r = FtcRun(LONG)
        pids = r.pids()
        r.wait_running(200)
        for pid in [r.proc.pid] + list(pids.values()):
            os.kill(pid, signal.SIGKILL)
        r.proc.communicate()
        wait_for(lambda: not any(alive(p) for p in pids.values()), 30, "the killed agents to be reaped")
        left = {e for e in shm_entries() - self.shm_before if "fastrtps_" in e}
        self.assertTrue(left, "a killed run with shared memory leaves segments")
        time.sleep(2.1)  # older than the age below which a sweep leaves a file alone
        nxt = FtcRun(["--duration", "0.01"])
        self.assertEqual(nxt.wait(120), 0, nxt.stderr)
        self.assertRegex(nxt.stderr, r"removed \d+ segments? and \d+ ports? of dead processes from /dev/shm "
                                     r"\(left by an earlier run that was killed\)")
        self.assertEqual({e for e in left if os.path.exists("/dev/shm/" + e)}, set())

    def test_hung_follower(self):
        r = FtcRun(LONG + ["--stall-timeout", "3"])
        pids = r.pids()
        r.wait_running(200)
        os.kill(pids["follower-2"], signal.SIGSTOP)
        try:
            self.assertEqual(r.wait(120), 3)
        finally:
            if os.path.exists("/proc/%d" % pids["follower-2"]):
                os.kill(pids["follower-2"], signal.SIGCONT)
        self.check_partial(r, ["follower-2", "is frozen: stopped (SIGSTOP)"])
        assert_all_gone(self, pids)

    def test_missing_at_start(self):
        fake = tmpdir("bin")
        for exe in ("ftc-leader", "ftc-plant"):
            os.symlink(os.path.join(BIN, exe), os.path.join(fake, exe))
        wrapper = os.path.join(fake, "ftc-follower")
        with open(wrapper, "w") as f:
            f.write('#!/bin/sh\ncase "$*" in *"--agent 4"*) echo "cannot start" >&2; exit 7;; esac\n'
                    'exec "%s/ftc-follower" "$@"\n' % BIN)
        os.chmod(wrapper, os.stat(wrapper).st_mode | stat.S_IEXEC)
        r = FtcRun(LONG + ["--bin-dir", fake, "--discovery-timeout", "10"])
        pids = r.pids()
        self.assertEqual(r.wait(120), 3)
        s = r.summary()
        self.assertTrue(s["partial"])
        self.assertIn("follower-4", s["partial_reason"])
        self.assertIn("exited with code 7", s["partial_reason"])
        assert_all_gone(self, pids)

    def test_interrupt(self):
        r = FtcRun(LONG)
        pids = r.pids()
        r.wait_running(200)
        r.proc.send_signal(signal.SIGINT)
        self.assertEqual(r.wait(120), 3)
        s = self.check_partial(r, ["interrupted"])
        self.assertTrue(all(p["exit"] == "exited with code 3" for p in s["processes"]), s["processes"])
        assert_all_gone(self, pids)


if __name__ == "__main__":
    main()
