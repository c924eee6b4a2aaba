#!/usr/bin/env python3
"""Work-precision of the local stage's quiescence settings (issue 31): the error of each setting
against the exact run (the swing's start, minutes) against its cost (the fraction of grain-steps
integrated; the wall time alone on the 2 cores beside the point where it was measured).

    plot_quiescence_work_precision.py docs/results/quiescence-work-precision.csv OUT.png
    plot_quiescence_work_precision.py docs/results/quiescence-window-settings.csv OUT.png

A table with a `pile` column (several piles, each with its settings) is drawn as the first event's
error against the whole stage's wall time alone, one line per pile through its settings.

Needs matplotlib (python3-matplotlib).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def piles(table, out):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    by_pile = {}
    for r in rows(table):
        if r["wall_alone_s"] and r["first_event_error_min"]:
            by_pile.setdefault(r["pile"], []).append(r)
    markers = {"exact": "s", "fast": "o", "naps to 1e-3": "^"}
    for k, (pile, points) in enumerate(by_pile.items()):
        colour = f"C{k}"
        xs = [float(r["wall_alone_s"]) for r in points]
        ys = [abs(float(r["first_event_error_min"])) for r in points]
        ax.plot(xs, ys, "-", color=colour, lw=0.8, label=pile)
        for r, x, y in zip(points, xs, ys):
            ax.plot(x, y, markers.get(r["setting"], "o"), color=colour)
    ax.axhline(1.0, color="tab:red", lw=0.8, ls="--")
    ax.axvline(180.0, color="tab:grey", lw=0.8, ls=":")
    ax.text(185, 8.5, "3 min", color="tab:grey", fontsize=7)
    ax.text(1000, 1.15, "issue 31: an event within a minute", color="tab:red", fontsize=7)
    ax.set_xscale("log")
    ax.set_xlabel("whole stage alone on 2 cores [s] (square: exact, circle: fast, triangle: naps to 1e-3)")
    ax.set_ylabel("first event against the exact run's [min]")
    ax.set_title("Local stage, whole window (18 → 18 R_E), six piles, trajectory 2, p_y", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


def main(table, out):
    if "pile" in rows(table)[0]:
        return piles(table, out)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for r in rows(table):
        x, y = float(r["grain_steps"]), float(r["first_event_error_min"])
        ax.plot(x, y, "o", color="tab:blue" if r["setting"] != "exact" else "black")
        label = r["setting"] + (f"\n{float(r['wall_alone_s']):.0f} s alone" if r["wall_alone_s"] else "")
        ax.annotate(label, (x, y), textcoords="offset points", xytext=(6, 4), fontsize=7)
    ax.axhline(1.0, color="tab:red", lw=0.8, ls="--")
    ax.text(0.78, 1.08, "issue 31: an event within a minute", color="tab:red", fontsize=7)
    ax.set_xlabel("grain-steps integrated (fraction of the exact run's)")
    ax.set_ylabel("swing's start against the exact run [min]")
    ax.set_title("Local stage, whole window (18 → 18 R_E), gravel pile seed 1", fontsize=9)
    ax.set_xlim(0, 1.15)
    ax.set_ylim(-0.3, 6)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
