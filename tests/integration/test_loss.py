"""Lock-step over a lossy network (`ftc run --network loss=...`, the lossy transport of
dds/include/ftc/dds/lossy_transport.h): lock-step data is best effort there, and each agent whose
period waits writes its last samples again (LockstepDriver), so every lost sample is repaired, the
run completes and equals `ftc simulate` byte for byte. Each process logs how many datagrams the
model lost (so a test that lost nothing cannot pass) and how often it resent."""
import json
import os
import re
import unittest

from ftc_it import FTC, load_json, main, read_file, run, tmpdir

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
        # At 10 % loss nearly every period loses a datagram, and every agent waits for it: each
        # one resends, many times over 3001 periods.
        for name in ("leader", "follower-3", "plant"):
            m = re.search(r"wrote its last samples again (\d+) times", read_file(os.path.join(out, "logs", name + ".log")))
            self.assertIsNotNone(m, name)
            self.assertGreater(int(m.group(1)), 100, name)

    def test_a_bad_network_spec_names_each_key(self):
        r = run([FTC, "run", "--network", "loss=2,latency=1", "--out", os.path.join(tmpdir("loss-bad"), "x")])
        self.assertEqual(r.returncode, 2)
        self.assertIn("loss: 2 loses every datagram", r.stderr)
        self.assertIn("unknown key 'latency'", r.stderr)
        r = run([FTC, "simulate", "--network", "delay=1ms,jitter=2ms", "--quiet"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("jitter exceeds delay", r.stderr)
        r = run([FTC, "simulate", "--rate", "100", "--quiet"])  # --rate belongs to --network
        self.assertEqual(r.returncode, 2)
        self.assertIn("--network", r.stderr)

    def test_real_time_samples_arrive_no_sooner_than_the_delay(self):
        # A fixed 3 ms delay (3 periods at 1 kHz) on every datagram: every sample a follower
        # uses is at least 3 ms old (its age runs from the sender's stamp), where on plain
        # loopback the median age is a fraction of a millisecond; and the run still completes.
        out = os.path.join(tmpdir("delay"), "run")
        r = run([FTC, "run", "--mode", "realtime", "--duration", "0.5", "--network", "delay=3ms", "--out", out,
                 "--no-progress"], timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "records", "follower-1.loop.json")) as f:
            inputs = json.load(f)["inputs"]
        for topic in ("ftc/leader", "ftc/est/3", "ftc/plant/1"):
            self.assertGreaterEqual(inputs[topic]["age_us"]["p50"], 3000.0, topic)
            self.assertGreater(inputs[topic]["stale"], 400, topic)  # carried from an earlier period
            # Its transit (arrival - send stamp, one clock here) is the delay and a little more.
            self.assertGreaterEqual(inputs[topic]["transit_us"]["p50"], 3000.0, topic)
            self.assertGreater(inputs[topic]["transit_us"]["count"], 400, topic)
        # The controls against the lead: auto picks D = 3 for 3 ms at 1 kHz ((3 + 0.35) periods
        # exceed 3 ms, (2 + 0.35) do not). A control of period m leaves at t_{m-3} + phi h (phi, the
        # follower's send phase, 0.1-0.85) and is due at t_{m+1} + 0.2 h, so its lateness is
        # transit - (4.2 - phi) ms >= -1.1 ms, as every transit is at least 3 ms, so the lead
        # that covers it, 3 + ceil(lateness / h), is at least 2. How far above depends on this
        # machine's overhead beyond the model's 3 ms (auto knows only the model): a quiet run
        # gave a transit p99 of 3.5 ms and D = 4, one beside a compiler 4.2 ms and D = 5.
        # Their transit is the delay and a little more (20 ms more would be a machine stalled for
        # tens of periods).
        cd = load_json(os.path.join(out, "summary.json"))["control_delay"]
        self.assertEqual(cd["control_lead"], 3, cd)
        self.assertGreaterEqual(cd["control_lead_for_p99"], 2, cd)
        self.assertEqual(cd["covered"], cd["lateness_p99_ms"] <= 0.0, cd)
        self.assertGreaterEqual(cd["transit_p99_ms"], 3.0, cd)
        self.assertLess(cd["transit_p99_ms"], 23.0, cd)
        self.assertIn("control delay: at p99 the controls reached the plant", r.stdout)
        m = re.search(r"delayed (\d+)", read_file(os.path.join(out, "logs", "follower-1.log")))
        self.assertIsNotNone(m)
        self.assertGreater(int(m.group(1)), 1000)

    def test_a_control_lead_gets_controls_to_the_plant_in_time(self):
        # 1 ms +- 0.5 ms at 1 kHz: a control sent at the end of period k reaches the plant after
        # it integrated [t_k, t_{k+1}], so the plant mostly applies an older one ("stale" in its
        # loop.json); computed two periods ahead (--control-lead 2) nearly every one is there.
        # The default, --control-lead auto, picks those 2 from the model's 1.5 ms at most
        # ((2 + 0.35) periods cover it, (1 + 0.35) do not) and says so in summary.json.
        stale, lead_used, delay = {}, {}, {}
        for lead in ("0", "2", "auto"):
            out = os.path.join(tmpdir("lead"), "run")
            flag = [] if lead == "auto" else ["--control-lead", lead]
            r = run([FTC, "run", "--mode", "realtime", "--duration", "0.5", "--network", "delay=1ms,jitter=0.5ms"] +
                    flag + ["--out", out, "--no-progress"], timeout=300)
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(os.path.join(out, "records", "plant.loop.json")) as f:
                stale[lead] = json.load(f)["inputs"]["ftc/control/3"]["stale"]
            lead_used[lead] = load_json(os.path.join(out, "summary.json"))["distributed"]["control_lead"]
            delay[lead] = (load_json(os.path.join(out, "summary.json"))["control_delay"], r.stdout)
        # Without a lead the report says the controls came after they were due and which lead
        # would have made them: the stale count above says most of them were late, so their
        # p99 lateness is > 0; and each lead moves them a period earlier, so it names 1 or more.
        self.assertFalse(delay["0"][0]["covered"], delay["0"][0])
        self.assertGreaterEqual(delay["0"][0]["control_lead_for_p99"], 1, delay["0"][0])
        self.assertIn("--control-lead 0 did NOT cover it; --control-lead %d would" %
                      delay["0"][0]["control_lead_for_p99"], delay["0"][1])
        self.assertTrue(delay["2"][0]["covered"], delay["2"][0])
        self.assertGreater(stale["0"], 250, stale)  # of 500 periods
        self.assertLess(stale["2"], 50, stale)
        self.assertLess(stale["auto"], 50, stale)
        self.assertEqual(lead_used, {"0": 0, "2": 2, "auto": 2})
        r = run([FTC, "run", "--control-lead", "2", "--duration", "0.01"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("conflicting options: --control-lead 2 with --mode lockstep", r.stderr)
        r = run([FTC, "run", "--mode", "realtime", "--control-lead", "7", "--duration", "0.01"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("must be auto or a whole number of periods from 0 to 6, got '7'", r.stderr)

    def test_simulate_predicts_the_same_schedule_over_the_network(self):
        out = os.path.join(tmpdir("simnet"), "sim")
        r = run([FTC, "simulate", "--network", "delay=3ms", "--rate", "1000", "--duration", "0.5", "--out", out,
                 "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        net = load_json(os.path.join(out, "summary.json"))["network"]
        self.assertEqual(net["samples_lost"], 0)
        self.assertGreater(net["inputs_late"], net["samples_sent"] // 2)


if __name__ == "__main__":
    main()
