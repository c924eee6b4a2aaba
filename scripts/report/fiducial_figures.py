#!/usr/bin/env python3
"""Figures of the fiducial-trajectory campaign from the runner's campaign.csv (paper Figs. 9, 11):
the largest slope change per trajectory, anywhere and at each pole, grouped by the three sets.
    python3 scripts/report/fiducial_figures.py CAMPAIGN_CSV OUT_DIR
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DEG = 180.0 / math.pi


def column(row, key):
    return float(next(v for k, v in row.items() if k.startswith("forcing.summary/" + key + " ")))


def main(csv_path, out_dir):
    rows = list(csv.DictReader(open(csv_path)))
    os.makedirs(out_dir, exist_ok=True)
    t = [int(r["trajectory"]) for r in rows]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    anywhere = [column(r, "max_abs_delta_slope") * DEG for r in rows]
    ax.bar(t, anywhere, color="0.7", label="anywhere")
    ax.set_ylim(0, 1.25 * max(anywhere))
    for pole, colour, dx in (("p_x", "tab:red", -0.25), ("p_y", "tab:green", 0.0), ("p_z", "tab:blue", 0.25)):
        ax.plot([x + dx for x in t], [column(r, pole + "/max_abs_delta_slope") * DEG for r in rows], "o",
                color=colour, label=pole)
    for start, name in ((1, "A: planet along x"), (5, "B: along y"), (9, "C: along z")):
        ax.axvspan(start - 0.5, start + 3.5, color="0.95" if start == 5 else "white", zorder=0)
        ax.text(start + 1.5, ax.get_ylim()[1] * 0.97, name, ha="center", va="top")
    ax.set(xlabel="fiducial trajectory", ylabel="max |Δθ| [°]", xticks=t,
           title="Largest slope change per fiducial trajectory (5.6 R_E)")
    ax.legend(loc="upper center", ncol=4, bbox_to_anchor=(0.5, 0.9), frameon=False)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "fiducial-max-delta-slope.png"), dpi=90, metadata={"Software": None})
    print(os.path.join(out_dir, "fiducial-max-delta-slope.png"))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
