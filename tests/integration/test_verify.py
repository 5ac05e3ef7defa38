"""`ftc verify` (issue 15): Monte-Carlo settling times against the bounds. The argmax start
replays with `ftc simulate` to the same settling time; shards merged equal one run; the thread
count changes nothing; an exceedance gets its own scenario and an explanation; bad flags are
refused naming the flag; a stopped run keeps its finished chunks and resumes to the outputs of
one run. Short horizons keep it quick: the statistics themselves are checked by
the core tests (core/tests/verify_test.cc)."""
import math
import os
import shutil
import signal
import subprocess
import time
import unittest

from ftc_it import FTC, load_json, main, run, tmpdir

METRICS = ("observer_velocity", "observer_position", "tracking")
TIMING = ("wall_s", "threads", "agent_steps_per_second")
# 0.3 s: the observer settles (bounds 0.1 s and 1 s), magnitudes to 3e3 make some Euler lanes
# diverge, so that the implicit rerun is exercised too.
COMMON = ["--duration", "0.3", "--max-magnitude", "3e3", "--quiet"]


def verify(args, out):
    return run([FTC, "verify"] + COMMON + args + ["--out", out])


def without_timing(j):
    return {k: v for k, v in j.items() if k not in TIMING}


def assert_same_outputs(test, one, other, what):
    """Every file of run `one` is byte-identical in `other`, and verify.json equal but for timing."""
    for name in sorted(os.listdir(one)):
        if name == "verify.json":
            continue
        with open(os.path.join(one, name), "rb") as a, open(os.path.join(other, name), "rb") as b:
            test.assertTrue(a.read() == b.read(), name + " differs between one run and " + what)
    a = without_timing(load_json(os.path.join(one, "verify.json")))
    b = without_timing(load_json(os.path.join(other, "verify.json")))
    test.assertEqual(a, b)
    return b


