"""Hostile peers on the run's DDS domain (ftc-inject): forged estimates, a forged STOP, a forged
FAILED status and a flood of stale samples. Each must leave the run unaffected: exit 0, not
partial, and in lock-step the very bytes `ftc simulate` writes; and the intrusion must be seen
(the dropped samples are counted and reported), so a test that injected nothing cannot pass."""
import os
import pwd
import shutil
import subprocess
import tempfile
import unittest

from ftc_it import BIN, FTC, end_injector, FtcRun, assert_all_gone, load_json, main, read_file, run, tmpdir

SHORT = ["--duration", "0.2"]  # 20001 lock-step periods: several seconds of injection


class Hostile(unittest.TestCase):
    def inject(self, r, args):
        return subprocess.Popen([os.path.join(BIN, "ftc-inject"), "--run-dir", r.out, "--seconds", "60"] + args,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def stop(self, inj):
        return end_injector(inj)[0][0]

    def lockstep_unaffected(self, inject_args):
        """A lock-step run with the injector beside it: complete, equal to simulate."""
        d = tmpdir("hostile")
        sim = os.path.join(d, "simulate")
        self.assertEqual(run([FTC, "simulate"] + SHORT + ["--out", sim, "--quiet"]).returncode, 0)
        r = FtcRun(SHORT, os.path.join(d, "lockstep"))
        pids = r.pids()
        r.wait_running(50)
        inj = self.inject(r, inject_args)
        try:
            rc = r.wait(300)
        finally:
            forged = self.stop(inj)
        self.assertGreater(forged, 0, "the injector wrote nothing: the test would prove nothing")
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        self.assertFalse(s["partial"], s["partial_reason"])
        self.assertEqual(read_file(os.path.join(sim, "trajectory.csv")), read_file(os.path.join(r.out, "trajectory.csv")),
                         "the forged samples changed the trajectory")
        assert_all_gone(self, pids)
        # What names the domain and partition is the user's alone.
        self.assertEqual(os.stat(r.out).st_mode & 0o777, 0o700)
        for f in ["run.json", "summary.json", "logs/leader.log", "logs/follower-3.log", "records/leader.bin"]:
            self.assertEqual(os.stat(os.path.join(r.out, f)).st_mode & 0o077, 0, f)
        return r, s

    def test_forged_estimates_from_any_partition_are_dropped(self):
        # Plausible values (0.0) for periods k+1..k+4 of follower 3's topic, from a writer with
        # partition '*': it matches without knowing the run's partition. Follower 1 reads ftc/est/3.
        r, s = self.lockstep_unaffected(["--forge", "estimate", "--agent", "3", "--xhat", "0.0", "--ahead", "4",
                                         "--partition", "*"])
        f1 = next(p for p in s["processes"] if p["name"] == "follower-1")
        self.assertGreater(f1["foreign_samples"], 0, f1)
        self.assertIn("on ftc/est/3", f1["foreign_first"])
        self.assertGreater(s["intruders"]["samples_dropped"], 0)
        self.assertIn("follower-1 dropped", r.stdout)

    def test_forged_nan_estimates_are_dropped(self):
        _, s = self.lockstep_unaffected(["--forge", "estimate", "--agent", "3", "--xhat", "nan"])
        self.assertGreater(s["intruders"]["samples_dropped"], 0)

    def test_forged_stop_does_nothing(self):
        _, s = self.lockstep_unaffected(["--forge", "stop"])
        # Every agent took the forged STOPs for foreign samples on the run-control topic.
        for p in s["processes"]:
            self.assertGreater(p["foreign_samples"], 0, p)
            self.assertIn("on ftc/run_control", p["foreign_first"])

    def test_forged_failed_status_is_rejected(self):
        text = "intruder was here"
        _, s = self.lockstep_unaffected(["--forge", "failed", "--agent", "2", "--text", text])
        self.assertGreater(s["intruders"]["status_rejected"], 0)
        self.assertIn("claiming follower-2", s["intruders"]["status_first"])
        self.assertNotIn(text, str(s))  # the intruder's words are nowhere in summary.json

    def as_nobody(self, args):
        """ftc-inject run as the unprivileged user nobody, from a copy it can execute (the
        clone may be in a mode-0700 directory)."""
        if os.geteuid() != 0:
            self.skipTest("needs root, to run the intruder as the user nobody")
        pwd.getpwnam("nobody")
        d = tempfile.mkdtemp(prefix="ftc-intruder-")
        self.addCleanup(shutil.rmtree, d, True)
        os.chmod(d, 0o755)
        exe = shutil.copy(os.path.join(BIN, "ftc-inject"), d)
        os.chmod(exe, 0o755)
        return subprocess.Popen(["setpriv", "--reuid=nobody", "--regid=nogroup", "--clear-groups", exe] + args,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=d)

    def test_startup_takeover_by_another_user_is_refused(self):
        # The intruder, as nobody, waits for follower 2's process, reads the domain, partition
        # and pid from its command line, joins with a GUID prefix carrying that pid, answers
        # READY for follower 2 with its own writers before follower 2 can, then relays follower
        # 2's estimates with xhat + 0.01. Without the run key's mac its READY is dropped: the
        # run is the one `ftc simulate` computes, byte for byte, and the intruder is named.
        d = tmpdir("takeover")
        sim = os.path.join(d, "simulate")
        self.assertEqual(run([FTC, "simulate"] + SHORT + ["--out", sim, "--quiet"]).returncode, 0)
        inj = self.as_nobody(["--forge", "takeover", "--agent", "2", "--bias", "0.01", "--seconds", "120"])
        try:
            r = FtcRun(SHORT, os.path.join(d, "lockstep"))
            rc = r.wait(300)
        finally:
            (forged, _), out = end_injector(inj)
        self.assertGreater(forged, 0, "the intruder wrote nothing: the test would prove nothing\n" + out)
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        self.assertFalse(s["partial"], s["partial_reason"])
        self.assertEqual(read_file(os.path.join(sim, "trajectory.csv")), read_file(os.path.join(r.out, "trajectory.csv")),
                         "the intruder's relayed samples changed the trajectory")
        self.assertGreater(s["intruders"]["status_rejected"], 0, s["intruders"])
        self.assertIn("claiming follower-2: no mac", s["intruders"]["status_first"])

    def test_forged_failed_at_startup_is_rejected(self):
        # The forged FAILED for follower 2 from before the agents are even READY.
        text = "intruder was here"
        d = tmpdir("forged-failed")
        sim = os.path.join(d, "simulate")
        self.assertEqual(run([FTC, "simulate"] + SHORT + ["--out", sim, "--quiet"]).returncode, 0)
        r = FtcRun(SHORT, os.path.join(d, "lockstep"))
        r.pids()  # run.json exists: the agents are starting, none is READY yet
        inj = self.inject(r, ["--forge", "failed", "--agent", "2", "--text", text])
        try:
            rc = r.wait(300)
        finally:
            forged = self.stop(inj)
        self.assertGreater(forged, 0)
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        self.assertFalse(s["partial"], s["partial_reason"])
        self.assertEqual(read_file(os.path.join(sim, "trajectory.csv")), read_file(os.path.join(r.out, "trajectory.csv")))
        self.assertIn("claiming follower-2: no mac", s["intruders"]["status_first"])
        self.assertNotIn(text, str(s))

    def realtime_unaffected(self, inject_args):
        r = FtcRun(["--mode", "realtime", "--rate", "1000", "--duration", "2.0", "--tolerance", "1e-2"])
        pids = r.pids()
        r.wait_running(50)
        inj = self.inject(r, ["--mode", "realtime"] + inject_args)
        try:
            rc = r.wait(300)
        finally:
            forged = self.stop(inj)
        self.assertGreater(forged, 0)
        self.assertIn(rc, (0, 3), r.stderr)
        s = r.summary()
        if s["partial"]:  # only an overloaded machine may make it partial, never the intruder
            self.assertIn("overloaded", s["partial_reason"])
        # ftc simulate --scheme implicit --period 1e-3 gives 1.85e-3; clean real-time runs measure
        # 2e-3..6.6e-3 (README). The forged sample of period k+1 gave 0.156 before the writer
        # check, the flood 0.23. A loaded machine once gave 0.0205 with the intruder's samples all
        # dropped (its v-hat chatter is 0.0275 at 1 kHz), so 0.05 is the line: 3.1x under the
        # smallest attack effect (0.156) and 2.4x over the noisiest run seen.
        self.assertLess(s["steady_state"]["velocity"], 0.05, s["steady_state"])
        self.assertGreater(s["intruders"]["samples_dropped"], 0)
        assert_all_gone(self, pids)
        return s

    def test_realtime_forged_next_period_estimate_is_dropped(self):
        self.realtime_unaffected(["--forge", "estimate", "--agent", "3", "--xhat", "0.0"])

    def test_realtime_flood_of_stale_samples_is_dropped(self):
        s = self.realtime_unaffected(["--forge", "flood", "--agent", "1", "--count", "20000"])
        self.assertGreater(s["intruders"]["samples_dropped"], 1000)


if __name__ == "__main__":
    main()
