#!/usr/bin/env python3
"""Figures and report.html of an `ftc verify` directory (docs/verify.md).

Usage: ftc_verify_report.py VERIFY_DIR [--quiet]

Reads verify.json and samples.csv; writes into VERIFY_DIR:
  settling_vs_magnitude.{png,svg,pdf}  settling time against the start's magnitude (log axis),
                                       one panel per protocol and settling time, the bound drawn:
                                       the fixed-time saturation picture
  histograms.{png,svg,pdf}             the distribution of each settling time, the bound drawn
  report.html                          the table of verify.json, the exceedances, the figures
"""
import argparse
import csv
import html
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

METRICS = (("observer_velocity", "observer velocity"), ("observer_position", "observer position"),
           ("tracking", "tracking"))
plt.rcParams.update({"font.size": 9, "axes.titlesize": 9, "legend.fontsize": 8})


def load(d):
    with open(os.path.join(d, "verify.json")) as f:
        j = json.load(f)
    rows = {}
    with open(os.path.join(d, "samples.csv")) as f:
        for r in csv.DictReader(f):
            rows.setdefault(r["protocol"], []).append(r)
    return j, rows


def save(fig, d, name, files):
    for ext in ("png", "svg", "pdf"):
        fig.savefig(os.path.join(d, name + "." + ext), dpi=150 if ext == "png" else None, bbox_inches="tight")
    files.append(name + ".png")
    plt.close(fig)


def settling_vs_magnitude(j, rows, d, files):
    protocols = [p for p in j["protocols"] if p in rows]
    fig, axes = plt.subplots(len(protocols), 3, figsize=(10, 3.0 * len(protocols)), squeeze=False)
    for a, p in enumerate(protocols):
        for b, (key, label) in enumerate(METRICS):
            ax = axes[a][b]
            bound = j["protocols"][p][key]["bound"]
            top = max([bound * 1.15] + [float(r[key]) * 1.05 for r in rows[p] if r[key]])
            for scheme, marker, colour in (("euler", "o", "tab:blue"), ("implicit", "^", "tab:orange")):
                xs = [float(r["magnitude"]) for r in rows[p] if r["scheme"] == scheme and r[key]]
                ys = [float(r[key]) for r in rows[p] if r["scheme"] == scheme and r[key]]
                if xs:
                    ax.scatter(xs, ys, s=6, marker=marker, color=colour, alpha=0.6, label=scheme)
            never = [float(r["magnitude"]) for r in rows[p] if not r[key]]
            if never:
                ax.scatter(never, [top] * len(never), s=10, marker="x", color="tab:red", label="not settled")
            ax.axhline(bound, color="k", linestyle="--", linewidth=1, label="bound %.4g s" % bound)
            ax.set_xscale("log")
            ax.set_ylim(0, top * 1.05)
            ax.set_xlabel("max |initial state|")
            ax.set_ylabel("settling time [s]")
            ax.set_title("%s: %s" % (p, label))
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(loc="best")
    fig.tight_layout()
    save(fig, d, "settling_vs_magnitude", files)


def histograms(j, rows, d, files):
    protocols = [p for p in j["protocols"] if p in rows]
    fig, axes = plt.subplots(len(protocols), 3, figsize=(10, 2.6 * len(protocols)), squeeze=False)
    for a, p in enumerate(protocols):
        for b, (key, label) in enumerate(METRICS):
            ax = axes[a][b]
            ys = [float(r[key]) for r in rows[p] if r[key]]
            bound = j["protocols"][p][key]["bound"]
            if ys:
                ax.hist(ys, bins=40, color="tab:blue", alpha=0.8)
            ax.axvline(bound, color="k", linestyle="--", linewidth=1, label="bound %.4g s" % bound)
            unsettled = len(rows[p]) - len(ys)
            ax.set_title("%s: %s%s" % (p, label, (" (%d not settled)" % unsettled) if unsettled else ""))
            ax.set_xlabel("settling time [s]")
            ax.set_ylabel("samples")
            ax.legend(loc="upper left")
    fig.tight_layout()
    save(fig, d, "histograms", files)


def fmt(v):
    if v is None:
        return "never"
    return "%.4g" % v


def html_report(j, d, files):
    out = ["<!doctype html><html><head><meta charset='utf-8'><title>ftc verify: %s</title>" % html.escape(j["scenario"]),
           "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}td,th{padding:2px 8px;text-align:right}"
           "th{background:#eee}.bad{color:#b00;font-weight:bold}img{max-width:100%}</style></head><body>",
           "<h1>ftc verify: %s</h1>" % html.escape(j["scenario"]),
           "<p>%d samples per protocol, seed %d; every initial state sign &middot; 10^u, u uniform on "
           "[log10 %g, log10 %g]; %s; dt %g s, horizon %g s, tolerance %g. %.3g agent-steps/s on %d threads, "
           "%.1f s.</p>" % (j["samples"], j["seed"], j["distribution"]["min_magnitude"],
                            j["distribution"]["max_magnitude"], html.escape(j["distribution"]["disturbance"]),
                            j["dt"], j["duration"], j["tolerance"], j["agent_steps_per_second"], j["threads"],
                            j["wall_s"]),
           "<table><tr><th>protocol</th><th>settling time</th><th>worst [s]</th><th>bound [s]</th>"
           "<th>worst / bound</th><th>p50</th><th>p90</th><th>p99</th><th>exceeded</th><th>argmax</th></tr>"]
    for p, pj in j["protocols"].items():
        for key, label in METRICS:
            st = pj[key]
            ratio = st["worst_over_bound"]
            bad = ratio is None or ratio > 1.0
            out.append("<tr><td>%s</td><td>%s</td><td>%s</td><td>%s</td><td class='%s'>%s</td><td>%s</td><td>%s</td>"
                       "<td>%s</td><td>%d</td><td>%s</td></tr>" % (
                           p, label, fmt(st["worst"]), fmt(st["bound"]), "bad" if bad else "", fmt(ratio),
                           fmt(st["p50"]), fmt(st["p90"]), fmt(st["p99"]), st["exceeded"], html.escape(st["argmax"])))
    out.append("</table>")
    if j["exceedances"]:
        out.append("<h2>Exceedances</h2><ul>")
        for e in j["exceedances"]:
            out.append("<li><b>%s %s, sample %d</b> (%s): settles at %s s against %s s. %s</li>" % (
                e["protocol"], e["metric"], e["sample"], html.escape(e["file"]), fmt(e["settling"]), fmt(e["bound"]),
                html.escape(e["explanation"])))
        out.append("</ul>")
    for f in files:
        out.append("<p><img src='%s' alt='%s'></p>" % (f, f))
    out.append("</body></html>")
    with open(os.path.join(d, "report.html"), "w") as f:
        f.write("\n".join(out))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args()
    try:
        j, rows = load(a.dir)
    except (OSError, ValueError, KeyError) as e:
        sys.exit("ftc report: %s: not an ftc verify directory (%s)" % (a.dir, e))
    files = []
    settling_vs_magnitude(j, rows, a.dir, files)
    histograms(j, rows, a.dir, files)
    html_report(j, a.dir, files)
    if not a.quiet:
        print("wrote %s/report.html, %s" % (a.dir, ", ".join(files)))


if __name__ == "__main__":
    main()
