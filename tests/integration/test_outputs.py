"""docs/outputs.md and docs/summary.schema.json describe what ftc writes (issue 14): a summary of
every kind validates against the schema (simulate of both protocols and over a network model,
lock-step and real-time runs, the placeholder of a run still going), the schema rejects an
undocumented or mistyped key, trajectory.csv has the documented columns, and every summary key
and CSV column is named in docs/outputs.md. (Every other test that reads a summary.json through
ftc_it.load_json validates it too.)"""
import copy
import os
import re
import shutil
import unittest

from ftc_it import FTC, FtcRun, load_json, main, read_file, run, tmpdir, validate_summary

DOCS = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "outputs.md")


def keys(obj, prefix=""):
    """Every key of a JSON object, recursively (list items: their keys)."""
    out = set()
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.add(k)
            out |= keys(v)
    elif isinstance(obj, list):
        for v in obj:
            out |= keys(v)
    return out


class Outputs(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tmpdir("outputs")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def simulate(self, name, *args):
        out = os.path.join(self.dir, name)
        r = run([FTC, "simulate", "--duration", "0.2", "--out", out, "--quiet"] + list(args))
        self.assertEqual(r.returncode, 0, r.stderr)
        return out, load_json(os.path.join(out, "summary.json"))  # validated there

    def test_simulate_summaries_validate_and_are_documented(self):
        docs = read_file(DOCS)
        seen = set()
        for name, args in (("auto", []), ("non-auto", ["--protocol", "non-autonomous"]),
                           ("network", ["--network", "loss=5%,delay=1ms,seed=3", "--rate", "1000"])):
            out, s = self.simulate(name, *args)
            seen |= keys(s)
        for k in sorted(seen):
            self.assertTrue("`%s`" % k in docs, "summary.json key %s is not in docs/outputs.md" % k)

    def test_trajectory_columns_are_the_documented_ones(self):
        out, s = self.simulate("columns")
        header = read_file(os.path.join(out, "trajectory.csv")).splitlines()[0].split(",")
        n = s["n_followers"]
        expected = ["t", "x0", "v0"] + ["%s%d" % (c, i) for c in ("x", "v", "xhat", "vhat", "u")
                                        for i in range(1, n + 1)]
        self.assertEqual(header, expected)
        docs = read_file(DOCS)
        for c in ("`t`", "`x0`", "`v0`", "`x1` .. `xN`", "`v1` .. `vN`", "`xhat1` .. `xhatN`", "`vhat1` .. `vhatN`",
                  "`u1` .. `uN`"):
            self.assertIn(c, docs)

    def test_run_summaries_and_the_placeholder_validate(self):
        r = FtcRun(["--mode", "realtime", "--rate", "500", "--duration", "1.0"], os.path.join(self.dir, "rt"))
        try:
            r.wait_running(50)
            placeholder = load_json(os.path.join(r.out, "summary.json"))  # a run still going
            self.assertTrue(placeholder["partial"])
            self.assertEqual(r.wait(300), 0, r.stdout + r.stderr)
        finally:
            r.kill()
        s = r.summary()
        self.assertIn("loop", s)
        docs = read_file(DOCS)
        topics = set()  # a loop's inputs are keyed by topic name (documented as such)
        for p in s["processes"]:
            topics |= set(p.get("loop", {}).get("inputs", {}).keys())
        for k in sorted(keys(s) - topics):
            self.assertTrue("`%s`" % k in docs, "summary.json key %s is not in docs/outputs.md" % k)

    def test_the_schema_rejects_what_the_docs_do_not_describe(self):
        _, s = self.simulate("strict")
        bad = copy.deepcopy(s)
        bad["undocumented"] = 1
        with self.assertRaisesRegex(AssertionError, "undocumented"):
            validate_summary(bad)
        bad = copy.deepcopy(s)
        bad["settling_time"]["tracking"] = "soon"
        with self.assertRaisesRegex(AssertionError, "settling_time/tracking"):
            validate_summary(bad)
        bad = copy.deepcopy(s)
        del bad["bound"]
        with self.assertRaisesRegex(AssertionError, "bound"):
            validate_summary(bad)

    def test_a_short_horizon_is_reported_as_undetermined(self):
        out = os.path.join(self.dir, "short")
        r = run([FTC, "simulate", "--duration", "0.05", "--out", out])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("bounds met (corrected): undetermined: s(x~) not reached by t = 0.05 s; bound 1.00 s, "
                      "s(e) not reached by t = 0.05 s; bound 2.41 s", r.stdout)
        self.assertNotIn("bounds met (corrected): NO", r.stdout)
        s = load_json(os.path.join(out, "summary.json"))
        self.assertIsNone(s["bounds_met"]["all"])
        self.assertIsNone(s["bounds_met"]["tracking"])
        self.assertTrue(s["bounds_met"]["observer_velocity"])  # settled at 0.0099 s, bound 0.1 s


if __name__ == "__main__":
    main()
