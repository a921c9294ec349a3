#!/usr/bin/env python3
"""Reproduce the paper's figures 3a/3b, 4a/4b, 5a/5b from UavFormation.fmu through fmpy.

T. Muslimov, "Adaptation Strategy for a Distributed Autonomous UAV Formation in Case of Aircraft
Loss": a 4-UAV decentralized circular formation (open chain) loses UAV 3 at t = 300 s.

Three runs of the FMU's DefaultExperiment (0..900 s, communication step 0.1 s):
  no loss                      -> fig3a_trajectories.png, fig3b_phase_errors.png
  loss of UAV 3, no adaptation -> fig4a_errors_after_loss.png, fig4b_speeds_after_loss.png
  loss of UAV 3, adaptation    -> fig5a_speeds_adaptation.png, fig5b_shifts_adaptation.png
the figure of the FMU's documentation page (UavFormation_paper_scenario.png: Fig. 4b and 5a side
by side; copy it to docs/figures/ after a run with the defaults to update the shipped one)
and a table of final speeds and errors (printed, and written to summary.md).

Usage:
    python examples/paper_experiment.py [--fmu PATH] [--out DIR] [--uav-model six_dof|kinematic] [--tau-p 0.1]

The FMU defaults to $UAVFORMATION_FMU, else target/fmu/UavFormation.fmu (build it with
`cargo run --release --bin build_fmu`).
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from choices import choice_codes, parse_choice  # noqa: E402

import fmpy  # noqa: E402
from fmpy import read_model_description, simulate_fmu  # noqa: E402

REPO_ROOT = Path(__file__).resolve().parents[1]
LOST = 3  # the paper loses UAV No. 3
COLORS = {1: "tab:blue", 2: "tab:orange", 3: "tab:green", 4: "tab:red"}


def parse_args(argv=None):
    default_fmu = os.environ.get("UAVFORMATION_FMU", str(REPO_ROOT / "target" / "fmu" / "UavFormation.fmu"))
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu", default=default_fmu, help="path to UavFormation.fmu (default: %(default)s)")
    parser.add_argument("--out", default=str(REPO_ROOT / "results"), help="output folder (default: %(default)s)")
    parser.add_argument("--uav-model", default="six_dof",
                        help="aircraft model: kinematic or six_dof, or their codes 1, 2 (default: %(default)s)")
    parser.add_argument("--tau-p", type=float, default=0.1, help="adaptation time-scale factor (paper: 0.1)")
    parser.add_argument("--stop-time", type=float, default=None,
                        help="end of the runs (default: the DefaultExperiment's, 900 s; shorter runs are for smoke tests)")
    return parser.parse_args(argv)


# ------------------------------------------------------------------------------------ the FMU
class Formation:
    """The FMU, its model description and the parameter defaults."""

    def __init__(self, path: Path, stop_time=None):
        self.path = path
        self.md = read_model_description(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.codes = choice_codes(path)
        self.n = sum(1 for name in self.vars if name.startswith("uav[") and name.endswith("].alive"))
        self.unzipdir = fmpy.extract(str(path))
        self.stop_time = float(stop_time if stop_time is not None else self.md.defaultExperiment.stopTime)

    def close(self):
        shutil.rmtree(self.unzipdir, ignore_errors=True)

    def default(self, name):
        v = self.vars[name]
        return float(v.start) if v.type == "Real" else int(v.start)

    def enum_value(self, name, item):
        """The code of choice ``item`` (a name or a code) of the Integer choice ``name``."""
        try:
            return parse_choice(self.codes, name, item)
        except ValueError as e:
            sys.exit(str(e))

    def simulate(self, start_values):
        de = self.md.defaultExperiment
        # The DefaultExperiment's step is passed explicitly: fmpy would otherwise widen the
        # output interval to keep at most 1000 steps.
        return simulate_fmu(
            self.unzipdir,
            model_description=self.md,
            start_time=float(de.startTime),
            stop_time=self.stop_time,
            output_interval=float(de.stepSize),
            start_values=start_values,
        )


def analytic_speed(f: Formation, lost: int) -> float:
    """Common airspeed of the survivors after losing `lost` from the chain, no adaptation.

    At a stationary pattern all alive UAVs share one interaction
        x* = sum over current links of (dp_head - dn_tail) / N_alive
    (the sum of xt_i = en_i - ep_i telescopes to the desired copies' mismatch), and
        V* = V0 + v_f (2/pi) atan(k_theta x*).
    The new link (lost-1) -> (lost+1) joins dn = D_(lost-1) with dp = D_lost.
    """
    if lost in (0, 1, f.n):
        mismatch = 0.0
    else:
        mismatch = f.default(f"D[{lost}]") - f.default(f"D[{lost - 1}]")
    x = mismatch / (f.n - (1 if lost else 0))
    return f.default("V0") + f.default("v_f") * (2 / math.pi) * math.atan(f.default("k_theta") * x)


# ------------------------------------------------------------------------------------ figures
def alive_mask(res, i):
    return np.asarray(res[f"uav[{i}].alive"], dtype=bool)


def finish(fig, ax, out: Path, name: str, title: str):
    ax.set_title(title, fontsize=11)
    ax.grid(True, alpha=0.3)
    if ax.get_legend() is None:
        ax.legend(loc="best", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / name, dpi=130)
    plt.close(fig)
    print(f"wrote {out / name}")


def mark_loss(ax, t_loss, label=True):
    """The loss instant: a black dotted vertical line (V0 is dash-dotted, analytic levels dashed)."""
    ax.axvline(t_loss, color="k", ls=":", lw=1.2, label=f"loss of UAV {LOST} (t = {t_loss:g} s)" if label else None)


def relink_index(res):
    """Index of the first communication point after the re-linking (UAV 2's successor is UAV 4 from
    here on): the first point where UAV 3 is no longer alive (the loss is detected at once,
    detection_delay = 0, so the re-linking is the loss instant)."""
    dead = np.flatnonzero(~alive_mask(res, LOST))
    return int(dead[0]) if dead.size else len(res["time"])


def split_at(y, k):
    """(y before index k, y from k on) as two full-length arrays with NaN elsewhere, so the two
    links of UAV 2 are drawn as two lines with no vertical jump between them."""
    y = np.asarray(y, dtype=float)
    before, after = y.copy(), y.copy()
    before[k:] = np.nan
    after[:k] = np.nan
    return before, after


def annotate_relink(ax, t, y_before, y_after, xytext):
    """Arrow at the jump of UAV 2's curve where its link switches from 2-3 to 2-4."""
    ax.annotate(f"re-linking at t = {t:g} s: UAV 2's successor\nis UAV 4 (link 2-3 becomes 2-4)",
                xy=(t, y_after), xytext=xytext, textcoords="data", fontsize=8.5,
                arrowprops=dict(arrowstyle="->", color="0.2", lw=0.9))
    ax.plot([t, t], [y_before, y_after], color="0.6", lw=0.8, ls="-", zorder=1)


def fig3(f: Formation, res, out: Path):
    rho = f.default("rho")
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    th = np.linspace(0, 2 * np.pi, 361)
    ax.plot(rho * np.sin(th), rho * np.cos(th), "k--", lw=1.0, zorder=5, label=f"orbit, radius {rho:g} m")
    ax.plot([0], [0], "k+", ms=10, label="target")
    for i in range(1, f.n + 1):
        east, north = res[f"uav[{i}].east"], res[f"uav[{i}].north"]
        ax.plot(east, north, color=COLORS.get(i), lw=1.0, label=f"UAV {i}")
        ax.plot(east[0], north[0], "o", color=COLORS.get(i), ms=5)
        ax.plot(east[-1], north[-1], "s", color=COLORS.get(i), ms=5)
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="upper right", fontsize=9)
    finish(fig, ax, out, "fig3a_trajectories.png",
           "Fig. 3a: trajectories of the 4-UAV formation (o start, \u25a1 end)")

    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    t = res["time"]
    for i in range(1, f.n):
        ax.plot(t, res[f"uav[{i}].error_next"], color=COLORS.get(i), lw=1.2,
                label=f"link {i}-{i + 1} (error_next of UAV {i})")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("phase-shift error (rad)")
    finish(fig, ax, out, "fig3b_phase_errors.png", "Fig. 3b: phase-shift errors, no loss")


