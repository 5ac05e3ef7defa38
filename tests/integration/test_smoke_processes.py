"""Every agent executable starts, explains its options and rejects bad input clearly."""
import os
import unittest

from ftc_it import BIN, main, run, tmpdir


class Smoke(unittest.TestCase):
    def test_help(self):
        for exe in ("ftc-leader", "ftc-follower", "ftc-plant", "ftc-inject"):
            r = run([os.path.join(BIN, exe), "--help"])
            self.assertEqual(r.returncode, 0, exe)
            self.assertIn("--run-dir", r.stdout, exe)

    def test_run_dir_is_required(self):
        for exe in ("ftc-leader", "ftc-follower", "ftc-plant"):
            r = run([os.path.join(BIN, exe)])
            self.assertNotEqual(r.returncode, 0, exe)
            self.assertIn("--run-dir is required", r.stderr + r.stdout, exe)

    def test_missing_scenario(self):
        d = tmpdir("smoke")
        for exe in ("ftc-leader", "ftc-plant"):
            r = run([os.path.join(BIN, exe), "--run-dir", d], timeout=60)
            self.assertEqual(r.returncode, 1, exe)
            self.assertIn("scenario.yaml: cannot open the scenario file", r.stderr + r.stdout, exe)

    def test_follower_index_out_of_range(self):
        d = tmpdir("smoke")
        r = run([os.path.join(BIN, "ftc"), "scenario"])
        with open(os.path.join(d, "scenario.yaml"), "w") as f:
            f.write(r.stdout)
        r = run([os.path.join(BIN, "ftc-follower"), "--run-dir", d, "--agent", "9"], timeout=60)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--agent 9 is out of range", r.stderr + r.stdout)

    def test_bad_mode_flag(self):
        r = run([os.path.join(BIN, "ftc-plant"), "--run-dir", "/tmp", "--mode", "fast"])
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("--mode", r.stderr + r.stdout)


if __name__ == "__main__":
    main()
