"""`ftc run --naming ros2` (issue 14): a plain Fast DDS participant that knows only ROS 2's
names (ftc-ros2-probe: topic rt/ftc/leader, type ftc_msgs::msg::dds_::LeaderState_, the domain of
ROS_DOMAIN_ID, no partition) receives the leader's states, and they equal trajectory.csv's x0, v0;
with ftc's own naming it receives nothing. ros2/ftc_msgs/msg/*.msg declare the IDL's fields."""
import os
import re
import errno
import shutil
import socket
import subprocess
import unittest

from ftc_it import BIN, FTC, end_injector, main, read_file, run, tmpdir, wait_for

PROBE = os.path.join(BIN, "ftc-ros2-probe")
CYCLONE = os.path.join(BIN, "ftc-cyclone-listener")
# Cyclone DDS on 127.0.0.1 only, no multicast, unicast discovery of the participant indices
# ftc's loopback discovery uses (docs/plant-contract.md, "Participant ids"): the test's
# traffic stays on loopback, as ftc's does.
CYCLONE_XML = ("<CycloneDDS><Domain id='any'><General><Interfaces><NetworkInterface address='127.0.0.1'/>"
               "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
               "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>"
               "<Peers><Peer address='127.0.0.1'/></Peers></Discovery></Domain></CycloneDDS>")
ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
DOMAIN = str(150 + os.getpid() % 60)


