"""`ftc security init` and `ftc run --secure` (DDS Security: PKI-DH authentication, access
control from the graph, AES-GCM encryption). A secure lock-step run equals `ftc simulate` byte
for byte while three intruders try to steer it at once:
  - an unauthenticated participant (no identity) sending STOP with partition '*': it must
    match no reader at all (test_hostile shows the same injector does match an insecure run);
  - a participant holding follower 3's genuine identity and permissions, trying to write
    follower 2's estimate topic: its own access control refuses the writer;
  - follower 3's identity with permissions signed by a rogue CA that allow ftc/est/2: it gets
    past its own checks, and the run's participants refuse it (they verify permissions
    against the run's CA), so it matches no reader and the agents log why.
The capture test (no plaintext on the wire) is in test_multihost.py, between namespaces."""
import os
import subprocess
import unittest

from ftc_it import BIN, FTC, end_injector, FtcRun, assert_all_gone, main, read_file, run, tmpdir

DURATION = ["--duration", "0.1"]  # 10001 lock-step periods: 10-20 s secure, time to intrude


def openssl(*args):
    r = subprocess.run(["openssl"] + list(args), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def rogue_dir(keys, d):
    """Follower 3's genuine certificate and key, the genuine identity CA, and governance and
    permissions (allowing ftc/est/2) signed by a CA of the intruder's own."""
    os.makedirs(d)
    for f in ("ca.cert.pem", "follower-3.cert.pem", "follower-3.key.pem"):
        with open(os.path.join(keys, f), "rb") as src, open(os.path.join(d, f), "wb") as dst:
            dst.write(src.read())
    key, ca = os.path.join(d, "rogue.key.pem"), os.path.join(d, "permissions-ca.cert.pem")
    openssl("genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", key)
    openssl("req", "-x509", "-new", "-key", key, "-subj", "/O=ftc/CN=ftc CA", "-days", "2", "-out", ca)
    xml = read_file(os.path.join(keys, "follower-3.permissions.xml"))
    wide = xml.replace("<topic>ftc/est/3</topic>", "<topic>ftc/est/3</topic><topic>ftc/est/2</topic>")
    assert wide != xml
    with open(os.path.join(d, "wide.xml"), "w") as f:
        f.write(wide)
    openssl("smime", "-sign", "-text", "-in", os.path.join(d, "wide.xml"), "-out", os.path.join(d, "follower-3.permissions.p7s"),
            "-signer", ca, "-inkey", key)
    openssl("smime", "-sign", "-text", "-in", os.path.join(keys, "governance.xml"), "-out", os.path.join(d, "governance.p7s"),
            "-signer", ca, "-inkey", key)
    return d


class Secure(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.d = tmpdir("secure")
        cls.keys = os.path.join(cls.d, "keys")
        r = run([FTC, "security", "init", cls.keys])
        assert r.returncode == 0, r.stderr

    def test_init_makes_private_keys_and_refuses_to_overwrite_a_ca(self):
        self.assertEqual(os.stat(self.keys).st_mode & 0o777, 0o700)
        for who in ("ca", "leader", "follower-5", "plant", "orchestrator"):
            self.assertEqual(os.stat(os.path.join(self.keys, who + ".key.pem")).st_mode & 0o077, 0, who)
        # Each permissions document verifies against the CA, and names the graph's topics:
        # follower 3's neighbour in the paper's graph is follower 1 only, and b_3 = 0.
        v = subprocess.run(["openssl", "smime", "-verify", "-text", "-in", os.path.join(self.keys, "follower-3.permissions.p7s"),
                            "-CAfile", os.path.join(self.keys, "ca.cert.pem")], capture_output=True, text=True)
        self.assertEqual(v.returncode, 0, v.stderr)
        self.assertIn("<subject_name>CN=follower-3,O=ftc</subject_name>", v.stdout)
        subscribe = v.stdout.split("<subscribe>")[1]
        self.assertIn("<topic>ftc/est/1</topic>", subscribe)
        self.assertNotIn("ftc/est/5", subscribe)
        self.assertNotIn("ftc/leader", subscribe)
        again = run([FTC, "security", "init", self.keys])
        self.assertEqual(again.returncode, 1)
        self.assertIn("already holds a CA", again.stderr)

    def test_a_missing_identity_file_is_named(self):
        partial = os.path.join(self.d, "partial")
        os.makedirs(partial)
        none = os.path.join(self.d, "none")
        r = run([FTC, "run", "--secure", partial, "--duration", "0.001", "--out", none, "--no-progress"])
        self.assertEqual(r.returncode, 2)  # checked before anything starts, every file named
        self.assertIn(partial + "/ca.cert.pem: No such file or directory", r.stderr)
        self.assertIn(partial + "/follower-3.key.pem: No such file or directory", r.stderr)
        self.assertFalse(os.path.exists(none))

    def intrude(self, r, name, args):
        # stderr to a file: Fast DDS logs every refused handshake there, and a full pipe would
        # block the intruder.
        err = open(os.path.join(self.d, name + ".err"), "w")
        p = subprocess.Popen([os.path.join(BIN, "ftc-inject"), "--run-dir", r.out, "--seconds", "120"] + args,
                             stdout=subprocess.PIPE, stderr=err, text=True)
        err.close()
        p.err_path = err.name
        return p

    def end(self, p):
        report, out = end_injector(p)
        return report, read_file(p.err_path) + out

    def test_secure_run_is_exact_and_intruders_reach_nothing(self):
        sim = os.path.join(self.d, "simulate")
        self.assertEqual(run([FTC, "simulate"] + DURATION + ["--out", sim, "--quiet"]).returncode, 0)
        r = FtcRun(DURATION + ["--secure", self.keys], os.path.join(self.d, "run"))
        pids = r.pids()
        r.wait_running(50)
        rogue = rogue_dir(self.keys, os.path.join(self.d, "rogue"))
        intruders = {
            "unauthenticated": self.intrude(r, "unauthenticated", ["--forge", "stop", "--partition", "*"]),
            "stolen": self.intrude(r, "stolen", ["--secure", self.keys, "--identity", "follower-3", "--forge", "flood", "--agent", "2"]),
            "rogue": self.intrude(r, "rogue", ["--secure", rogue, "--identity", "follower-3", "--forge", "flood", "--agent", "2",
                                      "--count", "100000000"]),
        }
        try:
            rc = r.wait(600)
        finally:
            ended = {k: self.end(p) for k, p in intruders.items()}
        self.assertEqual(rc, 0, r.stderr)
        s = r.summary()
        self.assertFalse(s["partial"], s["partial_reason"])
        self.assertEqual(s["distributed"]["security"], self.keys)
        self.assertEqual(read_file(os.path.join(sim, "trajectory.csv")), read_file(os.path.join(r.out, "trajectory.csv")))
        (sent, matched), _ = ended["unauthenticated"]
        self.assertGreater(sent, 0, "the unauthenticated intruder sent nothing: the test would prove nothing")
        self.assertEqual(matched, 0, "an unauthenticated participant matched a reader")
        (sent, _), err = ended["stolen"]
        self.assertEqual(sent, 0)
        self.assertIn("cannot create DDS writer on ftc/est/2", err)
        (sent, matched), err = ended["rogue"]
        self.assertGreater(sent, 0, err[-2000:])
        self.assertEqual(matched, 0, "a participant with rogue permissions matched a reader")
        logs = "".join(read_file(os.path.join(r.out, "logs", f)) for f in os.listdir(os.path.join(r.out, "logs")))
        self.assertIn("Error validating remote permissions", logs, "the agents never saw the rogue participant")
        assert_all_gone(self, pids)


if __name__ == "__main__":
    main()
