"""Features compose: `ftc run`'s options, pairwise.

The factors are the run plan's own choices. The enum ones (mode, transport, naming, plant
source, agent-loss policy) are read from `ftc run --help`, which prints each enum's spellings
from its one table (core/modes.h). The others are agents per process, DDS Security, the
dimension, a switching graph and a network model. Every pair of levels that some accepted
combination holds is covered by at least one run (a greedy covering array over the accepted
combinations). Each run is checked against an independent prediction:

- lock-step: trajectory.csv equals `ftc simulate`'s, byte for byte;
- real time, 3 s (past every tracking bound of these scenarios): the steady-state errors are
  within twice those of `ftc simulate`'s prediction at the same rate plus 0.01 (with
  --network, `ftc simulate --network` and the same model, in R^d too).

The refused combinations are exactly those of docs/processes.md, "What `ftc run` refuses"
(REFUSALS below, one line each). For each rule one combination that breaks it alone must exit 2
with its reason, and no accepted combination may be refused. The test prints how many
combinations it ran and which it found refused, with the reason."""
import itertools
import os
import re
import shutil
import subprocess
import sys
import unittest

from ftc_it import FTC, FtcRun, SCENARIOS, load_json, main, run, run_json, tmpdir, wait_for

RATE = 200
RT_DURATION = "3.0"
# 100 lock-step periods, a switch at 0.05 s; forward Euler diverges at h = 1 ms (docs/sampled-data.md)
LS = ["--duration", "0.1", "--dt", "1e-5", "--period", "1e-3", "--scheme", "implicit"]


def enum_choices(flag):
    """The spellings `ftc run --help` prints for an enum flag ("--mode ENUM:lockstep | realtime")."""
    text = run([FTC, "run", "--help"]).stdout
    m = re.search(re.escape(flag) + r" ENUM:([a-z0-9_ |-]+?)(?:\s{2,}|\n)", text)
    assert m, "ftc run --help names no choices for " + flag
    return [c.strip() for c in m.group(1).split("|")]


FACTORS = {
    "mode": enum_choices("--mode"),
    "transport": enum_choices("--transport"),
    "naming": enum_choices("--naming"),
    "plant": enum_choices("--plant"),
    "on_agent_loss": enum_choices("--on-agent-loss"),
    "agents_per_process": ["1", "2"],
    "secure": ["no", "yes"],
    "dimension": ["1", "3"],
    "schedule": ["no", "yes"],
    "network": ["none", "loss=0.02,seed=3"],
}

# docs/processes.md, "What `ftc run` refuses": (rule, the reason ftc prints).
REFUSALS = [
    (lambda c: c["mode"] == "lockstep" and c["on_agent_loss"] == "continue",
     "--on-agent-loss continue with --mode lockstep"),
    (lambda c: c["transport"] == "shm" and c["network"] != "none", "--transport shm with --network"),
    (lambda c: c["agents_per_process"] != "1" and c["on_agent_loss"] == "continue",
     "with --on-agent-loss continue: a lost follower's process runs others too"),
    (lambda c: c["agents_per_process"] != "1" and c["secure"] == "yes",
     "with --secure: each agent authenticates with an identity of its own"),
]


def refusals(c):
    return [why for rule, why in REFUSALS if rule(c)]


def all_combinations():
    names = list(FACTORS)
    return [dict(zip(names, levels)) for levels in itertools.product(*(FACTORS[n] for n in names))]


def pairs(c):
    names = sorted(c)
    return {((a, c[a]), (b, c[b])) for i, a in enumerate(names) for b in names[i + 1:]}


def covering_runs():
    """Accepted combinations covering every pair that some accepted combination holds."""
    accepted = [c for c in all_combinations() if not refusals(c)]
    todo = set().union(*(pairs(c) for c in accepted))
    chosen = []
    while todo:
        best = max(accepted, key=lambda c: len(pairs(c) & todo))  # first of the best: deterministic
        chosen.append(best)
        todo -= pairs(best)
    return chosen


def one_breaking(rule_index):
    """A combination that breaks refusal rule `rule_index` and no other."""
    for c in all_combinations():
        if [why for why in refusals(c)] == [REFUSALS[rule_index][1]]:
            return c
    raise AssertionError("no combination breaks only " + REFUSALS[rule_index][1])


