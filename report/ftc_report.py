#!/usr/bin/python3
"""ftc report: the paper's Section 6 figures and a one-page HTML report from run directories.

Usage: ftc_report.py DIR [DIR ...] [--out OUTDIR]
One directory: figures into DIR/report/ and DIR/report.html.
Several: each gets its own report, plus a comparison (OUTDIR, default the first DIR's
report/compare*) overlaying their errors.
Reads trajectory.csv and summary.json only; matplotlib from Debian's python3-matplotlib.
"""
import argparse
import base64
import html
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Readable when a figure is scaled to a paper's column: nothing below 9 pt.
plt.rcParams.update({"font.size": 10, "legend.fontsize": 9, "axes.titlesize": 11, "axes.labelsize": 10,
                     "xtick.labelsize": 9, "ytick.labelsize": 9, "pdf.fonttype": 42, "svg.fonttype": "none"})
FORMATS = ("png", "svg", "pdf")  # PDF for LaTeX (\includegraphics), fonts embedded as TrueType

KEYS = ("observer_velocity", "observer_position", "tracking")
LABELS = {"observer_velocity": "observer velocity error |v̂ − v0|",
          "observer_position": "observer position error |x̂ − x0|",
          "tracking": "tracking error max(|x − x0|, |v − v0|)"}
UNITS = {"observer_velocity": "m/s", "observer_position": "m", "tracking": "m and m/s"}
TABLE1 = {"autonomous": (0.08709, 0.8744, 0.743), "non-autonomous": (0.0023, 0.0016, 0.1154)}


def load(run_dir):
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    path = os.path.join(run_dir, "trajectory.csv")
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[0] == 0:
        raise SystemExit("%s: no rows" % path)
    cols = {name: data[:, i] for i, name in enumerate(header)}
    n = summary.get("n_followers") or sum(1 for h in header if h.startswith("xhat"))
    return summary, cols, n


def kappa_hat(g, t):
    """rho_i(t) of the non-autonomous protocol from the summary's gain parameters."""
    out = np.ones_like(t)
    inside = (t >= g["t0"]) & (t < g["window_end"])
    out[inside] = g["eta"] / (g["alpha_hat"] * (g["Tc"] - g["eta"] * (t[inside] - g["t0"])))
    return out


def save(fig, out_dir, name, files):
    for ext in FORMATS:
        p = os.path.join(out_dir, "%s.%s" % (name, ext))
        fig.savefig(p, dpi=130 if ext == "png" else None, bbox_inches="tight")
    plt.close(fig)
    files.append(name)


def agent_colors(n):
    cmap = plt.get_cmap("tab10" if n <= 10 else "viridis")
    return [cmap(i % 10) if n <= 10 else cmap(i / max(1, n - 1)) for i in range(n)]


def title_of(summary):
    return "%s, %s protocol (%s, %s, h = %g s)" % (summary.get("scenario", "?"), summary["protocol"], summary["mode"],
                                                  summary.get("scheme", "euler"), summary.get("period", summary["dt"]))


def offset_of(summary, i):
    """Follower i's formation offset d_i (summary.json's formation_offsets; 0 without one):
    its position error is x_i - d_i - x0 (docs/formations.md)."""
    d = summary.get("formation_offsets")
    return d[i - 1] if d else 0.0


def mark_switches(a, summary, tmax=None):
    """Graph switches (graph.schedule) as thin vertical lines, labelled once."""
    for idx, w in enumerate(summary.get("graph_switches", [])):
        if tmax is None or w["t"] <= tmax:
            a.axvline(w["t"], color="tab:purple", ls="-.", lw=0.9, alpha=0.8,
                      label="graph switch" if idx == 0 else None)


