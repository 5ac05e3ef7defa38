"""Loss injected by the kernel, not by ftc: a network namespace (created and deleted by this
test) whose loopback drops 5 % of all UDP datagrams by an nft rule (`numgen random`), with no
link model in ftc. Lock-step still equals `ftc simulate` byte for byte (reliable topics repair
every loss), and a real-time run completes and tracks; the rule's counter proves datagrams were
dropped, so a run that lost nothing cannot pass."""
import os
import re
import subprocess
import unittest

from ftc_it import FTC, load_json, main, read_file, run, tmpdir

NS = "ftcnft%d" % (os.getpid() % 100000)


def sh(*args):
    r = subprocess.run(list(args), capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("%s: %s" % (" ".join(args), r.stderr.strip()))
    return r.stdout


def dropped():
    """Packets the rule dropped so far."""
    m = re.search(r"counter packets (\d+)", sh("ip", "netns", "exec", NS, "nft", "list", "chain", "inet", "ftc", "out"))
    return int(m.group(1))


@unittest.skipUnless(os.geteuid() == 0, "network namespaces need root (CI runs as root)")
class NftLoss(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        sh("ip", "netns", "add", NS)
        try:
            sh("ip", "-n", NS, "link", "set", "lo", "up")
            sh("ip", "netns", "exec", NS, "nft", "add", "table", "inet", "ftc")
            sh("ip", "netns", "exec", NS, "nft", "add", "chain", "inet", "ftc", "out",
               "{ type filter hook output priority 0; }")
            sh("ip", "netns", "exec", NS, "nft", "add", "rule", "inet", "ftc", "out", "meta", "l4proto", "udp",
               "numgen", "random", "mod", "100", "<", "5", "counter", "drop")
        except Exception:
            subprocess.run(["ip", "netns", "del", NS])
            raise

    @classmethod
    def tearDownClass(cls):
        subprocess.run(["ip", "netns", "del", NS])
        assert NS not in sh("ip", "netns", "list"), "namespace left behind"

    def ftc_in_ns(self, args, timeout=600):
        return run(["ip", "netns", "exec", NS, FTC] + args, timeout=timeout)

    def test_lockstep_equals_simulate_under_kernel_loss(self):
        d = tmpdir("nft")
        sim = os.path.join(d, "sim")
        self.assertEqual(run([FTC, "simulate", "--duration", "0.01", "--out", sim, "--quiet"]).returncode, 0)
        before = dropped()
        out = os.path.join(d, "run")
        # On a lossy network the repair must be quick: ftc's default heartbeat on loopback
        # (0.1 s, where nothing is ever lost) would make each loss cost 0.1 s.
        r = self.ftc_in_ns(["run", "--duration", "0.01", "--heartbeat-period", "0.002", "--out", out, "--no-progress"])
        self.assertEqual(r.returncode, 0, r.stderr)
        lost = dropped() - before
        print("lock-step: the kernel dropped %d datagrams" % lost)
        self.assertGreater(lost, 50, "the rule dropped (almost) nothing")
        self.assertEqual(read_file(os.path.join(sim, "trajectory.csv")), read_file(os.path.join(out, "trajectory.csv")))

    def test_real_time_tracks_under_kernel_loss(self):
        # 1 kHz first. A machine that cannot keep up (CI's 2 shared cores once made the plant
        # overrun 40 % of its periods) is no verdict on loss: the run says "overloaded" and is
        # stopped early, and the test tries 500 Hz once. Any other failure fails at once.
        for rate in (1000, 500):
            out = os.path.join(tmpdir("nft-rt"), "run")
            before = dropped()
            r = self.ftc_in_ns(["run", "--mode", "realtime", "--rate", str(rate), "--duration", "2", "--tolerance",
                                "1e-2", "--out", out, "--no-progress"])
            if r.returncode == 3 and "overloaded" in r.stderr and rate != 500:
                print("real time at %d Hz: this machine was overloaded; trying 500 Hz" % rate)
                continue
            break
        self.assertEqual(r.returncode, 0, r.stderr)
        lost = dropped() - before
        s = load_json(os.path.join(out, "summary.json"))
        print("real time at %d Hz: the kernel dropped %d datagrams; steady |v - v0| %.3g" %
              (rate, lost, s["steady_state"]["velocity"]))
        self.assertGreater(lost, 500 * rate // 1000)
        self.assertIsNotNone(s["settling_time"]["tracking"])
        # 1 kHz without loss: steady |v - v0| 0.002-0.008 on this VM; 10 % loss by ftc's own
        # model gave 0.0043 (docs/dds.md). 5 % by the kernel stays under 2e-2 at 1 kHz; the
        # sampled-data error grows about linearly with the period h (docs/sampled-data.md),
        # so 500 Hz is allowed twice that.
        self.assertLess(s["steady_state"]["velocity"], 2e-2 * 1000 / rate, s["steady_state"])

if __name__ == "__main__":
    main()