COLOR_24 = "tab:purple"  # link 2-4, the link UAV 2 leads after re-linking


def fig4(f: Formation, res, out: Path, v_star: float):
    t = res["time"]
    t_loss = f.default("loss_time")
    x_star = (f.default(f"D[{LOST}]") - f.default(f"D[{LOST - 1}]")) / (f.n - 1)
    k = relink_index(res)
    e1 = np.asarray(res["uav[1].error_next"], dtype=float)
    e23, e24 = split_at(res["uav[2].error_next"], k)
    fig, ax = plt.subplots(figsize=(7.6, 6.0))
    ax.plot(t, e1, color=COLORS[1], lw=1.2, label="link 1-2 (error_next of UAV 1)")
    ax.plot(t, e23, color=COLORS[2], lw=1.2, label="link 2-3 (error_next of UAV 2, until the loss)")
    ax.plot(t, e24, color=COLOR_24, lw=1.2, label="link 2-4 (error_next of UAV 2, after re-linking)")
    # The analytic equilibrium holds only after the loss (before it the pattern is attainable and
    # the errors go to 0): drawn from the loss to the end.
    t_end = float(t[-1])
    ax.hlines(x_star, t_loss, t_end, color=COLORS[1], ls="--", lw=1.0,
              label=f"after the loss, analytic x* = {x_star:.4f} rad (link 1-2)")
    ax.hlines(2 * x_star, t_loss, t_end, color=COLOR_24, ls="--", lw=1.0,
              label=f"after the loss, analytic 2x* = {2 * x_star:.4f} rad (link 2-4)")
    mark_loss(ax, t_loss)
    if k < len(t):
        annotate_relink(ax, float(t[k]), e23[k - 1], e24[k], (t_loss + 60, 0.8 * np.nanmax(e24)))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("phase-shift error (rad)")
    # Limits that show both whole curves (the start is more than 2 rad off the pattern).
    lo = min(np.nanmin(e1), np.nanmin(np.fmin(e23, e24)))
    hi = max(np.nanmax(e1), np.nanmax(np.fmax(e23, e24)))
    pad = 0.05 * (hi - lo)
    ax.set_ylim(lo - pad, hi + pad)
    # Legend below the axes, inset in the empty lower right: neither hides a curve.
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=8)
    # Inset: the approach to the equilibrium, where the whole-curve scale hides x* and 2x*.
    late = t >= t_loss + 100
    if late.any():
        inset = ax.inset_axes([0.52, 0.08, 0.45, 0.34])
        inset.plot(t[late], e1[late], color=COLORS[1], lw=1.1)
        inset.plot(t[late], e24[late], color=COLOR_24, lw=1.1)
        inset.hlines([x_star, 2 * x_star], t[late][0], t_end, colors=[COLORS[1], COLOR_24], ls="--", lw=0.9)
        inset.set_ylim(2 * x_star - 0.06, x_star + 0.06)
        inset.set_title(f"zoom, t \u2265 {t_loss + 100:g} s", fontsize=8)
        inset.tick_params(labelsize=7)
        inset.grid(True, alpha=0.3)
    finish(fig, ax, out, "fig4a_errors_after_loss.png",
           f"Fig. 4a: phase-shift errors of the 3-UAV formation (UAV {LOST} lost, no adaptation)")

    speeds_figure(f, res, out, "fig4b_speeds_after_loss.png",
                  f"Fig. 4b: airspeeds after losing UAV {LOST}, no adaptation",
                  v_star, f"after the loss, analytic V* = {v_star:.4f} m/s", level_from=t_loss)


