"""`ftc run --mode realtime` on localhost converges and reports sane loop statistics. CI
machines are noisy: this asserts convergence and sanity, not tight timings (the benchmark
measures those)."""
import os
import unittest

from ftc_it import FtcRun, main, read_file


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
        self.assertIn("deadline_overrun_ratio", s["loop"])
        self.assertIn("jitter_p99_us", s["loop"])
        rows = read_file(os.path.join(r.out, "trajectory.csv")).splitlines()
        self.assertEqual(len(rows), 1 + 1001)
        self.assertIn("jitter p50", r.stdout)


if __name__ == "__main__":
    main()
