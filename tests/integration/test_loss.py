"""Lock-step over a lossy network (`ftc run --network loss=...`, the lossy transport of
dds/include/ftc/dds/lossy_transport.h): reliable topics repair every lost sample, so the run
completes and equals `ftc simulate` byte for byte, and each process logs how many datagrams the
model lost (so a test that lost nothing cannot pass)."""
import os
import re
import unittest

from ftc_it import FTC, main, read_file, run, tmpdir

DURATION = ["--duration", "0.03"]  # 3001 periods


class Loss(unittest.TestCase):
    def test_lockstep_is_exact_under_ten_percent_loss(self):
        d = tmpdir("loss")
        sim = os.path.join(d, "simulate")
        self.assertEqual(run([FTC, "simulate"] + DURATION + ["--out", sim, "--quiet"]).returncode, 0)
        out = os.path.join(d, "run")
        r = run([FTC, "run"] + DURATION + ["--network", "loss=10%,seed=5", "--out", out, "--no-progress"], timeout=600)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(read_file(os.path.join(sim, "trajectory.csv")), read_file(os.path.join(out, "trajectory.csv")))
        for name in ("leader", "follower-3", "plant"):
            m = re.search(r"lost (\d+) of (\d+) datagrams", read_file(os.path.join(out, "logs", name + ".log")))
            self.assertIsNotNone(m, name)
            lost, sent = int(m.group(1)), int(m.group(2))
            # 10 % of `sent` draws, within 5 binomial sigmas.
            self.assertAlmostEqual(lost / sent, 0.1, delta=5 * (0.09 / sent) ** 0.5 + 1e-9, msg=name)

    def test_a_bad_network_spec_names_each_key(self):
        r = run([FTC, "run", "--network", "loss=2,jitter=1", "--out", os.path.join(tmpdir("loss-bad"), "x")])
        self.assertEqual(r.returncode, 2)
        self.assertIn("loss: 2 loses every datagram", r.stderr)
        self.assertIn("unknown key 'jitter'", r.stderr)


if __name__ == "__main__":
    main()