def figures(summary, c, n, out_dir):
    files = []
    t = c["t"]
    colors = agent_colors(n)
    title = title_of(summary)

    def agents_and_leader(name, x_key, v_key, label, leader_label, ylabels, heading):
        """Two stacked panels (position, velocity) of every agent with the leader dashed."""
        fig, ax = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
        for i in range(1, n + 1):
            ax[0].plot(t, c[x_key % i], color=colors[i - 1], lw=1, label=label[0] % i)
            ax[1].plot(t, c[v_key % i], color=colors[i - 1], lw=1, label=label[1] % i)
        ax[0].plot(t, c["x0"], "k--", lw=1.5, label=leader_label[0])
        ax[1].plot(t, c["v0"], "k--", lw=1.5, label=leader_label[1])
        ax[0].set_ylabel(ylabels[0])
        ax[1].set_ylabel(ylabels[1])
        ax[1].set_xlabel("t [s]")
        ax[0].set_title(heading + " — " + title)
        for a in ax:
            mark_switches(a, summary)
            a.grid(alpha=0.3)
            a.legend(ncol=min(6, n + 1), loc="best")
        save(fig, out_dir, name, files)

    # 1. Leader states estimation (paper Figs. obs_auto_1 / pre_obs_state).
    agents_and_leader("estimates", "xhat%d", "vhat%d", ("x̂%d", "v̂%d"), ("leader x0", "leader v0"),
                      ("position estimate [m]", "velocity estimate [m/s]"), "Leader states estimation")
    # 2. Trajectories of every agent (Figs. sys_states_auto / sys_trajectories_non_auto).
    agents_and_leader("trajectories", "x%d", "v%d", ("agent %d", "agent %d"), ("leader", "leader"),
                      ("position x [m]", "velocity v [m/s]"), "Trajectories")

    # 3. Observer and tracking errors per agent (Figs. observer_errors / tracking_errors).
    fig, ax = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for i in range(1, n + 1):
        ax[0][0].plot(t, c["xhat%d" % i] - c["x0"], color=colors[i - 1], lw=1, label="agent %d" % i)
        ax[1][0].plot(t, c["vhat%d" % i] - c["v0"], color=colors[i - 1], lw=1, label="agent %d" % i)
        ax[0][1].plot(t, c["x%d" % i] - offset_of(summary, i) - c["x0"], color=colors[i - 1], lw=1,
                      label="agent %d" % i)
        ax[1][1].plot(t, c["v%d" % i] - c["v0"], color=colors[i - 1], lw=1, label="agent %d" % i)
    ax[0][0].set_ylabel("x̃ = x̂ − x0 [m]")
    ax[1][0].set_ylabel("ṽ = v̂ − v0 [m/s]")
    ax[0][1].set_ylabel("e_x = x − d − x0 [m]" if summary.get("formation_offsets") else "e_x = x − x0 [m]")
    ax[1][1].set_ylabel("e_v = v − v0 [m/s]")
    ax[0][0].set_title("Observation errors")
    ax[0][1].set_title("Tracking errors")
    for a in ax.flat:
        mark_switches(a, summary)
        a.grid(alpha=0.3)
    for a in ax[1]:
        a.set_xlabel("t [s]")
    ax[0][0].legend(ncol=2)
    fig.suptitle("Signed errors per agent — " + title)
    save(fig, out_dir, "errors", files)

    # 4. Zoomed convergence: each agent's absolute error on log axes (the titles' |.|), the
    # tolerance dashed, each UBST dotted and each settling time marked.
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.8))
    series = {"observer_velocity": lambda i: np.abs(c["vhat%d" % i] - c["v0"]),
              "observer_position": lambda i: np.abs(c["xhat%d" % i] - c["x0"]),
              "tracking": lambda i: np.maximum(np.abs(c["x%d" % i] - offset_of(summary, i) - c["x0"]),
                                               np.abs(c["v%d" % i] - c["v0"]))}
    for a, key in zip(ax, KEYS):
        bound = summary["bound"][key]
        bound_paper = summary["bound_paper"][key]
        settle = summary["settling_time"][key]
        tmax = min(t[-1], 1.25 * max(bound, settle or 0.0, bound_paper))
        sel = t <= tmax
        for i in range(1, n + 1):
            a.semilogy(t[sel], np.maximum(series[key](i)[sel], 1e-16), color=colors[i - 1], lw=1,
                       label="agent %d" % i)
        a.axhline(summary["tolerance"][key], color="k", ls="--", lw=0.8, label="tolerance %g" % summary["tolerance"][key])
        a.axvline(bound, color="k", ls=":", lw=1.5, label="UBST %.4g s" % bound)
        if abs(bound_paper - bound) > 1e-12:
            a.axvline(bound_paper, color="gray", ls=":", lw=1.2, label="paper's UBST %.4g s" % bound_paper)
        if settle is not None:
            a.axvline(settle, color="r", ls="--", lw=1, label="settled %.4g s" % settle)
        mark_switches(a, summary, tmax)
        a.set_title(LABELS[key])
        a.set_xlabel("t [s]")
        a.set_ylabel("[%s] (log)" % UNITS[key])
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=9, ncol=2 if n > 3 else 1)
    fig.suptitle("Convergence — " + title)
    save(fig, out_dir, "convergence", files)

    # 5. Control inputs, and the time-varying gains for the non-autonomous protocol.
    gains = summary.get("gains", {})
    tv = "rho1" in gains
    rows = 3 if tv else 2
    fig, ax = plt.subplots(rows, 1, figsize=(10, 3.4 * rows), sharex=True, squeeze=False)
    # The sliding mode switches u every period (chattering), so the sampled u is a band; its
    # moving mean over a window (the equivalent control) shows what the plant integrates.
    window = max(1, int(round(0.02 / max(t[1] - t[0], 1e-12)))) if len(t) > 1 else 1
    window = min(window, len(t))  # a run shorter than the window: the mean of all its rows
    kernel = np.ones(window) / window
    for i in range(1, n + 1):
        ax[0][0].plot(t, c["u%d" % i], color=colors[i - 1], lw=0.8, label="u%d" % i)
        u = np.nan_to_num(c["u%d" % i])
        ax[1][0].plot(t, np.convolve(u, kernel, mode="same"), color=colors[i - 1], lw=1, label="u%d" % i)
    # The first periods' controls are 10^4 times the steady ones (eq. (34) at the initial errors):
    # a symlog axis, linear within the steady range |u| <= 2 max zeta_i, keeps both readable.
    zetas = gains.get("zeta_i") or [1.0]
    linthresh = max(1.0, 2.0 * max(abs(z) for z in zetas))
    ax[0][0].set_yscale("symlog", linthresh=linthresh)
    ax[0][0].axhspan(-linthresh, linthresh, color="0.92", zorder=0)
    ax[0][0].set_ylabel("u [m/s²] (symlog)")
    ax[0][0].text(0.99, 0.03, "linear within ±%g (shaded)" % linthresh, transform=ax[0][0].transAxes, ha="right",
                  fontsize=9, color="0.3")
    ax[0][0].set_title("Control inputs — " + title)
    ax[0][0].legend(ncol=min(6, n))
    ax[0][0].grid(alpha=0.3)
    ax[1][0].set_yscale("symlog", linthresh=linthresh)
    ax[1][0].set_ylabel("mean u [m/s²] (symlog)")
    ax[1][0].set_title("Moving mean of the sampled u over %d rows (%g s): close to the equivalent control u0 − Δ_i once "
                       "tracking" % (window, window * (t[1] - t[0]) if len(t) > 1 else 0))
    ax[1][0].grid(alpha=0.3)
    if tv:
        for name, style in (("rho1", "-"), ("rho2", "--"), ("rho3", "-.")):
            ax[2][0].plot(t, kappa_hat(gains[name], t), style, lw=1.5, label="%s(t)" % name.replace("rho", "ϱ"))
        ax[2][0].set_ylabel("time-varying gain ϱ(t)")
        ax[2][0].grid(alpha=0.3)
        ax[2][0].legend()
    ax[-1][0].set_xlabel("t [s]")
    save(fig, out_dir, "control", files)

    # 6. Max error over agents, log scale, with the tolerances: shows chattering.
    fig, a = plt.subplots(figsize=(10, 4.5))
    maxima = max_errors(c, n, summary)
    for key in KEYS:
        line, = a.semilogy(t, np.maximum(maxima[key], 1e-16), lw=1, label=LABELS[key])
        a.axhline(summary["tolerance"][key], color=line.get_color(), ls=":", lw=1)
    a.set_xlabel("t [s]")
    a.set_ylabel("max over agents [m or m/s] (log)")
    a.set_title("Max error over agents; dotted: tolerance — " + title)
    a.grid(alpha=0.3, which="both")
    a.legend()
    save(fig, out_dir, "max_error", files)
    return files