def speeds_figure(f: Formation, res, out: Path, name: str, title: str, level: float, level_label: str,
                  level_from=None, ax=None):
    """Airspeeds of the UAVs, the expected level (dashed black, from `level_from` on), V0
    (dash-dotted grey, if it is not the level) and the loss instant (dotted black)."""
    t = res["time"]
    t_loss = f.default("loss_time")
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(7.0, 4.2))
    for i in range(1, f.n + 1):
        a = alive_mask(res, i)
        v = np.where(a, res[f"uav[{i}].airspeed"], np.nan)
        label = f"UAV {i}" + (" (lost)" if not a.all() else "")
        ax.plot(t, v, color=COLORS.get(i), lw=1.1, alpha=0.6 if not a.all() else 1.0, label=label)
    start = float(t[0]) if level_from is None else level_from
    ax.hlines(level, start, float(t[-1]), color="k", ls="--", lw=1.2, label=level_label)
    if not math.isclose(level, f.default("V0")):
        ax.axhline(f.default("V0"), color="0.45", ls="-.", lw=1.0, label=f"V0 = {f.default('V0'):g} m/s")
    mark_loss(ax, t_loss)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("airspeed (m/s)")
    ax.set_ylim(f.default("V_min") - 0.3, f.default("V_max") + 0.3)
    if own:
        finish(fig, ax, out, name, title)


def unwrap_segments(shift, k):
    """The shift unwrapped (numpy.unwrap) on each side of the re-linking at index k, where the
    link itself changes (a true jump, not a wrap), each side anchored so that its last value is
    the shift in [0, 2 pi): the start then reads as a small negative shift (UAV 2 behind UAV 1)
    instead of a wrap from 2 pi to 0."""
    y = np.asarray(shift, dtype=float)
    out = np.full_like(y, np.nan)
    for part in (slice(0, k), slice(k, len(y))):
        seg = y[part]
        if seg.size:
            u = np.unwrap(seg)
            out[part] = u + (seg[-1] - u[-1])
    return out


