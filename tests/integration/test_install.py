"""Installing and packaging (issue 14): `cmake --install` into a prefix that is then moved
elsewhere, a downstream CMake project built with find_package(ftc), and the Debian package that
`cpack -G DEB` makes, unpacked into an empty directory and run from there."""
import os
import shutil
import subprocess
import unittest

from ftc_it import load_json, main, run, tmpdir

BUILD = os.environ.get("FTC_BUILD", os.path.join(os.path.dirname(__file__), "..", "..", "build"))
SOURCE = os.environ.get("FTC_SOURCE", os.path.join(os.path.dirname(__file__), "..", ".."))


def check_simulate_report(test, bin_dir, cwd):
    """`ftc simulate --report` from bin_dir, in cwd: a complete summary and the report's page."""
    out = os.path.join(cwd, "sim")
    r = run([os.path.join(bin_dir, "ftc"), "simulate", "--duration", "0.3", "--report", "--out", out, "--quiet"],
            cwd=cwd)
    test.assertEqual(r.returncode, 0, r.stdout + r.stderr)
    test.assertFalse(load_json(os.path.join(out, "summary.json"))["partial"])
    test.assertTrue(os.path.getsize(os.path.join(out, "report.html")) > 1000)


class Install(unittest.TestCase):
    def setUp(self):
        self.dir = tmpdir("install")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def install(self, prefix):
        r = run(["cmake", "--install", BUILD, "--prefix", prefix])
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)

    def test_an_installed_prefix_runs_from_anywhere_even_moved(self):
        first = os.path.join(self.dir, "first")
        self.install(first)
        # Moved after installing: nothing in it may name the build tree or the first prefix.
        prefix = os.path.join(self.dir, "moved")
        os.rename(first, prefix)
        work = os.path.join(self.dir, "elsewhere")
        os.makedirs(work)
        check_simulate_report(self, os.path.join(prefix, "bin"), work)
        for exe in ("ftc", "ftc-leader", "ftc-follower", "ftc-plant"):
            r = run([os.path.join(prefix, "bin", exe), "--version"])
            self.assertEqual(r.returncode, 0, exe + ": " + r.stderr)
            self.assertRegex(r.stdout, r"^%s \d+\.\d+\.\d+ \(git [0-9a-f]{12}(-dirty)?\)\n$" % exe)
        self.assertTrue(os.path.exists(os.path.join(prefix, "share", "ftc", "scenarios", "paper-example.yaml")))

    def test_a_downstream_project_builds_against_find_package_ftc(self):
        prefix = os.path.join(self.dir, "prefix")
        self.install(prefix)
        build = os.path.join(self.dir, "consumer-build")
        r = run(["cmake", "-S", os.path.join(SOURCE, "tests", "consumer"), "-B", build,
                 "-DCMAKE_PREFIX_PATH=" + prefix])
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        r = run(["cmake", "--build", build])
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        # The consumer checks the controller's fixed-time convergence itself (track_origin.cc).
        r = run([os.path.join(build, "track_origin")])
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)

    def test_the_debian_package_installs_and_runs(self):
        out = os.path.join(self.dir, "cpack")
        r = run(["cpack", "-G", "DEB", "-B", out, "--config", os.path.join(BUILD, "CPackConfig.cmake")], timeout=900)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        debs = [f for f in os.listdir(out) if f.endswith(".deb")]
        self.assertEqual(len(debs), 1, os.listdir(out))
        deb = os.path.join(out, debs[0])
        depends = subprocess.run(["dpkg-deb", "-f", deb, "Depends"], capture_output=True, text=True).stdout
        # dpkg-shlibdeps found the Debian packages of the libraries the executables link.
        for package in ("libfastrtps", "libfastcdr", "libyaml-cpp", "libstdc++6", "python3"):
            self.assertIn(package, depends)
        root = os.path.join(self.dir, "root")
        r = run(["dpkg-deb", "-x", deb, root])
        self.assertEqual(r.returncode, 0, r.stderr)
        work = os.path.join(self.dir, "work")
        os.makedirs(work)
        check_simulate_report(self, os.path.join(root, "usr", "bin"), work)
        self.assertTrue(os.path.exists(os.path.join(root, "usr", "lib", "cmake", "ftc", "ftcConfig.cmake")))


if __name__ == "__main__":
    main()
