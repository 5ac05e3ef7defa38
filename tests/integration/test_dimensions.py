"""Agents in R^d (dimension: d, docs/dimensions.md): scenarios/hexagon-formation.yaml in the
plane through `ftc simulate` and `ftc report`, checked against the CSV itself, and the commands
that carry one axis only refusing such a scenario instead of running its first axis alone."""
import math
import os
import unittest

from ftc_it import FTC, SCENARIOS, load_json, main, run, tmpdir

HEXAGON = os.path.join(SCENARIOS, "hexagon-formation.yaml")


class Dimensions(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.out = os.path.join(tmpdir("dim"), "hex")
        cls.r = run([FTC, "simulate", HEXAGON, "--out", cls.out, "--report"])

    def test_the_hexagon_forms_within_the_per_axis_bounds(self):
        self.assertEqual(self.r.returncode, 0, self.r.stderr)
        s = load_json(os.path.join(self.out, "summary.json"))
        self.assertEqual(s["dimension"], 2)
        self.assertEqual([a["axis"] for a in s["axes"]], [1, 2])
        for a in s["axes"]:
            self.assertTrue(a["bounds_met"]["all"], a)
        self.assertTrue(s["bounds_met"]["all"], s["bounds_met"])
        # The top-level settling time is the latest over the axes.
        for key in ("observer_velocity", "observer_position", "tracking"):
            self.assertEqual(s["settling_time"][key], max(a["settling_time"][key] for a in s["axes"]), key)
        # Independent of ftc's meters: the last row of trajectory.csv has x_i - x0 = d_i on both
        # axes, d_i = 1.5 (cos((i-1) pi/3), sin((i-1) pi/3)) from the scenario's comments.
        with open(os.path.join(self.out, "trajectory.csv")) as f:
            rows = f.read().splitlines()
        head, last = rows[0].split(","), [float(v) for v in rows[-1].split(",")]
        col = {name: k for k, name in enumerate(head)}
        for i in range(1, 7):
            phi = (i - 1) * math.pi / 3
            for a, want in ((1, 1.5 * math.cos(phi)), (2, 1.5 * math.sin(phi))):
                got = last[col["x%d_%d" % (i, a)]] - last[col["x0_%d" % a]]
                self.assertAlmostEqual(got, want, delta=1e-3, msg="follower %d axis %d" % (i, a))
        # The leader is on its circle of radius 3.
        self.assertAlmostEqual(math.hypot(last[col["x0_1"]], last[col["x0_2"]]), 3.0, delta=1e-3)

    def test_the_report_draws_the_plane_and_each_axis(self):
        self.assertEqual(self.r.returncode, 0, self.r.stderr)
        for name in ("paths", "axes_errors", "max_error"):
            self.assertTrue(os.path.getsize(os.path.join(self.out, "report", name + ".png")) > 10000, name)
        self.assertTrue(os.path.exists(os.path.join(self.out, "report.html")))

    def test_commands_that_carry_one_axis_refuse(self):
        for args in (["run", HEXAGON, "--duration", "0.01"], ["verify", HEXAGON, "--samples", "4"],
                     ["simulate", HEXAGON, "--network", "loss=1%"]):
            r = run([FTC] + args + ["--out", os.path.join(tmpdir("dim-refused"), "x")])
            self.assertEqual(r.returncode, 2, (args, r.stderr))
            self.assertIn("dimension 2", r.stderr, args)

    def test_design_prints_each_axis(self):
        r = run([FTC, "design", HEXAGON])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("axis 1 of 2:", r.stdout)
        self.assertIn("axis 2 of 2:", r.stdout)


if __name__ == "__main__":
    main()
