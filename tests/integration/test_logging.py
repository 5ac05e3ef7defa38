"""One logging setup for every process (issue 14): SPDLOG_LEVEL and --log-level change what the
orchestrator and every agent print, every log line has the same format, --quiet prints nothing
on success, results go to stdout and diagnostics to stderr."""
import os
import re
import shutil
import unittest

from ftc_it import FTC, main, run, tmpdir

# "[2026-12-15 11:20:05.908] [ftc-follower] [info] ..."
LINE = re.compile(r"^\[\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3}\] \[(ftc|ftc-leader|ftc-follower|ftc-plant)\] "
                  r"\[(trace|debug|info|warning|error|critical)\] \S")
AGENTS = ["leader", "plant"] + ["follower-%d" % i for i in range(1, 6)]


class Logging(unittest.TestCase):
    def setUp(self):
        self.dir = tmpdir("logging")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def run_ftc(self, name, extra=(), env=None):
        out = os.path.join(self.dir, name)
        r = run([FTC, "run", "--mode", "lockstep", "--duration", "0.01", "--out", out, "--no-progress"] + list(extra),
                env=dict(os.environ, **(env or {})))
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        logs = {}
        for a in AGENTS:
            with open(os.path.join(out, "logs", a + ".log")) as f:
                logs[a] = f.read().splitlines()
        return r, logs

    def levels(self, lines):
        found = set()
        for line in lines:
            m = LINE.match(line)
            self.assertIsNotNone(m, "not in the common format: %r" % line)
            found.add(m.group(2))
        return found

    def test_spdlog_level_debug_reaches_every_process(self):
        r, logs = self.run_ftc("debug", env={"SPDLOG_LEVEL": "debug"})
        self.assertIn("debug", self.levels(r.stderr.splitlines()))
        for a, lines in logs.items():
            self.assertIn("debug", self.levels(lines), a)
        self.assertIn("bounds met", r.stdout)  # the results: on stdout, not log lines

    def test_default_is_info_without_debug(self):
        r, logs = self.run_ftc("info")
        self.assertEqual(self.levels(r.stderr.splitlines()), {"info"})
        for a, lines in logs.items():
            self.assertEqual(self.levels(lines), {"info"}, a)

    def test_log_level_warn_silences_info_everywhere_and_beats_spdlog_level(self):
        r, logs = self.run_ftc("warn", ["--log-level", "warn"], env={"SPDLOG_LEVEL": "debug"})
        self.assertEqual(r.stderr, "")
        for a, lines in logs.items():
            self.assertEqual(lines, [], a)
        self.assertIn("bounds met", r.stdout)

    def test_quiet_prints_nothing_on_success(self):
        r, logs = self.run_ftc("quiet", ["--quiet"])
        self.assertEqual((r.stdout, r.stderr), ("", ""))
        sim = os.path.join(self.dir, "sim")
        for args in (["simulate", "--duration", "0.01", "--out", sim, "--report"],
                     ["validate", os.path.join(os.path.dirname(__file__), "..", "..", "scenarios",
                                               "paper-example.yaml")],
                     ["collect", os.path.join(self.dir, "quiet")],
                     ["report", sim]):
            r = run([FTC] + args + ["--quiet"])
            self.assertEqual((r.returncode, r.stdout, r.stderr), (0, "", ""), args)

    def test_errors_go_to_stderr_as_log_lines(self):
        r = run([FTC, "validate", "/nonexistent/scenario.yaml"])
        self.assertNotEqual(r.returncode, 0)
        self.assertEqual(r.stdout, "")
        self.assertEqual(self.levels(r.stderr.splitlines()), {"error"})
        self.assertIn("/nonexistent/scenario.yaml", r.stderr)
        r = run([FTC, "simulate", "--log-level", "loud"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("--log-level", r.stderr)
        # spdlog alone would take an unknown level as "off" and print nothing at all.
        for exe in ("ftc", "ftc-leader", "ftc-follower", "ftc-plant"):
            r = run([os.path.join(os.path.dirname(FTC), exe), "--help"], env=dict(os.environ, SPDLOG_LEVEL="info,ftc=loud"))
            self.assertEqual(r.returncode, 2, exe)
            self.assertIn("SPDLOG_LEVEL='info,ftc=loud': unknown level 'loud'", r.stderr, exe)


if __name__ == "__main__":
    main()
