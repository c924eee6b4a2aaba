#!/usr/bin/env python3
"""Work-precision of the local stage's quiescence settings (issue 31): the error of each setting
against the exact run (the swing's start, minutes) against its cost (the fraction of grain-steps
integrated; the wall time alone on the 2 cores beside the point where it was measured).

    plot_quiescence_work_precision.py docs/results/quiescence-work-precision.csv OUT.png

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


def main(table, out):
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