def dimension_of(summary):
    """d of agents in R^d (docs/dimensions.md); 1 for the paper's scalar agents."""
    return summary.get("dimension", 1)


def axis_view(summary, c, a):
    """Axis a (1-based) of a run in R^d as a scalar run: its columns under the scalar names
    ("x1" for "x1_a") and its formation offsets, so that every scalar figure applies to it."""
    view = {name[:-len("_%d" % a)]: col for name, col in c.items() if name.endswith("_%d" % a)}
    view["t"] = c["t"]
    one = dict(summary)
    if summary.get("formation_offsets"):
        one["formation_offsets"] = [d[a - 1] for d in summary["formation_offsets"]]
    return one, view


def max_errors(c, n, summary):
    """Each error's max over the judged followers and, in R^d, over the axes (summary.json's
    top-level errors)."""
    d = dimension_of(summary)
    if d == 1:
        return max_errors_on_line(c, n, summary)
    per_axis = [max_errors_on_line(view, n, one) for one, view in (axis_view(summary, c, a) for a in range(1, d + 1))]
    return {k: np.max([m[k] for m in per_axis], axis=0) for k in KEYS}


def figures_axes(summary, c, n, out_dir):
    """Agents in R^d: the paths in the plane (or in space) with the formation at the end, each
    axis's max errors, and the max over the axes."""
    files = []
    d = dimension_of(summary)
    t = c["t"]
    colors = agent_colors(n)
    title = title_of(summary)
    fig = plt.figure(figsize=(8, 8))
    a3 = fig.add_subplot(projection="3d") if d == 3 else fig.add_subplot()
    comp = lambda name: [c["%s_%d" % (name, a)] for a in range(1, d + 1)]
    for i in range(1, n + 1):
        p = comp("x%d" % i)
        a3.plot(*p, color=colors[i - 1], lw=1, label="agent %d" % i)
        a3.scatter(*[q[-1:] for q in p], color=colors[i - 1], s=30)
    leader = comp("x0")
    a3.plot(*leader, "k--", lw=1.5, label="leader")
    a3.scatter(*[q[-1:] for q in leader], color="k", marker="*", s=120)
    ends = [[c["x%d_%d" % (i, a)][-1] for a in range(1, d + 1)] for i in range(1, n + 1)]
    if summary.get("formation_offsets") and n > 2:  # the formation's outline at the end
        ring = ends + ends[:1]
        a3.plot(*[[p[a] for p in ring] for a in range(d)], color="0.5", lw=1, ls=":")
    a3.set_xlabel("x_1 [m]")
    a3.set_ylabel("x_2 [m]")
    if d == 3:
        a3.set_zlabel("x_3 [m]")
    else:
        a3.set_aspect("equal", adjustable="datalim")
    a3.set_title("Paths in %s; dots: t = %.3g s — %s" % ("space" if d == 3 else "the plane", t[-1], title))
    a3.grid(alpha=0.3)
    a3.legend(ncol=2, loc="best")
    save(fig, out_dir, "paths", files)

    fig, ax = plt.subplots(d, 3, figsize=(15, 3.2 * d), sharex=True, squeeze=False)
    for a in range(1, d + 1):
        one, view = axis_view(summary, c, a)
        m = max_errors_on_line(view, n, one)
        for col, key in enumerate(KEYS):
            axx = ax[a - 1][col]
            axx.semilogy(t, np.maximum(m[key], 1e-16), lw=1)
            axx.axhline(summary["tolerance"][key], color="k", ls="--", lw=0.8)
            axx.axvline(summary["bound"][key], color="k", ls=":", lw=1)
            settle = summary["axes"][a - 1]["settling_time"][key]
            if settle is not None:
                axx.axvline(settle, color="C3", lw=1)
            axx.set_title("axis %d: %s" % (a, LABELS[key]))
            axx.grid(alpha=0.3, which="both")
    for axx in ax[-1]:
        axx.set_xlabel("t [s]")
    fig.suptitle("Max error over agents per axis; dashed: tolerance, dotted: bound, red: settling — " + title)
    save(fig, out_dir, "axes_errors", files)

    fig, a = plt.subplots(figsize=(10, 5))
    for key, m in max_errors(c, n, summary).items():
        a.semilogy(t, np.maximum(m, 1e-16), lw=1, label=LABELS[key])
    a.set_xlabel("t [s]")
    a.set_ylabel("max over agents and axes (log)")
    a.set_title("Max error over agents and axes — " + title)
    a.grid(alpha=0.3, which="both")
    a.legend()
    save(fig, out_dir, "max_error", files)
    return files


