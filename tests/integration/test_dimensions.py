"""Agents in R^d (dimension: d, docs/dimensions.md): scenarios/hexagon-formation.yaml in the
plane through `ftc simulate` and `ftc report`, checked against the CSV itself; the same hexagon
and scenarios/tetrahedron-3d.yaml over DDS, in lock-step (equal to `ftc simulate` byte for byte)
and in real time at 1 kHz; and the commands that carry one axis only refusing such a scenario
instead of running its first axis alone."""
import math
import os
import unittest

from ftc_it import FTC, SCENARIOS, FtcRun, load_json, main, read_file, run, tmpdir

HEXAGON = os.path.join(SCENARIOS, "hexagon-formation.yaml")
TETRAHEDRON = os.path.join(SCENARIOS, "tetrahedron-3d.yaml")
# 1 kHz with the implicit scheme, the plant integrating at 1e-4 s: the real-time loop's setting.
AT_1KHZ = ["--scheme", "implicit", "--dt", "1e-4", "--period", "1e-3", "--duration", "3"]


def assert_each_axis_meets_its_bounds(test, s, d):
    test.assertEqual(s["dimension"], d)
    test.assertEqual([a["axis"] for a in s["axes"]], list(range(1, d + 1)))
    for a in s["axes"]:
        test.assertTrue(a["bounds_met"]["all"], a)
    test.assertTrue(s["bounds_met"]["all"], s["bounds_met"])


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
        for args in (["verify", HEXAGON, "--samples", "4"],):
            r = run([FTC] + args + ["--out", os.path.join(tmpdir("dim-refused"), "x")])
            self.assertEqual(r.returncode, 2, (args, r.stderr))
            self.assertIn("dimension 2", r.stderr, args)

    def test_a_network_prediction_carries_every_axis(self):
        # ftc simulate --network in the plane: every axis over the one network. Without loss it
        # is the sampled-data simulation at the same period, byte for byte; with 10 % loss the
        # same draws hit both axes (summary's tally), and the run still settles the formation.
        d = tmpdir("dim-network")
        common = [HEXAGON, "--period", "0.005", "--duration", "3", "--scheme", "implicit", "--quiet"]
        for name, extra in (("plain", []), ("ideal", ["--network", "loss=0", "--rate", "200"]),
                            ("lossy", ["--network", "loss=0.1,seed=4", "--rate", "200"])):
            r = run([FTC, "simulate"] + common + extra + ["--out", os.path.join(d, name)])
            self.assertEqual(r.returncode, 0, (name, r.stderr))
        self.assertEqual(read_file(os.path.join(d, "ideal", "trajectory.csv")),
                         read_file(os.path.join(d, "plain", "trajectory.csv")))
        s = load_json(os.path.join(d, "lossy", "summary.json"))
        self.assertEqual(s["dimension"], 2)
        self.assertGreater(s["network"]["samples_lost"], 0)
        self.assertAlmostEqual(s["network"]["samples_lost"] / s["network"]["samples_sent"], 0.1, delta=0.02)
        self.assertLess(s["steady_state"]["position"], 0.05, s["steady_state"])
        self.assertNotEqual(read_file(os.path.join(d, "lossy", "trajectory.csv")),
                            read_file(os.path.join(d, "plain", "trajectory.csv")))

    def test_design_prints_each_axis(self):
        r = run([FTC, "design", HEXAGON])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("axis 1 of 2:", r.stdout)
        self.assertIn("axis 2 of 2:", r.stdout)


class DimensionsOverDds(unittest.TestCase):
    def test_3d_lockstep_equals_simulate_byte_for_byte(self):
        # The paper's forward Euler at dt = 1e-5 over 0.05 s (5001 periods, every axis): 6 processes
        # exchange 3-vectors; each axis's step must see exactly its own inputs.
        base = tmpdir("dim3")
        sim, ls = os.path.join(base, "sim"), os.path.join(base, "ls")
        args = [TETRAHEDRON, "--duration", "0.05", "--quiet"]
        r = run([FTC, "simulate"] + args + ["--out", sim])
        self.assertEqual(r.returncode, 0, r.stderr)
        r = FtcRun(args, ls)
        self.assertEqual(r.wait(300), 0, r.stderr)
        want = read_file(os.path.join(sim, "trajectory.csv"))
        self.assertEqual(want.splitlines()[0].count("_3"), 2 + 4 * 5)  # x0_3, v0_3, x/v/xhat/vhat/u of 4
        self.assertEqual(want, read_file(os.path.join(ls, "trajectory.csv")))
        a, b = load_json(os.path.join(sim, "summary.json")), r.summary()
        self.assertEqual(b["dimension"], 3)
        self.assertEqual(a["axes"], b["axes"])
        self.assertEqual(a["settling_time"], b["settling_time"])
        # ftc collect rebuilds the same file from the records alone.
        os.remove(os.path.join(ls, "trajectory.csv"))
        c = run([FTC, "collect", ls, "--quiet"])
        self.assertEqual(c.returncode, 0, c.stderr)
        self.assertEqual(want, read_file(os.path.join(ls, "trajectory.csv")))

    def test_hexagon_in_lockstep_at_1khz_forms_within_each_axis_bounds(self):
        # Tolerance 0.03: at h = 1 ms the sampled observer's velocity estimate chatters at about
        # 0.027 m/s on this circle (ftc simulate's steady_state.velocity_estimate with the same
        # flags; it shrinks with h, docs/sampled-data.md), so 1e-3 would never settle.
        base = tmpdir("hex-ls")
        sim, ls = os.path.join(base, "sim"), os.path.join(base, "ls")
        args = [HEXAGON] + AT_1KHZ + ["--tolerance", "0.03", "--quiet"]
        r = run([FTC, "simulate"] + args + ["--out", sim])
        self.assertEqual(r.returncode, 0, r.stderr)
        r = FtcRun(args, ls)
        self.assertEqual(r.wait(300), 0, r.stderr)
        self.assertEqual(read_file(os.path.join(sim, "trajectory.csv")), read_file(os.path.join(ls, "trajectory.csv")))
        assert_each_axis_meets_its_bounds(self, r.summary(), 2)

    def test_hexagon_in_real_time_at_1khz_forms_within_each_axis_bounds(self):
        # Tolerance 0.05: the sampled observer's chatter (0.027 m/s, above) plus what late samples
        # add on a loaded machine. A machine that cannot keep up with 8 processes at 1 kHz says
        # "overloaded" (rc 3); then the test tries 500 Hz once, where the chatter is twice as large.
        for rate, tol in ((1000, 0.05), (500, 0.1)):
            r = FtcRun([HEXAGON, "--mode", "realtime", "--rate", str(rate), "--dt", "1e-4", "--duration", "3",
                        "--tolerance", str(tol)])
            rc = r.wait(300)
            if rc == 3 and "overloaded" in r.stderr and rate != 500:
                print("real time at %d Hz: this machine was overloaded; trying 500 Hz" % rate)
                continue
            break
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        self.assertFalse(s["partial"], s.get("partial_reason"))
        self.assertEqual(s["periods_recorded"], 3 * rate + 1)
        assert_each_axis_meets_its_bounds(self, s, 2)
        print("hexagon in real time at %d Hz: steady |x - d - x0| %.3g, |vhat - v0| %.3g" %
              (rate, s["steady_state"]["position"], s["steady_state"]["velocity_estimate"]))
        self.assertLess(s["steady_state"]["position"], 1e-2, s["steady_state"])


if __name__ == "__main__":
    main()
