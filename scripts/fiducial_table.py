#!/usr/bin/env python3
"""Markdown table of the fiducial-trajectory campaign (paper Figs. 9 and 11) from the runner's
campaign.csv of workflows/fiducial-trajectories.yaml. Angles in degrees, times in minutes."""
import csv
import math
import sys

SETS = {range(1, 5): "A (planet along x)", range(5, 9): "B (along y)", range(9, 13): "C (along z)"}


def set_of(trajectory):
    return next(name for span, name in SETS.items() if trajectory in span)


def main(path):
    rows = list(csv.DictReader(open(path)))
    deg = lambda rad: float(rad) * 180.0 / math.pi
    minutes = lambda s: float(s) / 60.0
    col = lambda row, key: next(v for k, v in row.items() if k.startswith("forcing.summary/" + key + " "))
    print("| trajectory | set | max Δθ anywhere (°) | at (lat, lon) (°) | time of max (min) "
          "| max Δθ p_x (°) | p_y (°) | p_z (°) | most perturbed pole | strong at p_y (min) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        t = int(row["trajectory"])
        poles = {p: deg(col(row, p + "/max_abs_delta_slope")) for p in ("p_x", "p_y", "p_z")}
        print(f"| {t} | {set_of(t)} | {deg(col(row, 'max_abs_delta_slope')):.3f} "
              f"| ({deg(col(row, 'latitude_of_max')):.0f}, {deg(col(row, 'longitude_of_max')):.0f}) "
              f"| {minutes(col(row, 'time_of_max')):+.1f} "
              f"| {poles['p_x']:.3f} | {poles['p_y']:.3f} | {poles['p_z']:.4f} | {max(poles, key=poles.get)} "
              f"| {minutes(col(row, 'p_y/strong_duration')):.0f} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "workflows/.tidepile/runs/fiducial-trajectories/campaign.csv")