def max_errors_on_line(c, n, summary):
    """Max over the judged followers (summary.json's judged_followers when some were lost
    during the run: the others have no data, nan, after that); tracking on the formation error."""
    idx = summary.get("judged_followers") or range(1, n + 1)
    return {"observer_velocity": np.max([np.abs(c["vhat%d" % i] - c["v0"]) for i in idx], axis=0),
            "observer_position": np.max([np.abs(c["xhat%d" % i] - c["x0"]) for i in idx], axis=0),
            "tracking": np.max([np.maximum(np.abs(c["x%d" % i] - offset_of(summary, i) - c["x0"]),
                                           np.abs(c["v%d" % i] - c["v0"])) for i in idx], axis=0)}


def fmt(v, digits=4):
    """Numbers at `digits` significant digits (1.2e-07, not 0.000000), booleans as yes / NO."""
    if v is None:
        return "not settled"
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "%.*g" % (digits, v)
    return html.escape(str(v))


def img_tag(path, name):
    with open(path, "rb") as f:
        data = base64.b64encode(f.read()).decode()
    return '<figure><img id="fig-%s" alt="%s" src="data:image/png;base64,%s"><figcaption>%s</figcaption></figure>' % (
        name, name, data, name)


def settling(summary, key):
    """The settling time, or, when the horizon ended before the bound, that it was not reached by then."""
    if summary["settling_time"][key] is None and summary["bounds_met"][key] is None:
        return "not reached by t = %g s" % summary["duration"]
    return fmt(summary["settling_time"][key])


