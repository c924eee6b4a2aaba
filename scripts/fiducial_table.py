#!/usr/bin/env python3
"""Markdown table of the fiducial-trajectory campaign (paper Figs. 9 and 11) from the runner's
campaign.csv of workflows/fiducial-trajectories.yaml, with the paper's pole ranking (§3.2) beside
each row. With the run's forcing outputs it adds the leading pole when the librational term
(LTIF) is left out of F_E, which is what decides the ranking in the yz-plane trajectories.
Angles in degrees, times in minutes.
    /usr/bin/python3 scripts/fiducial_table.py CAMPAIGN_CSV [FORCING_OUTPUTS_DIR]"""
import csv
import math
import os
import sys

from campaign_csv import degrees, value

SETS = {range(1, 5): "A (planet along x)", range(5, 9): "B (along y)", range(9, 13): "C (along z)"}
# Paper §3.2: "trajectories in the same plane always share similar variation at the three poles,
# such as {1,2,5,6}, {3,4,9,10}, and {7,8,11,12}"; "The most perturbed pole is p_y ..., except in
# trajectories {3,4,9,10}".
PLANES = {(1, 2, 5, 6): "{1,2,5,6}: body x-y", (3, 4, 9, 10): "{3,4,9,10}: x-z", (7, 8, 11, 12): "{7,8,11,12}: y-z"}
POLES = ("p_x", "p_y", "p_z")


def set_of(trajectory):
    return next(name for span, name in SETS.items() if trajectory in span)


def plane_of(trajectory):
    return next(name for group, name in PLANES.items() if trajectory in group)


def paper_leader(trajectory):
    return "not p_y" if trajectory in (3, 4, 9, 10) else "p_y"


def leader_without_ltif(forcing_dir, trajectory):
    """The pole with the largest |Δθ| when F_E is summed without its −(dω/dt)×l term."""
    import h5py
    import numpy as np
    best = {}
    with h5py.File(os.path.join(forcing_dir, f"trajectory={trajectory}.h5"), "r") as f:
        for pole in POLES:
            e = f[f"sites/{pole}/effective_gravity"][()] - f[f"sites/{pole}/ltif"][()]
            theta = np.arctan2(np.hypot(e[:, 0], e[:, 1]), -e[:, 2])
            best[pole] = float(np.abs(theta - theta[0]).max()) * 180.0 / math.pi
    return max(best, key=best.get), best


def main(path, forcing_dir=None):
    rows = list(csv.DictReader(open(path)))
    deg = lambda row, key: degrees(row, "forcing", "summary." + key)  # noqa: E731
    minutes = lambda row, key: value(row, "forcing", "summary." + key)[0] / 60.0  # noqa: E731
    extra = " | without LTIF: leads (p_x, p_y, p_z °)" if forcing_dir else ""
    print("| trajectory | set | orbit plane (paper's group) | max Δθ anywhere (°) | at (lat, lon) (°) | time of max (min) "
          "| max Δθ p_x (°) | p_y (°) | p_z (°) | most perturbed pole | paper (§3.2) | agrees |"
          f" strong at p_y (min){extra} |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|" + ("---|" if forcing_dir else ""))
    for row in rows:
        t = int(row["trajectory"])
        poles = {p: deg(row, p + ".max_abs_delta_slope") for p in POLES}
        lead, paper = max(poles, key=poles.get), paper_leader(t)
        agrees = "yes" if (lead == paper or (paper == "not p_y" and lead != "p_y")) else "**no**"
        tail = ""
        if forcing_dir:
            without, values = leader_without_ltif(forcing_dir, t)
            tail = f" | {without} ({', '.join(f'{values[p]:.3f}' for p in POLES)})"
        print(f"| {t} | {set_of(t)} | {plane_of(t)} | {deg(row, 'max_abs_delta_slope'):.3f} "
              f"| ({deg(row, 'latitude_of_max'):.0f}, {deg(row, 'longitude_of_max'):.0f}) "
              f"| {minutes(row, 'time_of_max'):+.1f} "
              f"| {poles['p_x']:.3f} | {poles['p_y']:.3f} | {poles['p_z']:.4f} | {lead} | {paper} | {agrees} "
              f"| {minutes(row, 'p_y.strong_duration'):.0f}{tail} |")


if __name__ == "__main__":
    main(*(sys.argv[1:3] or [".tidepile/runs/fiducial-trajectories/campaign.csv"]))
