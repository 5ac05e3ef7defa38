"""A full disk: `ftc simulate` and `ftc run` name the file and the reason ("No space left on
device"), leave no file that looks like a result, and a run keeps every record, so that
`ftc collect` restores its results once there is space. The disk is a 16 MiB tmpfs mounted
here for the test and unmounted after it (root only: CI runs as root)."""
import errno
import os
import subprocess
import tempfile
import time
import unittest

from ftc_it import FTC, FtcRun, load_json, main, read_file, recorded_periods, run


class FullDisk(unittest.TestCase):
    def setUp(self):
        if os.geteuid() != 0:
            self.skipTest("mounting a tmpfs needs root (CI runs as root)")
        self.mnt = tempfile.mkdtemp(prefix="ftc-it-disk-")
        subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16m", "tmpfs", self.mnt], check=True)

    def tearDown(self):
        if self.run_ is not None:
            self.run_.kill()  # a failed test may leave its processes holding files here
        for _ in range(50):
            if subprocess.run(["umount", self.mnt]).returncode == 0:
                break
            time.sleep(0.1)
        else:
            subprocess.run(["umount", "-l", self.mnt], check=True)
        os.rmdir(self.mnt)

    run_ = None

    def fill(self):
        """Fills the disk to the last byte (unbuffered writes, so every ENOSPC is seen here)."""
        path = os.path.join(self.mnt, "filler")
        fd = os.open(path, os.O_WRONLY | os.O_CREAT, 0o600)
        try:
            for size in (1 << 20, 4096, 1):
                while True:
                    try:
                        os.write(fd, b"\0" * size)
                    except OSError as e:
                        self.assertEqual(e.errno, errno.ENOSPC)
                        break
        finally:
            os.close(fd)
        return path

    def test_simulate_names_the_file_and_the_reason(self):
        out = os.path.join(self.mnt, "sim")
        os.mkdir(out)
        self.fill()
        r = run([FTC, "simulate", "--duration", "0.5", "--out", out])
        self.assertNotEqual(r.returncode, 0)
        # The first write that fails is named, with the reason (here the placeholder summary,
        # written before the simulation starts).
        self.assertRegex(r.stderr, r"cannot write %s/summary\.json\.tmp: No space left on device" % out)
        # No summary that claims a result.
        path = os.path.join(out, "summary.json")
        self.assertTrue(not os.path.exists(path) or load_json(path)["partial"])
        self.assertFalse(os.path.exists(path + ".tmp"))

    def test_run_keeps_its_records_and_collect_restores_the_results(self):
        r = self.run_ = FtcRun(["--duration", "0.3"], os.path.join(self.mnt, "run"))
        r.wait_running(100)
        filler = self.fill()  # the records were reserved at the start: they still grow
        rc = r.wait(300)
        self.assertEqual(rc, 1, r.stdout + r.stderr)
        self.assertIn("No space left on device", r.stderr)
        self.assertIn("writing %s/trajectory.csv: No space left on device" % r.out, r.stderr)
        self.assertIn("ftc collect " + r.out, r.stderr)
        for f in ["leader.bin"] + ["follower-%d.bin" % i for i in range(1, 6)]:
            self.assertEqual(recorded_periods(os.path.join(r.out, "records", f)), 30001, f)
        # Nothing cut short under a result's name: the rows written are kept as .partial (here
        # none: the disk was full before the first line), and the summary, written over the
        # placeholder's own blocks, says what happened and what to do.
        self.assertFalse(os.path.exists(os.path.join(r.out, "trajectory.csv")))
        self.assertTrue(os.path.exists(os.path.join(r.out, "trajectory.csv.partial")))
        partial = load_json(os.path.join(r.out, "summary.json"))
        self.assertTrue(partial["partial"])
        self.assertIn("No space left on device", partial["partial_reason"])
        self.assertIn("whole lines, the header included, are kept as %s/trajectory.csv.partial" % r.out,
                      partial["partial_reason"])
        self.assertIn("ftc collect " + r.out, partial["partial_reason"])
        self.assertEqual(partial["periods_recorded"], 30001)
        os.remove(filler)
        c = run([FTC, "collect", r.out])
        self.assertEqual(c.returncode, 0, c.stdout + c.stderr)
        s = load_json(os.path.join(r.out, "summary.json"))
        self.assertFalse(s["partial"])
        self.assertEqual(s["periods_recorded"], 30001)
        self.assertEqual(len(read_file(os.path.join(r.out, "trajectory.csv")).splitlines()), 1 + 301)
        self.assertFalse(os.path.exists(os.path.join(r.out, "trajectory.csv.partial")))

    def test_records_that_cannot_be_reserved_are_named_and_leave_no_empty_file(self):
        # Room for the run directory's small files, not for a follower's records (30001 periods:
        # about 1.2 MB each): the process that cannot reserve its record says why, the summary
        # carries it, and no 0-byte record is left behind.
        out = os.path.join(self.mnt, "run")
        filler = self.fill()
        os.truncate(filler, os.path.getsize(filler) - 256 * 1024)  # 256 KiB free
        r = self.run_ = FtcRun(["--duration", "0.3"], out)
        rc = r.wait(300)
        self.assertNotEqual(rc, 0, r.stdout + r.stderr)
        s = load_json(os.path.join(out, "summary.json"))
        self.assertTrue(s["partial"])
        self.assertIn("cannot reserve", s["partial_reason"])
        self.assertIn("No space left on device", s["partial_reason"])
        for f in os.listdir(os.path.join(out, "records")):
            self.assertGreater(os.path.getsize(os.path.join(out, "records", f)), 0, f)


if __name__ == "__main__":
    main()