def met(summary, key):
    """yes / NO, or undetermined when the horizon ended before the bound (summary.json: null)."""
    if summary.get("bounds_met_reason"):
        return "not judged: no theorem covers this scenario"
    if summary["bounds_met"][key] is None:
        return "undetermined: the horizon ends before the bound"
    return fmt(summary["bounds_met"][key])


def table_rows(summary):
    rows = []
    paper = TABLE1.get(summary["protocol"]) if summary.get("scenario") == "paper-example" else None
    for idx, key in enumerate(KEYS):
        rows.append("<tr><th>%s</th><td class='settling'>%s</td><td class='bound'>%s</td><td class='slack'>%s</td>"
                    "<td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td></tr>" % (
                        LABELS[key], settling(summary, key), fmt(summary["bound"][key]),
                        fmt(summary["slack"][key]), fmt(summary["bound_paper"][key]), fmt(summary["slack_paper"][key]),
                        fmt(paper[idx]) if paper else "—", fmt(summary["tolerance"][key], 6),
                        met(summary, key)))
    return "\n".join(rows)


STYLE = """body{font-family:sans-serif;max-width:1250px;margin:1em auto;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}
th{background:#f3f3f3;text-align:left}img{max-width:100%;border:1px solid #ddd}figure{margin:1em 0}
.fail{color:#b00;font-weight:bold}.ok{color:#070}.partial{background:#fee;padding:0.5em;border:1px solid #b00}"""

SCRIPT = """<script>
window.addEventListener('load', function () {
  var imgs = document.images, ok = 0;
  for (var i = 0; i < imgs.length; i++) { if (imgs[i].complete && imgs[i].naturalWidth > 0) ok++; }
  document.body.setAttribute('data-images-loaded', ok + '/' + imgs.length);
});
</script>"""


