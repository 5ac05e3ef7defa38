"""DDS traffic of a default local run stays on loopback: every UDP socket of every process of
the run is bound to 127.0.0.1, and the other interfaces' packet counters do not move more
than they do while idle."""
import subprocess
import time
import unittest

from ftc_it import FtcRun, main


def counters():
    """Packets sent + received on every interface but lo."""
    total = 0
    with open("/proc/net/dev") as f:
        for line in f.readlines()[2:]:
            name, data = line.split(":", 1)
            if name.strip() == "lo":
                continue
            fields = data.split()
            total += int(fields[1]) + int(fields[9])
    return total


def udp_sockets(pids):
    out = subprocess.run(["ss", "-uanp"], capture_output=True, text=True).stdout
    found = []
    for line in out.splitlines()[1:]:
        for pid in pids:
            if "pid=%d," % pid in line:
                found.append((pid, line.split()[3]))
    return found


class LoopbackOnly(unittest.TestCase):
    def test_sockets_and_counters(self):
        idle_before = counters()
        time.sleep(4.0)
        idle = counters() - idle_before
        before = counters()
        r = FtcRun(["--duration", "0.05"])
        pids = list(r.pids().values())
        r.wait_running(50)
        sockets = udp_sockets(pids)
        rc = r.wait(300)
        delta = counters() - before
        self.assertEqual(rc, 0, r.stderr)
        self.assertGreater(len(sockets), len(pids), "expected DDS sockets for every process")
        for pid, local in sockets:
            self.assertTrue(local.startswith("127.0.0.1:"), "pid %d has a UDP socket on %s" % (pid, local))
        print("non-loopback packets: %d during the run, %d while idle for 4 s" % (delta, idle))
        self.assertLessEqual(delta, idle + 2, "the run sent or received packets outside loopback")


if __name__ == "__main__":
    main()
