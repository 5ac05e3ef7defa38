"""Agents on separate "hosts": Linux network namespaces joined by veth pairs and a bridge
(created and deleted by this test, also when it fails; traffic stays inside them). The
paper's example runs in lock-step with the leader and the plant on one host and the followers
on two others, with (a) multicast discovery, (b) initial peers with multicast blocked, (c) a
Fast DDS Discovery Server started by the orchestrator, (d) DDS Security, and each run equals
`ftc simulate` bit for bit. A capture on the switch between the hosts sees a known state value
in plain text in the insecure run and nowhere in the secure one."""
import atexit
import os
import signal
import struct
import subprocess
import time
import unittest

from ftc_it import FTC, load_json, main, read_file, run, shm_entries, tmpdir

TAG = str(os.getpid() % 100000)
SW = "ftcsw" + TAG
HOSTS = ["ftc%sh%d" % (TAG, i) for i in range(4)]  # h0: orchestrator, h1: leader + plant, h2, h3: followers
SUBNET = "10.201.%d" % (os.getpid() % 200 + 10)


def sh(*args, check=True):
    r = subprocess.run(list(args), capture_output=True, text=True)
    if check and r.returncode != 0:
        raise RuntimeError("%s: %s" % (" ".join(args), r.stderr.strip()))
    return r


def addr(i):
    return "%s.%d" % (SUBNET, i + 1)


def teardown_net():
    for ns in HOSTS + [SW]:
        sh("ip", "netns", "del", ns, check=False)


def setup_net():
    teardown_net()
    atexit.register(teardown_net)
    sh("ip", "netns", "add", SW)
    sh("ip", "-n", SW, "link", "add", "br0", "type", "bridge")
    sh("ip", "-n", SW, "link", "set", "br0", "up")
    for i, ns in enumerate(HOSTS):
        sh("ip", "netns", "add", ns)
        sh("ip", "-n", ns, "link", "set", "lo", "up")
        sh("ip", "-n", ns, "link", "add", "eth1", "type", "veth", "peer", "name", "p%d" % i, "netns", SW)
        sh("ip", "-n", SW, "link", "set", "p%d" % i, "master", "br0")
        sh("ip", "-n", SW, "link", "set", "p%d" % i, "up")
        sh("ip", "-n", ns, "addr", "add", addr(i) + "/24", "dev", "eth1")
        sh("ip", "-n", ns, "link", "set", "eth1", "up")
        sh("ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", "eth1")


def block_multicast():
    for ns in HOSTS:
        sh("ip", "-n", ns, "route", "del", "224.0.0.0/4", check=False)
        sh("ip", "-n", ns, "link", "set", "eth1", "multicast", "off")