def html_report(run_dir, summary, files, out_dir):
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>ftc report: %s</title><style>%s</style></head><body>"
             % (html.escape(title_of(summary)), STYLE)]
    parts.append("<h1>ftc run report</h1><p>%s<br>directory: %s</p>" % (html.escape(title_of(summary)), html.escape(os.path.abspath(run_dir))))
    if summary.get("partial"):
        parts.append("<p class='partial'>PARTIAL RUN: %s</p>" % html.escape(str(summary.get("partial_reason"))))
    for lost in summary.get("lost", []):
        parts.append("<p class='partial' id='lost'>The run went on without %s after its period %s: %s. "
                     "The settling times judge followers %s.</p>" % (
                         html.escape(lost["name"]), lost["last_period"], html.escape(lost["reason"]),
                         ", ".join(str(i) for i in summary.get("judged_followers", []))))
    parts.append("<h2>Settling times and slack (Table 1 layout)</h2><table id='slack-table'><tr><th></th><th>settling T [s]</th>"
                 "<th>bound [s]</th><th>slack [s]</th><th>paper's bound [s]</th><th>paper's slack [s]</th>"
                 "<th>paper Table 1 slack [s]</th><th>tolerance [m, m/s]</th><th>bound met</th></tr>%s</table>" % table_rows(summary))
    parts.append("<p>Bounds: <b>bound</b> is what the construction delivers (docs/paper-notes.md items 5, 6); "
                 "<b>paper's bound</b> is the theorems' statement.</p>")
    if summary.get("bounds_met_reason"):
        parts.append("<p class='partial' id='not-guaranteed'>NOT GUARANTEED: %s.</p>"
                     % html.escape(summary["bounds_met_reason"]))
    if summary.get("graph_switches"):
        parts.append("<p id='switches'>The graph switched at t = %s s (graph.schedule; dash-dotted lines in the "
                     "figures). %s</p>" % (", ".join("%.6g" % w["t"] for w in summary["graph_switches"]),
                                           html.escape(summary["bound"].get("kind", ""))))
    ss = summary.get("steady_state", {})
    if ss:
        parts.append("<h2>Steady state (t ≥ %s s)</h2><table id='steady-table'><tr><th>max |x − x0| [m]</th>"
                     "<th>max |v − v0| [m/s]</th><th>max |x̂ − x0| [m]</th><th>max |v̂ − v0| [m/s]</th></tr><tr><td>%s</td><td>%s</td><td>%s</td><td>%s</td></tr></table>"
                     % (fmt(ss["from"]), fmt(ss["position"], 6), fmt(ss["velocity"], 6), fmt(ss["position_estimate"], 6),
                        fmt(ss["velocity_estimate"], 6)))
    g = summary.get("gains", {})
    parts.append("<h2>Gains</h2><table id='gains-table'>")
    for k in ("lambda_min", "gamma_rho", "gamma1", "gamma2", "u0max", "kappa_x", "kappa_x_min", "kappa_v", "kappa_v_min",
              "zeta_x", "zeta_v", "c1", "G2"):
        if k in g:
            parts.append("<tr><th>%s</th><td>%s</td></tr>" % (k, fmt(g[k], 6)))
    parts.append("<tr><th>zeta_i</th><td>%s</td></tr>" % ", ".join(fmt(z, 3) for z in g.get("zeta_i", [])))
    parts.append("<tr><th>from the theorem</th><td>%s</td></tr></table>" % fmt(g.get("from_theorem")))
    parts.append("<h2>Theorem conditions</h2><table id='conditions-table'><tr><th>condition</th><th>lhs</th><th>rhs</th>"
                 "<th>holds</th><th>theorem</th></tr>")
    for cnd in summary.get("conditions", []):
        parts.append("<tr><th>%s</th><td>%s</td><td>%s</td><td class='%s'>%s</td><td>%s</td></tr>" % (
            html.escape(cnd["name"]), fmt(cnd["lhs"], 6), fmt(cnd["rhs"], 6), "ok" if cnd["holds"] else "fail",
            fmt(cnd["holds"]), html.escape(cnd["theorem"])))
    parts.append("</table>")
    if summary.get("processes"):
        parts.append("<h2>Processes</h2><table id='process-table'><tr><th>process</th><th>host</th><th>pid</th><th>exit</th>"
                     "<th>last period</th><th>jitter p50 / p99 / max [µs]</th><th>overruns</th><th>msg age p99 [µs]</th>"
                     "<th>late / missing</th></tr>")
        for p in summary["processes"]:
            loop = p.get("loop")
            if loop:
                ages = [v["age_us"]["p99"] for v in loop["inputs"].values()]
                stale = sum(v["stale"] for v in loop["inputs"].values())
                missing = sum(v.get("missing", 0) for v in loop["inputs"].values())
                lj = "%s / %s / %s" % (fmt(loop["jitter_us"]["p50"], 1), fmt(loop["jitter_us"]["p99"], 1), fmt(loop["jitter_us"]["max"], 1))
                lo, la, ls = str(loop["deadline_overruns"]), fmt(max(ages) if ages else 0.0, 1), "%d / %d" % (stale, missing)
            else:
                lj = lo = la = ls = "—"
            parts.append("<tr><th>%s</th><td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td></tr>"
                         % (html.escape(p["name"]), html.escape(p.get("host", "")), p.get("pid", ""), html.escape(p.get("exit", "")),
                            p.get("last_period", ""), lj, lo, la, ls))
        parts.append("</table>")
        d = summary.get("distributed", {})
        if d:
            parts.append("<p>domain %s, partition %s, discovery %s in %s s, %s periods/s</p>" % (
                d.get("domain"), html.escape(str(d.get("partition"))), html.escape(str(d.get("discovery"))),
                fmt(d.get("discovery_seconds"), 2), fmt(d.get("periods_per_second"), 1)))
    parts.append("<h2>Figures</h2>")
    for name in files:
        parts.append(img_tag(os.path.join(out_dir, name + ".png"), name))
    parts.append(SCRIPT + "</body></html>")
    return "\n".join(parts)


