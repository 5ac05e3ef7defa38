"""`ftc simulate --report` and `ftc report`: every figure exists as a valid PNG of sensible
size, as SVG and as PDF, report.html names every figure, its table equals summary.json, it renders in
headless Chromium with every image loaded, and a comparison overlays several runs."""
import os
import re
import shutil
import struct
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET

from ftc_it import FTC, SCENARIOS, load_json, main, read_file, run, tmpdir

FIGURES = ("estimates", "trajectories", "errors", "convergence", "control", "max_error")


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", "%s is not a PNG" % path
    return struct.unpack(">II", head[16:24])


def close(cell, v, digits=4):
    """A table cell equals summary value v at `digits` significant digits: printed with %.4g,
    the rounding error is at most half a unit of the 4th digit, 5e-4 relative."""
    if v is None:
        return cell == "not settled"
    return abs(float(cell) - v) <= 0.5 * 10 ** (1 - digits) * abs(v) + 1e-300


class Report(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.out = tmpdir("report")
        r = run([FTC, "simulate", "--protocol", "non-autonomous", "--duration", "2.4", "--report", "--out", cls.out])
        assert r.returncode == 0, r.stderr

    def test_every_figure_is_a_valid_image(self):
        for name in FIGURES:
            png = os.path.join(self.out, "report", name + ".png")
            w, h = png_size(png)
            self.assertGreaterEqual(w, 800, name)
            self.assertGreaterEqual(h, 400, name)
            self.assertGreater(os.path.getsize(png), 20000, name)
            root = ET.parse(os.path.join(self.out, "report", name + ".svg")).getroot()
            self.assertTrue(root.tag.endswith("svg"), name)
            with open(os.path.join(self.out, "report", name + ".pdf"), "rb") as f:
                self.assertEqual(f.read(5), b"%PDF-", name)  # for LaTeX

    def test_html_names_every_figure_and_matches_the_summary(self):
        page = read_file(os.path.join(self.out, "report.html"))
        s = load_json(os.path.join(self.out, "summary.json"))
        for name in FIGURES:
            self.assertIn('id="fig-%s"' % name, page)
        self.assertNotIn("http://", page.replace("http://www.w3.org", ""))  # opens from disk, no network
        table = page[page.index("id='slack-table'"):page.index("</table>", page.index("id='slack-table'"))]
        settling = re.findall(r"<td class='settling'>([^<]*)</td>", table)
        bounds = re.findall(r"<td class='bound'>([^<]*)</td>", table)
        slacks = re.findall(r"<td class='slack'>([^<]*)</td>", table)
        keys = ("observer_velocity", "observer_position", "tracking")
        for cells, key in ((settling, "settling_time"), (bounds, "bound"), (slacks, "slack")):
            self.assertEqual(len(cells), 3, key)
            for cell, k in zip(cells, keys):
                self.assertTrue(close(cell, s[key][k]), "%s %s: %s in the page, %r in summary.json" % (
                    key, k, cell, s[key][k]))
        # The steady state at significant digits: an error of order 1e-7 is not printed as 0.000000.
        steady = page[page.index("id='steady-table'"):page.index("</table>", page.index("id='steady-table'"))]
        cells = re.findall(r"<td>([^<]*)</td>", steady)
        for cell, k in zip(cells, ("position", "velocity", "position_estimate", "velocity_estimate")):
            self.assertTrue(close(cell, s["steady_state"][k], 6), "steady %s: %s vs %r" % (k, cell, s["steady_state"][k]))
            self.assertNotRegex(cell, r"^0\.0+$")
        self.assertIn("ϱ", read_file(os.path.join(self.out, "report", "control.svg")))  # the time-varying gains
        # Axes say their units and scales (SVG keeps text as text: svg.fonttype none).
        convergence = read_file(os.path.join(self.out, "report", "convergence.svg"))
        for label in ("observer velocity error |v̂ − v0|", "[m/s] (log)", "[m] (log)", "tolerance"):
            self.assertIn(label, convergence)
        self.assertIn("symlog", read_file(os.path.join(self.out, "report", "control.svg")))

    @unittest.skipUnless(shutil.which("chromium"), "Debian's chromium is not installed")
    def test_renders_in_headless_chromium(self):
        profile = tempfile.mkdtemp(prefix="ftc-chromium-")
        try:
            # In a network namespace of its own (root: CI): chromium's background services
            # otherwise send a few dozen packets on the external interface even with the flags below.
            isolated = ["unshare", "--net", "--"] if os.geteuid() == 0 and shutil.which("unshare") else []
            r = subprocess.run(isolated + ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                                "--user-data-dir=" + profile, "--virtual-time-budget=10000", "--dump-dom",
                                "file://" + os.path.abspath(os.path.join(self.out, "report.html"))],
                               capture_output=True, text=True, timeout=120)
        finally:
            shutil.rmtree(profile, ignore_errors=True)
        m = re.search(r'data-images-loaded="(\d+)/(\d+)"', r.stdout)
        self.assertIsNotNone(m, "the page's load handler did not run: " + r.stderr[-500:])
        self.assertEqual(m.group(1), m.group(2))
        self.assertEqual(int(m.group(2)), len(FIGURES))

    def test_comparison_of_two_runs(self):
        other = tmpdir("report-b")
        r = run([FTC, "simulate", "--duration", "2.4", "--out", other, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        cmp_dir = tmpdir("compare")
        r = run([FTC, "report", self.out, other, "--out", cmp_dir])
        self.assertEqual(r.returncode, 0, r.stderr)
        page = read_file(os.path.join(cmp_dir, "compare.html"))
        self.assertIn("comparison of 2 runs", page)
        self.assertIn("non-autonomous", page)
        self.assertIn("autonomous", page)
        png_size(os.path.join(cmp_dir, "compare.png"))

    def test_switches_and_unguaranteed_bounds_are_shown(self):
        # One run that both switches and is directed (figures cost seconds each): the report
        # names the switch times (and draws them) and says that no theorem covers the run, in
        # place of a yes/NO verdict.
        out = tmpdir("report-directed-switching")
        path = os.path.join(out, "scenario.yaml")
        with open(path, "w") as f:
            f.write(read_file(os.path.join(SCENARIOS, "directed-example.yaml")).replace(
                "  leader_links: {1: 1.0, 2: 1.0}           # b_i > 0: follower i hears the leader",
                "  leader_links: {1: 1.0, 2: 1.0}\n  schedule:\n"
                "    - {from: 0.05, edges: [[2, 1], [3, 2], [4, 3], [5, 4]], leader_links: {1: 1.0}}\n"
                "    - {from: 0.1, edges: [[3, 1], [4, 3], [5, 4], [5, 2], [1, 5]], leader_links: {1: 1.0, 2: 1.0}}"))
        r = run([FTC, "simulate", path, "--duration", "0.2", "--report", "--out", out, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        page = read_file(os.path.join(out, "report.html"))
        self.assertIn("id='switches'>The graph switched at t = 0.05, 0.1 s", page)
        self.assertIn("id='not-guaranteed'>NOT GUARANTEED: the graph is directed", page)
        self.assertIn("not judged: no theorem covers this scenario", page)
        # The paper's example has neither.
        main_page = read_file(os.path.join(self.out, "report.html"))
        self.assertNotIn("id='switches'", main_page)
        self.assertNotIn("NOT GUARANTEED", main_page)

    def test_not_a_run_directory(self):
        r = run([FTC, "report", tmpdir("empty")])
        self.assertEqual(r.returncode, 2)
        self.assertIn("has no summary.json", r.stderr)


if __name__ == "__main__":
    main()
