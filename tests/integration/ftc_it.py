"""Helpers for ftc's integration tests: run the binaries, read run directories, check cleanup."""
import atexit
import csv
import json
import os
import sys
import shutil
import signal
import struct
import subprocess
import tempfile
import time
import unittest

BIN = os.environ.get("FTC_BIN", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin"))
SCENARIOS = os.environ.get("FTC_SCENARIOS", os.path.join(os.path.dirname(__file__), "..", "..", "scenarios"))
FTC = os.path.join(BIN, "ftc")


def run(args, timeout=600, **kw):
    """Runs a command to completion; returns CompletedProcess with text output."""
    return subprocess.run(args, capture_output=True, text=True, timeout=timeout, **kw)


_made = []


def _remove_made():
    """At the end of a test file's process: every directory tmpdir() made goes (FTC_KEEP_TMP=1
    keeps them, to look at a failure)."""
    if os.environ.get("FTC_KEEP_TMP") == "1":
        return
    for d in _made:
        shutil.rmtree(d, ignore_errors=True)


atexit.register(_remove_made)


def tmpdir(prefix):
    d = tempfile.mkdtemp(prefix="ftc-it-" + prefix + "-")
    _made.append(d)
    return d


SCHEMA = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "summary.schema.json")
_validator = None


def validate_summary(summary, path="summary.json"):
    """Checks a summary against docs/summary.schema.json (jsonschema, Debian's python3-jsonschema);
    raises AssertionError naming the file and the key."""
    global _validator
    if _validator is None:
        import jsonschema
        with open(SCHEMA) as f:
            schema = json.load(f)
        _validator = jsonschema.Draft202012Validator(schema)
    # The schema is oneOf(placeholder, result): report the errors of the branch the file meant.
    branch = "placeholder" if set(summary) <= {"mode", "partial", "partial_reason", "periods_recorded"} else "result"
    one = {k: v for k, v in _validator.schema.items() if k != "oneOf"}
    one["$ref"] = "#/$defs/" + branch
    errors = sorted(_validator.evolve(schema=one).iter_errors(summary), key=lambda e: list(e.absolute_path))
    if errors:
        raise AssertionError("%s does not match docs/summary.schema.json: %s" % (path, "; ".join(
            "%s: %s" % ("/".join(str(p) for p in e.absolute_path) or "(top)", e.message[:300]) for e in errors[:5])))
    assert _validator.is_valid(summary), path


def load_json(path):
    """Reads a JSON file; every summary.json read by a test is checked against the schema."""
    with open(path) as f:
        data = json.load(f)
    if os.path.basename(path) == "summary.json":
        validate_summary(data, path)
    return data


def read_file(path):
    with open(path) as f:
        return f.read()


def wait_for(pred, timeout, what):
    end = time.time() + timeout
    while time.time() < end:
        v = pred()
        if v:
            return v
        time.sleep(0.05)
    raise AssertionError("timed out after %.0f s waiting for %s" % (timeout, what))


def run_json(run_dir):
    path = os.path.join(run_dir, "run.json")
    return load_json(path) if os.path.exists(path) else None


def alive(pid):
    """True if pid exists and is not a zombie."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def shm_entries():
    try:
        return set(os.listdir("/dev/shm"))
    except FileNotFoundError:
        return set()


def recorded_periods(path):
    """Records complete in a record file (io/include/ftc/records.h): the header's count, which
    the writer stores after each record into a file it reserved in advance."""
    try:
        with open(path, "rb") as f:
            header = f.read(64)
    except FileNotFoundError:
        return 0
    if len(header) < 40:
        return 0
    flags, = struct.unpack_from("<i", header, 20)
    written, = struct.unpack_from("<q", header, 32)
    return written if flags & 1 else 0


def tracking_errors(run_dir):
    """(t, max over followers i of max(|x_i - x0|, |v_i - v0|)) per row of trajectory.csv: the
    quantity the tracking settling time is judged on (docs/outputs.md), without formation offsets."""
    with open(os.path.join(run_dir, "trajectory.csv")) as f:
        rows = list(csv.DictReader(f))
    n = sum(1 for c in rows[0] if c.startswith("v") and c[1:].isdigit()) - 1
    out = []
    for r in rows:
        x0, v0 = float(r["x0"]), float(r["v0"])
        e = max(max(abs(float(r["x%d" % i]) - x0), abs(float(r["v%d" % i]) - v0)) for i in range(1, n + 1))
        out.append((float(r["t"]), e))
    return out


def worst_wake_late_ms(run_dir):
    """The latest any process woke for a period, in ms, from its records/*.timeline.csv."""
    worst = 0.0
    records = os.path.join(run_dir, "records")
    for name in os.listdir(records):
        if name.endswith(".timeline.csv"):
            with open(os.path.join(records, name)) as f:
                for r in csv.DictReader(f):
                    worst = max(worst, float(r["wake_late_us"]) / 1000.0)
    return worst


def end_injector(p):
    """SIGTERM to an ftc-inject process, then its report: (samples forged, most readers its
    writer matched), (0, -1) when it printed none, and everything it wrote to stdout (Fast DDS
    logs there too)."""
    p.send_signal(signal.SIGTERM)
    try:
        out, _ = p.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        p.kill()
        out, _ = p.communicate()
    line = next((l for l in out.splitlines() if l.startswith("forged ")), "")
    words = line.split()
    return ((int(words[1]), int(words[6])) if words else (0, -1)), out


class FtcRun:
    """`ftc run` started in the background, stopped and reaped by PID whatever happens."""

    def __init__(self, args, out_dir=None):
        self.out = out_dir or tmpdir("run")
        self.proc = subprocess.Popen([FTC, "run", "--out", self.out, "--no-progress"] + args,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.stdout = ""
        self.stderr = ""

    def pids(self):
        j = wait_for(lambda: run_json(self.out), 60, "run.json")
        return j["pids"]

    def wait_running(self, min_period=100, timeout=120):
        """Waits until the leader has recorded min_period periods."""
        rec = os.path.join(self.out, "records", "leader.bin")
        wait_for(lambda: recorded_periods(rec) >= min_period, timeout, "the run to reach period %d" % min_period)

    def wait(self, timeout=600):
        try:
            self.stdout, self.stderr = self.proc.communicate(timeout=timeout)
        finally:
            self.kill()
        return self.proc.returncode

    def kill(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.communicate(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.communicate()

    def summary(self):
        return load_json(os.path.join(self.out, "summary.json"))


def assert_all_gone(test, pids):
    for name, pid in pids.items():
        test.assertFalse(alive(pid), "%s (pid %d) is still running after the run" % (name, pid))


def main():
    """unittest.main, except that under FTC_FAIL_ON_SKIP=1 (CI sets it) a skipped test fails the
    file: a missing tool or privilege must not drop tests unseen."""
    result = unittest.main(verbosity=2, exit=False).result
    if os.environ.get("FTC_FAIL_ON_SKIP") == "1" and result.skipped:
        for test, why in result.skipped:
            print("FAIL (FTC_FAIL_ON_SKIP=1): %s was skipped: %s" % (test.id(), why), file=sys.stderr)
        sys.exit(1)
    sys.exit(0 if result.wasSuccessful() else 1)