def start_sshd(key_dir):
    """An sshd in h2 and h3 (key login only, sftp for scp), as if they were remote machines."""
    os.makedirs("/run/sshd", exist_ok=True)
    for name in ("id", "hostkey"):
        if not os.path.exists(os.path.join(key_dir, name)):
            sh("ssh-keygen", "-q", "-t", "ed25519", "-N", "", "-f", os.path.join(key_dir, name))
    with open(os.path.join(key_dir, "id.pub")) as src, open(os.path.join(key_dir, "authorized_keys"), "w") as dst:
        dst.write(src.read())
    procs = []
    for i in (2, 3):
        procs.append(subprocess.Popen(
            ["ip", "netns", "exec", HOSTS[i], "/usr/sbin/sshd", "-D", "-e", "-f", "/dev/null", "-h", os.path.join(key_dir, "hostkey"),
             "-o", "ListenAddress=" + addr(i), "-o", "PermitRootLogin=yes", "-o", "PasswordAuthentication=no",
             "-o", "AuthorizedKeysFile=" + os.path.join(key_dir, "authorized_keys"), "-o", "StrictModes=no", "-o", "PidFile=none",
             "-o", "Subsystem=sftp internal-sftp"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    time.sleep(1.0)
    return procs


# Every frame on the switch's ports (AF_PACKET, all interfaces of the switch namespace), to a
# file, until SIGTERM: tcpdump without tcpdump.
CAPTURE = r"""
import signal, socket, sys
s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(3))
s.settimeout(0.2)
stop = []
signal.signal(signal.SIGTERM, lambda *a: stop.append(1))
with open(sys.argv[1], "wb") as f:
    print("capturing", flush=True)
    while not stop:
        try:
            f.write(s.recv(65535))
        except socket.timeout:
            pass
"""

# State values that cross the switch in period 0, as CDR writes them (little-endian doubles):
# follower 1's initial observer state (xhat, vhat) = (-5.81, 5.57), its estimate read by
# followers 3 and 5 on h3, from the paper's example. Only values with a full mantissa: the
# plant position -10.0 is 00 00 00 00 00 00 24 c0, which the secure run's own 8-byte
# big-endian counters (the AES-GCM initialization-vector suffix) reach at message 9408, so it
# once "crossed in plain text" as a counter (in CI).
KNOWN = [struct.pack("<d", -5.81), struct.pack("<d", 5.57)]
# The captured runs are shorter: the known values (initial estimates) cross in their first
# periods, and a secure lock-step run through the capture makes about 30 periods/s.
SECURE_DURATION = "0.002"


def inventory(path, discovery, ssh_dir=None, security=None):
    lines = ["dds:", "  domain: 17", "  discovery: %s" % discovery]
    if security:
        lines.append("security: %s" % security)
    if discovery == "server":
        lines += ["  server: {host: h1, port: 11811}"]
    lines += ["orchestrator: {address: %s}" % addr(0), "hosts:"]
    for i in (1, 2, 3):
        if ssh_dir and i > 1:
            opts = "[-i, %s/id, -o, StrictHostKeyChecking=no, -o, UserKnownHostsFile=/dev/null, -o, LogLevel=ERROR]" % ssh_dir
            lines.append("  h%d: {address: %s, launcher: ssh, ssh: root@%s, bin_dir: %s, run_dir: %s/remote-h%d, ssh_options: %s}"
                         % (i, addr(i), addr(i), os.environ.get("FTC_BIN"), ssh_dir, i, opts))
        else:
            lines.append("  h%d: {address: %s, launcher: netns, netns: %s}" % (i, addr(i), HOSTS[i]))
    lines += ["placement:", "  leader: h1", "  plant: h1", "  followers: {1: h2, 2: h2, 3: h3, 4: h3, 5: h3}"]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


@unittest.skipUnless(os.geteuid() == 0, "network namespaces need root (CI runs as root)")
class MultiHost(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        setup_net()
        cls.sim = {}
        for duration in ("0.02", SECURE_DURATION):
            cls.sim[duration] = tmpdir("mh-sim")
            r = run([FTC, "simulate", "--duration", duration, "--out", cls.sim[duration], "--quiet"])
            assert r.returncode == 0, r.stderr

    @classmethod
    def tearDownClass(cls):
        teardown_net()
        left = sh("ip", "netns", "list").stdout
        assert TAG not in left, "namespaces left behind: " + left

    def run_on_hosts(self, discovery, ssh_dir=None, security=None, duration="0.02"):
        d = tmpdir("mh-" + discovery)
        inv = os.path.join(d, "inventory.yaml")
        inventory(inv, discovery, ssh_dir, security)
        out = os.path.join(d, "run")
        t0 = time.time()
        r = subprocess.run(["ip", "netns", "exec", HOSTS[0], FTC, "run", "--duration", duration, "--hosts", inv, "--out", out,
                            "--no-progress", "--discovery-timeout", "30"], capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertEqual(read_file(os.path.join(out, "trajectory.csv")), read_file(os.path.join(self.sim[duration], "trajectory.csv")))
        s = load_json(os.path.join(out, "summary.json"))
        self.assertFalse(s["partial"])
        hosts = {p["name"]: p["host"] for p in s["processes"]}
        self.assertTrue(hosts["leader"].startswith("h1 (%s" % addr(1)))
        self.assertTrue(hosts["follower-1"].startswith("h2 "))
        self.assertTrue(hosts["follower-5"].startswith("h3 "))
        print("%s: discovery %.2f s, %.0f periods/s, wall %.1f s" % (discovery, s["distributed"]["discovery_seconds"],
                                                                  s["distributed"]["periods_per_second"], time.time() - t0))
        return s

    def test_a_multicast(self):
        self.run_on_hosts("multicast")

    def captured(self, **kw):
        """A run (initial peers: secure multicast discovery is unreliable in Fast DDS 2.9, see
        docs/security.md) with every frame between the hosts captured: (summary, bytes)."""
        path = os.path.join(tmpdir("mh-capture"), "frames.bin")
        cap = subprocess.Popen(["ip", "netns", "exec", SW, "python3", "-c", CAPTURE, path], stdout=subprocess.PIPE, text=True)
        try:
            self.assertEqual(cap.stdout.readline().strip(), "capturing")
            s = self.run_on_hosts("peers", duration=SECURE_DURATION, **kw)
        finally:
            cap.send_signal(signal.SIGTERM)
            cap.wait(30)
            cap.stdout.close()
        with open(path, "rb") as f:
            return s, f.read()

    def test_d_secure_run_shows_no_plaintext(self):
        _, plain = self.captured()
        self.assertTrue(any(k in plain for k in KNOWN), "the capture misses the insecure run's state values")
        keys = os.path.join(tmpdir("mh-keys"), "keys")
        r = run([FTC, "security", "init", keys])
        self.assertEqual(r.returncode, 0, r.stderr)
        s, secure = self.captured(security=keys)  # the inventory's `security` key turns it on
        self.assertGreater(len(secure), 100000, "the secure run's traffic was not captured")
        for k in KNOWN:
            self.assertNotIn(k, secure, "a state value crossed the network in plain text")
        self.assertEqual(s["distributed"]["security"], keys)
        print("capture: %d bytes in the clear, %d secure" % (len(plain), len(secure)))

    def test_c_discovery_server(self):
        shm_before = shm_entries()
        s = self.run_on_hosts("server")
        # The server (Fast DDS defaults: shared memory too) must not leave /dev/shm segments.
        self.assertEqual(shm_entries() - shm_before, set())
        self.assertEqual(s["distributed"]["discovery"], "server")

    @unittest.skipUnless(os.path.exists("/usr/sbin/sshd"), "openssh-server is not installed")
    def test_b_ssh_launcher(self):
        # h2 and h3 are reached over ssh (an sshd in each namespace): the orchestrator creates the
        # remote run directories, copies the scenario, starts the followers over ssh and copies
        # their records back.
        key_dir = tmpdir("mh-ssh")
        sshd = start_sshd(key_dir)
        try:
            s = self.run_on_hosts("multicast", ssh_dir=key_dir)
        finally:
            for p in sshd:
                p.terminate()
                p.wait()
        self.assertIn("ssh", {p["name"]: p["host"] for p in s["processes"]}["follower-3"])
        self.assertEqual(sorted(os.listdir(os.path.join(key_dir, "remote-h3", "records"))),
                         ["follower-3.bin", "follower-4.bin", "follower-5.bin"])

    def test_z_peers_with_multicast_blocked(self):  # last: it changes the namespaces
        block_multicast()
        r = sh("ip", "netns", "exec", HOSTS[1], "ip", "route", "get", "239.255.0.1", check=False)
        self.assertNotEqual(r.returncode, 0, "multicast should have no route now: " + r.stdout)
        self.run_on_hosts("peers")


if __name__ == "__main__":
    main()