class Ros2Naming(unittest.TestCase):
    def setUp(self):
        self.dir = tmpdir("ros2")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def run_with_probe(self, naming, count, timeout, probe_exe=PROBE):
        env = dict(os.environ, ROS_DOMAIN_ID=DOMAIN)
        if probe_exe == CYCLONE:
            xml = os.path.join(self.dir, "cyclonedds.xml")
            with open(xml, "w") as f:
                f.write(CYCLONE_XML)
            env["CYCLONEDDS_URI"] = "file://" + xml
        probe = subprocess.Popen([probe_exe, "--count", str(count), "--timeout", str(timeout)], env=env,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        out = os.path.join(self.dir, naming)
        args = [FTC, "run", "--mode", "lockstep", "--duration", "0.3", "--out", out, "--no-progress", "--quiet"]
        if naming == "ros2":
            args += ["--naming", "ros2"]
        else:
            args += ["--domain", DOMAIN]
        r = run(args, env=env)
        stdout, stderr = probe.communicate(timeout=timeout + 30)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        return out, probe.returncode, stdout

    def test_a_ros2_named_participant_sees_the_leader(self):
        out, rc, stdout = self.run_with_probe("ros2", 1000000, 60)
        self.assertEqual(rc, 0, stdout[-500:])
        rows = {}
        for line in read_file(os.path.join(out, "trajectory.csv")).splitlines()[1:]:
            f = line.split(",")
            rows[round(float(f[0]) * 1e5)] = (f[1], f[2])  # t = k h, h = 1e-5 s: row k -> x0, v0
        matched = 0
        for line in stdout.splitlines():
            if line.startswith("received"):
                continue
            step, x, v = line.split()
            if int(step) in rows:
                self.assertEqual((float(x), float(v)), tuple(float(c) for c in rows[int(step)]), step)
                matched += 1
        self.assertGreater(matched, 5, "no sampled period among the probe's samples")
        summary = read_file(os.path.join(out, "summary.json"))
        self.assertRegex(summary, r'"domain":\s*%s\b' % DOMAIN)  # from ROS_DOMAIN_ID

    def test_another_vendors_dds_sees_every_period(self):
        # Eclipse Cyclone DDS, with a type of its own compiled from the ROS 2 message
        # (tests/cyclone/ros2_leader.idl): every period of the lock-step run from when it matched,
        # each equal to trajectory.csv's x0, v0 to the last digit. Nothing of Fast DDS or of ftc's
        # code on its side.
        if not os.path.exists(CYCLONE):
            self.skipTest("Cyclone DDS is not installed (cyclonedds-dev, cyclonedds-tools): no " + CYCLONE)
        out, rc, stdout = self.run_with_probe("ros2", 1000000, 60, CYCLONE)
        self.assertEqual(rc, 0, stdout[-500:])
        rows = {}
        for line in read_file(os.path.join(out, "trajectory.csv")).splitlines()[1:]:
            f = line.split(",")
            rows[round(float(f[0]) * 1e5)] = (float(f[1]), float(f[2]))  # t = k h, h = 1e-5 s
        got = {}
        for line in stdout.splitlines():
            if not line.startswith("received"):
                step, x, v = line.split()
                got[int(step)] = (float(x), float(v))
        # The topic is volatile: a reader that matches the leader's writer after the run started
        # misses what came before (seen: the first 2649 periods on a loaded machine). From its
        # first sample on, a reliable reader loses none: every period up to the last, 30000.
        first = min(got)
        self.assertLess(first, 15000, "matched only in the second half of the run")
        self.assertEqual(sorted(got), list(range(first, 30001)), "a period lost after the first came")
        matched = [k for k in rows if k in got]
        self.assertGreater(len(matched), 100)
        for k in matched:
            self.assertEqual(got[k], rows[k], k)

    def test_ftc_naming_is_invisible_to_ros2_names(self):
        _, rc, stdout = self.run_with_probe("ftc", 1, 8)
        self.assertEqual(rc, 3, stdout)
        self.assertIn("received 0", stdout)

    def test_the_ros2_messages_declare_the_idl_fields(self):
        idl = read_file(os.path.join(ROOT, "idl", "ftc_msgs.idl"))
        types = {"unsigned long": "uint32", "long long": "int64", "double": "float64", "string": "string"}
        for name in ("Estimate", "LeaderState", "PlantState", "Control", "RunControl"):
            body = re.search(r"struct %s\s*\{(.*?)\};" % name, idl, re.S).group(1)
            # A fixed array `double x[3]` is ROS 2's `float64[3] x`.
            want = [(types[m.group(1)] + (m.group(3) and "[%s]" % m.group(3) or ""), m.group(2)) for m in
                    re.finditer(r"^\s*(unsigned long|long long|double|string)\s+(\w+)(?:\[(\d+)\])?;", body, re.M)]
            msg = read_file(os.path.join(ROOT, "ros2", "ftc_msgs", "msg", name + ".msg"))
            got = [tuple(l.split("#")[0].split()) for l in msg.splitlines() if l.split("#")[0].strip()]
            self.assertEqual(got, want, name)

    def test_domain_in_use_counts_only_ftc_participants(self):
        # A participant without ftc's user data (a ROS 2 node, say) on the domain: no warning.
        # A participant of another ftc run: the warning, with the count. The run waits until the
        # participant holds the domain's first metatraffic port (7400 + 250 d + 10, RTPS).
        domain = 177
        port = 7400 + 250 * domain + 10

        def port_taken():
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            try:
                s.bind(("127.0.0.1", port))
                return False
            except OSError as e:
                return e.errno == errno.EADDRINUSE
            finally:
                s.close()

        for foreign, warned in ((True, False), (False, True)):
            p = subprocess.Popen([os.path.join(BIN, "ftc-inject"), "--forge", "idle", "--domain", str(domain),
                                  "--seconds", "120"] + (["--foreign"] if foreign else []),
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            try:
                wait_for(port_taken, 30, "the idle participant to join domain %d" % domain)
                r = run([FTC, "run", "--domain", str(domain), "--duration", "0.01", "--out", tmpdir("inuse")])
            finally:
                end_injector(p)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual("is in use on this host" in r.stderr, warned, r.stderr)
            if warned:
                self.assertIn("by 1 participants of another ftc run", r.stderr)

    def test_a_bad_ros_domain_id_is_an_error_naming_it(self):
        r = run([FTC, "run", "--naming", "ros2", "--duration", "0.01", "--out", os.path.join(self.dir, "bad")],
                env=dict(os.environ, ROS_DOMAIN_ID="seven"))
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("ROS_DOMAIN_ID='seven'", r.stderr)


if __name__ == "__main__":
    main()
