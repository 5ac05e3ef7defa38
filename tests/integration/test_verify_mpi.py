"""`mpirun -n 2 ftc verify` (issue 15, a build with MPI): the ranks split the samples, rank 0
gathers them, and the outputs equal one run's (samples.csv and every scenario byte for byte,
verify.json but for its timing fields). OpenMPI is kept on this machine: shared memory between
the ranks (btl self,vader) and its out-of-band channel on loopback."""
import os
import shutil
import unittest

from ftc_it import FTC, load_json, main, run, tmpdir

MPIEXEC = os.environ.get("FTC_MPIEXEC", "mpirun")
TIMING = ("wall_s", "threads", "agent_steps_per_second")
ARGS = ["verify", "--samples", "20", "--duration", "0.3", "--max-magnitude", "3e3", "--explain", "1", "--threads",
        "1", "--quiet"]


class VerifyMpi(unittest.TestCase):
    def setUp(self):
        self.dir = tmpdir("verify-mpi")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_two_ranks_equal_one_run(self):
        one = os.path.join(self.dir, "one")
        r = run([FTC] + ARGS + ["--out", one])
        self.assertEqual(r.returncode, 0, r.stderr)
        two = os.path.join(self.dir, "two")
        r = run([MPIEXEC, "--allow-run-as-root", "--oversubscribe", "-n", "2", "--mca", "btl", "self,vader", "--mca",
                 "oob_tcp_if_include", "lo", FTC] + ARGS + ["--out", two], timeout=300)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertEqual(sorted(os.listdir(one)), sorted(os.listdir(two)))
        for name in os.listdir(one):
            if name == "verify.json":
                continue
            with open(os.path.join(one, name), "rb") as a, open(os.path.join(two, name), "rb") as b:
                self.assertTrue(a.read() == b.read(), name + " differs between one rank and two")
        a = {k: v for k, v in load_json(os.path.join(one, "verify.json")).items() if k not in TIMING}
        b = {k: v for k, v in load_json(os.path.join(two, "verify.json")).items() if k not in TIMING}
        self.assertEqual(a, b)
        self.assertFalse(b["partial"])

    def test_shard_under_mpirun_is_refused(self):
        r = run([MPIEXEC, "--allow-run-as-root", "--oversubscribe", "-n", "2", "--mca", "btl", "self,vader", "--mca",
                 "oob_tcp_if_include", "lo", FTC] + ARGS + ["--shard", "0/2", "--out", os.path.join(self.dir, "x")],
                timeout=120)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("--shard with mpirun", r.stderr)


if __name__ == "__main__":
    main()