def comparison(runs, out_dir):
    """Overlays the max errors of several runs and tabulates their settling times."""
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    for run_dir, (summary, c, n) in runs:
        m = max_errors(c, n, summary)
        label = "%s / %s / %s" % (summary["protocol"], summary["mode"], summary.get("scheme", "euler"))
        for a, key in zip(ax, KEYS):
            line, = a.semilogy(c["t"], np.maximum(m[key], 1e-16), lw=1, label=label)
            a.axvline(summary["bound"][key], color=line.get_color(), ls=":", lw=1)
    for a, key in zip(ax, KEYS):
        a.set_title(LABELS[key])
        a.set_xlabel("t [s]")
        a.set_ylabel("max over agents [%s] (log)" % UNITS[key])
        a.grid(alpha=0.3, which="both")
        a.legend()
    fig.suptitle("Max error over agents; dotted: each run's UBST")
    files = []
    save(fig, out_dir, "compare", files)
    rows = []
    for run_dir, (summary, c, n) in runs:
        rows.append("<tr><th>%s</th><td>%s</td><td>%s</td><td>%s</td>%s</tr>" % (
            html.escape(os.path.basename(os.path.abspath(run_dir))), summary["protocol"], summary["mode"], summary.get("scheme", "euler"),
            "".join("<td>%s</td><td>%s</td>" % (fmt(summary["settling_time"][k]), fmt(summary["slack"][k])) for k in KEYS)))
    page = ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>ftc comparison</title><style>%s</style></head><body>"
            "<h1>ftc comparison of %d runs</h1><table id='compare-table'><tr><th>run</th><th>protocol</th><th>mode</th><th>scheme</th>%s</tr>%s</table>%s%s</body></html>"
            % (STYLE, len(runs), "".join("<th>T %s</th><th>slack</th>" % k for k in KEYS), "\n".join(rows),
               img_tag(os.path.join(out_dir, "compare.png"), "compare"), SCRIPT))
    with open(os.path.join(out_dir, "compare.html"), "w") as f:
        f.write(page)
    return os.path.join(out_dir, "compare.html")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--out", help="comparison output directory")
    ap.add_argument("--quiet", action="store_true", help="print nothing on success")
    args = ap.parse_args()
    say = (lambda *a: None) if args.quiet else print
    runs = []
    for d in args.dirs:
        for f in ("summary.json", "trajectory.csv"):
            if not os.path.exists(os.path.join(d, f)):
                print("ftc report: %s has no %s (is it a run directory?)" % (d, f), file=sys.stderr)
                return 2
        summary, cols, n = load(d)
        if "settling_time" not in summary:
            print("ftc report: %s/summary.json is a placeholder: the run did not finish writing" % d, file=sys.stderr)
            return 2
        out_dir = os.path.join(d, "report")
        os.makedirs(out_dir, exist_ok=True)
        files = (figures_axes if dimension_of(summary) > 1 else figures)(summary, cols, n, out_dir)
        with open(os.path.join(d, "report.html"), "w") as f:
            f.write(html_report(d, summary, files, out_dir))
        say("wrote %s/report.html and %d figures (PNG, SVG, PDF) in %s" % (d, len(files), out_dir))
        runs.append((d, (summary, cols, n)))
    if len(runs) > 1:
        out = args.out or os.path.join(args.dirs[0], "report")
        os.makedirs(out, exist_ok=True)
        say("wrote %s" % comparison(runs, out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
