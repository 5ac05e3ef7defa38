"""`ftc run --plant external` (issue 14): everything but the plant is started; a separately
started `ftc-plant`, standing in for a robot driver, takes the plant's part from the
coordinates in run.json (docs/plant-contract.md), and the lock-step run equals `ftc simulate`
byte for byte. Without a plant the run ends after --discovery-timeout, naming the plant."""
import os
import shutil
import subprocess
import unittest

from ftc_it import FTC, FtcRun, alive, assert_all_gone, main, run, run_json, tmpdir, wait_for

DURATION = "0.02"


class ExternalPlant(unittest.TestCase):
    def setUp(self):
        self.dir = tmpdir("external")
        self.plant = None

    def tearDown(self):
        if self.plant is not None and self.plant.poll() is None:
            self.plant.kill()
            self.plant.wait()
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_a_separately_started_plant_gives_the_built_in_result(self):
        sim = os.path.join(self.dir, "sim")
        self.assertEqual(run([FTC, "simulate", "--duration", DURATION, "--out", sim, "--quiet"]).returncode, 0)
        r = FtcRun(["--mode", "lockstep", "--duration", DURATION, "--plant", "external"], os.path.join(self.dir, "run"))
        try:
            j = wait_for(lambda: (run_json(r.out) or {}).get("external"), 30, "run.json naming the external plant")
            self.assertNotIn("plant", run_json(r.out)["pids"])  # ftc started no plant
            argv = j["plant"]["argv"]
            self.assertTrue(argv[0].endswith("ftc-plant"), argv)
            with open(os.path.join(self.dir, "plant.log"), "w") as log:
                self.plant = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT)
            self.assertEqual(r.wait(300), 0, r.stdout + r.stderr)
            self.assertEqual(self.plant.wait(timeout=30), 0)
        finally:
            r.kill()
        self.assertIn("waiting up to", r.stderr)
        with open(os.path.join(r.out, "trajectory.csv"), "rb") as a, open(os.path.join(sim, "trajectory.csv"), "rb") as b:
            self.assertTrue(a.read() == b.read(), "the run with the external plant differs from simulate")
        s = r.summary()
        plant = [p for p in s["processes"] if p["name"] == "plant"][0]
        self.assertEqual(plant["exit"], "external (not started by ftc)")
        self.assertEqual(plant["last_state"], "done")

    def test_no_plant_ends_the_run_after_the_discovery_timeout_naming_it(self):
        r = FtcRun(["--mode", "lockstep", "--duration", DURATION, "--plant", "external", "--discovery-timeout", "2"],
                   os.path.join(self.dir, "run"))
        rc = r.wait(120)
        self.assertEqual(rc, 3, r.stdout + r.stderr)
        self.assertIn("plant", r.summary()["partial_reason"])
        assert_all_gone(self, run_json(r.out)["pids"])


if __name__ == "__main__":
    main()