def fig5(f: Formation, res, out: Path, tau_p: float):
    speeds_figure(f, res, out, "fig5a_speeds_adaptation.png",
                  f"Fig. 5a: airspeeds after losing UAV {LOST}, adaptation tau_p = {tau_p:g}",
                  f.default("V0"), f"V0 = {f.default('V0'):g} m/s")
    t = res["time"]
    t_loss = f.default("loss_time")
    k = relink_index(res)
    s1 = unwrap_segments(res["uav[1].shift_next"], len(t))  # link 1-2 never changes
    s2 = unwrap_segments(res["uav[2].shift_next"], k)
    s23, s24 = split_at(s2, k)
    d23, d24 = split_at(res["uav[2].desired_next"], k)
    fig, ax = plt.subplots(figsize=(7.6, 4.6))
    ax.plot(t, s1, color=COLORS[1], lw=1.2, label="shift 1-2 (shift_next of UAV 1)")
    ax.plot(t, s23, color=COLORS[2], lw=1.2, label="shift 2-3 (shift_next of UAV 2, until the loss)")
    ax.plot(t, s24, color=COLOR_24, lw=1.2, label="shift 2-4 (shift_next of UAV 2, after re-linking)")
    ax.plot(t, res["uav[1].desired_next"], color=COLORS[1], ls="--", lw=1.0, label="desired 1-2 (UAV 1's copy)")
    ax.plot(t, d23, color=COLORS[2], ls="--", lw=1.0, label="desired 2-3 (UAV 2's copy)")
    ax.plot(t, d24, color=COLOR_24, ls="--", lw=1.0, label="desired 2-4 (UAV 2's copy, adapted)")
    mark_loss(ax, t_loss)
    if k < len(t):
        annotate_relink(ax, float(t[k]), s23[k - 1], s24[k], (t_loss + 80, s24[k] + 0.6))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("phase shift (rad), unwrapped")
    lo = min(np.nanmin(s1), np.nanmin(np.fmin(s23, s24)), 0.0)
    hi = max(np.nanmax(s1), np.nanmax(np.fmax(s23, s24)))
    ax.set_ylim(lo - 0.3, hi + 1.2)
    ax.legend(loc="lower right", fontsize=8)
    finish(fig, ax, out, "fig5b_shifts_adaptation.png",
           f"Fig. 5b: phase shifts during adaptive reconfiguration (tau_p = {tau_p:g})")


DOCS_FIGURE = "UavFormation_paper_scenario.png"


def documentation_figure(f: Formation, loss, adapt, out: Path, v_star: float, uav_model: str, tau_p: float):
    """The figure of the FMU's documentation page (docs/figures/UavFormation_paper_scenario.png,
    regenerated by copying this file there after a run with the defaults): the airspeeds of
    Fig. 4b and Fig. 5a side by side."""
    t_loss = f.default("loss_time")
    fig, (a, b) = plt.subplots(1, 2, figsize=(10.0, 3.8), sharey=True)
    speeds_figure(f, loss, out, "", "", v_star, f"after the loss, V* = {v_star:.4f} m/s", level_from=t_loss, ax=a)
    speeds_figure(f, adapt, out, "", "", f.default("V0"), f"V0 = {f.default('V0'):g} m/s", ax=b)
    a.set_title("no adaptation: the survivors settle at V*", fontsize=10)
    b.set_title(f"adaptation (tau_p = {tau_p:g}): back to V0", fontsize=10)
    b.set_ylabel("")
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=7.5)
    fig.suptitle(f"UavFormation, paper scenario: 4 UAVs in a chain, {uav_model} aircraft, UAV {LOST} lost at "
                 f"{t_loss:g} s", fontsize=11)
    fig.tight_layout()
    fig.savefig(out / DOCS_FIGURE, dpi=100)
    plt.close(fig)
    print(f"wrote {out / DOCS_FIGURE}")


# ------------------------------------------------------------------------------------ summary
def final_links(f: Formation, res):
    """The chain's links at the end of a run: consecutive alive UAVs (i, j), i leading."""
    alive = [i for i in range(1, f.n + 1) if alive_mask(res, i)[-1]]
    return list(zip(alive, alive[1:]))


