"""Fast DDS XML profiles (FASTRTPS_DEFAULT_PROFILES_FILE) take effect where ftc does not set a
field (issue 14): each profile of deploy/profiles/ runs a lock-step run equal to `ftc simulate`
byte for byte, inside a network namespace this test creates and deletes, with the change the
profile makes observed from outside:
  - shm.xml: shared-memory segments appear in /dev/shm during the run (ftc's own transport is
    UDP only), and are gone after it;
  - fixed-interface.xml against udp-only.xml: with the whitelist nothing is sent on a second
    interface of the namespace (a veth), without it multicast discovery goes out there too;
  - discovery-server-client.xml: the run matches through a Discovery Server and fails without one.
A malformed or missing profile file is an error naming the file."""
import os
import re
import signal
import subprocess
import time
import unittest

from ftc_it import FTC, main, run, shm_entries, tmpdir

NS = "ftcprof%d" % (os.getpid() % 100000)
PROFILES = os.path.join(os.path.dirname(__file__), "..", "..", "deploy", "profiles")
DURATION = "0.01"  # 1000 periods: long enough for every topic to carry samples


def sh(*args):
    r = subprocess.run(list(args), capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("%s: %s" % (" ".join(args), r.stderr.strip()))
    return r.stdout


def tx_packets(dev):
    """UDP datagrams sent on dev so far (an nft counter: the kernel's own IPv6 neighbour and
    multicast-listener packets on a new interface are not DDS traffic)."""
    assert dev == "d0"
    m = re.search(r"counter packets (\d+)", sh("ip", "netns", "exec", NS, "nft", "list", "chain", "inet", "ftc", "out"))
    return int(m.group(1))


@unittest.skipUnless(os.geteuid() == 0, "network namespaces need root (CI runs as root)")
class Profiles(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        sh("ip", "netns", "add", NS)
        try:
            sh("ip", "-n", NS, "link", "set", "lo", "up", "multicast", "on")
            sh("ip", "-n", NS, "route", "add", "224.0.0.0/4", "dev", "lo")
            # A second interface (one end of a veth pair inside the namespace): where a
            # participant without a whitelist also sends.
            sh("ip", "-n", NS, "link", "add", "d0", "type", "veth", "peer", "name", "d1")
            sh("ip", "-n", NS, "addr", "add", "10.213.0.1/24", "dev", "d0")
            sh("ip", "-n", NS, "link", "set", "d1", "up")
            sh("ip", "-n", NS, "link", "set", "d0", "up", "multicast", "on")
            sh("ip", "netns", "exec", NS, "nft", "add", "table", "inet", "ftc")
            sh("ip", "netns", "exec", NS, "nft", "add", "chain", "inet", "ftc", "out",
               "{ type filter hook output priority 0; }")
            sh("ip", "netns", "exec", NS, "nft", "add", "rule", "inet", "ftc", "out", "oifname", "d0", "meta",
               "l4proto", "udp", "counter")
        except Exception:
            subprocess.run(["ip", "netns", "del", NS])
            raise
        cls.dir = tmpdir("profiles")
        cls.sim = os.path.join(cls.dir, "sim")
        r = run([FTC, "simulate", "--duration", DURATION, "--out", cls.sim, "--quiet"])
        assert r.returncode == 0, r.stderr

    @classmethod
    def tearDownClass(cls):
        subprocess.run(["ip", "netns", "del", NS])
        assert NS not in sh("ip", "netns", "list"), "namespace left behind"
        subprocess.run(["rm", "-rf", cls.dir])

    def run_with(self, profile, name, discovery_timeout=10):
        env = dict(os.environ, FASTRTPS_DEFAULT_PROFILES_FILE=os.path.join(PROFILES, profile))
        out = os.path.join(self.dir, name)
        args = ["ip", "netns", "exec", NS, FTC, "run", "--mode", "lockstep", "--duration", DURATION,
                "--out", out, "--no-progress", "--discovery-timeout", str(discovery_timeout)]
        return subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True), out

    def assert_equals_simulate(self, proc, out, timeout=300):
        stdout, stderr = proc.communicate(timeout=timeout)
        self.assertEqual(proc.returncode, 0, stdout + stderr)
        with open(os.path.join(out, "trajectory.csv"), "rb") as a, \
                open(os.path.join(self.sim, "trajectory.csv"), "rb") as b:
            self.assertTrue(a.read() == b.read(), "lock-step under the profile differs from simulate")

    def test_shm_profile_puts_segments_in_dev_shm_and_removes_them(self):
        before = shm_entries()
        proc, out = self.run_with("shm.xml", "shm")
        seen = []
        while proc.poll() is None and not seen:
            seen = [e for e in shm_entries() - before if e.startswith("fastrtps_")]
            time.sleep(0.02)
        self.assert_equals_simulate(proc, out)
        self.assertTrue(seen, "no Fast DDS shared-memory segment appeared during the run")
        self.assertEqual(shm_entries() - before, set(), "segments left after the run")

    def test_the_interface_whitelist_of_a_profile_keeps_traffic_off_other_interfaces(self):
        before = tx_packets("d0")
        proc, out = self.run_with("udp-only.xml", "udp-only")
        self.assert_equals_simulate(proc, out)
        everywhere = tx_packets("d0") - before
        before = tx_packets("d0")
        proc, out = self.run_with("fixed-interface.xml", "fixed")
        self.assert_equals_simulate(proc, out)
        fixed = tx_packets("d0") - before
        self.assertGreater(everywhere, 10, "udp-only.xml sent nothing on d0: the comparison proves nothing")
        self.assertEqual(fixed, 0, "fixed-interface.xml still sent %d packets on d0" % fixed)

    def test_discovery_server_client_profile(self):
        # Without its server the clients never match: the profile, not ftc, chose the discovery.
        proc, out = self.run_with("discovery-server-client.xml", "ds-missing", discovery_timeout=2)
        stdout, stderr = proc.communicate(timeout=120)
        self.assertEqual(proc.returncode, 3, stdout + stderr)  # partial: discovery did not complete
        with open(os.path.join(out, "logs", "follower-1.log")) as f:
            self.assertIn("discovery timed out", f.read())
        server = subprocess.Popen(["ip", "netns", "exec", NS, "fast-discovery-server", "-i", "0", "-l", "127.0.0.1",
                                   "-p", "11811"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            time.sleep(0.5)
            proc, out = self.run_with("discovery-server-client.xml", "ds")
            self.assert_equals_simulate(proc, out)
        finally:
            server.send_signal(signal.SIGINT)  # it removes its /dev/shm segments on SIGINT only
            server.wait(timeout=10)

    def test_a_bad_profile_file_is_an_error_naming_it(self):
        bad = os.path.join(self.dir, "bad.xml")
        with open(bad, "w") as f:
            f.write("<dds><profiles><participant profile_name='x'>\n")
        for path, why in ((bad, "not a valid Fast DDS XML profile file"),
                          (os.path.join(self.dir, "missing.xml"), "No such file")):
            env = dict(os.environ, FASTRTPS_DEFAULT_PROFILES_FILE=path)
            r = run([FTC, "run", "--mode", "lockstep", "--duration", DURATION, "--out",
                     os.path.join(self.dir, "bad-run"), "--no-progress"], env=env, timeout=60)
            self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
            self.assertIn(path, r.stderr)
            self.assertIn(why, r.stderr)


if __name__ == "__main__":
    main()
