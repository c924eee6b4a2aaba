#!/usr/bin/env python3
"""Figures of the fiducial-trajectory campaign (paper Figs. 9-11): from the runner's campaign.csv,
the largest slope change per trajectory, anywhere and at each pole, grouped by the three sets
(Fig. 9); from the forcing artifacts, the maps of Δθ at perigee of the sets A, B, C (Fig. 10,
trajectories 1, 5, 9 as the paper shows them) and Δθ(t) at the three poles for all 12 (Fig. 11).
    python3 scripts/report/fiducial_figures.py CAMPAIGN_CSV OUT_DIR [FORCING_OUTPUTS_DIR]
FORCING_OUTPUTS_DIR holds trajectory=N.h5 (the run's outputs/forcing)."""
import csv
import math
import os
import sys

import h5py

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DEG = 180.0 / math.pi
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from campaign_csv import degrees  # noqa: E402  (scripts/)


def set_maps(forcing_dir, out_dir):
    """Fig. 10: |Δθ| at perigee over the surface, one colour scale up to 1.8° as in the paper."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 3.4), layout="constrained")
    for ax, (n, name) in zip(axes, ((1, "A"), (5, "B"), (9, "C"))):
        with h5py.File(os.path.join(forcing_dir, f"trajectory={n}.h5"), "r") as f:
            lon, lat = f["map/longitude"][()] * DEG, f["map/latitude"][()] * DEG
            grid = abs(f["map/delta_slope_perigee"][()]) * DEG
        mesh = ax.pcolormesh(lon, lat, grid, shading="nearest", cmap="jet", vmin=0, vmax=1.8)
        ax.set(title=f"set {name} (trajectory {n}): |Δθ| at perigee", xlabel="longitude [°]", ylabel="latitude [°]",
               aspect="equal")
    fig.colorbar(mesh, ax=axes.tolist(), label="|Δθ| [°]")
    path = os.path.join(out_dir, "fiducial-set-maps.png")
    fig.savefig(path, dpi=80, metadata={"Software": None})
    print(path)


def pole_series(forcing_dir, out_dir):
    """Fig. 11: Δθ(t) at p_x (dashed), p_y (solid), p_z (dotted), one panel per trajectory, one scale."""
    fig, axes = plt.subplots(3, 4, figsize=(14, 8), sharex=True, sharey=True, layout="constrained")
    for n, ax in enumerate(axes.flat, start=1):
        with h5py.File(os.path.join(forcing_dir, f"trajectory={n}.h5"), "r") as f:
            t = f["time_from_perigee"][()] / 60.0
            for pole, style in (("p_x", "--"), ("p_y", "-"), ("p_z", ":")):
                ax.plot(t, f[f"poles/{pole}/delta_slope"][()] * DEG, style, color="k", lw=1.0, label=pole)
        ax.text(0.04, 0.92, str(n), transform=ax.transAxes, va="top", fontweight="bold")
        ax.set_xlim(-120, 120)
    for ax in axes[-1]:
        ax.set_xlabel("time from perigee [min]")
    for ax in axes[:, 0]:
        ax.set_ylabel("Δθ [°]")
    axes[0, 0].legend(loc="lower left", fontsize=8, frameon=False)
    path = os.path.join(out_dir, "fiducial-pole-series.png")
    fig.savefig(path, dpi=80, metadata={"Software": None})
    print(path)


def main(csv_path, out_dir, forcing_dir=None):
    rows = list(csv.DictReader(open(csv_path)))
    os.makedirs(out_dir, exist_ok=True)
    t = [int(r["trajectory"]) for r in rows]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    anywhere = [degrees(r, "forcing", "summary.max_abs_delta_slope") for r in rows]
    ax.bar(t, anywhere, color="0.7", label="anywhere")
    ax.set_ylim(0, 1.25 * max(anywhere))
    for pole, colour, dx in (("p_x", "tab:red", -0.25), ("p_y", "tab:green", 0.0), ("p_z", "tab:blue", 0.25)):
        ax.plot([x + dx for x in t], [degrees(r, "forcing", f"summary.{pole}.max_abs_delta_slope") for r in rows], "o",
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
    if forcing_dir:
        set_maps(forcing_dir, out_dir)
        pole_series(forcing_dir, out_dir)


if __name__ == "__main__":
    main(*sys.argv[1:4])