class Composition(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.d = tmpdir("composition")
        cls.scenarios = {}
        cls.keys = {}  # the permissions follow each scenario's graph and names (ftc security init)
        for dim in FACTORS["dimension"]:
            for sched in FACTORS["schedule"]:
                path = cls.write_scenario(dim, sched)
                cls.scenarios[(dim, sched)] = path
                for naming in FACTORS["naming"]:
                    keys = os.path.join(cls.d, "keys-d%s-%s-%s" % (dim, sched, naming))
                    cls.keys[(dim, sched, naming)] = keys
                    r = run([FTC, "security", "init", "--scenario", path, "--naming", naming, keys])
                    assert r.returncode == 0, r.stderr
        cls.env = dict(os.environ, ROS_DOMAIN_ID=str(100 + os.getpid() % 100))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.d, ignore_errors=True)

    @classmethod
    def write_scenario(cls, dim, sched):
        base = "paper-example.yaml" if dim == "1" else "tetrahedron-3d.yaml"
        if dim == "1" and sched == "yes":
            base = "switching-example.yaml"
        with open(os.path.join(SCENARIOS, base)) as f:
            text = f.read()
        if dim != "1" and sched == "yes":  # the ring loses its closing edge at 0.05 s
            text = re.sub(r"(\n  leader_links: \{1: 1.0, 3: 1.0\})",
                          r"\1\n  schedule:\n    - from: 0.05\n      edges: [[1, 2], [2, 3], [3, 4]]\n"
                          r"      leader_links: {1: 1.0, 3: 1.0}", text, count=1)
            assert "schedule:" in text
        path = os.path.join(cls.d, "d%s-%s.yaml" % (dim, sched))
        with open(path, "w") as f:
            f.write(text.replace("name: ", "name: c-", 1))
        return path

    def args_of(self, c):
        a = [self.scenarios[(c["dimension"], c["schedule"])], "--mode", c["mode"], "--transport", c["transport"],
             "--naming", c["naming"], "--plant", c["plant"], "--on-agent-loss", c["on_agent_loss"],
             "--agents-per-process", c["agents_per_process"]]
        if c["secure"] == "yes":
            a += ["--secure", self.keys[(c["dimension"], c["schedule"], c["naming"])]]
        if c["network"] != "none":
            a += ["--network", c["network"]]
        if c["mode"] == "realtime":
            a += ["--rate", str(RATE), "--duration", RT_DURATION, "--scheme", "implicit"]
        else:
            a += LS
        return a

    def predict(self, c, out):
        a = [FTC, "simulate", self.scenarios[(c["dimension"], c["schedule"])], "--out", out, "--quiet"]
        if c["mode"] == "realtime":
            a += ["--period", repr(1.0 / RATE), "--duration", RT_DURATION, "--scheme", "implicit"]
            if c["network"] != "none":
                a += ["--network", c["network"], "--rate", str(RATE)]
        else:
            a += LS
        r = run(a)
        self.assertEqual(r.returncode, 0, r.stderr)

    def run_one(self, c, out):
        """Runs combination c; with an external plant, starts ftc-plant from run.json as the stand-in."""
        r = FtcRun(self.args_of(c), out)
        plant = None
        try:
            if c["plant"] == "external":
                j = wait_for(lambda: (run_json(out) or {}).get("external"), 60, "run.json naming the external plant")
                with open(os.path.join(out, "stand-in-plant.log"), "w") as log:
                    plant = subprocess.Popen(j["plant"]["argv"], stdout=log, stderr=subprocess.STDOUT)
            rc = r.wait(300)
        finally:
            r.kill()
            if plant is not None:
                try:
                    plant.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    plant.kill()
                    plant.wait()
        return rc, r

    def check_against_prediction(self, c, out, pred):
        with open(os.path.join(out, "trajectory.csv"), "rb") as f:
            got = f.read()
        with open(os.path.join(pred, "trajectory.csv"), "rb") as f:
            want = f.read()
        if c["mode"] == "lockstep":
            self.assertTrue(got == want, "%s: lock-step differs from ftc simulate" % c)
            return
        # The steady-state errors against the leader (summary.json, from --steady-from: the last
        # sixth, past every tracking bound here): the run's within twice the prediction's plus
        # 0.01. Seen: 0.0115 against 0.0115 (position) and 0.030 against 0.033 (velocity) with 2 %
        # loss; a run that did not converge is at 0.1 and more. Single rows are not compared:
        # the states chatter by a few cm about the leader once settled, and two runs that both
        # converged differ there by up to 0.06 at one instant.
        ran = load_json(os.path.join(out, "summary.json"))["steady_state"]
        predicted = load_json(os.path.join(pred, "summary.json"))["steady_state"]
        for what in ("position", "velocity"):
            self.assertLessEqual(ran[what], 2.0 * predicted[what] + 0.01,
                                 "%s: steady-state %s error %g against the prediction's %g" %
                                 (c, what, ran[what], predicted[what]))

    def test_every_pair_of_options_composes(self):
        runs = covering_runs()
        print("\ncomposition: %d factors, %d accepted runs cover every pair" % (len(FACTORS), len(runs)),
              file=sys.stderr)
        for k, c in enumerate(runs):
            with self.subTest(combination=c):
                out = os.path.join(self.d, "run-%d" % k)
                pred = os.path.join(self.d, "pred-%d" % k)
                os.environ["ROS_DOMAIN_ID"] = self.env["ROS_DOMAIN_ID"]
                rc, r = self.run_one(c, out)
                self.assertNotEqual(rc, 2, "%s was refused: %s" % (c, r.stderr))
                self.assertEqual(rc, 0, "%s: %s" % (c, r.stderr[-2000:]))
                summary = r.summary()
                self.assertFalse(summary["partial"], c)
                self.assertNotIn("lost_followers", summary, "%s: went on without a follower" % c)
                self.predict(c, pred)
                self.check_against_prediction(c, out, pred)
                print("composition: ran %s" % " ".join("%s=%s" % kv for kv in c.items()), file=sys.stderr)
                shutil.rmtree(out, ignore_errors=True)
                shutil.rmtree(pred, ignore_errors=True)

    def test_permissions_of_another_graph_are_named_before_anything_starts(self):
        # Keys made for the paper's graph do not let follower 2 read follower 1's estimate,
        # which the switching graph's path 1-2-3-4-5 needs: refused, naming the identity and the topic.
        out = os.path.join(self.d, "wrong-keys")
        r = run([FTC, "run", self.scenarios[("1", "yes")], "--secure", self.keys[("1", "no", "ftc")], "--out", out,
                 "--no-progress"] + LS)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("follower-2 may not subscribe ftc/est/1", r.stderr)
        self.assertIn("ftc security init --scenario", r.stderr)
        self.assertFalse(os.path.exists(out))
        # Permissions of ftc's names do not grant ROS 2's (rt/ftc/...): --naming ros2 needs its own.
        r = run([FTC, "run", self.scenarios[("1", "no")], "--secure", self.keys[("1", "no", "ftc")], "--naming", "ros2",
                 "--out", out, "--no-progress"] + LS)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("leader may not publish rt/ftc/leader", r.stderr)
        self.assertIn("--naming ros2 DIR", r.stderr)
        self.assertFalse(os.path.exists(out))

    def test_a_secure_run_under_ros2_names_equals_simulate(self):
        # Formerly refused: --secure with --naming ros2. The permissions grant ROS 2's names
        # (ftc security init --naming ros2), and the run is ftc simulate's, byte for byte.
        c = dict(covering_runs()[0], secure="yes", naming="ros2")
        self.assertEqual(refusals(c), [])
        out = os.path.join(self.d, "secure-ros2")
        pred = os.path.join(self.d, "secure-ros2-pred")
        rc, r = self.run_one(c, out)
        self.assertEqual(rc, 0, r.stderr[-2000:])
        self.predict(c, pred)
        self.check_against_prediction(c, out, pred)
        self.assertTrue(r.summary()["distributed"]["security"])

    def test_each_refusal_of_the_table_and_only_those(self):
        for i, (_, why) in enumerate(REFUSALS):
            c = one_breaking(i)
            with self.subTest(refusal=why):
                out = os.path.join(self.d, "refused-%d" % i)
                r = run([FTC, "run", "--out", out, "--no-progress"] + self.args_of(c))
                self.assertEqual(r.returncode, 2, "%s: %s" % (c, r.stderr))
                self.assertIn("conflicting options", r.stderr)
                self.assertIn(why, r.stderr)
                self.assertFalse(os.path.exists(out), "a refused run left " + out)
                print("composition: refused %s: %s" % (" ".join("%s=%s" % kv for kv in c.items()), why),
                      file=sys.stderr)


if __name__ == "__main__":
    main()