def summary_rows(f: Formation, runs):
    rows = []
    for label, res, lost, expected in runs:
        alive = [i for i in range(1, f.n + 1) if i != lost]
        speeds = {i: float(res[f"uav[{i}].airspeed"][-1]) for i in range(1, f.n + 1)}
        rows.append({
            "scenario": label,
            "speeds": {i: (speeds[i] if i in alive else None) for i in range(1, f.n + 1)},
            "mean": float(np.mean([speeds[i] for i in alive])),
            "expected": expected,
            # The error of link i-j is uav[i].error_next, the error of the link UAV i leads.
            "link_errors": {(i, j): float(res[f"uav[{i}].error_next"][-1]) for i, j in final_links(f, res)},
            "E": float(res["E"][-1]),
        })
    return rows


def markdown_table(f: Formation, rows):
    """One column per link, so each column has one meaning: the no-loss run has links 1-2, 2-3,
    3-4; after losing UAV 3, UAV 2 leads link 2-4. A link a run does not have at its end reads
    '-'."""
    links = []
    for r in rows:
        links += [link for link in r["link_errors"] if link not in links]
    head = (["scenario"] + [f"V{i} (m/s)" for i in range(1, f.n + 1)]
            + ["mean V (m/s)", "expected V (m/s)", "max dev. from expected (m/s)"]
            + [f"error of link {i}-{j} (rad)" for i, j in links] + ["E (rad2)"])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        alive_speeds = [v for v in r["speeds"].values() if v is not None]
        worst = max(abs(v - r["expected"]) for v in alive_speeds)
        cells = [r["scenario"]]
        cells += ["lost" if v is None else f"{v:.6f}" for v in r["speeds"].values()]
        cells += [f"{r['mean']:.6f}", f"{r['expected']:.6f}", f"{worst:.2e}"]
        cells += [f"{r['link_errors'][link]:+.2e}" if link in r["link_errors"] else "-" for link in links]
        cells += [f"{r['E']:.3e}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


TABLE_NOTE = ("The error of link i-j is `uav[i].error_next` at the end of the run, the error of the link "
              "UAV i leads (its successor is j): after UAV 3 is lost, UAV 2 re-links to UAV 4 and leads "
              "link 2-4, so links 2-3 and 3-4 no longer exist ('-').")


def main(argv=None):
    args = parse_args(argv)
    fmu = Path(args.fmu)
    if not fmu.is_file():
        sys.exit(f"UavFormation.fmu not found at {fmu}: build it with `cargo run --release --bin build_fmu` "
                 f"or pass --fmu / set UAVFORMATION_FMU")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    f = Formation(fmu, args.stop_time)
    try:
        model = f.enum_value("uav_model", args.uav_model)
        off, after_loss = f.enum_value("adaptation", "off"), f.enum_value("adaptation", "after_loss")
        base = {"uav_model": model, "topology": f.enum_value("topology", "chain")}
        print(f"FMU {fmu} (N = {f.n}), uav_model = {args.uav_model}")

        no_loss = f.simulate({**base, "lost_uav": 0, "adaptation": off})
        loss = f.simulate({**base, "lost_uav": LOST, "adaptation": off})
        adapt = f.simulate({**base, "lost_uav": LOST, "adaptation": after_loss, "tau_p": args.tau_p})

        v0 = f.default("V0")
        v_star = analytic_speed(f, LOST)
        fig3(f, no_loss, out)
        fig4(f, loss, out, v_star)
        fig5(f, adapt, out, args.tau_p)
        documentation_figure(f, loss, adapt, out, v_star, args.uav_model, args.tau_p)

        rows = summary_rows(f, [
            ("no loss", no_loss, 0, v0),
            (f"UAV {LOST} lost, no adaptation", loss, LOST, v_star),
            (f"UAV {LOST} lost, adaptation tau_p = {args.tau_p:g}", adapt, LOST, v0),
        ])
        table = markdown_table(f, rows)
        text = "\n".join([
            f"# Paper experiment: final values at t = {f.stop_time:g} s",
            "",
            f"FMU `{fmu.name}`, N = {f.n}, uav_model = {args.uav_model}, chain topology, "
            f"V0 = {v0:g} m/s, loss of UAV {LOST} at t = {f.default('loss_time'):g} s, "
            f"runs 0..{f.stop_time:g} s with communication step {float(f.md.defaultExperiment.stepSize):g} s.",
            "",
            f"Analytic post-loss speed without adaptation: V* = V0 + v_f (2/pi) atan(k_theta (D{LOST} - D{LOST - 1}) / "
            f"{f.n - 1}) = {v_star:.10f} m/s.",
            "",
            table,
            "",
            TABLE_NOTE,
            "",
        ])
        (out / "summary.md").write_text(text)
        print()
        print(text)
        print(f"wrote {out / 'summary.md'}")
    finally:
        f.close()


if __name__ == "__main__":
    main()