class Verify(unittest.TestCase):
    def setUp(self):
        self.dir = tmpdir("verify")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_the_argmax_replays_with_simulate_to_the_same_settling_time(self):
        out = os.path.join(self.dir, "v")
        r = verify(["--samples", "24", "--protocol", "autonomous", "--explain", "0", "--report"], out)
        self.assertEqual(r.returncode, 0, r.stderr)
        for f in ("report.html", "settling_vs_magnitude.png", "settling_vs_magnitude.pdf", "histograms.svg"):
            self.assertGreater(os.path.getsize(os.path.join(out, f)), 1000, f)
        with open(os.path.join(out, "report.html")) as f:
            page = f.read()
        self.assertIn("argmax-autonomous-tracking.yaml", page)
        self.assertIn("settling_vs_magnitude.png", page)
        j = load_json(os.path.join(out, "verify.json"))
        self.assertEqual(j["samples"], 24)
        auto = j["protocols"]["autonomous"]
        self.assertGreater(auto["implicit_reruns"], 0, "no Euler lane diverged: the rerun is not exercised")
        self.assertGreater(j["agent_steps_per_second"], 0)
        replayed = 0
        for m in METRICS:
            st = auto[m]
            self.assertIn("worst_over_bound", st)
            if st["worst"] is None:
                continue
            sim = os.path.join(self.dir, "sim-" + m)
            r = run([FTC, "simulate", os.path.join(out, st["argmax"]), "--out", sim, "--quiet"])
            self.assertEqual(r.returncode, 0, r.stderr)
            s = load_json(os.path.join(sim, "summary.json"))
            self.assertEqual(s["settling_time"][m], st["worst"], m)  # bit for bit: the lane is Simulate
            replayed += 1
        self.assertGreaterEqual(replayed, 2)
        with open(os.path.join(out, "samples.csv")) as f:
            rows = f.read().splitlines()
        self.assertEqual(len(rows), 1 + 24)
        self.assertTrue(any(",implicit," in row for row in rows))

    def test_shards_merged_and_any_thread_count_equal_one_run(self):
        args = ["--samples", "30", "--seed", "5", "--explain", "0"]
        one = os.path.join(self.dir, "one")
        self.assertEqual(verify(args + ["--threads", "1"], one).returncode, 0)
        shards = []
        for i in range(3):
            d = os.path.join(self.dir, "shard%d" % i)
            r = verify(args + ["--threads", "2", "--shard", "%d/3" % i], d)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertTrue(load_json(os.path.join(d, "verify.json"))["partial"])
            shards.append(d)
        merged = os.path.join(self.dir, "merged")
        r = run([FTC, "verify", "--quiet", "--explain", "0", "--merge"] + shards + ["--out", merged])
        self.assertEqual(r.returncode, 0, r.stderr)
        b = assert_same_outputs(self, one, merged, "the merged shards")
        self.assertFalse(b["partial"])
        # A missing shard is named.
        r = run([FTC, "verify", "--quiet", "--merge"] + shards[:2] + ["--out", os.path.join(self.dir, "m2")])
        self.assertEqual(r.returncode, 1)
        self.assertIn("missing shards 2/3", r.stderr)

    def test_an_exceedance_gets_a_scenario_and_an_explanation(self):
        # The non-autonomous observer's velocity bound, t0 + eta_1 T_c1 = 0.09704 s, is exceeded
        # from starts of 1e3 and more (docs/verify.md); the finer rerun says whether the step is
        # to blame.
        out = os.path.join(self.dir, "x")
        r = run([FTC, "verify", "--duration", "0.3", "--samples", "2", "--protocol", "non-autonomous",
                 "--min-magnitude", "1e3", "--max-magnitude", "1e4", "--explain", "1", "--out", out])
        self.assertEqual(r.returncode, 0, r.stderr)
        j = load_json(os.path.join(out, "verify.json"))
        ex = [e for e in j["exceedances"] if e["metric"] == "observer_velocity"]
        self.assertEqual(len(ex), 1, j["exceedances"])
        e = ex[0]
        self.assertGreater(e["settling"], e["bound"])
        self.assertIn(e["explanation"].split(":")[0], ("discretisation", "a violation of the bound"))
        self.assertIn("exceeded: non-autonomous observer_velocity", r.stdout)
        sim = os.path.join(self.dir, "sim")
        r = run([FTC, "simulate", os.path.join(out, e["file"]), "--out", sim, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(load_json(os.path.join(sim, "summary.json"))["settling_time"]["observer_velocity"],
                         e["settling"])

    def test_the_search_finds_no_less_than_the_monte_carlo_and_replays(self):
        out = os.path.join(self.dir, "s")
        r = run([FTC, "verify", "--duration", "0.3", "--max-magnitude", "1e2", "--samples", "8", "--protocol",
                 "autonomous", "--explain", "0", "--search", "20", "--out", out])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("search: autonomous observer_velocity", r.stdout)
        st = load_json(os.path.join(out, "verify.json"))["protocols"]["autonomous"]["observer_velocity"]
        s = st["search"]
        self.assertGreaterEqual(s["worst"], st["worst"])  # it starts from the Monte-Carlo's worst
        self.assertLessEqual(s["evaluations"], 21)
        sim = os.path.join(self.dir, "sim")
        r = run([FTC, "simulate", os.path.join(out, s["file"]), "--out", sim, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(load_json(os.path.join(sim, "summary.json"))["settling_time"]["observer_velocity"], s["worst"])

    def test_a_stopped_run_keeps_its_chunks_and_resumes_to_one_run(self):
        # 600 samples per protocol on 1 thread: chunks of 512, so the run is stopped after its
        # first chunk and resumed with the rest; a torn last line (a crash while writing it) is
        # dropped on resume. The outputs equal one uninterrupted run's.
        args = ["--samples", "600", "--seed", "7", "--explain", "0", "--threads", "1"]
        one = os.path.join(self.dir, "one")
        self.assertEqual(verify(args, one).returncode, 0)
        out = os.path.join(self.dir, "stopped")
        csv = os.path.join(out, "samples.csv")
        p = subprocess.Popen([FTC, "verify"] + COMMON + args + ["--out", out], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and p.poll() is None:
                if os.path.exists(csv) and sum(1 for _ in open(csv)) > 1:
                    break
                time.sleep(0.05)
            t0 = time.monotonic()
            p.send_signal(signal.SIGINT)
            _, err = p.communicate(timeout=30)
            self.assertLess(time.monotonic() - t0, 10.0)  # the chunk in progress is abandoned at once
        finally:
            if p.poll() is None:
                p.kill()
                p.wait()
        self.assertEqual(p.returncode, 3, err)
        self.assertIn("continue with: ftc verify --resume", err)
        j = load_json(os.path.join(out, "verify.json"))
        self.assertTrue(j["partial"] and j["stopped"])
        done = j["protocols"]["autonomous"]["completed"]
        self.assertEqual(done, 512)
        with open(csv) as f:
            self.assertEqual(len(f.read().splitlines()), 1 + done)
        self.assertTrue(os.path.exists(os.path.join(out, "checkpoint.json")))
        with open(csv, "a") as f:
            f.write("autonomous,512,3.5")  # torn: no newline
        # A resumed run takes the stopped run's options, and refuses others.
        r = run([FTC, "verify", "--resume", out, "--samples", "5", "--seed", "2"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("--samples, --seed", r.stderr)
        r = run([FTC, "verify", "--resume", out, "--threads", "2", "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "checkpoint.json")))
        # agent_steps too: the abandoned chunk's steps are not counted.
        assert_same_outputs(self, one, out, "the resumed run")
        # Nothing to resume in a finished run's directory.
        r = run([FTC, "verify", "--resume", one])
        self.assertEqual(r.returncode, 1)
        self.assertIn("checkpoint.json", r.stderr)

    def test_a_known_exceeding_start_exceeds_with_the_papers_design_and_not_with_the_corrected(self):
        # tests/data/known-exceeding-start.yaml: a start verify found. The bounds are computed
        # here from the paper's formulas, independently of ftc: eta = 1 - exp(-alpha_hat T),
        # bound = t0 + eta_1 T_c1 (velocity) and + eta_2 T_c2 (position); the corrected T is the
        # smallest whose window covers the deadline in tau-time, -ln(1 - sqrt(1 - e^{-a Tc}))/a,
        # which makes 1 - eta^2 = e^{-a Tc}.
        data = os.path.join(os.path.dirname(__file__), "..", "data", "known-exceeding-start.yaml")
        text = open(data).read()
        d = tmpdir("corrected")

        def settle(yaml_text, name):
            path = os.path.join(d, name + ".yaml")
            with open(path, "w") as f:
                f.write(yaml_text)
            out = os.path.join(d, name)
            # Forward Euler diverges from this start at dt = 1e-5 (as verify reports); the implicit
            # scheme at dt = 1e-6 is what verify replays it with.
            r = run([FTC, "simulate", path, "--duration", "1.2", "--scheme", "implicit", "--dt", "1e-6", "--out", out,
                     "--quiet"])
            self.assertEqual(r.returncode, 0, r.stderr)
            return load_json(os.path.join(out, "summary.json"))

        def bounds(t_alpha, t_beta):
            eta1 = 1.0 - math.exp(-220.0 * t_alpha)
            eta2 = 1.0 - math.exp(-90.0 * t_beta)
            return eta1 * 0.1, eta1 * 0.1 + eta2 * 0.9

        paper = settle(text, "paper")
        v_bound, x_bound = bounds(0.016, 0.055)
        self.assertAlmostEqual(paper["bound"]["observer_velocity"], v_bound, places=9)
        self.assertGreater(paper["settling_time"]["observer_velocity"], v_bound)  # the exceedance
        self.assertGreater(paper["settling_time"]["observer_position"], x_bound)
        self.assertFalse(paper["conditions_hold"])  # the window condition fails, and says so

        corrected = settle(text.replace("  design: paper\n", "  design: corrected\n")
                           .replace("  T: [0.016, 0.055, 1.5]\n", ""), "corrected")
        # 1 - sqrt(1 - x) written as x / (1 + sqrt(1 - x)): e^{-81} is below double's epsilon.
        smallest = [-math.log(math.exp(-a * tc) / (1.0 + math.sqrt(1.0 - math.exp(-a * tc)))) / a
                    for a, tc in ((220.0, 0.1), (90.0, 0.9))]
        v_bound, x_bound = bounds(*smallest)
        self.assertAlmostEqual(corrected["bound"]["observer_velocity"], v_bound, places=9)
        self.assertAlmostEqual(corrected["bound"]["observer_position"], x_bound, places=9)
        self.assertLessEqual(corrected["settling_time"]["observer_velocity"], v_bound)
        self.assertLessEqual(corrected["settling_time"]["observer_position"], x_bound)
        self.assertTrue(corrected["bounds_met"]["observer_velocity"])
        self.assertTrue(corrected["bounds_met"]["observer_position"])

    def test_bad_flags_are_refused_naming_the_flag(self):
        out = os.path.join(self.dir, "bad")
        for args, words in ((["--shard", "3/3"], "--shard"), (["--shard", "x"], "--shard"),
                            (["--min-magnitude", "1e4"], "--min-magnitude"),
                            (["--protocol", "both-ways"], "--protocol"), (["--samples", "0"], "--samples")):
            r = verify(args, out)
            self.assertEqual(r.returncode, 2, (args, r.stderr))
            self.assertIn(words, r.stderr, args)
        r = run([FTC, "verify", "--merge", self.dir, "--out", out])
        self.assertEqual(r.returncode, 1)
        self.assertIn("verify.json", r.stderr)
        # A damaged checkpoint is refused naming the key.
        bad = os.path.join(self.dir, "badcp")
        os.makedirs(bad)
        with open(os.path.join(bad, "checkpoint.json"), "w") as f:
            f.write('{"seed": "x"}')
        r = run([FTC, "verify", "--resume", bad])
        self.assertEqual(r.returncode, 1)
        self.assertIn("checkpoint.json: 'seed'", r.stderr)


if __name__ == "__main__":
    main()
